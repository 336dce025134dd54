"""Collection is a function of (base seed, episode index): worker count cannot change it."""

from _support import compose_cfg

from pipeline.stages import run_stage


def test_one_and_two_workers_and_ray_write_identical_episodes(tmp_path):
    arts = {}
    for name, overrides in (("1", ["collect.n_workers=1"]), ("2", ["collect.n_workers=2"]),
                            ("ray", ["collect.n_workers=2", "collect.launcher=ray"])):
        cfg = compose_cfg(["collect.n_episodes=3", "task.horizon=130", *overrides,
                           f"artifacts_root={tmp_path / name}"])
        arts[name] = run_stage(cfg, "collect", quiet=True)
    files = {w: sorted((a.path / "episodes").glob("*.mcap")) for w, a in arts.items()}
    assert len(files["1"]) == 3 and arts["1"].manifest["success_rate"] == 1.0
    for other in ("2", "ray"):
        assert [f.name for f in files[other]] == [f.name for f in files["1"]]
        for a, b in zip(files["1"], files[other]):
            assert a.read_bytes() == b.read_bytes(), (other, a.name)
        assert (arts[other].path / "episodes.jsonl").read_text() == (arts["1"].path / "episodes.jsonl").read_text()

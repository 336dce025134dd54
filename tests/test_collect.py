"""Collection is a function of (base seed, episode index): worker count cannot change it."""

from _support import compose_cfg

from pipeline.stages import run_stage


def test_one_and_two_workers_write_identical_episodes(tmp_path):
    arts = {}
    for workers in (1, 2):
        cfg = compose_cfg(["collect.n_episodes=3", "task.horizon=130", f"collect.n_workers={workers}",
                           f"artifacts_root={tmp_path / str(workers)}"])
        arts[workers] = run_stage(cfg, "collect", quiet=True)
    files = {w: sorted((a.path / "episodes").glob("*.mcap")) for w, a in arts.items()}
    assert [f.name for f in files[1]] == [f.name for f in files[2]] and len(files[1]) == 3
    for a, b in zip(files[1], files[2]):
        assert a.read_bytes() == b.read_bytes(), a.name
    assert (arts[1].path / "episodes.jsonl").read_text() == (arts[2].path / "episodes.jsonl").read_text()
    assert arts[1].manifest["success_rate"] == 1.0

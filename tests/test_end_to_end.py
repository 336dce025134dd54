"""The whole pipeline on the tiniest config: every artifact exists and loads; a rerun reuses all."""

import json

import numpy as np

from pipeline.cache import StageCache
from pipeline.episodes import read_episode
from pipeline.stages import resolve
from _support import TINY, compose_cfg, run_cli


def test_demo_end_to_end_and_rerun(tiny_root):
    proc = run_cli("demo", *TINY, f"artifacts_root={tiny_root}")
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "| bc_mlp | none |" in proc.stdout and "| bc_mlp | mine |" in proc.stdout

    cache = StageCache(tiny_root)
    cfg = compose_cfg(TINY)
    # collect: two MCAP episodes, readable
    collect = cache.lookup("collect", resolve(cfg, "collect")[0])
    files = sorted((collect.path / "episodes").glob("*.mcap"))
    assert len(files) == 2 and all(len(read_episode(f)) > 0 for f in files)
    assert collect.manifest["n_episodes"] == 2 and "lerobot" in collect.manifest["versions"]

    # convert: a LeRobot v3 dataset that lerobot's own loader reads
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    convert = cache.lookup("convert", resolve(cfg, "convert")[0])
    man = convert.manifest
    ds = LeRobotDataset(man["repo_id"], root=convert.path / "dataset")
    assert ds.meta.total_episodes == man["n_episodes"] == 2 - man["filters"]["drop_failed"]["dropped"]
    assert len(ds) == man["n_frames"]
    item = ds[0]
    assert tuple(item["observation.images.agentview"].shape) == (3, 32, 32)
    assert tuple(item["observation.images.eye_in_hand"].shape) == (3, 32, 32)
    assert item["observation.images.agentview"].std() > 0.01  # a real render, not a blank frame
    assert tuple(item["action"].shape) == (7,) and item["task"] == cfg.task.instruction

    # what eval renders for a policy is what convert rendered for training (same look, same scene)
    from pipeline.scenes import apply_look, make_env, render_cameras, reset_env

    first = LeRobotDataset(man["repo_id"], root=convert.path / "dataset", return_uint8=True)[0]
    seed = man["source_episodes"][0]["seed"]

    def live_error(look):
        env = make_env(cfg.task, offscreen=True)
        reset_env(env, seed)
        apply_look(env.sim, look)
        live = render_cameras(env.sim, ["agentview", "eye_in_hand"], 32)
        env.close()
        return max(np.abs(first[f"observation.images.{cam}"].permute(1, 2, 0).numpy().astype(float)
                          - img.astype(float)).mean() for cam, img in live.items())

    same, other = live_error(cfg.convert.look), live_error("default")
    assert same < 3.0 and same < 0.7 * other, (same, other)  # AV1 at CRF 30 costs a level or two

    # train + eval, for both variants
    from policies import BCPolicy

    for ib in ("none", "mine"):
        variant = compose_cfg(TINY + [f"ib={ib}"])
        train = cache.lookup("train", resolve(variant, "train")[0])
        policy = BCPolicy.from_pretrained(train.path / "checkpoint")
        obs = {"observation.state": np.zeros(12), **{f"observation.images.{c}": np.zeros((32, 32, 3), np.uint8)
                                                     for c in policy.cameras}}
        assert policy.select_action(obs).shape == (7,)
        log = [json.loads(line) for line in (train.path / "train_log.jsonl").read_text().splitlines()]
        assert log and all(np.isfinite(r["loss"]) for r in log)
        assert (log[-1]["mi"] is None) == (ib == "none")
        ev = cache.lookup("eval", resolve(variant, "eval")[0])
        result = json.loads((ev.path / "results.json").read_text())
        assert result["n_episodes"] == 1 and result["episodes"][0]["seed"] == variant.eval.seed
        assert 0 <= result["success_rate"] <= 1

    # a second run builds nothing
    again = run_cli("demo", *TINY, f"artifacts_root={tiny_root}")
    assert again.returncode == 0, again.stderr[-2000:]
    assert "building" not in again.stdout
    assert again.stdout.count("reusing") == 6

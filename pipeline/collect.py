"""collect: run a scripted expert in the scene and record one MCAP file per episode.

No cameras at collect time: every step's flattened MuJoCo state is saved, and
convert renders the images later by replaying those states exactly.
"""

from __future__ import annotations

import json
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context

import numpy as np
from omegaconf import OmegaConf
from tqdm import tqdm

from pipeline.episodes import EpisodeWriter
from pipeline.experts import EXPERTS
from pipeline.scenes import (apply_look, check_success, episode_goal, make_env, model_xml, object_pose, proprio,
                             render_cameras, reset_env)


def collect_episode(env, task_cfg, collect_cfg, seed: int, path) -> dict:
    """Run one seeded expert episode, streaming it to ``path``; returns its metadata."""
    expert_cfg = OmegaConf.to_container(collect_cfg.expert)
    obs = reset_env(env, seed)
    goal = episode_goal(env, task_cfg, seed)
    expert = EXPERTS[goal["verb"]](**expert_cfg, rng=np.random.default_rng(seed))
    expert.reset(obs, goal["object"], goal["bowl"])
    cameras = tuple(collect_cfg.cameras)
    writer = EpisodeWriter(path, model_xml(env), task_cfg.control_freq, cameras=cameras)
    success_step, hold = None, collect_cfg.steps_after_success
    try:
        for t in range(task_cfg.horizon):
            action = expert(obs)
            if cameras:  # for people viewing the episode in Foxglove; datasets render from states
                for cam, img in render_cameras(env.sim, list(cameras), collect_cfg.camera_size).items():
                    writer.add_image(cam, img)
            writer.add_step(proprio(obs), action, env.sim.get_state().flatten(), env.sim.data.time,
                            object_pose(obs, goal["object"]))
            obs, _, _, _ = env.step(action)
            if success_step is None and check_success(env):
                success_step = t
            if success_step is not None and t - success_step >= hold:
                break
        # A success must still hold at the end (a dropped object is a failure).
        success = success_step is not None and check_success(env)
        meta = {"task": task_cfg.name, "instruction": goal["instruction"], "goal": goal, "seed": seed, "success": success,
                "success_step": success_step, "expert": expert_cfg, "source": "scripted"}
        writer.close(meta)
    except BaseException:
        writer.abort()
        raise
    return {**meta, "n_steps": writer.n_steps}


_worker_env = None  # one env per worker process, built once


def _init_worker(task_cfg: dict, collect_cfg: dict) -> None:
    global _worker_env
    _worker_env = make_env(OmegaConf.create(task_cfg), offscreen=bool(collect_cfg["cameras"]))
    if collect_cfg["cameras"]:
        apply_look(_worker_env.sim, "fast")


def _collect_one(task_cfg: dict, collect_cfg: dict, index: int, path: str) -> dict:
    task, coll = OmegaConf.create(task_cfg), OmegaConf.create(collect_cfg)
    return collect_episode(_worker_env, task, coll, coll.seed + index, path)


class _RayCollector:
    """A Ray actor holding one env. It returns each episode's bytes rather than writing
    them, so cluster nodes need no filesystem shared with the driver."""

    def __init__(self, task_cfg: dict, collect_cfg: dict):
        self.task_cfg, self.collect_cfg = task_cfg, collect_cfg
        _init_worker(task_cfg, collect_cfg)

    def collect(self, index: int) -> tuple[dict, bytes]:
        import tempfile
        from pathlib import Path

        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / episode_name(index)
            rec = _collect_one(self.task_cfg, self.collect_cfg, index, str(path))
            return rec, path.read_bytes()


def _collect_with_ray(cfg, task_cfg: dict, collect_cfg: dict, n: int, n_workers: int, episodes_dir, record) -> None:
    import ray

    address = cfg.collect.ray_address or None
    started = not ray.is_initialized()
    if started:  # a local instance unless an address is given
        ray.init(address=address, num_cpus=None if address else n_workers, include_dashboard=False,
                 log_to_driver=False, configure_logging=False)
    try:
        actors = [ray.remote(_RayCollector).remote(task_cfg, collect_cfg) for _ in range(n_workers)]
        pool = ray.util.ActorPool(actors)
        for i, (rec, data) in enumerate(pool.map(lambda actor, index: actor.collect.remote(index), range(n))):
            (episodes_dir / episode_name(i)).write_bytes(data)
            record(i, rec)
    finally:
        if started:
            ray.shutdown()


def run(cfg, out_dir, manifest: dict) -> None:
    """Episode i always uses seed ``collect.seed + i`` on the same scene model, so the
    episodes are identical whatever ``collect.n_workers`` is."""
    episodes_dir = out_dir / "episodes"
    episodes_dir.mkdir()
    task_cfg = OmegaConf.to_container(cfg.task, resolve=True)
    collect_cfg = OmegaConf.to_container(cfg.collect, resolve=True)
    n, n_workers = cfg.collect.n_episodes, min(cfg.collect.n_workers, cfg.collect.n_episodes)
    records: list[dict | None] = [None] * n
    where = "ray" if cfg.collect.launcher == "ray" else "local"
    bar = tqdm(total=n, desc=f"collect ({n_workers} {where} worker{'s' * (n_workers > 1)})", unit="ep")
    n_ok = 0

    def record(i: int, rec: dict) -> None:
        nonlocal n_ok
        records[i] = {"file": f"episodes/{episode_name(i)}", **rec}
        n_ok += rec["success"]
        bar.update(1)
        bar.set_postfix(success=f"{n_ok}/{bar.n}", rate=f"{n_ok / bar.n:.0%}")

    if cfg.collect.launcher == "ray":
        _collect_with_ray(cfg, task_cfg, collect_cfg, n, n_workers, episodes_dir, record)
    elif n_workers <= 1:
        _init_worker(task_cfg, collect_cfg)
        for i in range(n):
            record(i, _collect_one(task_cfg, collect_cfg, i, str(episodes_dir / episode_name(i))))
    else:
        # spawn, not fork: MuJoCo's GL state and torch threads do not survive a fork
        with ProcessPoolExecutor(n_workers, mp_context=get_context("spawn"), initializer=_init_worker,
                                 initargs=(task_cfg, collect_cfg)) as pool:
            futures = {pool.submit(_collect_one, task_cfg, collect_cfg, i, str(episodes_dir / episode_name(i))): i
                       for i in range(n)}
            for fut in as_completed(futures):
                record(futures[fut], fut.result())
    bar.close()
    (out_dir / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    manifest.update(n_episodes=n, n_success=n_ok, success_rate=n_ok / n,
                    total_steps=sum(r["n_steps"] for r in records))


def episode_name(index: int) -> str:
    return f"episode_{index:06d}.mcap"

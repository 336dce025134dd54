"""collect: run a scripted expert in the scene and record one MCAP file per episode.

No cameras at collect time: every step's flattened MuJoCo state is saved, and
convert renders the images later by replaying those states exactly.
"""

from __future__ import annotations

import json

import numpy as np
from tqdm import tqdm

from pipeline.episodes import EpisodeWriter
from pipeline.experts import EXPERTS
from pipeline.scenes import SCENES, check_success, make_env, model_xml, object_pose, proprio, reset_env


def collect_episode(env, task_cfg, collect_cfg, seed: int, path) -> dict:
    """Run one seeded expert episode, streaming it to ``path``; returns its metadata."""
    expert_cfg = dict(collect_cfg.expert)
    obs = reset_env(env, seed)
    expert = EXPERTS[task_cfg.name](**expert_cfg, rng=np.random.default_rng(seed))
    expert.reset(obs, SCENES[task_cfg.name].object_name)
    writer = EpisodeWriter(path, model_xml(env), task_cfg.control_freq)
    success_step, hold = None, collect_cfg.steps_after_success
    try:
        for t in range(task_cfg.horizon):
            action = expert(obs)
            writer.add_step(proprio(obs), action, env.sim.get_state().flatten(), env.sim.data.time,
                            object_pose(obs, task_cfg.name))
            obs, _, _, _ = env.step(action)
            if success_step is None and check_success(env):
                success_step = t
            if success_step is not None and t - success_step >= hold:
                break
        # A success must still hold at the end (a dropped object is a failure).
        success = success_step is not None and check_success(env)
        meta = {"task": task_cfg.name, "instruction": task_cfg.instruction, "seed": seed, "success": success,
                "success_step": success_step, "expert": expert_cfg, "source": "scripted"}
        writer.close(meta)
    except BaseException:
        writer.abort()
        raise
    return {**meta, "n_steps": writer.n_steps}


def run(cfg, out_dir, manifest: dict) -> None:
    env = make_env(cfg.task)
    episodes_dir = out_dir / "episodes"
    episodes_dir.mkdir()
    records, n_ok = [], 0
    bar = tqdm(range(cfg.collect.n_episodes), desc="collect", unit="ep")
    for i in bar:
        seed = cfg.collect.seed + i
        rec = collect_episode(env, cfg.task, cfg.collect, seed, episodes_dir / f"episode_{i:06d}.mcap")
        records.append({"file": f"episodes/episode_{i:06d}.mcap", **rec})
        n_ok += rec["success"]
        bar.set_postfix(success=f"{n_ok}/{i + 1}", rate=f"{n_ok / (i + 1):.0%}")
    env.close()
    (out_dir / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    manifest.update(n_episodes=len(records), n_success=n_ok, success_rate=n_ok / len(records),
                    total_steps=sum(r["n_steps"] for r in records))

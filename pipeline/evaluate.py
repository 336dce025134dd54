"""eval: closed-loop rollouts of a trained checkpoint in the simulator, headless.

The checkpoint carries its own camera list, image size and render look, so
the policy sees the same kind of images it was trained on.
"""

from __future__ import annotations

import json

import numpy as np
from tqdm import tqdm

from pipeline.convert import state_vector
from pipeline.scenes import apply_look, check_success, episode_goal, make_env, render_cameras, reset_env


def rollout(env, policy, task_cfg, seed: int) -> dict:
    spec = policy.spec
    obs = reset_env(env, seed)
    goal = episode_goal(env, task_cfg, seed)
    policy.reset()
    for t in range(task_cfg.horizon):
        frames = render_cameras(env.sim, spec["cameras"], spec["image_size"])
        observation = {f"observation.images.{c}": img for c, img in frames.items()}
        observation["observation.state"] = state_vector(obs["robot0_joint_pos"], obs["robot0_gripper_qpos"])
        obs, _, _, _ = env.step(policy.select_action(observation))
        if check_success(env):
            return {"seed": seed, "instruction": goal["instruction"], "success": True, "length": t + 1}
    return {"seed": seed, "instruction": goal["instruction"], "success": False, "length": task_cfg.horizon}


def run(cfg, train_dir, out_dir, manifest: dict) -> None:
    from policies import BCPolicy

    policy = BCPolicy.from_pretrained(train_dir / "checkpoint")
    env = make_env(cfg.task, offscreen=True)
    reset_env(env, cfg.eval.seed)
    apply_look(env.sim, policy.spec["look"])
    episodes, n_ok = [], 0
    bar = tqdm(range(cfg.eval.n_episodes), desc="eval", unit="ep")
    for i in bar:
        ep = rollout(env, policy, cfg.task, cfg.eval.seed + i)
        episodes.append(ep)
        n_ok += ep["success"]
        bar.set_postfix(success=f"{n_ok}/{i + 1}")
    env.close()
    result = {
        "task": cfg.task.name,
        "policy": cfg.policy.name,
        "ib": cfg.ib.name,
        "beta": cfg.ib.beta,
        "n_episodes": len(episodes),
        "success_rate": n_ok / len(episodes),
        "mean_length": float(np.mean([e["length"] for e in episodes])),
        "episodes": episodes,
    }
    (out_dir / "results.json").write_text(json.dumps(result, indent=2))
    manifest.update({k: v for k, v in result.items() if k != "episodes"})
    print(f"eval {cfg.policy.name} ib={cfg.ib.name}: success {n_ok}/{len(episodes)} "
          f"({result['success_rate']:.0%}), mean length {result['mean_length']:.1f}")

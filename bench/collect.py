"""Collection and rendering speed, as ratios against raw robosuite in the same run.

    .venv/bin/python bench/collect.py [--episodes 6] [--png docs/render_looks.png]

Rows: env steps/s of raw stepping (expert actions, nothing recorded) against
`collect_episode` (the same steps, streamed to MCAP); episodes/min of the
collect stage with 1 and 2 worker processes; ms per rendered 128x128 frame in
robosuite's default look and in the fast look. Writes the two looks side by
side as a PNG.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from pipeline.collect import collect_episode
from pipeline.config import compose_config as compose_cfg
from pipeline.experts import EXPERTS
from pipeline.scenes import apply_look, episode_goal, make_env, render_cameras, reset_env
from pipeline.stages import run_stage

ROOT = Path(__file__).resolve().parents[1]


def raw_steps_per_s(cfg, episodes: int) -> float:
    env = make_env(cfg.task)
    steps, start = 0, time.perf_counter()
    for i in range(episodes):
        obs = reset_env(env, cfg.collect.seed + i)
        goal = episode_goal(env, cfg.task, cfg.collect.seed + i)
        expert = EXPERTS[goal["verb"]](**cfg.collect.expert, rng=np.random.default_rng(i))
        expert.reset(obs, goal["object"], goal["bowl"])
        for _ in range(cfg.task.horizon):
            obs, *_ = env.step(expert(obs))
            steps += 1
            if env._check_success():
                break
    return steps / (time.perf_counter() - start)


def collect_steps_per_s(cfg, episodes: int, tmp: Path) -> float:
    env = make_env(cfg.task)
    steps, start = 0, time.perf_counter()
    for i in range(episodes):
        # same stopping rule as the raw loop: stop at success
        meta = collect_episode(env, cfg.task, cfg.collect, cfg.collect.seed + i, tmp / f"e{i}.mcap")
        steps += meta["n_steps"]
    return steps / (time.perf_counter() - start)


def episodes_per_min(episodes: int, workers: int, tmp: Path) -> float:
    cfg = compose_cfg([f"collect.n_episodes={episodes}", f"collect.n_workers={workers}",
                       f"artifacts_root={tmp / f'w{workers}'}"])
    start = time.perf_counter()
    run_stage(cfg, "collect", quiet=True)
    return episodes / (time.perf_counter() - start) * 60


def ms_per_frame(look: str, size: int, frames: int = 40) -> tuple[float, np.ndarray]:
    cfg = compose_cfg([])
    env = make_env(cfg.task, offscreen=True)
    reset_env(env, 0)
    apply_look(env.sim, look)
    render_cameras(env.sim, ["agentview"], size)  # warm-up: GL buffers
    start = time.perf_counter()
    for _ in range(frames):
        img = render_cameras(env.sim, ["agentview"], size)["agentview"]
    ms = (time.perf_counter() - start) / frames * 1000
    env.close()
    return ms, img


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--episodes", type=int, default=6)
    ap.add_argument("--png", default=str(ROOT / "docs" / "render_looks.png"))
    args = ap.parse_args()
    # keep the raw and collect loops identical: stop at success
    cfg = compose_cfg(["collect.steps_after_success=0"])
    rows = []
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        raw = raw_steps_per_s(cfg, args.episodes)
        col = collect_steps_per_s(cfg, args.episodes, tmp)
        rows.append(("env steps/s, raw robosuite stepping (baseline)", f"{raw:.0f}", "1.00"))
        rows.append(("env steps/s, collect (expert + MCAP)", f"{col:.0f}", f"{col / raw:.2f}"))
        one = episodes_per_min(args.episodes, 1, tmp)
        two = episodes_per_min(args.episodes, 2, tmp)
        rows.append(("episodes/min, collect stage, 1 worker (baseline)", f"{one:.1f}", "1.00"))
        rows.append(("episodes/min, collect stage, 2 workers", f"{two:.1f}", f"{two / one:.2f}"))
    default_ms, default_img = ms_per_frame("default", 128)
    fast_ms, fast_img = ms_per_frame("fast", 128)
    rows.append(("ms per 128x128 frame, default look (baseline)", f"{default_ms:.1f}", "1.00"))
    rows.append(("ms per 128x128 frame, fast look", f"{fast_ms:.1f}", f"{fast_ms / default_ms:.2f}"))

    print("| measure | value | ratio to baseline |\n|---|---|---|")
    for name, value, ratio in rows:
        print(f"| {name} | {value} | {ratio} |")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(6, 3.3))
    for ax, img, title in ((axes[0], default_img, f"convert.look=default: robosuite's ({default_ms:.0f} ms)"),
                           (axes[1], fast_img, f"convert.look=fast, our default ({fast_ms:.0f} ms)")):
        ax.imshow(img)
        ax.set_title(title, fontsize=9)
        ax.axis("off")
    Path(args.png).parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(args.png, dpi=120)
    print(f"\nwrote {args.png}")


if __name__ == "__main__":
    main()

"""Helpers shared by the tests (imported as a plain module: tests/ is on sys.path)."""

import sys
from pathlib import Path

from pipeline.config import compose_config as compose_cfg  # noqa: F401  (the tests' name for it)

ROOT = Path(__file__).resolve().parents[1]

# The tiniest config that still runs every stage for real.
TINY = [
    "collect.n_episodes=2",
    "convert.image_size=32",
    "train.steps=4",
    "train.batch_size=8",
    "train.warmup_steps=1",
    "eval.n_episodes=1",
    "task.horizon=130",
]


def run_cli(*args: str, cwd=None, timeout=900):
    import subprocess

    return subprocess.run([sys.executable, "-m", "pipeline", *args], cwd=cwd or ROOT, capture_output=True,
                          text=True, timeout=timeout)

"""The pipeline's structured config: one tree for every stage, checked before any work.

Each stage reads the sections it needs; its cache key hashes those sections
(minus settings that cannot change the result, like worker counts) and the keys
of the artifacts it consumes. Defaults are sized for a 2-core CPU; the
``preset=paper`` group holds the paper's sizes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hydra.core.config_store import ConfigStore

from policies import FUSIONS, POLICIES, IBConfig, PolicyConfig


class ConfigError(ValueError):
    """A config value that cannot work; the message names the key."""


@dataclass
class TaskConfig:
    name: str = "ur5_pick"
    instruction: str = "pick up the cube"
    horizon: int = 150  # control steps per episode at most
    control_freq: int = 20
    model_seed: int = 0  # seeds the scene model itself (object sizes), shared by all episodes


@dataclass
class ExpertConfig:
    action_noise: float = 0.0
    speed: float = 0.3
    waypoint_jitter: float = 0.0
    align_yaw: bool = False


@dataclass
class CollectConfig:
    n_episodes: int = 20
    seed: int = 0  # episode i uses seed + i
    n_workers: int = 1  # worker processes (or Ray actors); results do not depend on it
    launcher: str = "local"  # local | ray
    ray_address: str = ""  # with launcher=ray: a cluster address; empty starts Ray locally
    # Optional camera streams in the MCAP files, for viewing in Foxglove (JPEG). Datasets never
    # use them: convert renders from the saved states at whatever size and look it is asked for.
    cameras: list[str] = field(default_factory=list)
    camera_size: int = 128
    steps_after_success: int = 10  # keep holding so policies learn to finish, not to let go
    expert: ExpertConfig = field(default_factory=ExpertConfig)


@dataclass
class ConvertConfig:
    cameras: list[str] = field(default_factory=lambda: ["agentview", "eye_in_hand"])
    image_size: int = 64
    look: str = "fast"  # fast | default (see pipeline.scenes.apply_look)
    drop_failed: bool = True
    use_videos: bool = True


@dataclass
class TrainConfig:
    steps: int = 1500
    batch_size: int = 32
    lr: float = 3e-4  # the paper's 1e-4 (preset=paper) needs far more steps than a CPU demo has
    weight_decay: float = 1e-4
    grad_clip: float = 100.0
    warmup_steps: int = 20
    augment_shift: int = 4  # random-shift augmentation in pixels (0 disables)
    seed: int = 0
    log_every: int = 10
    threads: int = 0  # torch intra-op threads; 0 = torch's default


@dataclass
class EvalConfig:
    n_episodes: int = 10
    seed: int = 100_000  # evaluation episode i uses seed + i; must not overlap collection seeds


@dataclass
class PipelineConfig:
    artifacts_root: str = "artifacts"
    task: TaskConfig = field(default_factory=TaskConfig)
    collect: CollectConfig = field(default_factory=CollectConfig)
    convert: ConvertConfig = field(default_factory=ConvertConfig)
    policy: PolicyConfig = field(default_factory=PolicyConfig)
    ib: IBConfig = field(default_factory=IBConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    eval: EvalConfig = field(default_factory=EvalConfig)


def register_configs() -> None:
    cs = ConfigStore.instance()
    cs.store(name="pipeline_schema", node=PipelineConfig)


def compose_config(overrides: list[str] | tuple[str, ...] = ()):
    """The pipeline config with command-line style overrides, for use from Python."""
    from hydra import compose, initialize_config_dir

    register_configs()
    with initialize_config_dir(config_dir=str(Path(__file__).parent / "conf"), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides))


def _require(cond: bool, key: str, value: Any, why: str) -> None:
    if not cond:
        raise ConfigError(f"{key}={value!r}: {why}")


def validate(cfg) -> None:
    """Reject values that cannot work, before any stage starts."""
    from pipeline.scenes import CAMERA_ALIASES, SCENES

    t, c, v, p, ib, tr, ev = cfg.task, cfg.collect, cfg.convert, cfg.policy, cfg.ib, cfg.train, cfg.eval
    _require(t.name in SCENES, "task.name", t.name, f"unknown task; choose from {sorted(SCENES)}")
    _require(t.horizon >= 1, "task.horizon", t.horizon, "must be >= 1")
    _require(t.control_freq >= 1, "task.control_freq", t.control_freq, "must be >= 1")
    _require(c.n_episodes >= 1, "collect.n_episodes", c.n_episodes, "must be >= 1")
    _require(c.seed >= 0, "collect.seed", c.seed, "must be >= 0")
    _require(c.n_workers >= 1, "collect.n_workers", c.n_workers, "must be >= 1")
    _require(c.launcher in ("local", "ray"), "collect.launcher", c.launcher, "choose local or ray")
    for cam in c.cameras:
        _require(cam in CAMERA_ALIASES, "collect.cameras", cam, f"unknown camera; choose from {sorted(CAMERA_ALIASES)}")
    _require(c.steps_after_success >= 0, "collect.steps_after_success", c.steps_after_success, "must be >= 0")
    _require(c.expert.action_noise >= 0, "collect.expert.action_noise", c.expert.action_noise, "must be >= 0")
    _require(0 < c.expert.speed <= 1, "collect.expert.speed", c.expert.speed, "must be in (0, 1]")
    _require(len(v.cameras) >= 1, "convert.cameras", list(v.cameras), "need at least one camera")
    for cam in v.cameras:
        _require(cam in CAMERA_ALIASES, "convert.cameras", cam, f"unknown camera; choose from {sorted(CAMERA_ALIASES)}")
    _require(v.image_size >= 16, "convert.image_size", v.image_size, "must be >= 16")
    _require(v.look in ("fast", "default"), "convert.look", v.look, "choose fast or default")
    _require(p.name in POLICIES, "policy.name", p.name, f"unknown policy; choose from {sorted(POLICIES)}")
    _require(p.fusion in FUSIONS, "policy.fusion", p.fusion, f"unknown fusion; choose from {sorted(FUSIONS)}")
    _require(ib.name in ("none", "mine"), "ib.name", ib.name, "choose none or mine")
    _require(tr.steps >= 1, "train.steps", tr.steps, "must be >= 1")
    _require(tr.batch_size >= 2, "train.batch_size", tr.batch_size, "must be >= 2 (MINE shuffles across the batch)")
    _require(tr.lr > 0, "train.lr", tr.lr, "must be > 0")
    _require(ev.n_episodes >= 1, "eval.n_episodes", ev.n_episodes, "must be >= 1")
    collect_seeds = range(c.seed, c.seed + c.n_episodes)
    eval_seeds = range(ev.seed, ev.seed + ev.n_episodes)
    _require(
        max(collect_seeds.start, eval_seeds.start) >= min(collect_seeds.stop, eval_seeds.stop),
        "eval.seed", ev.seed,
        f"evaluation seeds {eval_seeds.start}..{eval_seeds.stop - 1} overlap collection seeds "
        f"{collect_seeds.start}..{collect_seeds.stop - 1}",
    )

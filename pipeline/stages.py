"""The stages and how they chain through the cache.

Each stage names the config sections that decide its result and the stage it
consumes. ``run_stage`` finds the input artifact (or stops with a clear error),
computes the key, and either reuses the artifact or builds it atomically.
"""

from __future__ import annotations

import os
import time
import warnings
from dataclasses import dataclass
from typing import Callable

from omegaconf import OmegaConf

from pipeline.cache import Artifact, StageCache, stage_key
from pipeline.config import validate

# lerobot reads datasets from local folders here; never reach for the Hub implicitly.
os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("HF_DATASETS_DISABLE_PROGRESS_BARS", "1")  # one bar per stage is ours
warnings.filterwarnings("ignore", message="Cannot enable progress bars")  # lerobot asks; the env var wins


class MissingInputError(RuntimeError):
    """A stage's input artifact does not exist yet."""


@dataclass(frozen=True)
class Stage:
    name: str
    sections: tuple[str, ...]  # config sections hashed into the key
    input_stage: str | None
    run: Callable[..., None]
    ignore: tuple[str, ...] = ()  # "section.key" settings that cannot change the result


def _collect(cfg, _inp, out, manifest):
    from pipeline import collect

    collect.run(cfg, out, manifest)


def _convert(cfg, inp, out, manifest):
    from pipeline import convert

    convert.run(cfg, inp.path, out, manifest)


def _train(cfg, inp, out, manifest):
    from pipeline import train

    train.run(cfg, inp.path, out, manifest)


def _eval(cfg, inp, out, manifest):
    from pipeline import evaluate

    evaluate.run(cfg, inp.path, out, manifest)


STAGES = {
    s.name: s
    for s in (
        Stage("collect", ("task", "collect"), None, _collect, ignore=("collect.n_workers", "collect.launcher",
                                                                          "collect.ray_address")),
        Stage("convert", ("convert",), "collect", _convert),
        Stage("train", ("policy", "ib", "train"), "convert", _train, ignore=("train.threads", "train.log_every")),
        Stage("eval", ("eval",), "train", _eval),
    )
}
STAGE_HELP = {
    "collect": "record scripted demos in the scene as MCAP episodes",
    "convert": "turn MCAP episodes into a LeRobot v3 dataset (renders images by replay)",
    "train": "train a BC policy, with ib=mine for the Information Bottleneck term",
    "eval": "closed-loop success rate of the trained policy on unseen seeds",
    "demo": "collect -> convert -> train and eval BC and BC+IB; prints the table",
}


def stage_config(cfg, stage: Stage) -> dict:
    conf = {name: OmegaConf.to_container(cfg[name], resolve=True) for name in stage.sections}
    for dotted in stage.ignore:
        section, key = dotted.split(".", 1)
        conf[section].pop(key, None)
    return conf


def resolve(cfg, name: str) -> tuple[str, dict, dict[str, str]]:
    """The key of stage ``name`` under ``cfg``, its hashed config and its inputs' keys."""
    stage = STAGES[name]
    inputs: dict[str, str] = {}
    if stage.input_stage:
        inputs[stage.input_stage] = resolve(cfg, stage.input_stage)[0]
    conf = stage_config(cfg, stage)
    return stage_key(name, conf, inputs), conf, inputs


def run_stage(cfg, name: str, quiet: bool = False) -> Artifact:
    stage = STAGES[name]
    cache = StageCache(cfg.artifacts_root)
    key, conf, inputs = resolve(cfg, name)
    inp = None
    if stage.input_stage:
        inp = cache.lookup(stage.input_stage, inputs[stage.input_stage])
        if inp is None:
            raise MissingInputError(
                f"{name} needs the {stage.input_stage} artifact {stage.input_stage}/{inputs[stage.input_stage]} "
                f"under {cache.root}, which does not exist: run `python -m pipeline {stage.input_stage}` "
                f"with the same overrides first"
            )
    found = cache.lookup(name, key)
    if found is not None:
        if not quiet:
            m = found.manifest
            print(f"[{name}] reusing {found.path} (built {m['created']} in {m['wall_time_s']:.1f} s)")
        return found
    print(f"[{name}] building {name}/{key}")
    start = time.time()
    seed = {"collect": cfg.collect.seed, "train": cfg.train.seed, "eval": cfg.eval.seed}.get(name)
    with cache.build(name, key, conf, inputs, seed=seed) as (tmp, extra):
        stage.run(cfg, inp, tmp, extra)
    print(f"[{name}] done in {time.time() - start:.1f} s -> {cache.path(name, key)}")
    return cache.lookup(name, key)


def demo_table(rows: list[dict]) -> str:
    head = "| policy | IB | beta | success | mean ep. length | final train MSE | final I(X;Z) |"
    lines = [head, "|" + "---|" * 7]
    for r in rows:
        mi = "-" if r["mi"] is None else f"{r['mi']:.3f}"
        lines.append(f"| {r['policy']} | {r['ib']} | {r['beta']:g} | {r['successes']}/{r['n']} ({r['rate']:.0%}) "
                     f"| {r['length']:.1f} | {r['mse']:.4f} | {mi} |")
    return "\n".join(lines)


def run_demo(cfg) -> None:
    """The main job on a small default: one dataset, BC-MLP with and without the IB term."""
    from hydra import compose
    from hydra.core.hydra_config import HydraConfig

    overrides = list(HydraConfig.get().overrides.task)
    run_stage(cfg, "collect")
    run_stage(cfg, "convert")
    rows = []
    for ib in ("none", "mine"):
        keep = [o for o in overrides if not o.startswith("ib=") and (ib == "mine" or not o.startswith("ib."))]
        variant = compose(config_name="config", overrides=keep + [f"ib={ib}"])
        validate(variant)
        trained = run_stage(variant, "train")
        result = run_stage(variant, "eval").manifest
        rows.append({"policy": variant.policy.name, "ib": ib, "beta": variant.ib.beta,
                     "successes": round(result["success_rate"] * result["n_episodes"]), "n": result["n_episodes"],
                     "rate": result["success_rate"], "length": result["mean_length"],
                     "mse": trained.manifest["final_mse"], "mi": trained.manifest["final_mi"]})
    table = demo_table(rows)
    out = StageCache(cfg.artifacts_root).root / "demo_table.md"
    out.write_text(f"Task {cfg.task.name}, {cfg.collect.n_episodes} demos, eval seeds "
                   f"{cfg.eval.seed}..{cfg.eval.seed + cfg.eval.n_episodes - 1}\n\n{table}\n")
    print(f"\n{table}\n\n(saved to {out})")

"""``python -m pipeline STAGE [key=value ...]``: every stage is a Hydra app over one config tree.

  python -m pipeline collect collect.n_episodes=50
  python -m pipeline train ib=mine ib.beta=1e-3
  python -m pipeline eval --cfg job        # print the resolved config
"""

from __future__ import annotations

import sys
from pathlib import Path

CONF_DIR = Path(__file__).parent / "conf"


def _usage() -> str:
    from pipeline.stages import STAGE_HELP

    lines = ["usage: python -m pipeline STAGE [key=value ...] [--cfg job] [--help]", "", "stages:"]
    lines += [f"  {name:<8} {text}" for name, text in STAGE_HELP.items()]
    lines += ["  inspect  FILE.mcap ...: summarise raw episode files (task, length, success, channels)"]
    groups = sorted(p.name for p in CONF_DIR.iterdir() if p.is_dir())
    lines += ["", "config groups: " + ", ".join(
        f"{g}={{{','.join(sorted(f.stem for f in (CONF_DIR / g).glob('*.yaml')))}}}" for g in groups)]
    lines += ["", "`python -m pipeline STAGE --help` shows the whole config of a stage."]
    return "\n".join(lines)


def _check_group_choices(args: list[str]) -> str | None:
    """Hydra's own message for an unknown group option spans a dozen lines; say it in one."""
    for arg in args:
        if "=" not in arg or arg.startswith("-"):
            continue
        key, value = arg.lstrip("+~").split("=", 1)
        group = CONF_DIR / key
        if group.is_dir() and value not in ("null", "") and not (group / f"{value}.yaml").is_file():
            choices = sorted(f.stem for f in group.glob("*.yaml"))
            return f"error: {key}={value!r} is unknown; choose from {choices}"
    return None


def main() -> None:
    from pipeline.stages import STAGE_HELP

    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(_usage())
        sys.exit(0 if len(sys.argv) >= 2 else 2)
    stage = sys.argv[1]
    if stage == "inspect":  # a tool on files, not a Hydra stage
        from pipeline.inspect_episode import main as inspect_main

        sys.exit(inspect_main(sys.argv[2:]))
    if stage not in STAGE_HELP:
        print(f"error: unknown stage {stage!r}; choose from {list(STAGE_HELP)}", file=sys.stderr)
        sys.exit(2)
    problem = _check_group_choices(sys.argv[2:])
    if problem:
        print(problem, file=sys.stderr)
        sys.exit(2)

    import hydra

    from pipeline.config import register_configs

    register_configs()
    sys.argv = [f"pipeline {stage}"] + sys.argv[2:]

    @hydra.main(config_path="conf", config_name="config", version_base="1.3")
    def app(cfg) -> None:
        from pipeline.config import ConfigError, validate
        from pipeline.stages import MissingInputError, run_demo, run_stage

        try:
            validate(cfg)
            if stage == "demo":
                run_demo(cfg)
            else:
                run_stage(cfg, stage)
        except (ConfigError, MissingInputError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            sys.exit(2)

    app()


if __name__ == "__main__":
    main()

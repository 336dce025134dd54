"""Every scene's scripted expert solves it, and the success check says so only at the end."""

import pytest

from pipeline.collect import collect_episode
from pipeline.config import compose_config
from pipeline.episodes import read_episode
from pipeline.scenes import SCENES, make_env


@pytest.mark.parametrize("task", sorted(SCENES))
def test_expert_solves_scene(task, tmp_path):
    cfg = compose_config([f"task={task}"])
    env = make_env(cfg.task)
    meta = collect_episode(env, cfg.task, cfg.collect, seed=11, path=tmp_path / "ep.mcap")
    assert meta["success"], meta
    ep = read_episode(tmp_path / "ep.mcap")
    assert ep.meta["instruction"] == cfg.task.instruction
    # not solved at the start: success is something the expert achieved
    assert meta["success_step"] > 20 and len(ep) == meta["success_step"] + 1 + cfg.collect.steps_after_success

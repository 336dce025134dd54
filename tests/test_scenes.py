"""Every scene's scripted expert solves it, and the success check says so only at the end."""

import pytest

from pipeline.collect import collect_episode
from pipeline.config import compose_config
from pipeline.episodes import read_episode
from pipeline.scenes import MULTITASK_HELD_OUT, SCENES, episode_goal, make_env, multitask_goals


@pytest.mark.parametrize("task", sorted(SCENES))
def test_expert_solves_scene(task, tmp_path):
    cfg = compose_config([f"task={task}"])
    env = make_env(cfg.task)
    meta = collect_episode(env, cfg.task, cfg.collect, seed=11, path=tmp_path / "ep.mcap")
    assert meta["success"], meta
    ep = read_episode(tmp_path / "ep.mcap")
    if task == "ur5_multitask":
        assert ep.meta["instruction"] in {g["instruction"] for g in multitask_goals()}
    else:
        assert ep.meta["instruction"] == cfg.task.instruction
    # not solved at the start: success is something the expert achieved
    assert meta["success_step"] > 20 and len(ep) == meta["success_step"] + 1 + cfg.collect.steps_after_success


def test_multitask_draws_seen_goals_for_collection_and_held_out_ones_only_when_asked():
    cfg = compose_config(["task=ur5_multitask"])

    class Env:  # episode_goal only sets the goal attribute on the env
        goal = None

    held_out = {f"put the {o} in the {b} bowl" for o, b in MULTITASK_HELD_OUT}
    seen = [episode_goal(Env, cfg.task, seed)["instruction"] for seed in range(200)]
    unseen = [episode_goal(Env, cfg.task, seed, unseen=True)["instruction"] for seed in range(50)]
    assert not held_out & set(seen) and set(unseen) == held_out
    assert len(set(seen)) == len(multitask_goals()) >= 4  # every seen instruction occurs
    assert any(i.startswith("pick up") for i in seen) and any(i.startswith("put the") for i in seen)

"""MCAP episodes: what collect writes is what convert reads, and the saved states replay exactly."""

import numpy as np
import pytest

from pipeline.collect import collect_episode
from pipeline.episodes import EpisodeFileError, read_episode
from pipeline.scenes import make_env, reset_to_episode
from _support import compose_cfg


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    cfg = compose_cfg(["task.horizon=130"])
    env = make_env(cfg.task)
    path = tmp_path_factory.mktemp("ep") / "episode.mcap"
    meta = collect_episode(env, cfg.task, cfg.collect, seed=7, path=path)
    return cfg, env, path, meta


def test_round_trip(recorded):
    cfg, _env, path, meta = recorded
    ep = read_episode(path)
    assert ep.meta["seed"] == 7 and ep.meta["task"] == "ur5_pick"
    assert ep.meta["instruction"] == cfg.task.instruction
    assert ep.meta["success"] is True and meta["success"] is True
    assert len(ep) == meta["n_steps"] > 20
    assert ep.actions.shape == (len(ep), 7) and np.all(np.abs(ep.actions) <= 1)
    assert ep.proprio["joint_pos"].shape == (len(ep), 6)
    assert ep.proprio["gripper_qpos"].shape == (len(ep), 6)
    assert "<mujoco" in ep.model_xml
    # the object ends lifted in a successful episode
    assert ep.object_pose["pos"][-1, 2] > ep.object_pose["pos"][0, 2] + 0.04


@pytest.mark.parametrize("model_seed", [0, 1])  # 1: another cube size, so the episode's model is reloaded
def test_replaying_actions_from_saved_state_reproduces_every_state(recorded, model_seed):
    cfg, _env, path, _meta = recorded
    env = make_env(compose_cfg(["task.horizon=130", f"task.model_seed={model_seed}"]).task)
    ep = read_episode(path)
    if model_seed == 1:
        assert "cube_g0" in ep.model_xml and env.sim.model.get_xml().split("cube_g0")[1][:80] != \
            ep.model_xml.split("cube_g0")[1][:80]  # the cube really differs before the reload
    reset_to_episode(env, ep.model_xml, ep.meta["seed"], ep.states[0])
    errors = []
    for t in range(len(ep) - 1):
        env.step(ep.actions[t])
        errors.append(np.max(np.abs(env.sim.get_state().flatten() - ep.states[t + 1])))
    assert max(errors) == 0.0


def test_truncated_file_names_the_file(recorded, tmp_path):
    _cfg, _env, path, _meta = recorded
    broken = tmp_path / "broken.mcap"
    broken.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    with pytest.raises(EpisodeFileError, match="broken.mcap"):
        read_episode(broken)
    garbage = tmp_path / "garbage.mcap"
    garbage.write_bytes(b"not an mcap file at all")
    with pytest.raises(EpisodeFileError, match="garbage.mcap"):
        read_episode(garbage)


def test_inspect_summarises_and_names_bad_files(recorded, tmp_path, capsys):
    from pipeline.inspect_episode import main

    _cfg, _env, path, meta = recorded
    assert main([str(path)]) == 0
    out = capsys.readouterr().out
    assert "ur5_pick" in out and f"{meta['n_steps']} steps" in out and "/sim/state" in out
    broken = tmp_path / "cut.mcap"
    broken.write_bytes(path.read_bytes()[:3000])
    assert main([str(broken)]) == 2
    assert "cut.mcap" in capsys.readouterr().err


def test_camera_streams_are_foxglove_compressed_images(tmp_path):
    import base64
    import io
    import json

    from mcap.reader import make_reader
    from PIL import Image

    cfg = compose_cfg(["task.horizon=130", "collect.cameras=[agentview]", "collect.camera_size=48"])
    env = make_env(cfg.task, offscreen=True)
    meta = collect_episode(env, cfg.task, cfg.collect, seed=3, path=tmp_path / "cam.mcap")
    with open(tmp_path / "cam.mcap", "rb") as f:
        msgs = [(s, json.loads(m.data)) for s, c, m in make_reader(f).iter_messages(topics=["/camera/agentview"])]
    assert len(msgs) == meta["n_steps"] and msgs[0][0].name == "foxglove.CompressedImage"
    img = np.asarray(Image.open(io.BytesIO(base64.b64decode(msgs[-1][1]["data"]))))
    assert img.shape == (48, 48, 3) and img.std() > 5
    assert len(read_episode(tmp_path / "cam.mcap")) == meta["n_steps"]  # the rest reads as before

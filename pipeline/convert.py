"""convert: raw MCAP episodes -> a LeRobot v3 dataset, through lerobot's own writer.

Images are rendered here by replaying each episode's saved MuJoCo states, so
one collection can be turned into datasets of any camera set, size or look.
"""

from __future__ import annotations

import json
import os

import numpy as np
from tqdm import tqdm

from pipeline.episodes import read_episode
from pipeline.scenes import apply_look, load_model_xml, make_env, render_cameras

JOINT_DIM, GRIPPER_DIM = 6, 6
STATE_NAMES = [f"joint_{i}" for i in range(JOINT_DIM)] + [f"gripper_{i}" for i in range(GRIPPER_DIM)]
# Where each modality sits in observation.state; the policy encodes each into one token.
STATE_GROUPS = {"joint": [0, JOINT_DIM], "gripper": [JOINT_DIM, JOINT_DIM + GRIPPER_DIM]}
ACTION_NAMES = ["dx", "dy", "dz", "dax", "day", "daz", "gripper"]
REPO_PREFIX = "ur5-bcib"
os.environ.setdefault("SVT_LOG", "1")  # SVT-AV1 prints its whole config per video otherwise


def state_vector(joint_pos, gripper_qpos) -> np.ndarray:
    """observation.state as datasets store it and policies read it: joints then gripper (STATE_NAMES)."""
    return np.concatenate([joint_pos, gripper_qpos], axis=-1).astype(np.float32)


def dataset_features(cameras: list[str], size: int, use_videos: bool) -> dict:
    feats = {
        f"observation.images.{cam}": {
            "dtype": "video" if use_videos else "image",
            "shape": (size, size, 3),
            "names": ["height", "width", "channels"],
        }
        for cam in cameras
    }
    feats["observation.state"] = {"dtype": "float32", "shape": (len(STATE_NAMES),), "names": STATE_NAMES}
    feats["observation.ee_pose"] = {"dtype": "float32", "shape": (7,),
                                    "names": ["x", "y", "z", "qx", "qy", "qz", "qw"]}
    feats["action"] = {"dtype": "float32", "shape": (len(ACTION_NAMES),), "names": ACTION_NAMES}
    return feats


def repo_id(task_name: str) -> str:
    return f"{REPO_PREFIX}/{task_name}"


def run(cfg, collect_dir, out_dir, manifest: dict) -> None:
    import av
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    av.logging.set_level(av.logging.ERROR)

    conv = cfg.convert
    records = [json.loads(line) for line in (collect_dir / "episodes.jsonl").read_text().splitlines()]
    kept = [r for r in records if r["success"] or not conv.drop_failed]
    if not kept:
        raise RuntimeError(f"convert: every one of the {len(records)} episodes in {collect_dir} failed; nothing to write")

    dataset = LeRobotDataset.create(
        repo_id=repo_id(cfg.task.name),
        fps=cfg.task.control_freq,
        features=dataset_features(list(conv.cameras), conv.image_size, conv.use_videos),
        root=out_dir / "dataset",
        robot_type="ur5e_robotiq85",
        use_videos=conv.use_videos,
    )
    env = make_env(cfg.task, offscreen=True)
    apply_look(env.sim, conv.look)
    n_frames = 0
    source_episodes = []
    for rec in tqdm(kept, desc="convert", unit="ep"):
        ep = read_episode(collect_dir / rec["file"])
        if load_model_xml(env, ep.model_xml):
            apply_look(env.sim, conv.look)  # a rebuilt sim has a new render context
        state = state_vector(ep.proprio["joint_pos"], ep.proprio["gripper_qpos"])
        ee_pose = np.concatenate([ep.proprio["eef_pos"], ep.proprio["eef_quat"]], axis=1).astype(np.float32)
        for t in range(len(ep)):
            env.sim.set_state_from_flattened(ep.states[t])
            env.sim.forward()
            frames = render_cameras(env.sim, list(conv.cameras), conv.image_size)
            frame = {f"observation.images.{cam}": img for cam, img in frames.items()}
            frame.update({"observation.state": state[t], "observation.ee_pose": ee_pose[t],
                          "action": ep.actions[t].astype(np.float32), "task": ep.meta["instruction"]})
            dataset.add_frame(frame)
        dataset.save_episode()
        n_frames += len(ep)
        source_episodes.append({"file": rec["file"], "seed": rec["seed"]})
    dataset.finalize()
    env.close()
    manifest.update(
        repo_id=repo_id(cfg.task.name),
        n_source_episodes=len(records),
        n_episodes=len(kept),
        n_frames=n_frames,
        filters={"drop_failed": {"enabled": bool(conv.drop_failed), "dropped": len(records) - len(kept)}},
        source_episodes=source_episodes,
        state_groups=STATE_GROUPS,
    )

"""Scripted experts: privileged-state controllers that emit OSC_POSE delta actions.

The UR5e's BASIC controller takes 7 values: 3 position deltas and 3 axis-angle
deltas in [-1, 1] (scaled to 0.05 m and 0.5 rad per step) and one gripper
command (-1 open, +1 close).
"""

from __future__ import annotations

import numpy as np

from pipeline.scenes import gripper_yaw

POS_SCALE = 0.05  # metres per unit of action (robosuite's OSC_POSE output_max)


def _wrap(angle: float) -> float:
    return float(np.arctan2(np.sin(angle), np.cos(angle)))


class scripted_pick_expert:
    """Approach above the object, descend, close, lift.

    Diversity knobs (recorded with each episode): ``action_noise`` (std of
    Gaussian noise added to the arm deltas), ``speed`` (cap on the arm delta,
    in action units) and ``waypoint_jitter`` (metres, std of a per-episode
    offset of the grasp point). ``align_yaw`` turns the gripper to face the
    cube squarely; off by default, since the 2F-85 (85 mm) closes on a 42 mm
    cube at any yaw and a constant wrist keeps the demos easier to imitate.
    """

    phases = ("approach", "descend", "close", "lift")

    def __init__(self, action_noise: float = 0.0, speed: float = 0.3, waypoint_jitter: float = 0.0,
                 align_yaw: bool = False, lift_height: float = 0.15, close_steps: int = 12, rng: np.random.Generator | None = None):
        self.action_noise = action_noise
        self.speed = speed
        self.waypoint_jitter = waypoint_jitter
        self.align_yaw = align_yaw
        self.lift_height = lift_height
        self.close_steps = close_steps
        self.rng = rng or np.random.default_rng(0)

    def reset(self, obs: dict, object_name: str, bowl_name: str | None = None) -> None:
        self.object_name, self.bowl_name = object_name, bowl_name
        self._next("approach")
        self.table_z = float(obs[f"{object_name}_pos"][2])
        jitter = self.rng.normal(0.0, self.waypoint_jitter, size=2) if self.waypoint_jitter > 0 else np.zeros(2)
        self.grasp_offset = np.array([jitter[0], jitter[1], -0.005])
        # A parallel gripper grasps a cube across either pair of faces: take the nearer yaw.
        obj_yaw = _cube_yaw(obs[f"{object_name}_quat"])
        grip = gripper_yaw(obs["robot0_eef_quat"])
        self.target_yaw = obj_yaw + np.round((grip - obj_yaw) / (np.pi / 2)) * (np.pi / 2)

    def __call__(self, obs: dict) -> np.ndarray:
        target, gripper = self.waypoint(obs)
        return self.servo(obs, target, gripper)

    def waypoint(self, obs: dict) -> tuple[np.ndarray, float]:
        """Where the gripper should go now and the gripper command, advancing the phase."""
        eef = np.asarray(obs["robot0_eef_pos"])
        obj = np.asarray(obs[f"{self.object_name}_pos"])
        grasp = obj + self.grasp_offset
        gripper = -1.0
        self.phase_step += 1
        if self.phase == "approach":
            target = grasp + [0.0, 0.0, 0.10]
            if np.linalg.norm(target - eef) < 0.01:
                self._next("descend")
        elif self.phase == "descend":
            target = grasp
            # close when there, or when stalled just above it (a finger resting on a neighbouring object)
            self.recent_z.append(eef[2])
            stalled = (len(self.recent_z) > 10 and self.recent_z[-11] - eef[2] < 0.002
                       and np.linalg.norm(target - eef) < 0.02)
            if np.linalg.norm(target - eef) < 0.008 or stalled:
                self._next("close")
        elif self.phase == "close":
            target, gripper = grasp, 1.0
            if self.phase_step >= self.close_steps:
                self._next("lift")
        else:
            target, gripper = np.array([obj[0], obj[1], self.table_z + self.lift_height]), 1.0
        return target, gripper

    def servo(self, obs: dict, target: np.ndarray, gripper: float) -> np.ndarray:
        eef = np.asarray(obs["robot0_eef_pos"])
        action = np.zeros(7)
        action[:3] = np.clip((target - eef) / POS_SCALE * 0.5, -self.speed, self.speed)
        if self.action_noise > 0:
            action[:3] += self.rng.normal(0.0, self.action_noise, size=3)
        if self.align_yaw:
            action[5] = np.clip(4.0 * _wrap(self.target_yaw - gripper_yaw(obs["robot0_eef_quat"])), -1.0, 1.0)
        action[6] = gripper
        return np.clip(action, -1.0, 1.0)

    def _next(self, phase: str) -> None:
        self.phase, self.phase_step, self.recent_z = phase, 0, []


def _cube_yaw(quat_xyzw: np.ndarray) -> float:
    from robosuite.utils.transform_utils import quat2mat

    rot = quat2mat(quat_xyzw)
    return float(np.arctan2(rot[1, 0], rot[0, 0]))


class scripted_put_expert(scripted_pick_expert):
    """Pick as above, carry the object over the bowl, lower it, open, and back off upwards."""

    phases = scripted_pick_expert.phases + ("carry", "lower", "release", "retreat")

    def __init__(self, *args, carry_height: float = 0.12, release_steps: int = 10, **kwargs):
        super().__init__(*args, lift_height=carry_height, **kwargs)
        self.release_steps = release_steps

    def waypoint(self, obs: dict) -> tuple[np.ndarray, float]:
        eef = np.asarray(obs["robot0_eef_pos"])
        bowl = np.asarray(obs[f"{self.bowl_name}_pos"])
        if self.phase == "lift" and eef[2] > self.table_z + self.lift_height - 0.02:
            self._next("carry")
        if self.phase in scripted_pick_expert.phases:
            return super().waypoint(obs)
        self.phase_step += 1
        above = np.array([bowl[0], bowl[1], self.table_z + self.lift_height])
        if self.phase == "carry":
            if np.linalg.norm((above - eef)[:2]) < 0.01:
                self._next("lower")
            return above, 1.0
        if self.phase == "lower":
            # lower until the held object's centre is 3.5 cm above the bowl's: a short drop for any object
            obj = np.asarray(obs[f"{self.object_name}_pos"])
            low = np.array([bowl[0], bowl[1], eef[2] + bowl[2] + 0.035 - obj[2]])
            if np.linalg.norm(low - eef) < 0.01 or self.phase_step > 40:
                self._next("release")
            return low, 1.0
        if self.phase == "release":
            if self.phase_step >= self.release_steps:
                self._next("retreat")
            return eef, -1.0
        return above, -1.0


EXPERTS = {"pick": scripted_pick_expert, "put": scripted_put_expert}  # by the goal's verb

"""robosuite scenes for the UR5e with its Robotiq 2F-85 gripper, and how they are rendered.

Rendering is done here, from the simulator state, for both convert (replaying
saved states) and eval (live rollouts), so that a policy sees at evaluation
exactly the kind of images it was trained on.
"""

from __future__ import annotations

import os

# MuJoCo picks its GL backend at import time; headless EGL works on CPU (Mesa) and GPU.
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])

import sys
import types
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

# robosuite reads user settings from an optional `robosuite.macros_private` module and
# warns on every import when there is none. Ours: log errors only.
_macros = types.ModuleType("robosuite.macros_private")
_macros.CONSOLE_LOGGING_LEVEL = "ERROR"
sys.modules.setdefault("robosuite.macros_private", _macros)

import robosuite  # noqa: E402
from robosuite.environments.manipulation.lift import Lift  # noqa: E402
from robosuite.environments.manipulation.manipulation_env import ManipulationEnv  # noqa: E402
from robosuite.models.arenas import TableArena  # noqa: E402
from robosuite.models.objects import BoxObject, CompositeObject, CylinderObject  # noqa: E402
from robosuite.models.tasks import ManipulationTask  # noqa: E402
from robosuite.utils.mjcf_utils import add_to_dict  # noqa: E402
from robosuite.utils.observables import Observable, sensor  # noqa: E402
from robosuite.utils.placement_samplers import SequentialCompositeSampler, UniformRandomSampler  # noqa: E402
from robosuite.utils.transform_utils import convert_quat, quat2mat  # noqa: E402

CAMERA_ALIASES = {"agentview": "agentview", "eye_in_hand": "robot0_eye_in_hand"}


def fix_robotiq85_linkage(model) -> None:
    """Make robosuite's Robotiq 2F-85 close like the real one.

    In robosuite 1.5.1 the inner finger and inner knuckle of each finger collide
    with each other and jam the soft tendon coupling: the gripper stalls half
    closed for about 50 control steps and most grasps miss. The real gripper is
    a parallel four-bar linkage, so we drop that self-collision and tie the
    passive joints to the driven one (inner knuckle = +driver, inner finger =
    -driver), which keeps the pads parallel.
    """
    for side, driver in (("left", "finger_joint"), ("right", "right_outer_knuckle_joint")):
        prefix = "gripper0_right_"
        ET.SubElement(
            model.contact, "exclude", body1=f"{prefix}{side}_inner_finger", body2=f"{prefix}{side}_inner_knuckle"
        )
        for passive, sign in (("inner_knuckle_joint", 1), ("inner_finger_joint", -1)):
            ET.SubElement(
                model.equality,
                "joint",
                joint1=f"{prefix}{side}_{passive}",
                joint2=f"{prefix}{driver}",
                polycoef=f"0 {sign} 0 0 0",
            )


class UR5ePickCube(Lift):
    """robosuite's Lift (a cube at a random pose on a table) with a working Robotiq 2F-85."""

    def _load_model(self):
        super()._load_model()
        fix_robotiq85_linkage(self.model)


class BowlObject(CompositeObject):
    """An open bowl from primitives (robosuite has none): a flat disc and a ring of wall boxes.

    Objects dropped inside rest on the disc, held in by the walls.
    """

    def __init__(self, name: str, radius: float = 0.06, height: float = 0.035, wall: float = 0.006,
                 base: float = 0.006, n_walls: int = 16, rgba=(0.15, 0.35, 0.85, 1.0)):
        self.radius, self.height = radius, height
        args = {"total_size": [radius, radius, height / 2], "name": name, "locations_relative_to_center": True,
                "obj_types": "all", "density": 400.0}
        geoms: dict = {}
        add_to_dict(dic=geoms, geom_types="cylinder", geom_locations=(0.0, 0.0, -height / 2 + base / 2),
                    geom_quats=(1, 0, 0, 0), geom_sizes=(radius, base / 2), geom_names="base",
                    geom_rgbas=rgba, geom_frictions=None, geom_condims=4)
        half_width = radius * np.sin(np.pi / n_walls) * 1.05  # a touch wider, so the ring has no gaps
        for i in range(n_walls):
            angle = 2 * np.pi * i / n_walls
            centre = (radius - wall / 2) * np.array([np.cos(angle), np.sin(angle)])
            add_to_dict(dic=geoms, geom_types="box", geom_locations=(centre[0], centre[1], 0.0),
                        geom_quats=(np.cos(angle / 2), 0, 0, np.sin(angle / 2)),
                        geom_sizes=(wall / 2, half_width, height / 2), geom_names=f"wall{i}",
                        geom_rgbas=rgba, geom_frictions=None, geom_condims=4)
        geoms["sites"] = [{"name": "center", "pos": (0, 0, 0), "size": "0.002", "rgba": (1, 0, 0, 0), "type": "sphere"}]
        args.update(geoms)
        super().__init__(**args)


class UR5ePutInBowl(UR5ePickCube):
    """Pick the cube and put it in the bowl; success = the cube rests inside and is released."""

    def _load_model(self):
        ManipulationEnv._load_model(self)  # the robot; the rest replaces Lift's scene
        xpos = self.robots[0].robot_model.base_xpos_offset["table"](self.table_full_size[0])
        self.robots[0].robot_model.set_base_xpos(xpos)
        arena = TableArena(table_full_size=self.table_full_size, table_friction=self.table_friction,
                           table_offset=self.table_offset)
        arena.set_origin([0, 0, 0])
        self.cube = BoxObject(name="cube", size=[0.021, 0.021, 0.021], rgba=[1, 0, 0, 1])
        self.bowl = BowlObject(name="bowl")
        self.placement_initializer = SequentialCompositeSampler(name="ObjectSampler")
        for obj, y_range in ((self.cube, [-0.16, -0.06]), (self.bowl, [0.06, 0.16])):
            self.placement_initializer.append_sampler(UniformRandomSampler(
                name=f"{obj.name}_sampler", mujoco_objects=obj, x_range=[-0.08, 0.08], y_range=y_range,
                rotation=None if obj is self.cube else 0.0, ensure_object_boundary_in_range=False,
                ensure_valid_placement=True, reference_pos=self.table_offset, z_offset=0.01))
        self.model = ManipulationTask(mujoco_arena=arena, mujoco_robots=[r.robot_model for r in self.robots],
                                      mujoco_objects=[self.cube, self.bowl])
        fix_robotiq85_linkage(self.model)

    def _setup_references(self):
        super()._setup_references()
        self.bowl_body_id = self.sim.model.body_name2id(self.bowl.root_body)

    def _setup_observables(self):
        observables = super()._setup_observables()

        @sensor(modality="object")
        def bowl_pos(obs_cache):
            return np.array(self.sim.data.body_xpos[self.bowl_body_id])

        observables["bowl_pos"] = Observable(name="bowl_pos", sensor=bowl_pos, sampling_rate=self.control_freq)
        return observables

    def _check_success(self):
        cube = self.sim.data.body_xpos[self.cube_body_id]
        bowl = self.sim.data.body_xpos[self.bowl_body_id]
        inside = np.linalg.norm(cube[:2] - bowl[:2]) < self.bowl.radius - 0.015
        resting = cube[2] < bowl[2] + self.bowl.height / 2 + 0.01
        released = not self._check_grasp(gripper=self.robots[0].gripper, object_geoms=self.cube)
        return bool(inside and resting and released)


# The language-conditioned scene: graspable objects, bowls and one distractor that no
# instruction names. Combinations in MULTITASK_HELD_OUT are never collected; eval reports them as unseen.
MULTITASK_OBJECTS = {"red cube": "cube_red", "green cube": "cube_green", "can": "can"}
MULTITASK_BOWLS = {"blue": "bowl_blue", "yellow": "bowl_yellow"}
MULTITASK_HELD_OUT = (("can", "blue"), ("green cube", "yellow"))


def multitask_goals(include_held_out: bool = False) -> list[dict]:
    """Every instruction of the multi-task scene (the pick ones and the put ones)."""
    goals = [{"verb": "pick", "object": o, "bowl": None, "instruction": f"pick up the {o}"} for o in MULTITASK_OBJECTS]
    for o in MULTITASK_OBJECTS:
        for b in MULTITASK_BOWLS:
            if include_held_out or (o, b) not in MULTITASK_HELD_OUT:
                goals.append({"verb": "put", "object": o, "bowl": b, "instruction": f"put the {o} in the {b} bowl"})
    return goals


class UR5eMultiTask(UR5ePutInBowl):
    """Three objects, two bowls and a distractor at random places; the goal is set per episode."""

    goal = {"verb": "pick", "object": "red cube", "bowl": None}

    def _load_model(self):
        ManipulationEnv._load_model(self)
        xpos = self.robots[0].robot_model.base_xpos_offset["table"](self.table_full_size[0])
        self.robots[0].robot_model.set_base_xpos(xpos)
        arena = TableArena(table_full_size=self.table_full_size, table_friction=self.table_friction,
                           table_offset=self.table_offset)
        arena.set_origin([0, 0, 0])
        self.objects = {
            "cube_red": BoxObject(name="cube_red", size=[0.021] * 3, rgba=[0.9, 0.1, 0.1, 1]),
            "cube_green": BoxObject(name="cube_green", size=[0.021] * 3, rgba=[0.1, 0.75, 0.2, 1]),
            # light and grippy: a parallel gripper holds a cylinder by two line contacts only
            "can": CylinderObject(name="can", size=[0.022, 0.026], rgba=[0.75, 0.75, 0.8, 1], density=300,
                                  friction=[2.0, 0.01, 0.001]),
            "distractor": BoxObject(name="distractor", size=[0.03, 0.015, 0.015], rgba=[0.55, 0.2, 0.7, 1]),
        }
        self.bowls = {
            "bowl_blue": BowlObject(name="bowl_blue", rgba=(0.15, 0.35, 0.85, 1)),
            "bowl_yellow": BowlObject(name="bowl_yellow", rgba=(0.95, 0.8, 0.1, 1)),
        }
        self.placement_initializer = SequentialCompositeSampler(name="ObjectSampler")
        for group, rotation in ((list(self.bowls.values()), 0.0), (list(self.objects.values()), None)):
            self.placement_initializer.append_sampler(UniformRandomSampler(
                name=f"{group[0].name}_sampler", mujoco_objects=group, x_range=[-0.18, 0.03],
                y_range=[-0.26, 0.26], rotation=rotation, ensure_object_boundary_in_range=False,
                ensure_valid_placement=True, reference_pos=self.table_offset, z_offset=0.01))
        self.model = ManipulationTask(mujoco_arena=arena, mujoco_robots=[r.robot_model for r in self.robots],
                                      mujoco_objects=list(self.bowls.values()) + list(self.objects.values()))
        fix_robotiq85_linkage(self.model)
        self.cube, self.bowl = self.objects["cube_red"], self.bowls["bowl_blue"]  # Lift's references

    def _setup_references(self):
        ManipulationEnv._setup_references(self)
        self.body_ids = {name: self.sim.model.body_name2id(o.root_body)
                         for name, o in {**self.objects, **self.bowls}.items()}
        self.cube_body_id, self.bowl_body_id = self.body_ids["cube_red"], self.body_ids["bowl_blue"]

    def _setup_observables(self):
        observables = ManipulationEnv._setup_observables(self)
        for name in self.body_ids:
            def pos(obs_cache, _id=self.body_ids[name]):
                return np.array(self.sim.data.body_xpos[_id])

            def quat(obs_cache, _id=self.body_ids[name]):
                return convert_quat(np.array(self.sim.data.body_xquat[_id]), to="xyzw")

            for suffix, fn in (("pos", pos), ("quat", quat)):
                observables[f"{name}_{suffix}"] = Observable(name=f"{name}_{suffix}", sensor=sensor(modality="object")(fn),
                                                             sampling_rate=self.control_freq)
        return observables

    def _check_success(self):
        obj = self.objects[MULTITASK_OBJECTS[self.goal["object"]]]
        pos = self.sim.data.body_xpos[self.body_ids[obj.name]]
        if self.goal["verb"] == "pick":
            return bool(pos[2] > self.model.mujoco_arena.table_offset[2] + 0.04)
        bowl = self.bowls[MULTITASK_BOWLS[self.goal["bowl"]]]
        centre = self.sim.data.body_xpos[self.body_ids[bowl.name]]
        inside = np.linalg.norm(pos[:2] - centre[:2]) < bowl.radius - 0.015
        resting = pos[2] < centre[2] + bowl.height / 2 + 0.02
        released = not self._check_grasp(gripper=self.robots[0].gripper, object_geoms=obj)
        return bool(inside and resting and released)


@dataclass(frozen=True)
class SceneSpec:
    env_name: str
    object_name: str  # robosuite observable prefix of the object to manipulate
    verb: str = "pick"  # pick | put; the multi-task scene sets it per episode
    bowl_name: str | None = None


SCENES = {
    "ur5_pick": SceneSpec(env_name="UR5ePickCube", object_name="cube"),
    "ur5_put": SceneSpec(env_name="UR5ePutInBowl", object_name="cube", verb="put", bowl_name="bowl"),
    "ur5_multitask": SceneSpec(env_name="UR5eMultiTask", object_name="cube_red"),
}


def make_env(task_cfg, offscreen: bool = False):
    """A robosuite env for the task. Cameras are never observables: we render ourselves."""
    spec = SCENES[task_cfg.name]
    # Model building draws from np.random too (robosuite randomises the cube's size):
    # a fixed model seed gives every collect worker, convert and eval the same scene.
    np.random.seed(task_cfg.model_seed)
    env = robosuite.make(
        spec.env_name,
        robots="UR5e",
        gripper_types="default",  # Robotiq85 for the UR5e
        has_renderer=False,
        has_offscreen_renderer=offscreen,
        use_camera_obs=False,
        use_object_obs=True,
        control_freq=task_cfg.control_freq,
        horizon=task_cfg.horizon,
        ignore_done=True,
        hard_reset=False,  # a hard reset rebuilds the model and costs ~1-2 s with a renderer
    )
    # Run on the sim parsed from the model's own XML, which is what episodes record:
    # a sim built from Python objects differs from its XML export in the last float
    # digits, and replays would drift apart from it.
    load_model_xml(env, env.sim.model.get_xml())
    return env


def reset_env(env, seed: int) -> dict:
    """Reset with a seeded placement. robosuite samples placement from np.random."""
    np.random.seed(seed)
    return env.reset()


def load_model_xml(env, model_xml: str) -> bool:
    """Rebuild the env's sim from a recorded model unless it was built from it already.

    (The sim's own XML cannot be compared: a reset rewrites site colours in it.)
    A rebuild costs 0.2 s, or 1-2 s with an offscreen renderer. Returns whether it rebuilt.
    """
    if getattr(env, "_loaded_model_xml", None) == model_xml:
        return False
    env.reset_from_xml_string(model_xml)
    env._loaded_model_xml = model_xml
    return True


def model_xml(env) -> str:
    """The XML the env's sim was built from: what an episode records for replay."""
    return env._loaded_model_xml


def reset_to_episode(env, model_xml: str, seed: int, state) -> dict:
    """Put the env where a recorded episode started, controllers included.

    Setting the sim state alone is not enough for an exact replay: the OSC
    controller takes references (its nullspace posture) at reset, and
    ``reset_from_xml_string`` resets deterministically, without the noise the
    episode was reset with. So load the episode's model if it differs, repeat
    the episode's own seeded reset, then set the saved state.
    """
    load_model_xml(env, model_xml)
    reset_env(env, seed)
    env.sim.set_state_from_flattened(state)
    env.sim.forward()
    return env._get_observations(force_update=True)


def episode_goal(env, task_cfg, seed: int, unseen: bool = False) -> dict:
    """What this episode asks: verb, object and bowl observable names, and the instruction.

    Single-task scenes ask the config's instruction. The multi-task scene draws
    one instruction from the episode seed (``unseen``: from the held-out
    object-bowl combinations only) and tells the env, whose success check
    depends on it.
    """
    spec = SCENES[task_cfg.name]
    if task_cfg.name != "ur5_multitask":
        return {"verb": spec.verb, "object": spec.object_name, "bowl": spec.bowl_name,
                "instruction": task_cfg.instruction}
    goals = [g for g in multitask_goals(include_held_out=True)
             if ((g["object"], g["bowl"]) in MULTITASK_HELD_OUT) == unseen]
    goal = goals[int(np.random.default_rng([seed, 1]).integers(len(goals)))]
    env.goal = goal
    return {"verb": goal["verb"], "object": MULTITASK_OBJECTS[goal["object"]],
            "bowl": MULTITASK_BOWLS.get(goal["bowl"]), "instruction": goal["instruction"]}


def check_success(env) -> bool:
    return bool(env._check_success())


def proprio(obs: dict) -> dict[str, np.ndarray]:
    return {
        "joint_pos": np.asarray(obs["robot0_joint_pos"], dtype=np.float64),
        "eef_pos": np.asarray(obs["robot0_eef_pos"], dtype=np.float64),
        "eef_quat": np.asarray(obs["robot0_eef_quat"], dtype=np.float64),
        "gripper_qpos": np.asarray(obs["robot0_gripper_qpos"], dtype=np.float64),
    }


def object_pose(obs: dict, name: str) -> dict[str, np.ndarray]:
    return {"pos": np.asarray(obs[f"{name}_pos"], float), "quat": np.asarray(obs[f"{name}_quat"], float)}


def gripper_yaw(eef_quat: np.ndarray) -> float:
    """World-frame angle of the axis between the fingers (modulo pi)."""
    rot = quat2mat(eef_quat)
    return float(np.arctan2(rot[1, 1], rot[0, 1]))


def apply_look(sim, look: str) -> None:
    """Set the render look. 'fast' turns MSAA, shadows, reflections and the skybox off:
    3-4x cheaper frames on a CPU. Call again after anything that rebuilds the sim."""
    import mujoco

    ctx = sim._render_context_offscreen
    if ctx is None:
        raise RuntimeError("apply_look needs an env made with offscreen=True")
    if look == "default":
        return
    if sim.model.vis.quality.offsamples != 0:
        sim.model.vis.quality.offsamples = 0
        ctx.con.free()  # the MSAA sample count is fixed when the GL context is made
        ctx._set_mujoco_context_and_buffers()
    for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION, mujoco.mjtRndFlag.mjRND_SKYBOX):
        ctx.scn.flags[flag] = 0


def render_cameras(sim, cameras: list[str], size: int) -> dict[str, np.ndarray]:
    """HxWx3 uint8 images in image convention (row 0 at the top)."""
    frames = {}
    for cam in cameras:
        img = sim.render(width=size, height=size, camera_name=CAMERA_ALIASES.get(cam, cam))
        frames[cam] = np.ascontiguousarray(img[::-1])  # OpenGL rows start at the bottom
    return frames

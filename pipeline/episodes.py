"""Raw episodes as MCAP files: one file per episode, JSON messages with JSON schemas.

Layout of one episode file (all channels at the control rate; step t's
observation is recorded before action t is applied):

  /robot/proprio   {"step", "joint_pos"[6], "eef_pos"[3], "eef_quat"[4] (xyzw), "gripper_qpos"[6]}
  /robot/action    {"step", "action"[7]}   OSC_POSE deltas + gripper, in [-1, 1]
  /sim/state       {"step", "time", "state"[n]}   MjSim.get_state().flatten(), for exact replay
  /object/pose     {"step", "pos"[3], "quat"[4]}  privileged pose of the manipulated object
  /camera/<name>   foxglove.CompressedImage (JPEG), only with ``collect.cameras``: for viewing in
                   Foxglove; convert never reads them (it renders from /sim/state)
  attachment  model.xml   the MuJoCo model the episode ran in
  metadata    episode     task, instruction, seed, success, n_steps, expert settings (JSON values)

Any MCAP reader (the mcap CLI, Foxglove) can open these files.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from mcap.reader import make_reader
from mcap.writer import Writer

PROPRIO_KEYS = ("joint_pos", "eef_pos", "eef_quat", "gripper_qpos")


def _array_schema(title: str, fields: dict[str, str]) -> bytes:
    props: dict[str, Any] = {"step": {"type": "integer"}}
    for name, desc in fields.items():
        props[name] = {"type": "array", "items": {"type": "number"}, "description": desc}
    return json.dumps({"title": title, "type": "object", "properties": props}).encode()


CHANNELS = {
    "/robot/proprio": _array_schema("ur5_bcib.Proprio", {
        "joint_pos": "UR5e joint positions (rad)", "eef_pos": "end-effector position (m, world)",
        "eef_quat": "end-effector orientation (xyzw)", "gripper_qpos": "Robotiq 2F-85 joint positions"}),
    "/robot/action": _array_schema("ur5_bcib.Action", {"action": "OSC_POSE dx dy dz dax day daz + gripper"}),
    "/sim/state": _array_schema("ur5_bcib.SimState", {"state": "MjSim flattened state (time, qpos, qvel)"}),
    "/object/pose": _array_schema("ur5_bcib.ObjectPose", {"pos": "object position (m)", "quat": "xyzw"}),
}


# Foxglove's own schema (foxglove/schemas, JSON flavour: bytes travel base64-encoded), so the
# Foxglove app shows these channels as images.
COMPRESSED_IMAGE_SCHEMA = json.dumps({
    "title": "foxglove.CompressedImage",
    "type": "object",
    "properties": {
        "timestamp": {"type": "object", "properties": {"sec": {"type": "integer", "minimum": 0},
                                                       "nsec": {"type": "integer", "minimum": 0}}},
        "frame_id": {"type": "string"},
        "data": {"type": "string", "contentEncoding": "base64"},
        "format": {"type": "string"},
    },
}).encode()


class EpisodeFileError(ValueError):
    """A raw episode file that cannot be read: corrupt, truncated or incomplete."""


@dataclass
class Episode:
    meta: dict[str, Any]
    model_xml: str
    actions: np.ndarray  # (T, 7)
    states: np.ndarray  # (T, n) flattened sim state before each action
    proprio: dict[str, np.ndarray] = field(default_factory=dict)  # each (T, d)
    object_pose: dict[str, np.ndarray] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.actions)


class EpisodeWriter:
    """Streams one episode to an MCAP file; ``close(meta)`` records the outcome."""

    def __init__(self, path: str | Path, model_xml: str, control_freq: int, cameras: tuple[str, ...] = ()):
        self.path = Path(path)
        self._file = open(self.path, "wb")
        self._writer = Writer(self._file)
        self._writer.start(profile="", library="ur5-bcib")
        self._period_ns = int(1e9 / control_freq)
        self._channels = {}
        for topic, schema in CHANNELS.items():
            sid = self._writer.register_schema(name=json.loads(schema)["title"], encoding="jsonschema", data=schema)
            self._channels[topic] = self._writer.register_channel(topic=topic, message_encoding="json", schema_id=sid)
        if cameras:
            sid = self._writer.register_schema(name="foxglove.CompressedImage", encoding="jsonschema",
                                               data=COMPRESSED_IMAGE_SCHEMA)
            for cam in cameras:
                self._channels[f"/camera/{cam}"] = self._writer.register_channel(
                    topic=f"/camera/{cam}", message_encoding="json", schema_id=sid)
        self._writer.add_attachment(create_time=0, log_time=0, name="model.xml", media_type="application/xml",
                                    data=model_xml.encode())
        self.n_steps = 0

    def _log(self, topic: str, step: int, payload: dict) -> None:
        msg = {"step": step, **{k: np.asarray(v).tolist() if not np.isscalar(v) else v for k, v in payload.items()}}
        t = step * self._period_ns
        self._writer.add_message(self._channels[topic], log_time=t, publish_time=t, data=json.dumps(msg).encode())

    def add_step(self, proprio: dict, action: np.ndarray, state: np.ndarray, sim_time: float, obj_pose: dict) -> None:
        step = self.n_steps
        self._log("/robot/proprio", step, {k: proprio[k] for k in PROPRIO_KEYS})
        self._log("/robot/action", step, {"action": action})
        self._log("/sim/state", step, {"time": float(sim_time), "state": state})
        self._log("/object/pose", step, obj_pose)
        self.n_steps += 1

    def add_image(self, camera: str, image: np.ndarray, quality: int = 90) -> None:
        """A camera frame (HxWx3 uint8) for the current step, as JPEG."""
        import base64
        import io

        from PIL import Image

        buf = io.BytesIO()
        Image.fromarray(image).save(buf, format="JPEG", quality=quality)
        t = self.n_steps * self._period_ns
        msg = {"timestamp": {"sec": t // 10**9, "nsec": t % 10**9}, "frame_id": camera, "format": "jpeg",
               "data": base64.b64encode(buf.getvalue()).decode()}
        self._writer.add_message(self._channels[f"/camera/{camera}"], log_time=t, publish_time=t,
                                 data=json.dumps(msg).encode())

    def close(self, meta: dict[str, Any]) -> None:
        meta = {**meta, "n_steps": self.n_steps}
        self._writer.add_metadata("episode", {k: json.dumps(v) for k, v in meta.items()})
        self._writer.finish()
        self._file.close()

    def abort(self) -> None:
        self._file.close()
        self.path.unlink(missing_ok=True)


def read_episode(path: str | Path) -> Episode:
    """Read an episode file back; any damage raises EpisodeFileError naming the file."""
    path = Path(path)
    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            meta = None
            for record in reader.iter_metadata():
                if record.name == "episode":
                    meta = {k: json.loads(v) for k, v in record.metadata.items()}
            model_xml = None
            for att in reader.iter_attachments():
                if att.name == "model.xml":
                    model_xml = att.data.decode()
            rows: dict[str, list[dict]] = {topic: [] for topic in CHANNELS}
            for _schema, channel, message in reader.iter_messages(log_time_order=True):
                if channel.topic in rows:
                    rows[channel.topic].append(json.loads(message.data))
    except EpisodeFileError:
        raise
    except Exception as exc:  # mcap raises several types for truncated or corrupt files
        raise EpisodeFileError(f"{path}: not a readable MCAP episode ({type(exc).__name__}: {exc})") from exc
    if meta is None or model_xml is None:
        raise EpisodeFileError(f"{path}: incomplete MCAP episode (missing episode metadata or model.xml)")
    n = meta["n_steps"]
    for topic, msgs in rows.items():
        if len(msgs) != n or [m["step"] for m in msgs] != list(range(n)):
            raise EpisodeFileError(f"{path}: channel {topic} has {len(msgs)} messages, expected {n}")

    def stack(topic: str, key: str) -> np.ndarray:
        return np.asarray([m[key] for m in rows[topic]], dtype=np.float64)

    return Episode(
        meta=meta,
        model_xml=model_xml,
        actions=stack("/robot/action", "action"),
        states=stack("/sim/state", "state"),
        proprio={k: stack("/robot/proprio", k) for k in PROPRIO_KEYS},
        object_pose={k: stack("/object/pose", k) for k in ("pos", "quat")},
    )

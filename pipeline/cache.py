"""Content-addressed stage cache.

Every stage writes to ``<root>/<stage>/<key>/``. The key hashes what decides the
result: the stage's resolved config, the keys of its inputs and the project
version. An artifact is built in a temporary sibling folder and renamed into
place only when complete, so a killed stage never leaves a folder under a key
that a later run would trust. ``manifest.json`` is written last, inside the
temporary folder, and its presence is what marks an artifact as complete.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import platform
import shutil
import sys
import time
import uuid
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any, Iterator

MANIFEST = "manifest.json"
# Packages whose versions change what a stage produces; recorded in manifests.
_RECORDED_PACKAGES = ("ur5-bcib", "lerobot", "robosuite", "mujoco", "torch", "torchvision", "mcap", "numpy")


def project_version() -> str:
    try:
        return metadata.version("ur5-bcib")
    except metadata.PackageNotFoundError:  # running from a checkout without install
        return "0+unknown"


def package_versions() -> dict[str, str]:
    versions = {"python": platform.python_version()}
    for name in _RECORDED_PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "missing"
    return versions


def stage_key(stage: str, config: dict[str, Any], inputs: dict[str, str]) -> str:
    """Hash of the stage name, its config, its inputs' keys and the project version."""
    payload = {"stage": stage, "config": config, "inputs": inputs, "version": project_version()}
    blob = json.dumps(payload, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Artifact:
    stage: str
    key: str
    path: Path

    @property
    def manifest(self) -> dict[str, Any]:
        return json.loads((self.path / MANIFEST).read_text())


class StageCache:
    def __init__(self, root: str | os.PathLike):
        self.root = Path(root).expanduser().resolve()

    def path(self, stage: str, key: str) -> Path:
        return self.root / stage / key

    def lookup(self, stage: str, key: str) -> Artifact | None:
        """The complete artifact under this key, or None."""
        path = self.path(stage, key)
        if (path / MANIFEST).is_file():
            return Artifact(stage, key, path)
        return None

    @contextlib.contextmanager
    def build(
        self, stage: str, key: str, config: dict[str, Any], inputs: dict[str, str], seed: int | None = None
    ) -> Iterator[tuple[Path, dict[str, Any]]]:
        """Yield a private folder to build the artifact in and a dict of extra manifest fields.

        On normal exit the manifest is written and the folder renamed to its key;
        on any exception (Ctrl-C included) the folder is removed and nothing is
        published.
        """
        final = self.path(stage, key)
        final.parent.mkdir(parents=True, exist_ok=True)
        tmp = final.parent / f".tmp-{key}-{uuid.uuid4().hex[:8]}"
        tmp.mkdir()
        extra: dict[str, Any] = {}
        start = time.time()
        try:
            yield tmp, extra
            manifest = {
                "stage": stage,
                "key": key,
                "config": config,
                "inputs": inputs,
                "seed": seed,
                "versions": package_versions(),
                "command": " ".join(sys.argv),
                "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                "wall_time_s": round(time.time() - start, 3),
                **extra,
            }
            (tmp / MANIFEST).write_text(json.dumps(manifest, indent=2, sort_keys=True, default=str))
            if final.exists():  # an incomplete leftover (no manifest) from an older layout
                shutil.rmtree(final)
            os.replace(tmp, final)
        finally:
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)

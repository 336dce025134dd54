import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("HF_HUB_OFFLINE", "1")

@pytest.fixture(scope="session")
def tiny_root(tmp_path_factory):
    """One artifacts root shared by the tests that need a real collection."""
    return tmp_path_factory.mktemp("artifacts")

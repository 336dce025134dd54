"""The stage cache: keys follow the config, and nothing incomplete is ever published."""

import subprocess
import sys
import textwrap

import pytest

from pipeline.cache import StageCache, stage_key
from pipeline.stages import resolve
from _support import compose_cfg


def test_key_changes_with_config_and_inputs():
    base = stage_key("train", {"train": {"steps": 10}}, {"convert": "abc"})
    assert base == stage_key("train", {"train": {"steps": 10}}, {"convert": "abc"})
    assert base != stage_key("train", {"train": {"steps": 11}}, {"convert": "abc"})
    assert base != stage_key("train", {"train": {"steps": 10}}, {"convert": "abd"})
    assert base != stage_key("eval", {"train": {"steps": 10}}, {"convert": "abc"})


def test_keys_chain_through_stages_and_ignore_cosmetic_settings():
    a = compose_cfg([])
    b = compose_cfg(["collect.n_episodes=21"])
    c = compose_cfg(["train.threads=1", "train.log_every=5"])
    d = compose_cfg(["ib=mine"])
    for stage in ("collect", "convert", "train", "eval"):
        assert resolve(a, stage)[0] != resolve(b, stage)[0], stage  # upstream change reaches every stage
        assert resolve(a, stage)[0] == resolve(c, stage)[0], stage  # thread count cannot change results
    assert resolve(a, "convert")[0] == resolve(d, "convert")[0]
    assert resolve(a, "train")[0] != resolve(d, "train")[0]


def test_complete_build_is_published_with_manifest(tmp_path):
    cache = StageCache(tmp_path)
    with cache.build("collect", "k1", {"x": 1}, {}, seed=3) as (tmp, extra):
        (tmp / "data.txt").write_text("hello")
        extra["n"] = 5
    art = cache.lookup("collect", "k1")
    assert art is not None and (art.path / "data.txt").read_text() == "hello"
    m = art.manifest
    assert m["config"] == {"x": 1} and m["seed"] == 3 and m["n"] == 5
    assert "torch" in m["versions"] and m["wall_time_s"] >= 0
    assert list(tmp_path.joinpath("collect").iterdir()) == [art.path]


@pytest.mark.parametrize("exc", [RuntimeError, KeyboardInterrupt])
def test_interrupted_build_leaves_nothing(tmp_path, exc):
    cache = StageCache(tmp_path)
    with pytest.raises(exc):
        with cache.build("convert", "k2", {}, {}) as (tmp, _):
            (tmp / "half.parquet").write_bytes(b"PAR1")
            raise exc()
    assert cache.lookup("convert", "k2") is None
    assert list((tmp_path / "convert").iterdir()) == []


def test_killed_process_leaves_no_trusted_artifact(tmp_path):
    script = textwrap.dedent(f"""
        import os, signal
        from pipeline.cache import StageCache
        cache = StageCache({str(tmp_path)!r})
        with cache.build("train", "k3", {{}}, {{}}) as (tmp, _):
            (tmp / "model.safetensors").write_bytes(b"partial")
            os.kill(os.getpid(), signal.SIGKILL)
    """)
    proc = subprocess.run([sys.executable, "-c", script])
    assert proc.returncode == -9
    cache = StageCache(tmp_path)
    assert cache.lookup("train", "k3") is None
    assert not (tmp_path / "train" / "k3").exists()
    leftovers = [p.name for p in (tmp_path / "train").iterdir()]
    assert all(name.startswith(".tmp-") for name in leftovers)


def test_worker_count_is_not_part_of_the_collect_key():
    assert resolve(compose_cfg(["collect.n_workers=1"]), "collect")[0] == \
        resolve(compose_cfg(["collect.n_workers=2"]), "collect")[0]

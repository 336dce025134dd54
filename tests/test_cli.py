"""Bad input stops before any work with one line naming the key, and a non-zero exit."""

import pytest

from _support import run_cli


@pytest.mark.parametrize(
    "args, needle",
    [
        (["collect", "collect.n_episodes=-1"], "collect.n_episodes=-1"),
        (["train", "policy=transformerx"], "policy='transformerx'"),
        (["collect", "task=ur5_fly"], "task='ur5_fly'"),
        (["collect", "task.name=ur5_fly"], "task.name='ur5_fly'"),
        (["eval", "eval.seed=5"], "eval.seed=5"),
        (["convert", "convert.look=pretty"], "convert.look='pretty'"),
        (["launch"], "unknown stage 'launch'"),
    ],
)
def test_bad_value_is_one_clear_line(args, needle, tmp_path):
    proc = run_cli(*args, f"artifacts_root={tmp_path}")
    assert proc.returncode == 2, proc.stderr
    errors = [line for line in proc.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and needle in errors[0], proc.stderr
    assert not any(tmp_path.iterdir())  # nothing was built


def test_missing_input_artifact(tmp_path):
    proc = run_cli("train", f"artifacts_root={tmp_path}")
    assert proc.returncode == 2
    assert "needs the convert artifact" in proc.stderr and "python -m pipeline convert" in proc.stderr


def test_help_lists_stages_and_cfg_prints_resolved_config(tmp_path):
    proc = run_cli("--help")
    assert proc.returncode == 0
    for stage in ("collect", "convert", "train", "eval", "demo"):
        assert f"  {stage}" in proc.stdout
    proc = run_cli("train", "ib=mine", "ib.beta=0.02", "--cfg", "job")
    assert proc.returncode == 0, proc.stderr
    assert "beta: 0.02" in proc.stdout and "name: mine" in proc.stdout

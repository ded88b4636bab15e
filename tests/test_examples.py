"""Smoke tests of the runnable scripts in examples/ (short runs, real code paths)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # runs the example scripts

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize(
    ("name", "t_final"), [("lesson_replay", 8.0), ("panda_payload", 1.0), ("own_urdf", 1.0)]
)
def test_example_runs_and_writes_plots(name, t_final, tmp_path, capsys):
    """Each example runs to the end on a short horizon and writes its two plots."""
    _load(name).main(["--out", str(tmp_path), "--t-final", str(t_final)])
    assert (tmp_path / "tracking.png").stat().st_size > 1000
    assert (tmp_path / "parameters.png").stat().st_size > 1000
    assert capsys.readouterr().out.strip()


def test_lesson_example_prints_problem_4(tmp_path, capsys):
    """The lesson example reports the lesson's initial torque of Problem 4."""
    _load("lesson_replay").main(["--out", str(tmp_path)])
    assert "29.575" in capsys.readouterr().out


def test_discrete_gain_example_quick(tmp_path, capsys):
    """The Problem 6 example runs its quick grid and draws the figure."""
    _load("discrete_gain").main(["--out", str(tmp_path), "--t-final", "1", "--quick"])
    assert (tmp_path / "discrete_gain.png").stat().st_size > 1000
    assert "inf" in capsys.readouterr().out


@pytest.mark.slow  # identifies the Panda (friction, offset, armature, physical): about 30 s
def test_identify_panda_example(tmp_path, capsys):
    """The identification example writes its log, identified.toml, the URDF and the plots."""
    _load("identify_panda").main(["--out", str(tmp_path), "--duration", "12"])
    for name in ("panda_log.csv", "identified.toml", "identified.urdf", "torques.png"):
        assert (tmp_path / name).stat().st_size > 1000
    assert "held out" in capsys.readouterr().out

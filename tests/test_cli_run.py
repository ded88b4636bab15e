"""`pinadapt run` and `replay` in a user's first hour: folders, payload, early failures, manners."""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import pinadapt.simulation.experiment
from pinadapt import MissingDependencyError, UnknownRobotError, visualization
from pinadapt.cli.common import RUN_FILES, run_folder
from pinadapt.cli.main import main
from pinadapt.cli.output import read_result_csv
from pinadapt.control.gains import GainOptions
from pinadapt.simulation.options import PriorOptions

pytestmark = pytest.mark.slow  # runs pinadapt run end to end

REPO = Path(__file__).resolve().parents[1]
PLANAR_2R = REPO / "robots" / "planar_2r.urdf"


def _call(argv: list[str]) -> tuple[int, str, str]:
    """Run ``main(argv)``, returning the exit code, stdout and stderr."""
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(argv)
    return code, stdout.getvalue(), stderr.getvalue()


def _summary(folder: Path) -> dict[str, Any]:
    return json.loads((folder / "summary.json").read_text(encoding="utf-8"))


@pytest.fixture
def no_simulation(monkeypatch: pytest.MonkeyPatch) -> list[object]:
    """Record (and refuse) any simulation the command would start."""
    calls: list[object] = []

    def refuse(*args: object, **kwargs: object) -> None:
        calls.append(args)
        raise AssertionError("simulated although it should have stopped before")

    monkeypatch.setattr(pinadapt.simulation.experiment, "simulate", refuse)
    return calls


def _interrupt_at(monkeypatch: pytest.MonkeyPatch, step: int) -> None:
    """Make the next simulation raise KeyboardInterrupt (as Ctrl-C) once it reaches ``step``."""
    real = pinadapt.simulation.experiment.simulate

    def interrupted(*args: Any, **kwargs: Any) -> Any:
        def progress(done: int, steps: int) -> None:
            if done >= step:
                raise KeyboardInterrupt

        kwargs["options"] = dataclasses.replace(kwargs["options"], progress=progress)
        return real(*args, **kwargs)

    monkeypatch.setattr(pinadapt.simulation.experiment, "simulate", interrupted)


# --------------------------------------------------------------------------- folders
def test_an_interrupted_run_leaves_no_stale_files(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Plots of an earlier run (of another robot) are removed when --out DIR is reused."""
    for name in RUN_FILES:
        (tmp_path / name).write_text("old run of another robot", encoding="utf-8")
    (tmp_path / "notes.txt").write_text("the user's own file", encoding="utf-8")
    _interrupt_at(monkeypatch, 100)
    code, _, stderr = _call(["run", "planar_2r", "--t-final", "2", "--out", str(tmp_path)])
    assert code == 130, stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "notes.txt",
        "results.csv",
        "summary.json",
    ]
    assert _summary(tmp_path)["partial"] is True
    assert f"partial results were written in {tmp_path}/" in stderr


def test_each_run_gets_its_own_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Two runs without --out write two folders, print them, and `latest` is the second."""
    monkeypatch.chdir(tmp_path)
    folders = []
    for _ in range(2):
        code, stdout, stderr = _call(["run", "planar_2r", "--t-final", "0.2", "--quiet"])
        assert code == 0, stderr
        line = next(x for x in stdout.splitlines() if x.startswith("Wrote "))
        folders.append(Path(line.rsplit(" in ", 1)[1].rstrip("/")))
    assert folders[0] != folders[1]
    assert folders[0].parent == folders[1].parent == Path("pinadapt-runs") / "planar_2r"
    for folder in folders:
        assert (folder / "summary.json").exists()
    latest = Path("pinadapt-runs") / "planar_2r" / "latest"
    assert latest.resolve() == folders[1].resolve()
    assert run_folder(latest.parent) == latest  # `view pinadapt-runs/planar_2r` works
    assert run_folder(folders[0]) == folders[0]


# --------------------------------------------------------------------------- payload
def test_default_payload_is_printed_and_its_time_rounded(tmp_path: Path) -> None:
    """The default payload sits at the end of the chain; link, mass, time are printed, 1.2 s."""
    argv = ["run", "planar_2r", "--t-final", "3", "--payload-mass", "0.5", "--out", str(tmp_path)]
    code, stdout, stderr = _call([*argv, "--quiet", "--dt", "0.01"])
    assert code == 0, stderr
    assert "Payload: 0.5 kg at 'tip'" in stdout
    assert "from t = 1.2 s" in stdout
    summary = _summary(tmp_path)
    assert summary["payload"]["link"] == "tip"
    assert summary["payload"]["time"] == 1.2
    assert summary["payload_time"] == 1.2
    assert "rms_whole_run" not in summary  # rms_before is before the payload here


# --------------------------------------------------------------------------- fail early
def test_missing_meshcat_fails_before_simulating(
    tmp_path: Path, no_simulation: list[object], monkeypatch: pytest.MonkeyPatch
) -> None:
    """--html without meshcat exits 1 with the install hint, before any simulation."""

    def missing() -> None:
        raise MissingDependencyError("meshcat", "viz", "visualisation")

    monkeypatch.setattr(visualization, "import_meshcat", missing)
    html = tmp_path / "run.html"
    code, _, stderr = _call(["run", "planar_2r", "--out", str(tmp_path), "--html", str(html)])
    assert code == 1
    assert "pinadapt[viz]" in stderr
    assert no_simulation == []


def test_unresolved_mesh_fails_before_simulating(
    tmp_path: Path, no_simulation: list[object]
) -> None:
    """A mesh that does not resolve is reported before simulating when --html is asked for."""
    pytest.importorskip("meshcat")
    text = PLANAR_2R.read_text(encoding="utf-8").replace(
        "<visual>",
        '<visual><geometry><mesh filename="package://nowhere/missing.stl"/></geometry></visual>'
        "<visual>",
        1,
    )
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(text, encoding="utf-8")
    html = tmp_path / "run.html"
    code, _, stderr = _call(["run", str(urdf), "--out", str(tmp_path / "o"), "--html", str(html)])
    assert code == 1, stderr
    assert "missing.stl" in stderr or "geometry" in stderr
    assert no_simulation == []


def test_tuning_flags_reach_the_experiment(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """--initial-scale, --bandwidth, --damping-rate and --adaptation-rate set the experiment."""
    seen: dict[str, Any] = {}

    def record(robot: Any, **kwargs: Any) -> Any:
        seen.update(kwargs)
        raise KeyboardInterrupt  # stop here

    monkeypatch.setattr(pinadapt.simulation.experiment, "arm_experiment", record)
    flags = ["--initial-scale", "0.5", "--bandwidth", "3", "--damping-rate", "7"]
    code, _, _ = _call(
        ["run", "planar_2r", *flags, "--adaptation-rate", "2", "--out", str(tmp_path)]
    )
    assert code == 130
    assert seen["prior"] == PriorOptions(initial_scale=0.5)
    assert seen["gains"] == GainOptions(bandwidth=3.0, damping_rate=7.0, adaptation_rate=2.0)


def test_lock_joint_and_package_dir(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`info --lock-joint joint2=0.5 --package-dir DIR` loads a 1-DOF arm; bad values exit 1."""
    assert (
        main(["info", str(PLANAR_2R), "--lock-joint", "joint2=0.5", "--package-dir", str(tmp_path)])
        == 0
    )
    assert "nv = 1" in capsys.readouterr().out
    assert main(["info", "planar_2r", "--lock-joint", "joint2"]) == 0
    assert "nv = 1" in capsys.readouterr().out
    assert main(["info", "planar_2r", "--lock-joint", "joint2=half"]) == 1
    assert "--lock-joint" in capsys.readouterr().err
    assert main(["info", "planar_2r", "--package-dir", str(tmp_path / "none")]) == 1
    assert "not a folder" in capsys.readouterr().err
    assert main(["info", "planar_2r", "--lock-joint", "joint3"]) == 1
    assert "did you mean 'joint2'?" in capsys.readouterr().err


# --------------------------------------------------------------------------- manners
def test_info_into_head_exits_0_quietly() -> None:
    """`pinadapt info panda | head -1`: exit 0 and nothing on stderr (broken pipe)."""
    process = subprocess.Popen(
        [sys.executable, "-m", "pinadapt", "info", "panda"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env={**os.environ, "PYTHONUNBUFFERED": ""},
    )
    assert process.stdout is not None
    assert process.stderr is not None
    first = process.stdout.readline()
    process.stdout.close()  # as `head -1` does after one line
    stderr = process.stderr.read()
    assert process.wait(timeout=600) == 0, stderr  # a hang guard
    assert first.startswith(b"panda:")
    assert stderr == b""


def test_unknown_names_suggest_the_closest(no_simulation: list[object]) -> None:
    """A misspelt robot name suggests the closest one, in the error and on the console."""
    error = UnknownRobotError("pandaa", ["panda", "ur5"])
    assert error.suggestion == "panda"
    assert "did you mean 'panda'?" in str(error)
    code, _, stderr = _call(["run", "pandaa"])
    assert code == 1
    assert "did you mean 'panda'?" in stderr


def test_a_floating_joint_is_called_floating(tmp_path: Path) -> None:
    """A URDF whose root joint is floating is refused with the word 'floating'."""
    text = PLANAR_2R.read_text(encoding="utf-8")
    root = text.index("<link", text.index("<robot"))
    floating = (
        '<link name="world_body"/><joint name="float" type="floating">'
        '<parent link="world_body"/><child link="base"/></joint>'
    )
    urdf = tmp_path / "floating.urdf"
    urdf.write_text(text[:root] + floating + text[root:], encoding="utf-8")
    code, _, stderr = _call(["info", str(urdf)])
    assert code == 1
    assert "'float' is floating" in stderr
    assert "freeflyer" not in stderr


def test_divergence_says_where_partial_results_are(tmp_path: Path) -> None:
    """A diverged run's message says that partial results were written, and where."""
    code, _, stderr = _call(["replay", "--dt", "0.1", "--out", str(tmp_path), "--quiet"])
    assert code == 1
    assert f"partial results were written in {tmp_path}/" in stderr


# --------------------------------------------------------------------------- statistics
def test_window_statistics_match_the_csv(tmp_path: Path) -> None:
    """--window gives RMS and max |e| over the logged rows of each window (default last second)."""
    argv = ["replay", "--no-payload", "--t-final", "3", "--out", str(tmp_path), "--quiet"]
    code, stdout, stderr = _call([*argv, "--window", "0.5", "1", "--window", "1", "2.5"])
    assert code == 0, stderr
    summary = _summary(tmp_path)
    columns = read_result_csv(tmp_path / "results.csv")
    e = np.column_stack([columns["e1"], columns["e2"]])
    assert [(w["start"], w["end"]) for w in summary["windows"]] == [(0.5, 1.0), (1.0, 2.5)]
    for window in summary["windows"]:
        inside = (columns["t"] >= window["start"] - 1e-9) & (columns["t"] <= window["end"] + 1e-9)
        np.testing.assert_allclose(window["rms"], np.sqrt(np.mean(e[inside] ** 2, axis=0)))
        np.testing.assert_allclose(window["max_abs"], np.max(np.abs(e[inside]), axis=0))
        assert window["samples"] == int(inside.sum())
    assert "RMS tracking error over [0.5, 1] s:" in stdout
    np.testing.assert_allclose(summary["rms_whole_run"], summary["rms_before"])
    code, _, _ = _call(
        ["replay", "--no-payload", "--t-final", "3", "--out", str(tmp_path), "--quiet"]
    )
    assert [(w["start"], w["end"]) for w in _summary(tmp_path)["windows"]] == [(2.0, 3.0)]


def test_a_backward_window_fails_before_simulating(no_simulation: list[object]) -> None:
    """--window 2 1 exits 1 before any simulation."""
    code, _, stderr = _call(["run", "planar_2r", "--window", "2", "1"])
    assert code == 1
    assert "START < END" in stderr
    assert no_simulation == []


# --------------------------------------------------------------------------- final estimate
def _estimate_block(stdout: str) -> list[str]:
    """The lines of the final estimate: its heading and the indented rows below it."""
    lines = stdout.splitlines()
    start = next(i for i, x in enumerate(lines) if x.startswith("Final parameter estimate:"))
    block = [lines[start]]
    for line in lines[start + 1 :]:
        if not line.startswith("  "):
            break
        block.append(line)
    return block


def test_few_final_estimates_are_printed_by_name(tmp_path: Path) -> None:
    """Up to ten parameters: one aligned row each, name, estimate and true value."""
    argv = ["run", "planar_2r", "--t-final", "0.5", "--dt", "0.005", "--out", str(tmp_path)]
    code, stdout, stderr = _call(argv)
    assert code == 0, stderr
    summary = _summary(tmp_path)
    heading, header, *rows = _estimate_block(stdout)
    assert heading == "Final parameter estimate:"
    assert header.split() == ["parameter", "estimate", "θ̂", "true", "θ"]
    assert len(rows) == len(summary["parameter_names"]) == 6
    for row, name, value, truth in zip(
        rows, summary["parameter_names"], summary["theta_hat_final"],
        summary["theta_true_final"], strict=True,
    ):  # fmt: skip
        assert row.startswith(f"  {name} ")
        assert row.split()[-2:] == [f"{value:.6g}", f"{truth:.6g}"]
    assert len({len(row) for row in rows}) == 1  # right-aligned columns


def test_many_final_estimates_point_to_summary_json(tmp_path: Path) -> None:
    """Beyond ten parameters: where all are (summary.json) and the six that moved most, named."""
    argv = ["run", "planar_2r", "--t-final", "0.5", "--dt", "0.005", "--out", str(tmp_path)]
    code, stdout, stderr = _call([*argv, "--adapt", "standard"])
    assert code == 0, stderr
    summary = _summary(tmp_path)
    heading, header, *rows = _estimate_block(stdout)
    assert heading.startswith("Final parameter estimate:          20 values, by name in summary")
    assert header.split()[0] == "parameter"
    assert len(rows) == 6
    final = dict(zip(summary["parameter_names"], summary["theta_hat_final"], strict=True))
    for row in rows:
        name = next(n for n in final if row.startswith(f"  {n} "))
        assert row.split()[-1] == f"{final[name]:.6g}"


def test_the_lesson_replay_keeps_its_one_line_estimate(tmp_path: Path) -> None:
    """The lesson's unnamed θ1..θ5 stay on one line, as the README quotes it."""
    code, stdout, stderr = _call(["replay", "--t-final", "0.5", "--out", str(tmp_path)])
    assert code == 0, stderr
    assert _estimate_block(stdout) == [
        next(x for x in stdout.splitlines() if x.startswith("Final parameter estimate:"))
    ]
    assert "Final parameter estimate:          [" in stdout

"""The ``pinadapt`` command line: replay, run, info, configs, errors and exit codes."""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import pinadapt.lesson.experiment
import pinadapt.model.robot
import pinadapt.simulation.experiment
from pinadapt import EXAMPLES, UnknownRobotError, lesson
from pinadapt.cli.main import LOG_RATE, main
from pinadapt.cli.output import read_result_csv

pytestmark = pytest.mark.slow  # runs the command line end to end, most in subprocesses

REFERENCE = Path(__file__).parent / "data" / "lesson_reference.csv"
LESSON_COLUMNS = [
    "t", "q1", "q2", "qd1", "qd2", "e1", "e2", "qdot1", "qdot2",
    "thetaHat1", "thetaHat2", "thetaHat3", "thetaHat4", "thetaHat5",
    "thetaTrue1", "thetaTrue2", "thetaTrue3", "thetaTrue4", "thetaTrue5",
    "tau1", "tau2",
]  # fmt: skip
OUTPUTS = ["parameters.png", "results.csv", "summary.json", "tracking.png"]
RUN_OUTPUTS = sorted([*OUTPUTS, "excitation.png"])  # run also measures the excitation


def _call(argv: list[str]) -> tuple[int, str, str]:
    """Run ``main(argv)``, returning the exit code, stdout and stderr."""
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(argv)
    return code, stdout.getvalue(), stderr.getvalue()


def _summary(folder: Path) -> dict[str, Any]:
    return json.loads((folder / "summary.json").read_text(encoding="utf-8"))


def _table(folder: Path) -> tuple[list[str], np.ndarray]:
    columns = read_result_csv(folder / "results.csv")
    return list(columns), np.column_stack(list(columns.values()))


def _logged_rows(steps: int, dt: float) -> int:
    """Rows of a ``run`` CSV: every k-th step at about LOG_RATE, plus the last."""
    k = max(1, round(1.0 / (LOG_RATE * dt)))
    return steps // k + 1 + (1 if steps % k else 0)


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


def _assert_one_line_error(stderr: str, *fragments: str) -> None:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith("pinadapt: error: ")
    assert "Traceback" not in stderr
    for fragment in fragments:
        assert fragment in lines[0]


@pytest.fixture(scope="module")
def replay(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, int, str, str]:
    """``pinadapt replay --out DIR --quiet``: the folder, exit code, stdout and stderr."""
    folder = tmp_path_factory.mktemp("replay") / "out"
    code, stdout, stderr = _call(["replay", "--out", str(folder), "--quiet"])
    return folder, code, stdout, stderr


@pytest.fixture
def no_simulation(monkeypatch: pytest.MonkeyPatch) -> list[object]:
    """Record (and refuse) any simulation the command would start."""
    calls: list[object] = []

    def refuse(*args: object, **kwargs: object) -> None:
        calls.append(args)
        raise AssertionError("simulated although it should have stopped before")

    monkeypatch.setattr(pinadapt.simulation.experiment, "simulate", refuse)
    return calls


# --------------------------------------------------------------------------- replay
def test_replay_writes_the_lesson_outputs(replay: tuple[Path, int, str, str]) -> None:
    """`replay` writes results.csv (the lesson's 21 columns), both plots and summary.json."""
    folder, code, stdout, stderr = replay
    assert code == 0, stderr
    assert stderr == ""
    assert sorted(p.name for p in folder.iterdir()) == OUTPUTS
    header = (folder / "results.csv").read_text(encoding="utf-8").splitlines()[0]
    assert header.split(",") == LESSON_COLUMNS
    for image in ("tracking.png", "parameters.png"):
        assert (folder / image).read_bytes()[:4] == b"\x89PNG"
    assert "RMS tracking error before payload: [0.07659287 0.10478526]" in stdout
    assert "RMS tracking error after payload:  [0.09032047 0.03652955]" in stdout


def test_replay_csv_matches_the_reference(replay: tuple[Path, int, str, str]) -> None:
    """The replay's CSV equals the lesson's reference rows within 1e-9 (matched by t)."""
    folder = replay[0]
    _names, rows = _table(folder)
    reference = np.loadtxt(REFERENCE, delimiter=",", skiprows=1)
    assert rows.shape == (8001, 21)
    index = np.searchsorted(rows[:, 0], reference[:, 0])
    np.testing.assert_allclose(rows[index, 0], reference[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(rows[index], reference, rtol=0, atol=1e-9)


def test_replay_summary_agrees_with_its_csv(replay: tuple[Path, int, str, str]) -> None:
    """summary.json's RMS errors, final θ̂ and θ agree with the CSV it sits next to."""
    folder = replay[0]
    summary = _summary(folder)
    columns = read_result_csv(folder / "results.csv")
    e = np.column_stack([columns["e1"], columns["e2"]])
    before = columns["t"] < 3.0
    np.testing.assert_allclose(
        summary["rms_before"], np.sqrt(np.mean(e[before] ** 2, axis=0)), rtol=1e-12
    )
    np.testing.assert_allclose(
        summary["rms_after"], np.sqrt(np.mean(e[~before] ** 2, axis=0)), rtol=1e-12
    )
    last = {name: column[-1] for name, column in columns.items()}
    assert summary["theta_hat_final"] == [last[f"thetaHat{j}"] for j in range(1, 6)]
    assert summary["theta_true_final"] == [last[f"thetaTrue{j}"] for j in range(1, 6)]
    assert summary["final_error_norm"] == pytest.approx(np.hypot(last["e1"], last["e2"]))
    assert summary["peak_tau"] == pytest.approx(
        [np.max(np.abs(columns["tau1"])), np.max(np.abs(columns["tau2"]))]
    )
    assert summary["experiment"] == "lesson"
    assert summary["robot"] == "planar_2r"
    assert summary["payload_time"] == 3.0
    assert summary["steps"] == 8000
    assert summary["t_final"] == pytest.approx(8.0)
    assert summary["dt"] == 1e-3
    assert summary["partial"] is False
    assert summary["reason"] is None
    assert summary["parameter_names"] == list(lesson.PARAMETER_NAMES)


def test_replay_physical(tmp_path: Path) -> None:
    """`replay --physical` reports the physical payload's Δθ and θ in lesson coordinates."""
    code, _, stderr = _call(["replay", "--physical", "--out", str(tmp_path), "--quiet"])
    assert code == 0, stderr
    summary = _summary(tmp_path)
    np.testing.assert_allclose(
        summary["delta_theta_lesson"], [2.35682, 1.17720, 1.12500, 7.69889, 7.35750], atol=1e-5
    )
    for key in ("theta_true_initial_lesson", "theta_true_final_lesson", "theta_hat_final_lesson"):
        assert len(summary[key]) == 5
    np.testing.assert_allclose(
        summary["theta_true_initial_lesson"], lesson.THETA_NOMINAL, atol=1e-9
    )
    np.testing.assert_allclose(
        np.subtract(summary["theta_true_final_lesson"], summary["theta_true_initial_lesson"]),
        summary["delta_theta_lesson"],
        atol=1e-12,
    )
    T = pinadapt.lesson.experiment.physical_lesson_experiment().lesson_map
    np.testing.assert_allclose(
        summary["theta_hat_final_lesson"], T @ np.array(summary["theta_hat_final"]), atol=1e-12
    )
    assert summary["payload"] == {"mass": 0.5, "link": "tip", "com": [0.0, 0.0, 0.0], "time": 3.0}
    names, rows = _table(tmp_path)
    assert names[:9] == LESSON_COLUMNS[:9]
    assert "thetaHat6" in names
    assert "V" not in names
    assert rows.shape[0] == 8001
    assert sorted(p.name for p in tmp_path.iterdir()) == OUTPUTS


def test_replay_without_payload(tmp_path: Path) -> None:
    """`replay --no-payload` keeps θ constant: no 'after' RMS, no payload time."""
    code, stdout, stderr = _call(["replay", "--no-payload", "--out", str(tmp_path), "--quiet"])
    assert code == 0, stderr
    summary = _summary(tmp_path)
    assert summary["rms_after"] is None
    assert summary["payload_time"] is None
    assert "payload" not in summary
    assert summary["lyapunov_max_rise"] <= 1e-9
    columns = read_result_csv(tmp_path / "results.csv")
    for j in range(1, 6):
        assert np.all(columns[f"thetaTrue{j}"] == lesson.THETA_NOMINAL[j - 1])
    assert "RMS tracking error (whole run):" in stdout


def test_replay_interrupted_writes_partial_results(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Ctrl-C during a replay exits 130 with the partial CSV and summary written, no plots."""
    _interrupt_at(monkeypatch, 1000)
    code, _, stderr = _call(["replay", "--out", str(tmp_path), "--quiet"])
    assert code == 130
    assert "interrupted" in stderr
    assert "partial results were written" in stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.csv", "summary.json"]
    summary = _summary(tmp_path)
    assert summary["partial"] is True
    assert summary["reason"] == "interrupted"
    assert "interrupted" in summary["error"]
    _, rows = _table(tmp_path)
    assert rows.shape == (1001, 21)
    assert rows[-1, 0] == pytest.approx(1.0)


def test_replay_divergence(tmp_path: Path) -> None:
    """A replay with a far too large step exits 1 with one line, keeping the partial log."""
    code, _, stderr = _call(["replay", "--dt", "0.1", "--out", str(tmp_path), "--quiet"])
    assert code == 1
    _assert_one_line_error(stderr, "diverged")
    summary = _summary(tmp_path)
    assert summary["partial"] is True
    assert summary["reason"] == "diverged"
    _, rows = _table(tmp_path)
    assert rows.shape[0] >= 1
    assert np.all(np.isfinite(rows))


# --------------------------------------------------------------------------- run
def test_run_planar_2r_with_payload(tmp_path: Path) -> None:
    """`run planar_2r` with a payload writes all outputs; the summary records the payload."""
    code, stdout, stderr = _call(
        ["run", "planar_2r", "--t-final", "1", "--payload-mass", "0.2", "--out", str(tmp_path),
         "--quiet"]
    )  # fmt: skip
    assert code == 0, stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == RUN_OUTPUTS
    summary = _summary(tmp_path)
    assert summary["payload"]["mass"] == 0.2
    assert summary["payload"]["time"] == pytest.approx(0.4)
    assert summary["payload_time"] == pytest.approx(0.4)
    assert len(summary["base_parameter_names"]) == 6
    assert summary["t_final"] == pytest.approx(1.0)
    assert summary["steps"] == 1000
    names, rows = _table(tmp_path)
    assert names[-1] == "V"
    assert rows.shape == (_logged_rows(1000, 1e-3), len(names))
    assert rows[-1, 0] == pytest.approx(1.0)
    assert summary["rms_after"] is not None
    assert "RMS tracking error after payload" in stdout


def test_excite_writes_a_trajectory_that_run_runs(tmp_path: Path) -> None:
    """`excite` designs a TOML trajectory; `run --trajectory` runs it and reports excitation."""
    path = tmp_path / "traj.toml"
    code, stdout, stderr = _call(["excite", "planar_2r", "--out", str(path)])
    assert code == 0, stderr
    assert path.is_file()
    assert "condition number" in stdout
    assert "unexcited parameters" in stdout
    out = tmp_path / "run"
    code, _, stderr = _call(
        ["run", "planar_2r", "--trajectory", str(path), "--t-final", "1", "--out", str(out),
         "--quiet", "--prior", "true"]
    )  # fmt: skip
    assert code == 0, stderr
    entry = _summary(out)["excitation"]
    assert set(entry) >= {"condition_number", "min_eigenvalue", "window_s", "unexcited"}
    assert entry["window_s"] == pytest.approx(0.2)
    assert (out / "excitation.png").stat().st_size > 0


def test_excite_check_warns_about_unexcited_parameters(tmp_path: Path) -> None:
    """`excite --check sines` reports and warns on one line, naming what is unexcited."""
    code, stdout, stderr = _call(["excite", "planar_2r", "--check", "sines"])
    assert code == 0, stderr
    assert "directions (weakest first)" in stdout
    warning = [line for line in stderr.splitlines() if "warning" in line]
    assert len(warning) == 1
    assert "unexcited" in warning[0]
    assert "link" in warning[0]


def test_excite_of_a_designed_motion_advises_what_helps(tmp_path: Path) -> None:
    """A designed trajectory's warning advises faster or richer motion, not 'pinadapt excite'."""
    from pinadapt.excitation.cache import SHIPPED

    [design] = SHIPPED.glob("ur5-*.toml")
    code, _, stderr = _call(["excite", "ur5", "--check", str(design)])
    assert code == 0, stderr
    [warning] = [line for line in stderr.splitlines() if "warning" in line]
    assert "design an exciting motion" not in warning
    assert "--velocity-scale" in warning
    assert "--harmonics" in warning


@pytest.mark.parametrize(
    "argv",
    [["excite", "planar_2r", "--check", "sine"], ["run", "planar_2r", "--trajectory", "sine"]],
)
def test_a_trajectory_near_sines_is_suggested(argv: list[str], tmp_path: Path) -> None:
    """'sine' is no file: the error suggests 'sines', the built-in sum of sines."""
    code, _, stderr = _call([*argv, "--out", str(tmp_path / "out")])
    assert code == 1
    assert stderr.strip().endswith("(did you mean 'sines'?)")


def test_excite_errors(tmp_path: Path) -> None:
    """Too few harmonics or a missing trajectory file: one error line, exit code 1."""
    code, _, stderr = _call(
        ["excite", "planar_2r", "--harmonics", "1", "--out", str(tmp_path / "t")]
    )
    assert code == 1
    assert "at least 2" in stderr
    code, _, stderr = _call(["excite", "planar_2r", "--check", str(tmp_path / "none.toml")])
    assert code == 1
    assert "cannot read" in stderr
    code, _, stderr = _call(["run", "planar_2r", "--prior", "oracle"])
    assert code == 2
    assert "perturbed" in stderr


def test_run_ur5(tmp_path: Path) -> None:
    """`run ur5` works on an example-robot-data arm."""
    code, _, stderr = _call(["run", "ur5", "--t-final", "0.5", "--out", str(tmp_path), "--quiet"])
    assert code == 0, stderr
    summary = _summary(tmp_path)
    assert summary["robot"] == "ur5"
    assert summary["payload_time"] is None
    names, rows = _table(tmp_path)
    assert "q6" in names
    assert "q7" not in names
    assert rows.shape[0] == _logged_rows(500, 1e-3)
    assert np.all(np.isfinite(rows[:, names.index("V")]))


def test_run_with_config(tmp_path: Path) -> None:
    """Settings come from a TOML --config; flags given on the command line win over it."""
    out = tmp_path / "from-config"
    config = tmp_path / "run.toml"
    config.write_text(
        f"t_final = 0.3\ndt = 0.002\npayload_mass = 0.1\npayload_time = 0.1\nseed = 1\n"
        f'log_every = 5\nout = "{out.as_posix()}"\namplitude = 0.2\n',
        encoding="utf-8",
    )
    code, _, stderr = _call(["run", "planar_2r", "--config", str(config), "--quiet"])
    assert code == 0, stderr
    summary = _summary(out)
    assert summary["t_final"] == pytest.approx(0.3)
    assert summary["dt"] == 0.002
    assert summary["payload"]["mass"] == 0.1
    assert summary["payload"]["time"] == 0.1
    assert _table(out)[1].shape[0] == 31  # 150 steps, every 5th logged

    flags = tmp_path / "from-flags"
    code, _, stderr = _call(
        ["run", "planar_2r", "--config", str(config), "--t-final", "0.2", "--payload-mass",
         "0.3", "--out", str(flags), "--quiet"]
    )  # fmt: skip
    assert code == 0, stderr
    summary = _summary(flags)
    assert summary["t_final"] == pytest.approx(0.2)
    assert summary["dt"] == 0.002
    assert summary["payload"]["mass"] == 0.3
    assert _table(flags)[1].shape[0] == 21


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("bogus = 1\n", "unknown key 'bogus'"),
        ('t_final = "long"\n', "'t_final' must be a number"),
        ("harmonics = 2.5\n", "'harmonics' must be a whole number"),
        ("payload_mass = true\n", "'payload_mass'"),
        ("payload_com = [0.0, 1.0]\n", "payload_com"),
        ("t_final = \n", "invalid TOML"),
    ],
)
def test_run_config_errors(
    tmp_path: Path, no_simulation: list[object], text: str, fragment: str
) -> None:
    """A config with an unknown key, a wrong type or bad syntax exits 1 with one line."""
    config = tmp_path / "bad.toml"
    config.write_text(text, encoding="utf-8")
    code, _, stderr = _call(
        ["run", "planar_2r", "--config", str(config), "--out", str(tmp_path / "o"), "--quiet"]
    )
    assert code == 1
    _assert_one_line_error(stderr, str(config), fragment)
    assert no_simulation == []


def test_run_missing_config(tmp_path: Path) -> None:
    """A --config file that does not exist exits 1."""
    code, _, stderr = _call(["run", "planar_2r", "--config", str(tmp_path / "none.toml")])
    assert code == 1
    _assert_one_line_error(stderr, "none.toml")


# --------------------------------------------------------------------------- info
def test_info_panda(capsys: pytest.CaptureFixture[str]) -> None:
    """`info panda` lists its joints, links and 43 base parameters."""
    assert main(["info", "panda"]) == 0
    stdout = capsys.readouterr().out
    assert "panda: nq = 7, nv = 7" in stdout
    assert "base parameters: 43 of 70 standard" in stdout
    numbered = [int(m.group(1)) for m in re.finditer(r"^ +(\d+)\. \S", stdout, re.MULTILINE)]
    assert numbered == list(range(1, 44))
    assert "panda_joint7" in stdout
    assert "panda_hand" in stdout
    assert "joint armature [kg·m²], damping [N·m·s/rad], friction loss [N·m]:" in stdout
    assert re.search(r"^  panda_joint7 +0 +0\.003 +0$", stdout, re.MULTILINE)  # the URDF's


def test_info_list(capsys: pytest.CaptureFixture[str]) -> None:
    """`info --list` (or `info` alone) names every example robot."""
    for argv in (["info", "--list"], ["info"]):
        assert main(argv) == 0
        stdout = capsys.readouterr().out
        for name in EXAMPLES:
            assert name in stdout


# --------------------------------------------------------------------------- errors
def test_unknown_robot(tmp_path: Path, no_simulation: list[object]) -> None:
    """An unknown robot exits 1 with one line listing the known names, no traceback."""
    for argv in (["run", "nosuch", "--out", str(tmp_path)], ["info", "nosuch"]):
        code, stdout, stderr = _call(argv)
        assert code == 1
        _assert_one_line_error(stderr, "nosuch", *sorted(EXAMPLES))
        assert "Traceback" not in stdout


def test_missing_urdf(tmp_path: Path, no_simulation: list[object]) -> None:
    """A URDF path that does not exist exits 1 with one line."""
    missing = tmp_path / "arm.urdf"
    code, _, stderr = _call(["run", str(missing), "--out", str(tmp_path / "o")])
    assert code == 1
    _assert_one_line_error(stderr, "arm.urdf")


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "planar_2r", "--dt", "-1"],
        ["run", "planar_2r", "--t-final", "0"],
        ["run", "planar_2r", "--t-final", "nan"],
        ["run", "planar_2r", "--payload-mass", "1", "--payload-link", "nolink"],
        ["replay", "--dt", "0"],
    ],
)
def test_invalid_values_exit_1(tmp_path: Path, argv: list[str]) -> None:
    """Invalid numbers or names exit 1 with one line on stderr."""
    code, _, stderr = _call([*argv, "--out", str(tmp_path), "--quiet"])
    assert code == 1
    _assert_one_line_error(stderr)


@pytest.mark.parametrize(
    "argv",
    [
        ["replay", "--bogus"],
        ["run"],
        ["run", "planar_2r", "--t-final", "soon"],
        ["info", "panda", "extra"],
        ["launch"],
    ],
)
def test_usage_errors_exit_2(argv: list[str], no_simulation: list[object]) -> None:
    """Bad flags, missing arguments and unknown commands exit 2 with a usage message."""
    code, _, stderr = _call(argv)
    assert code == 2
    assert "error:" in stderr
    assert "Traceback" not in stderr


def test_no_command_exits_2() -> None:
    """`pinadapt` with no command prints its help on stderr and exits 2."""
    code, stdout, stderr = _call([])
    assert code == 2
    assert stdout == ""
    assert "usage: pinadapt" in stderr
    assert "replay" in stderr


@pytest.mark.parametrize("command", ["replay", "run"])
def test_unwritable_out_fails_before_simulating(
    tmp_path: Path, no_simulation: list[object], command: str
) -> None:
    """An --out under a regular file exits 1 before any simulation."""
    blocker = tmp_path / "file"
    blocker.write_text("", encoding="utf-8")
    argv = [command, *(["planar_2r"] if command == "run" else []), "--out", str(blocker / "x")]
    code, _, stderr = _call([*argv, "--quiet"])
    assert code == 1
    _assert_one_line_error(stderr, "cannot write")
    assert no_simulation == []


def test_debug_shows_the_exception() -> None:
    """With --debug, errors propagate (for a traceback) instead of one line."""
    with pytest.raises(UnknownRobotError):
        main(["--debug", "info", "nosuch"])


@pytest.mark.parametrize("command", [[], ["replay"], ["run"], ["info"], ["view"]])
def test_help_exits_0(command: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    """--help prints usage on stdout; main lets argparse's SystemExit(0) through."""
    with pytest.raises(SystemExit) as info:
        main([*command, "--help"])
    assert info.value.code == 0
    stdout = capsys.readouterr().out
    assert stdout.startswith("usage: pinadapt")


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    """--version prints the package version and exits 0."""
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert pinadapt.__version__ in capsys.readouterr().out


def test_python_m_pinadapt_help() -> None:
    """`python -m pinadapt --help` exits 0."""
    completed = subprocess.run(
        [sys.executable, "-m", "pinadapt", "--help"],
        capture_output=True,
        text=True,
        timeout=600,  # a hang guard, not a speed budget
        check=False,
    )
    assert completed.returncode == 0, completed.stderr
    assert "usage: pinadapt" in completed.stdout


# --------------------------------------------------------------------------- review fixes
def test_partial_summary_is_complete(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """An interrupted `run` writes a summary naming the robot and its base parameters."""
    _interrupt_at(monkeypatch, 100)
    code, _, _ = _call(["run", "planar_2r", "--t-final", "2", "--out", str(tmp_path), "--quiet"])
    assert code == 130
    summary = _summary(tmp_path)
    assert summary["robot"] == "planar_2r"
    assert summary["partial"] is True
    assert len(summary["base_parameter_names"]) == 6


def test_replay_physical_without_payload_says_so(tmp_path: Path) -> None:
    """`replay --physical --no-payload` describes runs without a payload."""
    code, stdout, _ = _call(["replay", "--physical", "--no-payload", "--out", str(tmp_path)])
    assert code == 0
    assert "no payload" in stdout
    assert "0.5 kg" not in stdout


def test_replay_ending_before_the_payload(tmp_path: Path) -> None:
    """A replay shorter than the payload time reports the after-payload RMS as not reached."""
    code, stdout, _ = _call(["replay", "--t-final", "1", "--out", str(tmp_path), "--quiet"])
    assert code == 0
    assert "not reached" in stdout
    assert _summary(tmp_path)["rms_after"] is None


def test_payload_options_need_a_mass(tmp_path: Path, no_simulation: list[object]) -> None:
    """--payload-link without --payload-mass is an error, not silently ignored."""
    code, _, stderr = _call(
        ["run", "panda", "--payload-link", "panda_hand", "--out", str(tmp_path)]
    )
    assert code == 1
    _assert_one_line_error(stderr, "--payload-link", "--payload-mass")
    assert no_simulation == []


def test_config_sets_quiet(tmp_path: Path) -> None:
    """A TOML config can set the boolean flags (quiet) too."""
    config = tmp_path / "run.toml"
    config.write_text("quiet = true\nt_final = 0.2\n", encoding="utf-8")
    code, stdout, _ = _call(["run", "planar_2r", "--config", str(config), "--out", str(tmp_path)])
    assert code == 0
    assert "wall time" not in stdout


def test_warnings_are_one_line(tmp_path: Path) -> None:
    """A URDF warning reaches stderr as one 'pinadapt: warning:' line, without source lines."""
    text = (Path(pinadapt.model.robot.robots_dir()) / "planar_2r.urdf").read_text(encoding="utf-8")
    text = text.replace('ixx="0.001"', 'ixx="5.0"', 1)
    path = tmp_path / "odd.urdf"
    path.write_text(text, encoding="utf-8")
    code, _, stderr = _call(["info", str(path)])
    assert code == 0
    warning_lines = [line for line in stderr.splitlines() if "warning" in line]
    assert warning_lines
    assert all(line.startswith("pinadapt: warning: ") for line in warning_lines)
    assert len(stderr.strip().splitlines()) == len(warning_lines)


def test_debug_after_the_command_is_accepted() -> None:
    """`pinadapt run ROBOT --debug` parses (and shows the exception)."""
    with pytest.raises(UnknownRobotError):
        main(["run", "no_such_robot", "--debug"])


def test_html_target_that_is_a_directory(tmp_path: Path, no_simulation: list[object]) -> None:
    """--html naming a directory fails before simulating, naming the path."""
    code, _, stderr = _call(["replay", "--out", str(tmp_path), "--html", str(tmp_path)])
    assert code == 1
    _assert_one_line_error(stderr, "is a directory")
    assert no_simulation == []


def test_view_needs_no_working_directory(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A run of a URDF given by a relative path records its absolute path for `view`."""
    source = Path(pinadapt.model.robot.robots_dir()) / "planar_2r.urdf"
    (tmp_path / "arm.urdf").write_text(source.read_text(encoding="utf-8"), encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    code, _, _ = _call(["run", "arm.urdf", "--t-final", "0.1", "--out", "out", "--quiet"])
    assert code == 0
    assert Path(_summary(tmp_path / "out")["robot"]).is_absolute()


def test_run_reports_the_payload_in_physical_units(tmp_path: Path) -> None:
    """`--law bregman --adapt payload`: payload estimate and truth in kg and m, all physical."""
    code, _, stderr = _call(
        ["run", "planar_2r", "--t-final", "0.3", "--payload-mass", "0.2", "--payload-link",
         "tip", "--payload-com", "0.05", "0.02", "0", "--payload-time", "0", "--law", "bregman",
         "--adapt", "payload", "--out", str(tmp_path), "--quiet"]
    )  # fmt: skip
    assert code == 0, stderr
    summary = _summary(tmp_path)
    assert summary["physically_consistent_fraction"] == 1.0
    assert set(summary["payload_estimate"]) == {"mass", "com", "inertia"}
    assert summary["payload_true"]["mass"] == pytest.approx(0.2)
    assert summary["payload_true"]["com"] == pytest.approx([0.05, 0.02, 0.0])
    assert 0.1 < summary["payload_estimate"]["mass"] < 0.3


def test_consistency_is_reported_where_bodies_adapt(tmp_path: Path) -> None:
    """`--adapt standard` reports the consistent fraction (any law); base parameters do not."""
    code, _, stderr = _call(
        ["run", "planar_2r", "--t-final", "0.2", "--adapt", "standard", "--out",
         str(tmp_path / "standard"), "--quiet"]
    )  # fmt: skip
    assert code == 0, stderr
    assert 0.0 <= _summary(tmp_path / "standard")["physically_consistent_fraction"] <= 1.0
    assert "payload_estimate" not in _summary(tmp_path / "standard")
    code, _, stderr = _call(
        ["run", "planar_2r", "--t-final", "0.2", "--out", str(tmp_path / "base"), "--quiet"]
    )  # fmt: skip
    assert code == 0, stderr
    assert "physically_consistent_fraction" not in _summary(tmp_path / "base")
    code, _, stderr = _call(
        ["run", "planar_2r", "--t-final", "0.2", "--law", "bregman", "--out",
         str(tmp_path / "refused"), "--quiet"]
    )  # fmt: skip
    assert code == 1
    assert "bregman needs --adapt standard or payload" in stderr


def test_the_commands_load_on_first_use() -> None:
    """COMMANDS lists the commands in --help's order and imports a command's module on lookup."""
    from pinadapt.cli.main import COMMANDS

    assert list(COMMANDS)[:3] == ["replay", "run", "compare"]
    assert COMMANDS["run"].__name__ == "pinadapt.cli.run"
    assert "nosuchcommand" not in COMMANDS

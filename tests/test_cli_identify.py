"""`pinadapt identify`: the per-joint report, the files, one-line errors with nothing written."""

from __future__ import annotations

import contextlib
import io
import sys
from pathlib import Path

import pytest

from _identification import log_of, write_csv
from pinadapt import Robot, read_identified
from pinadapt.cli.main import main


def _call(argv: list[str]) -> tuple[int, str, str]:
    """Run ``main(argv)``, returning the exit code, stdout and stderr."""
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(argv)
    return code, stdout.getvalue(), stderr.getvalue()


@pytest.fixture(scope="module")
def logs(planar_2r: Robot, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A fitting and a held-out log of the 2R arm with friction and noise, as CSV files."""
    folder = tmp_path_factory.mktemp("logs")
    options = {"viscous": 0.4, "coulomb": 0.2, "torque_noise": 0.02, "jitter": 0.3}
    fit = log_of(planar_2r, 6.0, seed=1, **options)
    held = log_of(planar_2r, 4.0, start=6.0, seed=2, **options)
    return write_csv(folder / "fit.csv", fit), write_csv(folder / "held.csv", held)


def test_identify_reports_and_writes(
    logs: tuple[Path, Path], planar_2r: Robot, tmp_path: Path
) -> None:
    """The report has the per-joint errors of both logs; identified.toml and the URDF exist."""
    fit, held = logs
    out = tmp_path / "out"
    (out).mkdir()
    (out / "online.png").write_bytes(b"stale")  # an earlier identification's file
    code, stdout, stderr = _call(
        [
            "identify",
            "planar_2r",
            str(fit),
            "--validate",
            str(held),
            "--friction",
            "both",
            "--physical",
            "--out",
            str(out),
            "--no-plots",
        ]
    )
    assert code == 0, stderr
    assert "Torque error after the 5 Hz filter, fitted logs:" in stdout
    assert f"Torque error after the 5 Hz filter, validation log {held}:" in stdout
    assert stdout.count("  joint2 ") == 2
    assert "Physically consistent: yes (least squares alone: " in stdout
    assert f"Wrote identified.toml, identified.urdf in {out}/" in stdout
    assert not (out / "online.png").exists()
    prior = read_identified(out / "identified.toml", planar_2r)
    assert prior.viscous == pytest.approx([0.4, 0.4], rel=0.05)
    assert Robot.from_urdf(out / "identified.urdf").nv == 2


@pytest.mark.slow  # draws the four figures and runs the online estimator: about 10 s
def test_identify_with_plots_and_online(logs: tuple[Path, Path], tmp_path: Path) -> None:
    """With --online composite, the plots and online.png are written and the result printed."""
    fit, held = logs
    out = tmp_path / "out"
    code, stdout, stderr = _call(
        [
            "identify",
            "planar_2r",
            str(fit),
            "--validate",
            str(held),
            "--friction",
            "viscous",
            "--online",
            "composite",
            "--out",
            str(out),
        ]
    )
    assert code == 0, stderr
    assert "Online composite estimate: largest error along an excited direction" in stdout
    for name in ("identified.toml", "torques.png", "residuals.png", "parameters.png", "online.png"):
        assert (out / name).stat().st_size > 0
    assert not (out / "identified.urdf").exists()


def _bad(tmp_path: Path, header: str, rows: list[str]) -> Path:
    path = tmp_path / "bad.csv"
    path.write_text(header + "\n" + "\n".join(rows) + "\n", encoding="utf-8")
    return path


def _assert_refused(argv: list[str], out: Path, code: int, message: str) -> None:
    """Exit ``code``, one stderr line containing ``message``, the earlier files untouched."""
    out.mkdir(exist_ok=True)
    (out / "identified.toml").write_text("earlier\n", encoding="utf-8")
    result, _, stderr = _call([*argv, "--out", str(out)])
    assert result == code
    assert stderr.count("\n") == 1, stderr
    assert message in stderr
    assert (out / "identified.toml").read_text(encoding="utf-8") == "earlier\n"
    assert sorted(p.name for p in out.iterdir()) == ["identified.toml"]


def test_a_missing_column(tmp_path: Path) -> None:
    """A missing torque column: exit 1, the column and its closest name."""
    path = _bad(tmp_path, "t,q1,q2,tau1,tau_2", [f"{k / 100},0,0,0,0" for k in range(300)])
    _assert_refused(
        ["identify", "planar_2r", str(path)],
        tmp_path / "out",
        1,
        f"pinadapt: error: log '{path}': has no torques for joint 'joint2': expected a column "
        "'tau2' or 'joint2.tau' (did you mean 'tau_2'?)",
    )


def test_time_going_backwards(tmp_path: Path) -> None:
    """Time going backwards: exit 1, the row."""
    rows = [f"{k / 100},0,0,0,0" for k in range(300)]
    rows[10] = "0.05,0,0,0,0"
    path = _bad(tmp_path, "t,q1,q2,tau1,tau2", rows)
    _assert_refused(
        ["identify", "planar_2r", str(path)],
        tmp_path / "out",
        1,
        "time goes backwards at row 11 (t = 0.05 s after 0.09 s)",
    )


def test_a_log_too_short_for_the_filter(tmp_path: Path) -> None:
    """A log shorter than the filter needs: exit 1, what it needs."""
    path = _bad(tmp_path, "t,q1,q2,tau1,tau2", [f"{k / 100},0,0,0,0" for k in range(50)])
    _assert_refused(
        ["identify", "planar_2r", str(path)],
        tmp_path / "out",
        1,
        "too short for the filter: its longest segment lasts 0.49 s; a 5 Hz cut-off needs "
        "segments of at least 1.2 s",
    )


def test_a_joint_count_mismatch(tmp_path: Path) -> None:
    """Columns of three joints for a 2-joint arm: exit 1."""
    rows = [f"{k / 100},0,0,0,0,0,0" for k in range(300)]
    path = _bad(tmp_path, "t,q1,q2,q3,tau1,tau2,tau3", rows)
    _assert_refused(
        ["identify", "planar_2r", str(path)],
        tmp_path / "out",
        1,
        "has positions of 3 joints (q1..q3); 'planar_2r' has 2 joints (joint1, joint2)",
    )


def test_a_missing_validation_log(logs: tuple[Path, Path], tmp_path: Path) -> None:
    """A validation log that does not exist: exit 1 before anything is computed or written."""
    _assert_refused(
        ["identify", "planar_2r", str(logs[0]), "--validate", str(tmp_path / "none.csv")],
        tmp_path / "out",
        1,
        "none.csv': no such file",
    )


def test_a_bad_column_map(logs: tuple[Path, Path], tmp_path: Path) -> None:
    """A column map with an unknown key: exit 1, the key and its closest."""
    columns = tmp_path / "map.toml"
    columns.write_text('tua = "x"\n', encoding="utf-8")
    _assert_refused(
        ["identify", "planar_2r", str(logs[0]), "--columns", str(columns)],
        tmp_path / "out",
        1,
        "unknown key 'tua' (did you mean 'tau'?)",
    )


def test_a_bad_option_is_a_usage_error(logs: tuple[Path, Path], tmp_path: Path) -> None:
    """An unknown friction model is a usage error: exit 2."""
    _assert_refused(
        ["identify", "planar_2r", str(logs[0]), "--friction", "stribeck"],
        tmp_path / "out",
        2,
        "argument --friction: invalid choice: 'stribeck'",
    )


def test_physical_without_cvxpy(
    logs: tuple[Path, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """--physical without cvxpy names the extra to install."""
    monkeypatch.setitem(sys.modules, "cvxpy", None)
    _assert_refused(
        ["identify", "planar_2r", str(logs[0]), "--physical"],
        tmp_path / "out",
        1,
        "install it with pip install 'pinadapt[identify]'",
    )

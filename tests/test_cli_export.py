"""``pinadapt export``: the run's controller written as C, from the same flags."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import pytest

from pinadapt.cli.main import main

pytest.importorskip("casadi")


def _export(*argv: str) -> tuple[int, str, str]:
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(["export", *argv])
    return code, stdout.getvalue(), stderr.getvalue()


def test_export_writes_the_three_files(tmp_path: Path) -> None:
    """`pinadapt export planar_2r --out DIR` writes the header, the source and the example."""
    out = tmp_path / "c"
    code, stdout, stderr = _export(
        "planar_2r", "--trajectory", "sines", "--velocity-filter", "30", "--out", str(out)
    )
    assert code == 0, stderr
    assert sorted(p.name for p in out.iterdir()) == [
        "example_main.c", "pinadapt_controller.c", "pinadapt_controller.h",
    ]  # fmt: skip
    assert "Wrote pinadapt_controller.h" in stdout
    header = (out / "pinadapt_controller.h").read_text(encoding="utf-8")
    assert "#define PINADAPT_RATE_HZ 1000.0" in header  # the default rate
    assert "#define PINADAPT_FILTERED 1" in header
    assert "/* velocity_filter = 30.0 */" in header


def test_export_takes_the_law_and_rate(tmp_path: Path) -> None:
    """--law composite --control-rate 500: the composite controller at 500 Hz."""
    out = tmp_path / "c"
    code, _, stderr = _export(
        "planar_2r", "--trajectory", "sines", "--law", "composite", "--control-rate", "500",
        "--out", str(out),
    )  # fmt: skip
    assert code == 0, stderr
    header = (out / "pinadapt_controller.h").read_text(encoding="utf-8")
    assert "#define PINADAPT_RATE_HZ 500.0" in header
    assert "/* law = composite */" in header


def test_export_refuses_bad_flags(tmp_path: Path) -> None:
    """An unknown law is a usage error (exit 2), as for run."""
    code, _, stderr = _export("planar_2r", "--law", "nope", "--out", str(tmp_path))
    assert code == 2
    assert "invalid choice" in stderr

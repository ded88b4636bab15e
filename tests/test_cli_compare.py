"""`pinadapt compare`: where it writes (one folder per comparison, `latest`, or --out)."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import pytest

from pinadapt.cli.folders import COMPARE_FILES
from pinadapt.cli.main import main

QUICK = ["planar_2r", "--laws", "gradient,none", "--t-final", "0.2", "--dt", "0.01"]


def _call(argv: list[str]) -> tuple[int, str, str]:
    """Run ``main(argv)``, returning the exit code, stdout and stderr."""
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(argv)
    return code, stdout.getvalue(), stderr.getvalue()


def test_each_comparison_gets_its_own_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Two comparisons write two folders, say where first, and `latest` is the second."""
    monkeypatch.chdir(tmp_path)
    folders = []
    for _ in range(2):
        code, stdout, stderr = _call(["compare", *QUICK])
        assert code == 0, stderr
        lines = stdout.splitlines()
        assert lines[0].startswith("Writing to ")
        folder = Path(lines[0].removeprefix("Writing to ").rstrip("/"))
        assert lines[-1] == f"Wrote comparison.csv, comparison.json, comparison.png in {folder}/"
        folders.append(folder)
    assert folders[0] != folders[1]
    parent = Path("pinadapt-runs") / "compare-planar_2r"
    assert folders[0].parent == folders[1].parent == parent
    for folder in folders:
        assert sorted(p.name for p in folder.iterdir()) == sorted(COMPARE_FILES)
    assert (parent / "latest").resolve() == folders[1].resolve()
    rows = json.loads((folders[0] / "comparison.json").read_text(encoding="utf-8"))["rows"]
    assert [row["label"] for row in rows] == ["gradient", "none"]


def test_table_header_lines_up_with_its_columns(tmp_path: Path) -> None:
    """Each header of the table ends where its column's values end (|θ̂-θ| included)."""
    import unicodedata

    code, stdout, stderr = _call(["compare", *QUICK, "--out", str(tmp_path), "--quiet"])
    assert code == 0, stderr
    lines = ["".join(c for c in x if not unicodedata.combining(c)) for x in stdout.splitlines()]
    header = next(x for x in lines if x.startswith("law "))
    row = next(x for x in lines if x.startswith("gradient "))
    assert len(header) == len(row)
    # a header ends before two spaces or the line's end (one space sits inside "RMS before")
    ends = [i + 1 for i, c in enumerate(header) if c != " " and header[i + 1 : i + 3] in ("", "  ")]
    assert len(ends) == 8
    for end in ends[1:]:  # the law's label is left-aligned
        assert row[end - 1] != " ", (header, row)


def test_out_writes_into_the_folder_and_replaces_only_a_comparison(tmp_path: Path) -> None:
    """--out DIR writes there: an earlier comparison's files go, the user's own stay."""
    (tmp_path / "comparison.json").write_text("an earlier comparison", encoding="utf-8")
    (tmp_path / "notes.txt").write_text("the user's own file", encoding="utf-8")
    code, stdout, stderr = _call(["compare", *QUICK, "--laws", "gradient", "--out", str(tmp_path)])
    assert code == 0, stderr
    assert f"Writing to {tmp_path}/" in stdout.splitlines()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([*COMPARE_FILES, "notes.txt"])
    rows = json.loads((tmp_path / "comparison.json").read_text(encoding="utf-8"))["rows"]
    assert [row["label"] for row in rows] == ["gradient"]


def test_help_says_where_it_writes(capsys: pytest.CaptureFixture[str]) -> None:
    """`compare --help` names the per-run folders and the `latest` link."""
    with pytest.raises(SystemExit) as info:
        main(["compare", "--help"])
    assert info.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "pinadapt-runs/compare-<robot>/<date-time>" in text
    assert "pinadapt-runs/compare-<robot>/latest" in text


def test_comparison_log_axes_start_where_the_curves_are(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """comparison.png's log axes start near the curves, not at e(0) = 0's floor (1e-12)."""
    import numpy as np

    from pinadapt.plots import style

    saved: list[object] = []
    real = style.save
    monkeypatch.setattr(
        style, "save", lambda figure, path: saved.append(figure) or real(figure, path)
    )
    argv = ["compare", "planar_2r", "--laws", "gradient,none", "--t-final", "1", "--dt", "0.005"]
    code, _, stderr = _call([*argv, "--out", str(tmp_path), "--quiet"])
    assert code == 0, stderr
    error_axes, parameter_axes = saved[0].axes  # type: ignore[attr-defined]
    for axes in (error_axes, parameter_axes):
        values = np.concatenate([line.get_ydata() for line in axes.get_lines()[:2]])
        positive = values[np.isfinite(values) & (values > 0)]
        bottom = axes.get_ylim()[0]
        assert 1e-3 * float(np.median(positive)) <= bottom <= float(np.percentile(positive, 5))

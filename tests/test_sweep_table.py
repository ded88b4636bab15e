"""The sweep table: whole rows appended, half rows dropped, typed columns, both table kinds."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from pinadapt import OutputError
from pinadapt.scenario import FIGURES
from pinadapt.sweeps.table import SweepFile, as_table, cells, header, typed_columns

SWEPT = ("payload_mass", "harmonics", "robot")


def _row(key: str, mass: float, status: str = "ok") -> dict[str, str]:
    settings = {"robot": "planar_2r", "payload_mass": mass, "harmonics": 3}
    figures = dict.fromkeys(FIGURES, 0.1 * mass) | {"rms_after": math.nan}
    return cells(
        key, settings, status, 'a, "quoted" note' if status != "ok" else "", figures, SWEPT
    )


def test_rows_survive_a_reopen_and_floats_round_trip(tmp_path: Path) -> None:
    """Appended rows read back identical, with floats exact and NaN as an empty cell."""
    store = SweepFile(tmp_path, header(SWEPT))
    rows = [_row("a", 1 / 3), _row("b", 0.1, "error")]
    for row in rows:
        store.append(row)
    again = SweepFile(tmp_path, header(SWEPT))
    assert again.rows == {"a": rows[0], "b": rows[1]}
    assert again.finished() == {"a", "b"}
    columns = typed_columns(list(again.rows.values()), header(SWEPT))
    assert columns["payload_mass"][0] == 1 / 3
    assert math.isnan(columns["rms_after"][0])
    assert columns["harmonics"].dtype == np.int64
    assert columns["message"][1] == 'a, "quoted" note'


def test_a_whole_number_setting_some_rows_leave_out_reads_as_nan() -> None:
    """A variant that does not set a whole-number setting leaves an empty cell: NaN."""
    swept = ("encoder_counts",)
    given = cells("a", {"robot": "planar_2r", "encoder_counts": 4096}, "ok", "", {}, swept)
    left_out = cells("b", {"robot": "planar_2r"}, "ok", "", {}, swept)
    column = typed_columns([given, left_out], header(swept))["encoder_counts"]
    assert column[0] == 4096
    assert math.isnan(column[1])
    assert typed_columns([given], header(swept))["encoder_counts"].dtype == np.int64


def test_a_half_written_last_row_is_dropped(tmp_path: Path) -> None:
    """A last line without newline (a crash mid-write) is cut off when reopened."""
    store = SweepFile(tmp_path, header(SWEPT))
    store.append(_row("a", 0.5))
    with (tmp_path / "sweep.csv").open("a", encoding="utf-8") as file:
        file.write("b,ok,,0.2,3")
    again = SweepFile(tmp_path, header(SWEPT))
    assert set(again.rows) == {"a"}
    assert (tmp_path / "sweep.csv").read_bytes().endswith(b"\n")


def test_interrupted_rows_are_not_finished(tmp_path: Path) -> None:
    """An interrupted row is redone on a rerun; a later row of the same id wins."""
    store = SweepFile(tmp_path, header(SWEPT))
    store.append(_row("a", 0.5, "interrupted"))
    assert store.finished() == set()
    store.append(_row("a", 0.5))
    assert SweepFile(tmp_path, header(SWEPT)).finished() == {"a"}


def test_another_sweeps_file_is_refused(tmp_path: Path) -> None:
    """A sweep.csv with other columns is an error telling to use another folder."""
    SweepFile(tmp_path, header(SWEPT))
    with pytest.raises(OutputError, match="another sweep"):
        SweepFile(tmp_path, header(("dt",)))


def test_table_is_a_dataframe_or_a_structured_array(monkeypatch: pytest.MonkeyPatch) -> None:
    """With pandas a DataFrame; without, a structured array with the same columns."""
    columns = typed_columns([_row("a", 0.5), _row("b", 1.0)], header(SWEPT))
    if importlib.util.find_spec("pandas") is not None:
        frame = as_table(columns)
        assert list(frame.columns) == header(SWEPT)
        assert frame["payload_mass"].tolist() == [0.5, 1.0]
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas now raises ImportError
    array = as_table(columns)
    assert isinstance(array, np.ndarray)
    assert array.dtype.names == tuple(header(SWEPT))
    assert array["payload_mass"].tolist() == [0.5, 1.0]
    assert array["id"].tolist() == ["a", "b"]

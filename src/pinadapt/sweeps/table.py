"""The table of a sweep: ``sweep.csv`` appended a whole row at a time, read back typed.

Columns: ``id``, ``status``, ``message``, the swept settings, the scenario figures of
:data:`LEADING` and ``settings`` (the scenario's settings as JSON, enough to rerun it with
``pinadapt run``), then the other figures of :data:`pinadapt.scenario.FIGURES`. Unknown
figures are empty cells.

Each row is one ``write`` on a file opened with ``O_APPEND``, then ``fsync``; a last line cut
short by a crash (no newline) is dropped when the sweep is opened again, so the file never
holds a half row that counts.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._files import atomic_open
from ..exceptions import OutputError
from ..scenario import FIGURES, KEYS, NUMBER

#: Statuses of scenarios that a rerun skips (``interrupted`` ones run again).
FINISHED: tuple[str, ...] = ("ok", "diverged", "error")

#: The figures before ``settings``; the others follow it, so that a figure added to
#: :data:`~pinadapt.scenario.FIGURES` moves no column a reader finds by position.
LEADING: tuple[str, ...] = (
    "rms_before",
    "rms_after",
    "final_error",
    "peak_tau",
    "parameter_error",
    "consistency",
    "t_end",
    "wall_time_s",
)


def header(swept: Sequence[str]) -> list[str]:
    """The columns of a sweep over ``swept``."""
    trailing = [name for name in FIGURES if name not in LEADING]
    return ["id", "status", "message", *swept, *LEADING, "settings", *trailing]


def cells(
    scenario: str,
    settings: Mapping[str, Any],
    status: str,
    message: str,
    figures: Mapping[str, float],
    swept: Sequence[str],
) -> dict[str, str]:
    """One row as CSV text cells (floats in their shortest round-trip form)."""
    row = {"id": scenario, "status": status, "message": message}
    for key in swept:
        row[key] = _format(settings.get(key))
    for name in FIGURES:
        row[name] = _format(figures.get(name))
    row["settings"] = json.dumps(dict(settings), sort_keys=True)
    return row


class SweepFile:
    """``DIR/sweep.csv``: the rows so far, and appending one.

    Raises:
        OutputError: The file cannot be read or written, or has other columns (another sweep).
    """

    def __init__(self, folder: Path, columns: list[str]) -> None:
        self.path = folder / "sweep.csv"
        self.columns = columns
        self.rows: dict[str, dict[str, str]] = {}
        try:
            if self.path.exists() and self.path.stat().st_size:
                self._load()
            else:
                with atomic_open(self.path) as file:
                    csv.writer(file, lineterminator="\n").writerow(columns)
        except OSError as error:
            raise OutputError(self.path, error.strerror or str(error)) from None

    def _load(self) -> None:
        data = self.path.read_bytes()
        if not data.endswith(b"\n"):  # a row cut short by a crash: drop it
            cut = data.rfind(b"\n") + 1
            with self.path.open("r+b") as file:
                file.truncate(cut)
            data = data[:cut]
        reader = csv.reader(io.StringIO(data.decode("utf-8"), newline=""))
        found = next(reader, None)
        if found != self.columns:
            raise OutputError(
                self.path,
                f"it belongs to another sweep (columns {found}, this sweep's are "
                f"{self.columns}): give another --out",
            )
        for values in reader:
            if len(values) == len(self.columns):
                row = dict(zip(self.columns, values, strict=True))
                self.rows[row["id"]] = row  # a later row of an id wins

    def finished(self) -> set[str]:
        """Ids whose row is final (:data:`FINISHED`)."""
        return {key for key, row in self.rows.items() if row["status"] in FINISHED}

    def append(self, row: Mapping[str, str]) -> None:
        """Append one row atomically (one write, then fsync)."""
        buffer = io.StringIO()
        csv.writer(buffer, lineterminator="\n").writerow([row[c] for c in self.columns])
        data = buffer.getvalue().encode("utf-8")
        try:
            fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
            try:
                written = os.write(fd, data)
                if written != len(data):  # a full disk; never leave the part
                    os.ftruncate(fd, os.fstat(fd).st_size - written)
                    raise OSError(28, "no space left on device")
                os.fsync(fd)
            finally:
                os.close(fd)
        except OSError as error:
            raise OutputError(self.path, error.strerror or str(error)) from None
        self.rows[row["id"]] = dict(row)


def typed_columns(rows: Sequence[Mapping[str, str]], columns: Sequence[str]) -> dict[str, Any]:
    """Columns of ``rows`` as NumPy arrays: figures and number settings as floats."""
    out: dict[str, Any] = {}
    for name in columns:
        texts = [row[name] for row in rows]
        key = KEYS.get(name)
        if name in FIGURES or (key is not None and key.kind == NUMBER):
            out[name] = np.array([float(t) if t else math.nan for t in texts], dtype=float)
        elif key is not None and key.kind is int and all(texts):
            out[name] = np.array([int(t) for t in texts], dtype=np.int64)
        elif key is not None and key.kind is int:  # not set by every variant: NaN where not
            out[name] = np.array([float(t) if t else math.nan for t in texts], dtype=float)
        elif key is not None and key.kind is bool:
            out[name] = np.array([t == "true" for t in texts], dtype=bool)
        else:
            out[name] = np.array(texts, dtype=str) if texts else np.zeros(0, dtype="U1")
    return out


def as_table(columns: Mapping[str, Any]) -> Any:
    """A pandas DataFrame of ``columns`` if pandas is installed, else a structured array."""
    try:
        import pandas as pd
    except ImportError:
        size = len(next(iter(columns.values()))) if columns else 0
        dtype = [(name, values.dtype) for name, values in columns.items()]
        table = np.zeros(size, dtype=dtype)
        for name, values in columns.items():
            table[name] = values
        return table
    return pd.DataFrame({name: values for name, values in columns.items()})


def write_parquet(path: Path, columns: Mapping[str, Any]) -> bool:
    """Write ``columns`` as Parquet if pyarrow is installed; whether it was written."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return False
    buffer = io.BytesIO()
    pq.write_table(pa.table({name: list(values) for name, values in columns.items()}), buffer)
    with atomic_open(path, "wb") as file:
        file.write(buffer.getvalue())
    return True


def _format(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) or math.isinf(value) else ""
    if isinstance(value, (list, tuple, dict)):
        return json.dumps(value)
    return str(value)

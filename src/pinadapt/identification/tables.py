"""Reading a log's table: text with a header line (comma, tab, whitespace; ``.gz``) or ``.npz``."""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np

from .._validation import FloatArray
from ..exceptions import LogError


def read_table(file: Path) -> tuple[list[str], FloatArray]:
    """Column names and the ``rows x columns`` values of a text file or an ``.npz`` archive.

    Raises:
        LogError: The file is missing or unreadable, has no header, a field that is not a
            number, a row of the wrong length or a column named twice.
    """
    if not file.is_file():
        raise LogError(file, "is a directory, not a file" if file.exists() else "no such file")
    if file.suffix.lower() == ".npz":
        return _read_npz(file)
    try:
        if file.suffix.lower() == ".gz":
            with gzip.open(file, "rt", encoding="utf-8") as handle:
                text = handle.read()
        else:
            text = file.read_text(encoding="utf-8")
    except (OSError, EOFError) as error:
        reason = getattr(error, "strerror", None) or error
        raise LogError(file, f"cannot read it ({reason})") from None
    except UnicodeDecodeError:
        raise LogError(file, "is not UTF-8 text (give a .csv, .tsv, .txt, .gz or .npz)") from None
    return _parse_text(file, text)


def _parse_text(file: Path, text: str) -> tuple[list[str], FloatArray]:
    lines = [line for line in text.splitlines() if line.strip() and line.lstrip()[:1] != "#"]
    if not lines:
        raise LogError(file, "is empty")
    header = lines[0]
    delimiter = "," if "," in header else "\t" if "\t" in header else None
    names = [name.strip() for name in header.split(delimiter)]
    if all(_is_number(name) for name in names):
        raise LogError(file, "has no header: its first line must name the columns (t, q1, ...)")
    for name in names:
        if names.count(name) > 1:
            raise LogError(file, f"column '{name}' appears more than once in the header")
    body = lines[1:]
    try:
        data = np.loadtxt(body, delimiter=delimiter, ndmin=2, dtype=float)
    except ValueError:
        raise LogError(file, _bad_row(body, names, delimiter)) from None
    if data.size == 0:
        data = np.zeros((0, len(names)))
    if data.shape[1] != len(names):
        raise LogError(file, _bad_row(body, names, delimiter))
    return names, data


def _bad_row(body: list[str], names: list[str], delimiter: str | None) -> str:
    for row, line in enumerate(body, start=1):
        fields = line.split(delimiter)
        if len(fields) != len(names):
            return f"row {row} has {len(fields)} fields; the header names {len(names)} columns"
        for name, value in zip(names, fields, strict=True):
            if not _is_number(value):
                return f"row {row}, column '{name}': '{value.strip()}' is not a number"
    return "its rows cannot be read as numbers"


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _read_npz(file: Path) -> tuple[list[str], FloatArray]:
    try:
        with np.load(file, allow_pickle=False) as archive:
            arrays = {key: np.asarray(archive[key]) for key in archive.files}
    except (OSError, ValueError, EOFError) as error:
        raise LogError(file, f"is not a readable .npz archive ({error})") from None
    names: list[str] = []
    columns: list[FloatArray] = []
    for key, array in arrays.items():
        if array.ndim == 1:
            names.append(key)
            columns.append(array)
        elif array.ndim == 2:
            names.extend(f"{key}{i + 1}" for i in range(array.shape[1]))
            columns.extend(array.T)
        else:
            raise LogError(file, f"array '{key}' has {array.ndim} dimensions; 1 or 2 expected")
    lengths = {name: column.shape[0] for name, column in zip(names, columns, strict=True)}
    if len(set(lengths.values())) > 1:
        detail = ", ".join(f"'{k}' {v}" for k, v in lengths.items())
        raise LogError(file, f"its arrays have different numbers of rows ({detail})")
    try:
        data = np.column_stack(columns).astype(float) if columns else np.zeros((0, 0))
    except (TypeError, ValueError):
        raise LogError(file, "holds arrays that are not numbers") from None
    return names, data

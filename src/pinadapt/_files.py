"""Files: atomic writes (a temporary sibling, fsync, then a rename), TOML, CSV and JSON.

Every file is written to a temporary file in the same folder and then renamed over the
target, so an interrupted or failed run never leaves a truncated file that looks complete.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np

from .exceptions import ConfigError, OutputError

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]


def read_toml(path: str | Path) -> dict[str, Any]:
    """The table of the TOML file ``path``.

    Raises:
        ConfigError: The file cannot be read, or is not UTF-8 TOML (the parser's words).
    """
    try:
        return tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as error:
        raise ConfigError(str(path), f"cannot read it ({error.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
        raise ConfigError(str(path), f"invalid TOML ({error})") from None


@contextlib.contextmanager
def atomic_open(path: str | Path, mode: str = "w") -> Iterator[IO[Any]]:
    """Open a temporary sibling of ``path`` for writing; rename it over ``path`` on success."""
    target = Path(path)
    try:
        fd, temporary = tempfile.mkstemp(
            dir=target.parent, prefix=f".{target.name}.", suffix=".tmp"
        )
    except OSError as error:
        raise OutputError(target, error.strerror or str(error)) from None
    try:
        if "b" in mode:
            opened = os.fdopen(fd, mode)
        else:
            opened = os.fdopen(fd, mode, encoding="utf-8", newline="")
        with opened as file:
            yield file
            file.flush()
            os.fsync(file.fileno())
        os.chmod(temporary, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual mode
        os.replace(temporary, target)
    except BaseException as error:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        if isinstance(error, OSError):
            raise OutputError(target, error.strerror or str(error)) from None
        raise


# --------------------------------------------------------------------------- helpers
def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: Rows formatted at a time when writing a CSV.
_CSV_CHUNK = 10_000


def prepare_directory(path: str | Path) -> Path:
    """Create ``path`` if needed and check that files can be written in it (before a run).

    Raises:
        OutputError: It cannot be created or written.
    """
    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as error:
        raise OutputError(folder, error.strerror or str(error)) from None
    return folder


def write_csv(path: str | Path, names: Sequence[str], rows: Any) -> Path:
    """Write a table with a header line; numbers round-trip exactly (17 significant digits).

    Rows are formatted in chunks, so memory stays small for long logs.
    """
    with atomic_open(path) as file:
        file.write(",".join(names) + "\n")
        for start in range(0, rows.shape[0], _CSV_CHUNK):
            chunk = rows[start : start + _CSV_CHUNK].tolist()
            # repr of a float is its shortest round-trip form, like the lesson's csv.writer.
            file.write("".join(",".join(map(repr, row)) + "\n" for row in chunk))
    return Path(path)


def write_json(path: str | Path, data: dict[str, Any]) -> Path:
    """Write ``data`` as indented JSON (NaN and inf become ``null``)."""
    text = json.dumps(_jsonable(data), indent=2, allow_nan=False)
    with atomic_open(path) as file:
        file.write(text + "\n")
    return Path(path)


def write_result_csv(path: str | Path, result: Any, *, lyapunov: bool = True) -> Path:
    """Write a run's named columns (a :class:`~pinadapt.SimulationResult`'s ``table``)."""
    names, rows = result.table(lyapunov=lyapunov)
    return write_csv(path, names, rows)


def read_result_csv(path: str | Path) -> dict[str, Any]:
    """Read a results CSV back as named columns.

    Raises:
        OutputError: The file is missing or not a results table.
    """
    file = Path(path)
    try:
        with file.open(encoding="utf-8") as handle:
            names = handle.readline().strip().split(",")
        data = np.loadtxt(file, delimiter=",", skiprows=1, ndmin=2)
    except (OSError, ValueError) as error:
        raise OutputError(file, f"not a readable results table ({error})") from None
    if data.shape[1] != len(names):
        raise OutputError(file, "header and rows disagree")
    return {name: data[:, i] for i, name in enumerate(names)}


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        number = float(value)
        return number if math.isfinite(number) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, Path):
        return str(value)
    return value

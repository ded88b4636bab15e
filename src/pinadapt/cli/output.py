"""Writing runs to disk: CSV, JSON and plots, each written atomically.

Every file is written to a temporary file in the same folder and then renamed over the
target, so an interrupted or failed run never leaves a truncated file that looks complete.
"""

from __future__ import annotations

import json
import math
import multiprocessing
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._files import atomic_open
from .._validation import FloatArray
from ..exceptions import OutputError
from .plots import PLOT_POINTS, PlotInfo, _thin, plot_parameters, plot_run, plot_tracking

__all__ = [
    "PLOT_POINTS",
    "PlotInfo",
    "PlotWorker",
    "_thin",
    "plot_parameters",
    "plot_tracking",
    "prepare_directory",
    "read_result_csv",
    "write_csv",
    "write_json",
    "write_result_csv",
]

if TYPE_CHECKING:  # not at run time: output must import without Pinocchio (see PlotWorker)
    from ..simulation.loop import SimulationResult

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


def write_csv(path: str | Path, names: Sequence[str], rows: FloatArray) -> Path:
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


def write_result_csv(path: str | Path, result: SimulationResult, *, lyapunov: bool = True) -> Path:
    """Write a run's named columns (see :meth:`SimulationResult.columns`)."""
    names, rows = result.table(lyapunov=lyapunov)
    return write_csv(path, names, rows)


def read_result_csv(path: str | Path) -> dict[str, FloatArray]:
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


class PlotWorker:
    """Draws the two plots of a run in a forked process.

    Importing matplotlib takes about as long as simulating the lesson, so a command starts
    the worker first: it imports matplotlib on the second core while the first simulates,
    then draws. Where ``fork`` is not available, or the worker fails, plots are drawn in this
    process instead. Use it as a context manager.
    """

    def __init__(self) -> None:
        self._pool: Any = None
        if "fork" in multiprocessing.get_all_start_methods():
            from concurrent.futures import ProcessPoolExecutor

            self._pool = ProcessPoolExecutor(
                max_workers=1,
                mp_context=multiprocessing.get_context("fork"),
                initializer=_worker_start,
            )
            self._pool.submit(int)  # start the worker (and its matplotlib import) now

    def plot(
        self,
        directory: Path,
        result: SimulationResult,
        name: str,
        info: PlotInfo | None = None,
    ) -> Callable[[], None]:
        """Start writing the plots of ``result`` in ``directory`` (see :mod:`.plots`).

        Returns a function that waits until all are written (and raises what went wrong),
        so the caller can write its other files meanwhile.
        """
        info = info or PlotInfo()
        if self._pool is not None:
            future = self._pool.submit(_plot_run, directory, result, name, info)

            def wait() -> None:
                from concurrent.futures.process import BrokenProcessPool

                try:
                    future.result()
                except BrokenProcessPool:  # the worker died: draw here instead
                    _plot_run(directory, result, name, info)

            return wait
        _plot_run(directory, result, name, info)
        return lambda: None

    def close(self) -> None:
        """Stop the worker."""
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None

    def __enter__(self) -> PlotWorker:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _worker_start() -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    import matplotlib.backends.backend_agg
    import matplotlib.figure  # noqa: F401


def _plot_run(directory: Path, result: SimulationResult, name: str, info: PlotInfo) -> None:
    plot_run(directory, result, name, info)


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

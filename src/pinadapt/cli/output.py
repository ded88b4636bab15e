"""Writing runs to disk: CSV, JSON and plots, each written atomically.

Every file is written to a temporary file in the same folder and then renamed over the
target, so an interrupted or failed run never leaves a truncated file that looks complete.
"""

from __future__ import annotations

import io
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

if TYPE_CHECKING:  # not at run time: output must import without Pinocchio (see PlotWorker)
    from ..simulation.loop import SimulationResult

#: Most points per curve in the plots: more than a PNG can show.
PLOT_POINTS = 2000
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


def plot_tracking(path: str | Path, result: SimulationResult, *, title: str | None = None) -> Path:
    """The lesson's tracking plot: q and q_d per joint over time, the payload time marked."""
    figure = _figure()
    axes = figure.add_subplot()
    index = _thin(result.t.size)
    t = result.t[index]
    for i in range(result.nv):
        (line,) = axes.plot(t, result.q[index, i], label=f"q{i + 1}")
        axes.plot(t, result.q_d[index, i], "--", color=line.get_color(), label=f"qd{i + 1}")
    measured = getattr(result, "q_measured", None)  # sampled runs with inexact sensors
    if measured is not None:
        for i in range(result.nv):
            label = "measured" if i == 0 else "_nolegend_"
            axes.plot(t, measured[index, i], ":", lw=0.8, color="0.3", label=label)
    _mark_events(axes, result, "payload change")
    axes.set_xlabel("time [s]")
    axes.set_ylabel("joint position [rad]")
    axes.set_title(title or "Joint tracking")
    axes.grid(True)
    axes.legend(ncol=2 if result.nv > 3 else 1, fontsize="small")
    return _save(figure, path)


def plot_parameters(
    path: str | Path, result: SimulationResult, *, title: str | None = None
) -> Path:
    """The lesson's parameter plot: each estimate over time (true values dotted when known)."""
    figure = _figure()
    axes = figure.add_subplot()
    index = _thin(result.t.size)
    t = result.t[index]
    p = result.theta_hat.shape[1]
    for j in range(p):
        label = f"thetaHat{j + 1}" if p <= 12 else None
        (line,) = axes.plot(t, result.theta_hat[index, j], label=label, linewidth=1.0)
        truth = result.theta_true[index, j]
        if np.all(np.isfinite(truth)):
            axes.plot(t, truth, ":", color=line.get_color(), linewidth=0.8)
    _mark_events(axes, result, None)
    axes.set_xlabel("time [s]")
    axes.set_ylabel("parameter estimate")
    axes.set_title(title or "Parameter estimates (dotted: true values)")
    axes.grid(True)
    if p <= 12:
        axes.legend(fontsize="small", ncol=2)
    return _save(figure, path)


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

    def plot(self, directory: Path, result: SimulationResult, name: str) -> Callable[[], None]:
        """Start writing ``tracking.png`` and ``parameters.png`` of ``result`` in ``directory``.

        Returns a function that waits until both are written (and raises what went wrong),
        so the caller can write its other files meanwhile.
        """
        if self._pool is not None:
            future = self._pool.submit(_plot_run, directory, result, name)

            def wait() -> None:
                from concurrent.futures.process import BrokenProcessPool

                try:
                    future.result()
                except BrokenProcessPool:  # the worker died: draw here instead
                    _plot_run(directory, result, name)

            return wait
        _plot_run(directory, result, name)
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


def _plot_run(directory: Path, result: SimulationResult, name: str) -> None:
    plot_tracking(directory / "tracking.png", result, title=f"Joint tracking ({name})")
    plot_parameters(directory / "parameters.png", result, title=f"Parameter estimates ({name})")


def _figure() -> Any:
    from matplotlib.figure import Figure  # lazy: matplotlib is slow to import

    figure = Figure(figsize=(8.0, 4.8), dpi=100)
    # Fixed margins: an automatic (tight) layout would cost a second draw of the figure.
    figure.subplots_adjust(left=0.09, right=0.98, bottom=0.11, top=0.93)
    return figure


def _save(figure: Any, path: str | Path) -> Path:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(figure)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", pil_kwargs={"compress_level": 1})  # fast, ~10% larger
    with atomic_open(path, "wb") as file:
        file.write(buffer.getvalue())
    return Path(path)


def _thin(size: int) -> np.ndarray:
    step = max(1, math.ceil(size / PLOT_POINTS))
    index = np.arange(0, size, step)
    if size and index[-1] != size - 1:
        index = np.append(index, size - 1)
    return index


def _mark_events(axes: Any, result: SimulationResult, label: str | None) -> None:
    for i, event in enumerate(result.event_times):
        axes.axvline(event, linestyle=":", color="k", label=label if i == 0 else None)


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

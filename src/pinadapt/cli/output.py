"""The command line's output: the plots of a run drawn in a worker process while it writes.

The files themselves (CSV, JSON) are written by :mod:`pinadapt._files`, atomically; the plots
are :mod:`pinadapt.plots`. The names are re-exported here for the commands.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .._files import (
    atomic_open,
    prepare_directory,
    read_result_csv,
    write_csv,
    write_json,
    write_result_csv,
)
from ..plots.run import PlotInfo, plot_parameters, plot_run, plot_tracking
from ..plots.style import PLOT_POINTS

__all__ = [
    "PLOT_POINTS",
    "PlotInfo",
    "PlotWorker",
    "atomic_open",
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

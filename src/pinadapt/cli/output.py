"""The command line's output: the plots of a run drawn in a worker process while it writes.

The files themselves (CSV, JSON) are written by :mod:`pinadapt._files`, atomically; the plots
are :mod:`pinadapt.plots`. The names are re-exported here for the commands.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import sys
from collections.abc import Callable, Iterator, Sequence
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
from .._interrupts import default_sigterm, sigterm_exits
from ..plots.run import PlotInfo, RunLog, plot_parameters, plot_tracking, run_plots
from ..plots.style import PLOT_POINTS

__all__ = [
    "PLOTTING_COMMANDS",
    "PLOT_POINTS",
    "PRELOAD",
    "PlotInfo",
    "PlotWorker",
    "atomic_open",
    "plot_parameters",
    "plot_tracking",
    "plot_worker",
    "plots_started",
    "prepare_directory",
    "read_result_csv",
    "write_csv",
    "write_json",
    "write_result_csv",
]

if TYPE_CHECKING:  # not at run time: output must import without Pinocchio (see PlotWorker)
    from ..simulation.loop import SimulationResult


class PlotWorker:
    """Draws the plots of a run in a forked process, each figure in a process of its own.

    Importing matplotlib takes longer than simulating the lesson, so a command starts the
    worker first (the command line before its own imports: :func:`plots_started`): it imports
    matplotlib on the second core while the first imports Pinocchio and simulates. It receives
    a :class:`~pinadapt.plots.run.RunLog`, which unpickles without those imports, and forks
    once per figure beyond the first, so the figures are drawn side by side. Where ``fork``
    is not available, where this process runs other threads (a fork copies the locks they
    hold, and the child can wait on one forever), or where the worker fails, plots are drawn
    in this process instead. Use it as a context manager.
    """

    def __init__(self, preload: Sequence[str] = ()) -> None:
        self._pool: Any = None
        if _can_fork():
            from concurrent.futures import ProcessPoolExecutor

            try:
                self._pool = ProcessPoolExecutor(
                    max_workers=1,
                    mp_context=multiprocessing.get_context("fork"),
                    initializer=_worker_start,
                    initargs=(tuple(preload),),
                )
                with default_sigterm():  # the fork must not run this process's handler
                    self._pool.submit(int)  # start the worker (and its matplotlib import) now
            except OSError:  # no process to be had (EAGAIN): draw in this process
                self.close()

    def plot(
        self,
        directory: Path,
        result: SimulationResult,
        name: str,
        info: PlotInfo | None = None,
        extra: Sequence[Callable[[], object]] = (),
    ) -> Callable[[], None]:
        """Start writing the plots of ``result`` in ``directory`` (see :mod:`.plots`).

        ``extra``: further drawings (picklable callables, e.g. a ``functools.partial`` of
        :func:`~pinadapt.excitation.plot.plot_excitation`), drawn beside the run's.

        Returns a function that waits until all are written (and raises what went wrong),
        so the caller can write its other files meanwhile.
        """
        from concurrent.futures.process import BrokenProcessPool

        info = info or PlotInfo()
        drawings = (*run_plots(directory, RunLog.of(result), name, info), *extra)
        if self._pool is not None:
            try:
                future = self._pool.submit(_side_by_side, drawings)
            except BrokenProcessPool:  # the worker did not start: draw here instead
                self.close()
            else:

                def wait() -> None:
                    try:
                        future.result()
                    except BrokenProcessPool:  # the worker died: draw here instead
                        _draw_all(drawings)

                return wait
        _draw_all(drawings)
        return lambda: None

    def close(self) -> None:
        """Stop the worker, also if it is busy (an interrupted command does not wait for it).

        A finished command has waited for its plots, so the worker is idle here. Python has no
        public way to stop a busy pool's worker before 3.14 (``terminate_workers``), so its
        processes are read from the pool; a worker left running would keep the interpreter's
        exit waiting for it (a second Ctrl-C hung there).
        """
        pool, self._pool = self._pool, None
        if pool is None:
            return
        for process in list((getattr(pool, "_processes", None) or {}).values()):
            if process.is_alive():
                process.terminate()  # first: a second Ctrl-C may cut this method short
        pool.shutdown(wait=False, cancel_futures=True)

    def __enter__(self) -> PlotWorker:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


#: The commands that draw a run's plots: the command line starts their worker first.
PLOTTING_COMMANDS = ("replay", "run")
#: What the worker of a command imports while it waits (``run`` also draws the excitation).
PRELOAD = {"run": ("pinadapt.excitation.plot",)}
_started: list[PlotWorker] = []
#: prctl's option that sends a process a signal when its parent ends (Linux).
_PR_SET_PDEATHSIG = 1


@contextlib.contextmanager
def plots_started(argv: Sequence[str]) -> Iterator[None]:
    """Start the plot worker now if ``argv`` names a command that plots; stop it at the end.

    The command line calls this before it imports the commands (Pinocchio among them), so the
    worker's matplotlib import runs beside them; :func:`plot_worker` then hands the command
    this worker.
    """
    command = next((word for word in argv if not word.startswith("-")), None)
    if command not in PLOTTING_COMMANDS or {"-h", "--help"} & set(argv):
        yield
        return
    worker = PlotWorker(preload=PRELOAD.get(command, ()))
    _started.append(worker)
    try:
        with sigterm_exits():  # SIGTERM ends the command through the exit below, worker and all
            yield
    finally:
        _started.remove(worker)
        worker.close()


def plot_worker() -> contextlib.AbstractContextManager[PlotWorker]:
    """The worker :func:`plots_started` started (left running), or a new one to use in ``with``."""
    if _started:
        return contextlib.nullcontext(_started[-1])
    return PlotWorker()


def _can_fork() -> bool:
    """Whether this process may fork: ``fork`` exists and no other Python thread runs."""
    import threading

    return "fork" in multiprocessing.get_all_start_methods() and threading.active_count() == 1


def _end_with_parent() -> None:
    """SIGTERM this process when its parent ends, even by SIGKILL (Linux; elsewhere nothing)."""
    if sys.platform.startswith("linux"):
        import ctypes
        import signal

        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


def _worker_start(preload: tuple[str, ...] = ()) -> None:
    import importlib
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    # SIGTERM ends the worker (the parent's handler, inherited by the fork, raises SystemExit,
    # which the pool's loop would catch and outlive): close() and the parent's end send it.
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _end_with_parent()
    import matplotlib.backends.backend_agg
    import matplotlib.figure  # noqa: F401

    for module in preload:  # what the drawings it will receive unpickle into
        importlib.import_module(module)


def _side_by_side(drawings: Sequence[Callable[[], object]]) -> None:
    """Call the first drawing here and each other one in a forked child; raise what failed."""
    first, *others = drawings
    children, here = [], [first]
    try:
        for draw in others:
            pid = _fork()
            if pid is None:  # no process to be had: draw it here
                here.append(draw)
                continue
            if pid == 0:  # the child draws one figure and exits without Python's clean-up
                code = 1
                try:
                    _end_with_parent()  # a stopped worker stops its drawings
                    draw()
                    code = 0
                finally:
                    os._exit(code)
            children.append((pid, draw))
        _draw_all(here)
    finally:
        failed = [draw for pid, draw in children if os.waitpid(pid, 0)[1] != 0]
    _draw_all(failed)  # here, to raise the error a child met


def _draw_all(drawings: Sequence[Callable[[], object]]) -> None:
    for draw in drawings:
        draw()


def _fork() -> int | None:
    """``os.fork()``, or ``None`` where this process must not fork or cannot (EAGAIN)."""
    if not _can_fork():
        return None
    try:
        return os.fork()
    except OSError:
        return None

"""What the commands share: loading robots, running with partial results, printing results."""

from __future__ import annotations

import argparse
import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from .._interrupts import check_interrupt, sigterm_exits
from ..exceptions import DivergenceError, SimulationInterrupted
from ..scenario.run import _time
from ..scenario.run import summary_dict as _summary_dict
from .folders import DEFAULT_OUT, RUN_FILES, _slug, output_folder, run_folder
from .robots import (
    _is_example,
    _robot_spec,
    check_viewer,
    load_robot,
    robot_options,
    robot_summary,
)

__all__ = [
    "DEFAULT_OUT",
    "RUN_FILES",
    "_is_example",
    "_robot_spec",
    "_slug",
    "_summary_dict",
    "check_viewer",
    "load_robot",
    "output_folder",
    "robot_options",
    "robot_summary",
    "run_folder",
]

#: Most rows a results CSV gets by default; longer runs are decimated.
MAX_ROWS = 100_000


#: Logging rate of ``run`` by default [Hz].
LOG_RATE = 200.0


def _simulate(
    setup: Any,
    out: Path,
    *,
    quiet: bool,
    lesson_columns: bool,
    summarize: Callable[[Any], dict[str, Any]],
    log_every: int = 1,
    backend: str | None = None,
) -> Any:
    """Run ``setup`` with a progress bar; on Ctrl-C or divergence, write what there is.

    One stderr line says which backend ran (and why not the compiled one, if not).
    """
    bar = None
    if not quiet and sys.stderr.isatty() and setup.steps > 2000:
        from tqdm import tqdm

        bar = tqdm(total=setup.steps, unit="step", file=sys.stderr, leave=False)

    def progress(step: int, steps: int) -> None:
        if bar is not None:
            bar.update(step - bar.n)

    previous = signal.getsignal(signal.SIGINT)
    if previous is signal.SIG_IGN:  # e.g. started in the background: let Ctrl-C through
        signal.signal(signal.SIGINT, signal.default_int_handler)

    def status(message: str) -> None:
        if bar is not None:
            bar.clear()
        print(f"pinadapt: {message}", file=sys.stderr, flush=True)

    try:
        check_interrupt()  # one that some library swallowed while the run was set up
        result = setup.run(log_every=log_every, progress=progress, backend=backend, status=status)
        _print_backend(result, quiet)
        return result
    except (SimulationInterrupted, DivergenceError) as error:
        partial = error.partial
        if partial is not None:
            _print_backend(partial, quiet)
            summary = summarize(partial)
            summary["error"] = str(error)
            _finish(out, setup, partial, summary, lesson_columns=lesson_columns)
            error.output = out
        raise
    finally:
        if bar is not None:
            bar.close()
        if previous is signal.SIG_IGN:
            signal.signal(signal.SIGINT, previous)


def _print_backend(result: Any, quiet: bool) -> None:
    """One stderr line: the backend that ran (with ``--quiet`` only a fallback's reason)."""
    summary = result.summary
    if quiet and not summary.backend_reason:
        return
    line = f"pinadapt: backend: {summary.backend}"
    if summary.backend_reason:
        line += f" (compiled backend not used: {summary.backend_reason})"
    print(line, file=sys.stderr, flush=True)


def print_setup(setup: Any, out: Path, *, quiet: bool) -> None:
    """The run's folder and its payload (link, mass, time), before simulating."""
    if setup.payload is not None:
        payload = setup.payload.payload
        print(
            f"Payload: {payload.mass:g} kg at '{payload.link}' "
            f"(centre of mass {[float(c) for c in payload.com]} m) from t = "
            f"{_time(setup.payload.time):g} s"
        )
    if not quiet:
        print(f"Writing to {out}/")


def _finish(
    out: Path,
    setup: Any,
    result: Any,
    summary: dict[str, Any],
    *,
    lesson_columns: bool,
    plotter: Any = None,
    log_error: bool = False,
) -> None:
    """Write results.csv, the plots (unless ``plotter`` is ``None``) and summary.json."""
    from .output import PlotInfo, write_json, write_result_csv

    # The plots are drawn by the worker process while this one writes the table.
    wait = None
    if plotter is not None:
        info = PlotInfo.of(setup, log_error=log_error)
        wait = plotter.plot(out, result, setup.name, info)
    write_result_csv(out / "results.csv", result, lyapunov=not lesson_columns)
    if wait is not None:
        wait()
    write_json(out / "summary.json", summary)


def _print_summary(result: Any, *, quiet: bool, summary: dict[str, Any] | None = None) -> None:
    s = result.summary
    with np.printoptions(precision=8, suppress=True, linewidth=120):
        if s.rms_after is not None:
            print(f"RMS tracking error before payload: {s.rms_before}")
            print(f"RMS tracking error after payload:  {s.rms_after}")
        elif s.payload_time is not None:
            print(f"RMS tracking error before payload: {s.rms_before}")
            print(
                "RMS tracking error after payload:  (not reached: payload at "
                f"{_time(s.payload_time):g} s)"
            )
        else:
            print(f"RMS tracking error (whole run):    {s.rms_before}")
        for window in (summary or {}).get("windows", ()):
            span = f"[{window['start']:g}, {window['end']:g}] s:"
            print(f"{'RMS tracking error over ' + span:35s}{np.asarray(window['rms'])}")
            print(f"{'max |e| over ' + span:35s}{np.asarray(window['max_abs'])}")
        print(f"Final tracking-error norm:         {s.final_error_norm:.10g}")
        if not quiet or len(s.theta_hat_final) <= 10:
            print(f"Final parameter estimate:          {s.theta_hat_final}")
        if not quiet:
            print(
                f"Simulated {_time(s.t_final):g} s in {s.wall_time_s:.2f} s wall time"
                + _compiling(s.compile_time_s)
            )


def _compiling(seconds: float | None) -> str:
    """`` (+ 3.2 s compiling the loop, cached for next time)`` when the loop was compiled."""
    if seconds is None:
        return ""
    return f" (+ {seconds:.1f} s compiling the loop, cached for next time)"


def pad(text: str, width: int, align: str = "<") -> str:
    """``text`` padded to ``width`` columns as a terminal shows it.

    Combining marks (the hat of θ̂ is one) take no column, so ``f"{text:30s}"`` would pad a
    label holding one a column short.
    """
    import unicodedata

    shown = sum(0 if unicodedata.combining(c) else 1 for c in text)
    fill = " " * max(0, width - shown)
    return fill + text if align == ">" else text + fill


def _print_files(out: Path, quiet: bool) -> None:
    files = [name for name in RUN_FILES if (out / name).exists()]
    print(f"Wrote {', '.join(files)} in {out}/")


def _check_html_target(path: Path | None) -> None:
    """Fail before simulating when the HTML file could not be written."""
    if path is None:
        return
    from ..exceptions import OutputError
    from .output import prepare_directory

    if path.is_dir():
        raise OutputError(path, "is a directory; give a file name such as run.html")
    try:
        prepare_directory(path.parent)
    except OutputError as error:
        raise OutputError(
            path, f"its folder '{path.parent}' is not writable ({error.reason})"
        ) from None


def _visualize(args: argparse.Namespace, setup: Any, result: Any, robot_spec: str) -> None:
    if not (args.html or args.view):
        return
    from .. import visualization

    robot = setup.robot if setup.robot is not None else load_robot(robot_spec)
    payload = setup.payload
    if args.html:
        path = visualization.export_html(robot, result, args.html, payload=payload)
        print(f"Wrote {path}")
    if args.view:
        with sigterm_exits():  # the server stops on SIGTERM as on Ctrl-C
            url = visualization.view_result(robot, result, payload=payload)
            print(f"meshcat viewer at {url} (Ctrl-C to stop)", flush=True)
            _wait_forever()


def _wait_forever() -> None:
    while True:
        time.sleep(3600)

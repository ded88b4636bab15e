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

from ..exceptions import DivergenceError, SimulationInterrupted

# Defined with the scenario settings; imported from here by the commands.
from ..scenario import LOG_RATE, MAX_ROWS, load_robot  # noqa: F401
from ..scenario import robot_spec as _robot_spec  # noqa: F401
from ..scenario import summary_dict as _summary_dict  # noqa: F401

DEFAULT_OUT = Path("pinadapt-runs")


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name) or "robot"


def _simulate(
    setup: Any,
    out: Path,
    *,
    quiet: bool,
    lesson_columns: bool,
    summarize: Callable[[Any], dict[str, Any]],
    **options: Any,
) -> Any:
    """Run ``setup`` (with ``options`` of its ``run``) with a progress bar.

    On Ctrl-C or divergence, write what there is.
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
    try:
        return setup.run(progress=progress, **options)
    except (SimulationInterrupted, DivergenceError) as error:
        partial = error.partial
        if partial is not None:
            summary = summarize(partial)
            summary["error"] = str(error)
            _finish(out, setup, partial, summary, lesson_columns=lesson_columns)
        raise
    finally:
        if bar is not None:
            bar.close()
        if previous is signal.SIG_IGN:
            signal.signal(signal.SIGINT, previous)


def _finish(
    out: Path,
    setup: Any,
    result: Any,
    summary: dict[str, Any],
    *,
    lesson_columns: bool,
    plotter: Any = None,
) -> None:
    """Write results.csv, the plots (unless ``plotter`` is ``None``) and summary.json."""
    from .output import write_json, write_result_csv

    # The plots are drawn by the worker process while this one writes the table.
    wait = plotter.plot(out, result, setup.name) if plotter is not None else None
    write_result_csv(out / "results.csv", result, lyapunov=not lesson_columns)
    if wait is not None:
        wait()
    write_json(out / "summary.json", summary)


def _print_summary(result: Any, *, quiet: bool) -> None:
    s = result.summary
    with np.printoptions(precision=8, suppress=True, linewidth=120):
        if s.rms_after is not None:
            print(f"RMS tracking error before payload: {s.rms_before}")
            print(f"RMS tracking error after payload:  {s.rms_after}")
        elif s.payload_time is not None:
            print(f"RMS tracking error before payload: {s.rms_before}")
            print(
                f"RMS tracking error after payload:  (not reached: payload at {s.payload_time:g} s)"
            )
        else:
            print(f"RMS tracking error:                {s.rms_before}")
        print(f"Final tracking-error norm:         {s.final_error_norm:.10g}")
        if not quiet or len(s.theta_hat_final) <= 10:
            print(f"Final parameter estimate:          {s.theta_hat_final}")
        if not quiet:
            print(f"Simulated {s.t_final:g} s in {s.wall_time_s:.2f} s wall time")


def _print_files(out: Path, quiet: bool) -> None:
    files = ("results.csv", "tracking.png", "parameters.png", "summary.json")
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
        url = visualization.view_result(robot, result, payload=payload)
        print(f"meshcat viewer at {url} (Ctrl-C to stop)")
        _wait_forever()


def _wait_forever() -> None:
    while True:
        time.sleep(3600)

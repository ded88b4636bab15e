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

DEFAULT_OUT = Path("pinadapt-runs")


#: Most rows a results CSV gets by default; longer runs are decimated.
MAX_ROWS = 100_000


#: Logging rate of ``run`` by default [Hz].
LOG_RATE = 200.0


def load_robot(spec: str) -> Any:
    """A :class:`~pinadapt.robot.Robot` from a URDF path or an example name.

    Raises:
        UnknownRobotError: Neither an existing file nor a known example name.
    """
    from ..model.robot import Robot

    path = Path(spec)
    if _is_example(spec):
        return Robot.from_example(spec)
    if path.suffix.lower() in {".urdf", ".xml"} or path.exists():
        return Robot.from_urdf(path)
    return Robot.from_example(spec)  # raises, listing the known names


def _is_example(spec: str) -> bool:
    """Whether ``spec`` names an example robot (a file of that name wins)."""
    from ..model.robot import EXAMPLES

    return spec in EXAMPLES and not Path(spec).exists()


def _robot_spec(spec: str) -> str:
    """What ``view`` needs to load the robot again: an example name or an absolute path."""
    return spec if _is_example(spec) else str(Path(spec).resolve())


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name) or "robot"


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


def _summary_dict(setup: Any, result: Any, *, robot: str | None) -> dict[str, Any]:
    s = result.summary
    data: dict[str, Any] = {
        "experiment": setup.name,
        "robot": robot,
        "rms_before": s.rms_before,
        "rms_after": s.rms_after,
        "final_error_norm": s.final_error_norm,
        "theta_hat_final": s.theta_hat_final,
        "theta_true_final": s.theta_true_final,
        "parameter_names": list(result.parameter_names),
        "payload_time": s.payload_time,
        "dt": s.dt,
        "t_final": s.t_final,
        "steps": s.steps,
        "peak_tau": s.peak_tau,
        "lyapunov_max_rise": s.lyapunov_max_rise,
        "partial": s.partial,
        "reason": s.reason,
        "wall_time_s": s.wall_time_s,
        "backend": s.backend,
    }
    if setup.payload is not None:
        payload = setup.payload.payload
        data["payload"] = {
            "mass": payload.mass,
            "link": payload.link,
            "com": payload.com,
            "time": setup.payload.time,
        }
    return data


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

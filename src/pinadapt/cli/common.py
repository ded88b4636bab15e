"""What the commands share: loading robots, running with partial results, printing results."""

from __future__ import annotations

import argparse
import signal
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._interrupts import check_interrupt, sigterm_exits
from ..exceptions import DivergenceError, SimulationInterrupted
from ..scenario.run import rounded_time, summary_dict
from .folders import DEFAULT_OUT, RUN_FILES, output_folder, run_folder, slug
from .robots import (
    check_viewer,
    load_robot,
    robot_options,
    robot_summary,
)

__all__ = [
    "DEFAULT_OUT",
    "RUN_FILES",
    "check_viewer",
    "load_robot",
    "output_folder",
    "robot_options",
    "robot_summary",
    "run_folder",
    "slug",
    "summary_dict",
]

#: Most final estimates printed by name; beyond, the largest changes and summary.json.
NAMED_ESTIMATES = 10
#: How many final estimates are printed beyond :data:`NAMED_ESTIMATES` (those that moved most).
LARGEST_CHANGES = 6


def run_simulation(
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
            finish_run(out, setup, partial, summary, lesson_columns=lesson_columns)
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
            f"{rounded_time(setup.payload.time):g} s"
        )
    gains = getattr(setup, "gains", None)
    if gains is not None and gains.limited:
        print(f"Gains: {gains.limited}")
    if not quiet:
        print(f"Writing to {out}/")


def finish_run(
    out: Path,
    setup: Any,
    result: Any,
    summary: dict[str, Any],
    *,
    lesson_columns: bool,
    plotter: Any = None,
    log_error: bool = False,
    extra_plots: Sequence[Callable[[], object]] = (),
) -> None:
    """Write results.csv, the plots (unless ``plotter`` is ``None``) and summary.json.

    ``extra_plots``: further drawings the plotter draws beside the run's (picklable).
    """
    from .output import PlotInfo, write_json, write_result_csv

    # The plots are drawn by the worker process while this one writes the table.
    wait = None
    if plotter is not None:
        info = PlotInfo.of(setup, log_error=log_error)
        wait = plotter.plot(out, result, setup.name, info, extra=extra_plots)
    write_result_csv(out / "results.csv", result, lyapunov=not lesson_columns)
    if wait is not None:
        wait()
    write_json(out / "summary.json", summary)


def print_summary(result: Any, *, quiet: bool, summary: dict[str, Any] | None = None) -> None:
    s = result.summary
    with np.printoptions(precision=8, suppress=True, linewidth=120):
        if s.rms_after is not None:
            print(f"RMS tracking error before payload: {s.rms_before}")
            print(f"RMS tracking error after payload:  {s.rms_after}")
        elif s.payload_time is not None:
            print(f"RMS tracking error before payload: {s.rms_before}")
            print(
                "RMS tracking error after payload:  (not reached: payload at "
                f"{rounded_time(s.payload_time):g} s)"
            )
        else:
            print(f"RMS tracking error (whole run):    {s.rms_before}")
        for window in (summary or {}).get("windows", ()):
            span = f"[{window['start']:g}, {window['end']:g}] s:"
            print(f"{'RMS tracking error over ' + span:35s}{np.asarray(window['rms'])}")
            print(f"{'max |e| over ' + span:35s}{np.asarray(window['max_abs'])}")
        print(f"Final tracking-error norm:         {s.final_error_norm:.10g}")
        if not quiet or len(s.theta_hat_final) <= NAMED_ESTIMATES:
            _print_estimate(result)
        if not quiet:
            print(
                f"Simulated {rounded_time(s.t_final):g} s in {s.wall_time_s:.2f} s wall time"
                + compile_note(s.compile_time_s)
            )


def _print_estimate(result: Any) -> None:
    """The final estimate: one line (unnamed parameters), by name, or its largest changes.

    Up to :data:`NAMED_ESTIMATES` parameters are listed by name (with the true value when
    known); the lesson's unnamed θ1..θ5 stay one line. Beyond, summary.json holds them all by
    name, and the :data:`LARGEST_CHANGES` that moved most from θ̂(0) are listed, relative to
    each one's scale (:func:`_scales`).
    """
    s = result.summary
    final = np.asarray(s.theta_hat_final, dtype=float)
    generic = tuple(f"theta{j + 1}" for j in range(final.size))
    names = tuple(result.parameter_names) or generic
    if names == generic and final.size <= NAMED_ESTIMATES:
        print(f"Final parameter estimate:          {final}")
        return
    if final.size <= NAMED_ESTIMATES:
        truth = s.theta_true_final
        print("Final parameter estimate:")
        header = ("parameter", "estimate θ̂", *(() if truth is None else ("true θ",)))
        rows = [
            (name, f"{value:.6g}", *(() if truth is None else (f"{truth[j]:.6g}",)))
            for j, (name, value) in enumerate(zip(names, final, strict=True))
        ]
        _print_rows([header, *rows])
        return
    start = np.asarray(result.theta_hat[0], dtype=float) if len(result.t) else final
    moved = np.abs(final - start) / _scales(names, start)
    order = np.argsort(-moved, kind="stable")[:LARGEST_CHANGES]
    print(
        f"Final parameter estimate:          {final.size} values, by name in summary.json"
        f" (theta_hat_final); the {order.size} that moved most from θ̂(0):"
    )
    rows = [(names[j], f"{start[j]:.6g}", "→", f"{final[j]:.6g}") for j in order]
    _print_rows([("parameter", "θ̂(0)", "", "θ̂(end)"), *rows])


def _scales(names: tuple[str, ...], values: np.ndarray) -> np.ndarray:
    """Each parameter's size: its magnitude plus 1 % of the largest of its unit.

    The rule of :func:`~pinadapt.control.information.parameter_scales` with ``values`` as the
    nominal, so a product of inertia of 1e-5 kg·m² does not outrank a mass that moved.
    """
    from ..plots.run import parameter_unit

    units = [parameter_unit(name) for name in names]
    size = np.abs(values)
    largest = {u: max(float(size[j]) for j in range(size.size) if units[j] == u) for u in units}
    floor = np.array([0.01 * largest[u] for u in units])
    return np.maximum(size + floor, 1e-300)


def _print_rows(rows: list[tuple[str, ...]]) -> None:
    """Rows of a name (shortened, padded) then cells, each column right-aligned."""
    names = [row[0] if len(row[0]) <= 40 else row[0][:39] + "…" for row in rows]
    name_width = max(_columns(n) for n in names)
    widths = [max(_columns(row[k]) for row in rows) for k in range(1, len(rows[0]))]
    for name, row in zip(names, rows, strict=True):
        cells = "  ".join(pad(cell, w, ">") for cell, w in zip(row[1:], widths, strict=True))
        print(f"  {pad(name, name_width)}  {cells}".rstrip())


def compile_note(seconds: float | None) -> str:
    """`` (+ 3.2 s compiling the loop, cached for next time)`` when the loop was compiled."""
    if seconds is None:
        return ""
    return f" (+ {seconds:.1f} s compiling the loop, cached for next time)"


def pad(text: str, width: int, align: str = "<") -> str:
    """``text`` padded to ``width`` columns as a terminal shows it.

    Combining marks (the hat of θ̂ is one) take no column, so ``f"{text:30s}"`` would pad a
    label holding one a column short.
    """
    fill = " " * max(0, width - _columns(text))
    return fill + text if align == ">" else text + fill


def _columns(text: str) -> int:
    """The terminal columns ``text`` takes (combining marks take none)."""
    import unicodedata

    return sum(0 if unicodedata.combining(c) else 1 for c in text)


def print_files(out: Path, quiet: bool) -> None:
    files = [name for name in RUN_FILES if (out / name).exists()]
    print(f"Wrote {', '.join(files)} in {out}/")


def check_html_target(path: Path | None) -> None:
    """Fail before simulating when the HTML file could not be written."""
    if path is None:
        return
    from .._files import prepare_directory
    from ..exceptions import OutputError

    if path.is_dir():
        raise OutputError(path, "is a directory; give a file name such as run.html")
    try:
        prepare_directory(path.parent)
    except OutputError as error:
        raise OutputError(
            path, f"its folder '{path.parent}' is not writable ({error.reason})"
        ) from None


def visualize(args: argparse.Namespace, setup: Any, result: Any, robot_spec: str) -> None:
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
            wait_forever()


def wait_forever() -> None:
    while True:
        time.sleep(3600)


def add_output_flags(parser: argparse.ArgumentParser) -> None:
    """The output flags of ``replay`` and ``run``: HTML, viewer, quiet, windows, log error."""
    parser.add_argument("--html", type=Path, help="also write an offline meshcat HTML animation")
    parser.add_argument("--view", action="store_true", help="show the run in a live meshcat viewer")
    parser.add_argument("--quiet", action="store_true", help="no progress bar, less output")
    parser.add_argument(
        "--window",
        type=float,
        nargs=2,
        action="append",
        metavar=("START", "END"),
        help="RMS and max |e| over [START, END] [s] in summary.json (repeatable; default the "
        "last second)",
    )
    parser.add_argument(
        "--log-error", action="store_true", help="plot the tracking error as |e| on a log scale"
    )

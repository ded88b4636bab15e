"""``pinadapt sweep``: many scenarios on Dask, a local cluster by default."""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import signal
import sys
import threading
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .common import DEFAULT_OUT, slug

#: Scenarios shown by ``--dry-run``.
DRY_RUN_SHOWN = 5


def add_parser(commands: Any) -> argparse.ArgumentParser:
    """Add the ``sweep`` command to ``commands`` (the subparsers of ``pinadapt``)."""
    sweep = commands.add_parser(
        "sweep",
        help="run many scenarios (a grid and/or random draws) on Dask",
        description="Run every scenario of a sweep file (a base scenario with any 'run' "
        "setting and robot, plus [grid] lists and/or [random] distributions) on a local Dask "
        "cluster, or on an existing one with --scheduler. Rows go to DIR/sweep.csv as "
        "scenarios finish; running the same command again does only the unfinished ones.",
    )
    sweep.add_argument("sweep_file", type=Path, metavar="SWEEP.toml", help="the sweep file")
    sweep.add_argument(
        "--out", type=Path, help="output folder (default pinadapt-runs/sweep-<name>)"
    )
    where = sweep.add_mutually_exclusive_group()
    where.add_argument(
        "--workers", type=_positive_int, metavar="N", help="local worker processes (default: cores)"
    )
    where.add_argument(
        "--scheduler", metavar="ADDRESS", help="an existing cluster's scheduler (tcp://HOST:PORT)"
    )
    sweep.add_argument(
        "--dry-run", action="store_true", help="print the scenario count and the first scenarios"
    )
    sweep.add_argument(
        "--retries",
        type=_count,
        default=3,
        metavar="K",
        help="retries of a failed task (default 3)",
    )
    sweep.add_argument(
        "--keep-runs", action="store_true", help="also keep runs/<id>/results.csv, summary.json"
    )
    sweep.add_argument(
        "--connect-timeout",
        type=_positive_float,
        default=10.0,
        metavar="S",
        help="seconds to wait for the scheduler and its first worker (default 10)",
    )
    sweep.add_argument("--quiet", action="store_true", help="no progress bar, less output")
    return sweep


def execute(args: argparse.Namespace) -> int:
    """Run ``pinadapt sweep``: the unfinished scenarios of a sweep file; the exit code."""
    from ..scenario import scenario_id
    from ..sweeps.spec import SweepSpec

    spec = SweepSpec.from_file(args.sweep_file)
    out = args.out or DEFAULT_OUT / f"sweep-{slug(args.sweep_file.stem)}"
    if args.dry_run:
        _dry_run(spec, out, scenario_id)
        return 0
    from ..sweeps.runner import execute, local_client, remote_client, unfinished

    logging.getLogger("distributed").setLevel(logging.ERROR)
    context: Any
    if not unfinished(spec, out):  # nothing to run: no cluster
        context, timeout = contextlib.nullcontext(), None
    elif args.scheduler:
        context = remote_client(args.scheduler, timeout=args.connect_timeout)
        timeout = args.connect_timeout
    else:
        context = local_client(args.workers, retries=args.retries)
        timeout = None
    progress = _Progress(quiet=args.quiet)

    def interrupt(signum: int, frame: Any) -> None:
        # Also remembered: should Dask's event-loop plumbing swallow the KeyboardInterrupt,
        # the next finished row raises it again.
        progress.stop = True
        raise KeyboardInterrupt

    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, interrupt) if main_thread else None
    try:
        with context as client:
            if client is not None and not args.quiet:
                workers = len(client.nthreads())
                where = args.scheduler or "a local cluster"
                print(f"Running on {where} ({workers} worker{'s' * (workers != 1)})")
            outcome = execute(
                spec,
                client,
                out=out,
                keep_runs=args.keep_runs,
                retries=args.retries,
                on_start=progress.start,
                on_row=progress.row,
                worker_timeout=timeout,
            )
    except KeyboardInterrupt:
        progress.close()
        print(
            f"pinadapt: sweep interrupted; {progress.done} finished scenarios are in "
            f"{out / 'sweep.csv'}: run the same command again to do the rest",
            file=sys.stderr,
        )
        return 130
    finally:
        if main_thread:
            signal.signal(signal.SIGINT, previous)
    progress.close()
    counts = ", ".join(f"{n} {status}" for status, n in sorted(outcome.counts().items()))
    print(f"{outcome.total} scenarios: {counts} ({outcome.skipped} already done before)")
    names = ", ".join(path.name for path in outcome.files)
    print(f"Wrote {names} in {out}/")
    return 0


def _dry_run(spec: Any, out: Path, scenario_id: Any) -> None:
    scenarios = spec.scenarios()
    shape = " × ".join(str(len(v)) for v in spec.grid.values())
    parts = [f"grid {shape}"] if spec.grid else []
    for dimension, named in spec.variants.items():
        parts.append(f"{len(named)} {dimension} variants")
    if spec.random:
        parts.append(f"{spec.count} random draws (seed {spec.seed})")
    distinct = len({scenario_id(s) for s in scenarios})
    print(f"{distinct} scenarios ({', '.join(parts) or 'the base scenario only'}); out: {out}/")
    print(f"swept: {', '.join(spec.swept) or '(nothing)'}")
    for settings in scenarios[:DRY_RUN_SHOWN]:
        print(f"  {scenario_id(settings)}  {json.dumps(settings)}")
    if len(scenarios) > DRY_RUN_SHOWN:
        print(f"  ... ({len(scenarios) - DRY_RUN_SHOWN} more)")


class _Progress:
    """A tqdm bar counting scenarios (on a terminal, unless quiet)."""

    def __init__(self, *, quiet: bool) -> None:
        self.quiet, self.bar, self.done, self.stop = quiet, None, 0, False
        self.counts: dict[str, int] = {}

    def start(self, to_run: int, skipped: int) -> None:
        self.done = skipped
        if not self.quiet and skipped:
            print(f"{skipped} scenarios already done; running the other {to_run}")
        if not self.quiet and sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=to_run, unit="scenario", file=sys.stderr)

    def row(self, row: Mapping[str, str]) -> None:
        self.done += 1
        self.counts[row["status"]] = self.counts.get(row["status"], 0) + 1
        if self.bar is not None:
            self.bar.set_postfix(self.counts, refresh=False)
            self.bar.update(1)
        if self.stop:  # Ctrl-C came while Dask had the main thread
            raise KeyboardInterrupt

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def _count(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def _positive_float(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {value}")
    return value

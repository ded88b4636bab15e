"""The benchmarks' shared harness: timing, machine info, result files and one table renderer.

A benchmark is a module ``benchmarks/<name>.py`` that defines

- ``CASES``: ``{case: measure}``, each ``measure(quick: bool) -> dict`` returning JSON-ready
  numbers (raise :class:`NotAvailable` when the case cannot run here);
- ``DEFAULT`` (optional): the cases run when none is named (default: all of ``CASES``);
- ``TARGETS`` (optional): the :class:`Target` s its numbers are held to;
- ``render(cases) -> str``: its Markdown tables, from the stored cases alone;

and ends with ``sys.exit(main())``. ``python benchmarks/<name>.py [--quick] [CASE ...]`` then
runs the cases, prints the tables and writes ``benchmarks/results/<name>.json``: the numbers
with the command, the commit, the machine and its load average at start and end.
"""

from __future__ import annotations

import datetime
import difflib
import gc
import importlib.metadata
import json
import math
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results"


class NotAvailable(Exception):  # noqa: N818 - a case's outcome, not an error
    """A case that cannot run on this machine (its message says why: stored as ``n/a``)."""


class Target(NamedTuple):
    """A goal for one number: ``cases[case][key] op goal``, with ``path = "case.key"``."""

    label: str
    path: str
    op: str  # ">=" or "<="
    goal: float
    unit: str

    def check(self, cases: dict[str, Any]) -> tuple[float | None, str]:
        """The measured value and ``pass``, ``FAIL`` or ``n/a``."""
        value = lookup(cases, self.path)
        if not isinstance(value, int | float):
            return None, "n/a"
        ok = value >= self.goal if self.op == ">=" else value <= self.goal
        return value, "pass" if ok else "FAIL"


# ----------------------------------------------------------------------------- timing
def per_call_us(fn: Callable[[], object], quick: bool = False) -> float:
    """Median time of one call [µs]: warm-up, calls calibrated to about 0.1 s, GC off."""
    for _ in range(20):
        fn()
    start = time.perf_counter()
    for _ in range(20):
        fn()
    once = max((time.perf_counter() - start) / 20, 1e-9)
    calls = max(20, int((0.02 if quick else 0.1) / once))
    samples = []
    enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(3 if quick else 7):
            start = time.perf_counter()
            for _ in range(calls):
                fn()
            samples.append((time.perf_counter() - start) / calls * 1e6)
    finally:
        if enabled:
            gc.enable()
    return statistics.median(samples)


def timed(fn: Callable[[], Any]) -> tuple[float, float, Any]:
    """Wall and CPU seconds of ``fn()`` (CPU of this process) and its result."""
    wall, cpu = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - wall, time.process_time() - cpu, out


def median_runs(fn: Callable[[], Any], repeats: int) -> tuple[float, float]:
    """Median wall and CPU seconds of ``repeats`` calls of ``fn``."""
    runs = [timed(fn)[:2] for _ in range(repeats)]
    return statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs)


def run_process(command: list[str], cwd: Path, env: dict[str, str] | None = None) -> tuple:
    """Wall and CPU seconds (user + system of the child) of a subprocess, and its outcome."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = usage.ru_utime + usage.ru_stime
    env = {**os.environ, "MPLBACKEND": "Agg", **(env or {})}
    start = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - start
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, usage.ru_utime + usage.ru_stime - cpu, done


# ----------------------------------------------------------------------------- results
def machine() -> dict[str, Any]:
    """The processor, the platform and the versions of what the numbers depend on."""
    import numpy
    import pinocchio

    import pinadapt

    cpu = platform.processor() or "unknown"
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file():
        names = [line for line in cpuinfo.read_text().splitlines() if line.startswith("model name")]
        cpu = names[0].split(":", 1)[1].strip() if names else cpu
    return {
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "pinocchio": pinocchio.__version__,
        "pinadapt": pinadapt.__version__,
        "casadi": _version("casadi"),
    }


def _version(distribution: str) -> str | None:
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return None


def commit() -> str:
    """The checkout's commit (``+dirty`` when ``src/`` or ``benchmarks/`` has changes)."""
    git = ["git", "-C", str(ROOT)]
    try:
        head = subprocess.run(
            [*git, "rev-parse", "--short", "HEAD"], capture_output=True, text=True
        )
        changes = subprocess.run(
            [*git, "status", "--porcelain", "src", "benchmarks/*.py"],
            capture_output=True,
            text=True,
        ).stdout.strip()
    except OSError:  # no git
        return "unknown"
    if head.returncode != 0:
        return "unknown"
    return head.stdout.strip() + ("+dirty" if changes else "")


def load(name: str) -> dict[str, Any] | None:
    """The stored results of benchmark ``name`` (``None`` if it has not run)."""
    path = RESULTS / f"{name}.json"
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else None


def lookup(cases: dict[str, Any], path: str) -> Any:
    """``cases["a"]["b"]`` for ``path = "a.b"`` (``None`` where a part is missing)."""
    value: Any = cases
    for part in path.split("."):
        value = value.get(part) if isinstance(value, dict) else None
    return value


# ----------------------------------------------------------------------------- tables
def fmt(value: Any) -> str:
    """A cell: text as it is, a number to three significant digits, ``n/a`` for none."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "yes" if value else "no"
    if not isinstance(value, int | float) or not math.isfinite(value):
        return "n/a"
    magnitude = abs(value)
    if isinstance(value, int) or magnitude == 0:
        return f"{value:.0f}"
    if magnitude >= 1e5 or magnitude < 1e-3:
        return f"{value:.2g}"
    return f"{value:.0f}" if magnitude >= 100 else f"{value:.3g}"


def table(header: list[str], rows: list[list[Any]]) -> str:
    """A Markdown table; cells that are not strings go through :func:`fmt`."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(fmt(cell) for cell in row) + " |" for row in rows]
    return "\n".join(lines)


def report(module: Any, cases: dict[str, Any]) -> str:
    """``module.render`` of the cases that ran, then a line for each that did not."""
    ran = {k: v for k, v in cases.items() if not {"n/a", "error"} & set(v)}
    missing = [f"- {k}: {v.get('n/a') or v.get('error')}" for k, v in cases.items() if k not in ran]
    return "\n\n".join(part for part in (ran and module.render(ran), "\n".join(missing)) if part)


# ----------------------------------------------------------------------------- main
def begin(name: str, args: list[str]) -> dict[str, Any]:
    """The stamp of a run of benchmark ``name``: command, commit, machine, load at start."""
    return {
        "benchmark": name,
        "command": " ".join(["python", f"benchmarks/{name}.py", *args]),
        "quick": "--quick" in args,
        "commit": commit(),
        "machine": machine(),
        "load_average": {"start": [round(x, 2) for x in os.getloadavg()]},
        "started": time.perf_counter(),
    }


def write(stamp: dict[str, Any], cases: dict[str, Any]) -> Path:
    """``benchmarks/results/<name>.json``: the stamp, the load at the end, the cases."""
    stamp["load_average"]["end"] = [round(x, 2) for x in os.getloadavg()]
    stamp["wall_s"] = round(time.perf_counter() - stamp.pop("started"), 1)
    RESULTS.mkdir(exist_ok=True)
    path = RESULTS / f"{stamp['benchmark']}.json"
    text = json.dumps({**stamp, "cases": cases}, indent=1, ensure_ascii=False)
    path.write_text(text + "\n", encoding="utf-8")
    return path


def main(argv: list[str] | None = None) -> int:
    """Run the ``__main__`` benchmark's cases (``--quick``: short runs), write and print them."""
    module = sys.modules["__main__"]
    name = Path(module.__file__ or "").stem
    args = sys.argv[1:] if argv is None else argv
    named = [a for a in args if a != "--quick"]
    for case in named:
        if case not in module.CASES:
            close = difflib.get_close_matches(case, module.CASES, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            print(f"unknown case {case!r}; the cases: {', '.join(module.CASES)}{hint}")
            return 2
    stamp = begin(name, args)
    cases: dict[str, Any] = {}
    failed = False
    for case in named or list(getattr(module, "DEFAULT", module.CASES)):
        print(f"[{name}] {case}", file=sys.stderr, flush=True)
        try:
            cases[case] = module.CASES[case](stamp["quick"])
        except NotAvailable as reason:
            cases[case] = {"n/a": str(reason)}
        except Exception as error:  # a benchmark that fails is reported, the others go on
            traceback.print_exc()
            cases[case] = {"error": f"{type(error).__name__}: {error}"}
            failed = True
    path = write(stamp, cases)
    print(report(module, cases))
    shown = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path
    print(f"\nwrote {shown} ({stamp['wall_s']:g} s)", file=sys.stderr)
    return 1 if failed else 0

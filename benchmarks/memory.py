"""Peak memory of a long run: the 2R through Pinocchio in a subprocess.

Peak resident memory is ``VmHWM`` of ``/proc/self/status`` in the child (not ``ru_maxrss``: on
Linux that keeps the high-water mark of the forking parent across ``exec``); ``baseline_mb``
is the peak after the imports and the setup, so the difference is what the simulation and its
log add. Cases:

- ``proxy``: the Python loop, 36 s simulated with every step logged (``--quick``: 5 s):
  36,001 log rows, as many as the hour's. The log is preallocated, so this is a cheap proxy of
  the hour's footprint.
- ``hour``: 3,600 s at 1 kHz (3.6 M RK4 steps), ``log_every = 100``, with the compiled loop
  (seconds; ``n/a`` without casadi). Both backends keep the same preallocated log.
- ``hour_python`` (only when named): the same hour with the Python loop (it takes as long as
  3,600 s at the Python 2R's speed: tens of minutes).

    python benchmarks/memory.py [--quick] [proxy hour hour_python]
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any

from _harness import HERE, Target, main, run_process, table
from _setups import needs_casadi

DEFAULT = ("proxy", "hour")
TARGETS = (Target("1-hour run at 1 kHz, peak memory", "hour.peak_mb", "<=", 200.0, "MB"),)
CHILD = "import sys; sys.path.insert(0, sys.argv[1]); import memory; memory.child(*sys.argv[2:])"


def peak_rss_kib() -> int:
    """Peak resident memory of this process [KiB] (``VmHWM``)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1])
    raise RuntimeError("no VmHWM in /proc/self/status")


def child(t_final: str, log_every: str, backend: str) -> None:
    """In the subprocess: run the 2R for ``t_final`` s and print the figures as JSON."""
    from _setups import pin2r_setup

    setup = pin2r_setup()
    setup.run(0.01, backend)
    baseline = peak_rss_kib()
    start = time.perf_counter()
    result = setup.run(float(t_final), backend, log_every=int(log_every))
    wall = time.perf_counter() - start
    out = {
        "wall_s": wall,
        "rows": int(result.t.shape[0]),
        "baseline_kib": baseline,
        "peak_kib": peak_rss_kib(),
    }
    print(json.dumps(out))


def memory_run(t_final: float, log_every: int, backend: str = "python") -> dict[str, Any]:
    if backend == "compiled":
        needs_casadi()
    command = [sys.executable, "-c", CHILD, str(HERE), repr(t_final), str(log_every), backend]
    wall, _, done = run_process(command, HERE)
    if done.returncode != 0:
        raise RuntimeError(f"the memory run failed: {done.stderr.strip()[-300:]}")
    data = json.loads(done.stdout.strip().splitlines()[-1])
    return {
        "simulated_s": t_final,
        "log_every": log_every,
        "rows": data["rows"],
        "wall_s": data["wall_s"],
        "process_s": wall,
        "rt": t_final / data["wall_s"],
        "baseline_mb": data["baseline_kib"] / 1024,
        "peak_mb": data["peak_kib"] / 1024,
    }


CASES = {
    "proxy": lambda quick: memory_run(5.0 if quick else 36.0, 1),
    "hour": lambda quick: memory_run(3600.0, 100, "compiled"),
    "hour_python": lambda quick: memory_run(3600.0, 100),
}


def render(cases: dict[str, Any]) -> str:
    labels = {
        "proxy": "Python loop, every step logged",
        "hour": "compiled loop, 1 h at 1 kHz, log_every = 100",
        "hour_python": "Python loop, 1 h at 1 kHz, log_every = 100",
    }
    rows = [
        [
            labels[k],
            c["simulated_s"],
            c["rows"],
            c["wall_s"],
            c["rt"],
            c["baseline_mb"],
            c["peak_mb"],
        ]
        for k, c in cases.items()
    ]
    header = ["2R through Pinocchio", "simulated [s]", "rows", "wall [s]", "× real time"]
    return table([*header, "RSS before run [MB]", "peak RSS [MB]"], rows)


if __name__ == "__main__":
    sys.exit(main())

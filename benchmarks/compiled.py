"""The compiled loop: compile time, step time, speed-up over the Python loop, same numbers.

Every case runs against a fresh temporary cache folder, so the first use of each loop is a
cold compile (``first_use_s``: building the CasADi expressions, generating C, compiling it).
Then the setup runs compiled (median of 3 runs, every step logged with V; ``--quick``: one
run of 2 s), the same setup runs with the Python backend (2 s; ``--quick``: 0.5 s), and the
two runs' logs are compared over that span (``rel_diff``: the largest difference of any
logged column relative to that column's largest magnitude). Wall and CPU time are both
reported; on a loaded machine the CPU-time ratio is the honest one. Cases:

- ``lesson``, ``pin2r``: the lesson's θ-space setup and the 2R through Pinocchio, 8 s;
- ``ur5``, ``panda``: the arms of ``_setups.arm``, 10 s;
- ``chains``: the random revolute chains of ``scaling.py`` (n = 2 … 60; ``--quick``: up to
  8), compiled and Python RK4 steps and the compile time; larger chains are skipped once one
  took longer than 300 s to compile.

Needs casadi (``pip install casadi``) and a C compiler; ``n/a`` without them.

    python benchmarks/compiled.py [--quick] [lesson pin2r ur5 panda chains]
"""

from __future__ import annotations

import statistics
import sys
import time
from collections.abc import Callable
from typing import Any

from _harness import Target, main, median_runs, table
from _setups import (
    DT,
    Setup,
    arm,
    chain,
    fitted_exponent,
    fresh_cache,
    lesson_setup,
    max_relative_difference,
    needs_casadi,
    pin2r_setup,
)
from scaling import SIZES, rk4_step_us

COMPILE_BUDGET_S = 300.0
TARGETS = (
    Target("Panda closed loop, compiled (RK4, 1 kHz)", "panda.rt", ">=", 80.0, "× real time"),
    Target("Panda closed loop, compiled, CPU time", "panda.rt_cpu", ">=", 80.0, "× real time"),
    Target("2R through Pinocchio, compiled", "pin2r.rt", ">=", 1000.0, "× real time"),
    Target("2R through Pinocchio, compiled, CPU time", "pin2r.rt_cpu", ">=", 1000.0, "× real time"),
    Target(
        "compiled = Python loop, Panda (max relative difference)", "panda.rel_diff", "<=", 1e-10, ""
    ),
)


def compiled_loop(make: Callable[[], Setup], t_final: float) -> Any:
    def measure(quick: bool) -> dict[str, Any]:
        setup, seconds = make(), 2.0 if quick else t_final
        python_s = 0.5 if quick else 2.0
        needs_casadi()
        with fresh_cache():
            start = time.perf_counter()
            setup.run(0.05, backend="compiled")
            first_use = time.perf_counter() - start
            wall, cpu = median_runs(
                lambda: setup.run(seconds, backend="compiled"), 1 if quick else 3
            )
            py_wall, _ = median_runs(lambda: setup.run(python_s), 1 if quick else 2)
            diff = max_relative_difference(
                setup.run(python_s, backend="compiled"), setup.run(python_s)
            )
        steps, py_steps = round(seconds / DT), round(python_s / DT)
        return {
            "first_use_s": first_use,
            "simulated_s": seconds,
            "wall_s": wall,
            "cpu_s": cpu,
            "step_us": wall / steps * 1e6,
            "step_cpu_us": cpu / steps * 1e6,
            "rt": seconds / wall,
            "rt_cpu": seconds / cpu,
            "python_step_us": py_wall / py_steps * 1e6,
            "speedup": (py_wall / py_steps) / (wall / steps),
            "rel_diff": diff,
        }

    return measure


def chain_row(n: int, quick: bool) -> dict[str, Any]:
    setup = chain(n)
    start = time.perf_counter()
    setup.run(5 * DT, backend="compiled")
    compile_s = time.perf_counter() - start
    steps = 300 if quick else 2000
    runs = [rk4_step_us(setup, steps, "compiled") for _ in range(1 if quick else 3)]
    python = [rk4_step_us(setup, 30 if quick else 200) for _ in range(1 if quick else 3)]
    return {
        "n": n,
        "parameters": len(setup.controller.parameterization.names),
        "compile_s": compile_s,
        "compiled_us": statistics.median(r[0] for r in runs),
        "python_us": statistics.median(r[0] for r in python),
        "diverged": any(r[1] for r in runs + python),
    }


def chains(quick: bool) -> dict[str, Any]:
    rows: list[dict[str, Any]] = []
    needs_casadi()
    with fresh_cache():
        for n in SIZES[:3] if quick else SIZES:
            if rows and rows[-1].get("compile_s", 0.0) > COMPILE_BUDGET_S:
                rows.append({"n": n, "skipped": f"n = {rows[-1]['n']} took over 300 s to compile"})
                continue
            rows.append(chain_row(n, quick))
    done = [r for r in rows if "compile_s" in r]
    sizes = [r["n"] for r in done]
    keys = ("compiled_us", "python_us", "compile_s")
    return {
        "chains": rows,
        "exponents": {k: fitted_exponent(sizes, [r[k] for r in done]) for k in keys},
    }


CASES = {
    "lesson": compiled_loop(lesson_setup, 8.0),
    "pin2r": compiled_loop(pin2r_setup, 8.0),
    "ur5": compiled_loop(lambda: arm("ur5"), 10.0),
    "panda": compiled_loop(lambda: arm("panda"), 10.0),
    "chains": chains,
}
LABELS = {
    "lesson": "lesson θ-space",
    "pin2r": "2R through Pinocchio",
    "ur5": "UR5",
    "panda": "Panda",
}


def render(cases: dict[str, Any]) -> str:
    keys = (
        "first_use_s",
        "step_us",
        "step_cpu_us",
        "rt",
        "rt_cpu",
        "python_step_us",
        "speedup",
        "rel_diff",
    )
    rows = [[LABELS[k], *(c[key] for key in keys)] for k, c in cases.items() if k in LABELS]
    header = ["setup", "first use [s]", "step [µs]", "step CPU [µs]", "× real time"]
    header += ["× real time (CPU)", "Python step [µs]", "speed-up", "max rel. diff"]
    parts = [table(header, rows)] if rows else []
    if "chains" in cases:
        c = cases["chains"]
        rows = [
            [
                r["n"],
                r.get("parameters", ""),
                r.get("compile_s"),
                r.get("compiled_us"),
                r.get("python_us"),
                r["python_us"] / r["compiled_us"] if "compiled_us" in r else "",
                r.get("skipped") or "diverged" * r["diverged"],
            ]
            for r in c["chains"]
        ]
        exponents = c["exponents"]
        rows.append(
            [
                "exponent (n ≥ 8)",
                "",
                exponents["compile_s"],
                exponents["compiled_us"],
                exponents["python_us"],
                "",
                "",
            ]
        )
        header = ["n", "params", "compile [s]", "compiled step [µs]", "Python step [µs]"]
        parts.append(table([*header, "speed-up", "note"], rows))
    return "\n\n".join(parts)


if __name__ == "__main__":
    sys.exit(main())

"""Cost growth with the joint count: random revolute chains of n = 2 … 60 joints, Python loop.

Per chain (``_setups.chain``: random axes, offsets and link frames, valid inertias, loaded
with ``Robot.from_urdf``): the controller step and the Pinocchio floor as in ``steps.py``,
and one RK4 step of the Python loop (median over closed loops of 200 steps; ``--quick``: 30
steps, one run). The exponents are the slopes of log time against log n for n ≥ 8 (where
the constant Python overhead stops dominating); ``benchmarks/results/scaling.png`` is the
log-log plot. ``--quick``: n up to 32.

    python benchmarks/scaling.py [--quick]
"""

from __future__ import annotations

import statistics
import sys
from typing import Any

from _harness import RESULTS, main, per_call_us, table
from _setups import DT, chain, fitted_exponent, floor_calls, step_state

import pinadapt

SIZES = (2, 4, 8, 16, 32, 60)
COLUMNS = ("controller_us", "rk4_us", "floor_us", "aba_us")


def rk4_step_us(setup: Any, steps: int, backend: str = "python") -> tuple[float, bool]:
    """Wall time of one RK4 step [µs] over a closed loop of ``steps`` (and whether it diverged)."""
    try:
        return setup.run(steps * DT, backend=backend).summary.wall_time_s / steps * 1e6, False
    except pinadapt.DivergenceError as error:  # keep what ran
        partial = error.partial.summary
        return partial.wall_time_s / max(1, partial.steps) * 1e6, True


def chain_row(n: int, quick: bool) -> dict[str, Any]:
    """One chain's controller step, RK4 step and Pinocchio floor."""
    setup = chain(n)
    q, qdot, desired, theta = step_state(setup)
    controller = setup.controller
    two, aba = floor_calls(setup.robot)
    setup.run(5 * DT)  # warm-up
    runs = [rk4_step_us(setup, 30 if quick else 200) for _ in range(1 if quick else 3)]
    return {
        "n": n,
        "parameters": len(controller.parameterization.names),
        "controller_us": per_call_us(lambda: controller(q, qdot, desired, theta), quick),
        "rk4_us": statistics.median(r[0] for r in runs),
        "floor_us": per_call_us(two, quick),
        "aba_us": per_call_us(aba, quick),
        "diverged": any(r[1] for r in runs),
    }


def chains(quick: bool) -> dict[str, Any]:
    """Every chain (``--quick``: up to n = 32), the fitted exponents, and the plot."""
    rows = [chain_row(n, quick) for n in (SIZES[:5] if quick else SIZES)]
    sizes = [r["n"] for r in rows]
    slopes = {k: fitted_exponent(sizes, [r[k] for r in rows]) for k in COLUMNS}
    plot(rows, slopes)
    return {"chains": rows, "exponents": slopes}


CASES = {"chains": chains}


def plot(rows: list[dict[str, Any]], slopes: dict[str, float | None]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    sizes = [r["n"] for r in rows]
    fig, ax = plt.subplots(figsize=(7.0, 6.0))
    curves = (
        ("rk4_us", "one RK4 step (4 controller calls + 4 aba + log)", "o-"),
        ("controller_us", "controller step", "s-"),
        ("floor_us", "floor: 2 × computeJointTorqueRegressor", "^--"),
        ("aba_us", "pin.aba", "v--"),
    )
    for key, label, style in curves:
        slope = slopes[key]
        ax.loglog(
            sizes,
            [r[key] for r in rows],
            style,
            label=label + ("" if slope is None else f" (slope {slope:.2f})"),
        )
    last = rows[-1]["rk4_us"]
    for power, style in ((1, ":"), (2, "-.")):
        guide = [last * (n / sizes[-1]) ** power for n in sizes]
        ax.loglog(sizes, guide, style, color="grey", linewidth=0.8, label=f"∝ n^{power}")
    ax.set_xticks(sizes)
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("joints n (random revolute chain)")
    ax.set_ylabel("time [µs]")
    ax.set_title("pinadapt cost growth (slopes fitted for n ≥ 8)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)
    fig.tight_layout()
    RESULTS.mkdir(exist_ok=True)
    fig.savefig(RESULTS / "scaling.png", dpi=120)
    plt.close(fig)


def render(cases: dict[str, Any]) -> str:
    c = cases["chains"]
    rows = [
        [r["n"], r["parameters"], *(r[k] for k in COLUMNS), "diverged" * r["diverged"]]
        for r in c["chains"]
    ]
    rows.append(["exponent (n ≥ 8)", "", *(c["exponents"][k] for k in COLUMNS), ""])
    header = ["n", "base params", "controller step [µs]", "RK4 step [µs]"]
    return table([*header, "floor 2× regressor [µs]", "pin.aba [µs]", "note"], rows)


if __name__ == "__main__":
    sys.exit(main())

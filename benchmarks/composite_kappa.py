"""The composite law's prediction weight κ in the sampled loops (not timed): no κ fits every arm.

The scenario matrix's composite cells fail most in the sampled loops (``matrix.py``). This
measures why: the matrix's 10 s scenarios (``pinadapt run`` defaults, a 1 kg payload at 4 s,
0.1 kg on so101) in its ``zoh`` (1 kHz, torque held) and ``filtered`` (that + 1e-4 rad
position noise + a 50 Hz velocity filter) loops, with the composite law at each κ of
:data:`KAPPAS` (``--law-option kappa=…``; the default is 100) against the gradient law of the
same cell. Per cell and κ: the after-payload RMS over the gradient law's and the parameter
error ‖θ̂ − θ‖ over the gradient law's (the matrix's ``composite_rms`` ≤ 1 and
``composite_parameters`` ≤ ⅓), or ``diverged``.

What it showed when written (see benchmarks/README.md): a large arm diverges after the payload
at the default κ in the ZOH loop (UR10: κ ≥ 30) and runs at κ ≤ 10, while a light one needs a
large κ (SO-101's parameter error is 2 × gradient's at κ = 1, 0.55 × at 100) and some diverge
at a small one (kinova and xArm7 at κ = 1, where the least-squares gain has grown in the
directions the motion leaves unexcited). No κ passes both checks on every arm.

    python benchmarks/composite_kappa.py [--quick] [sampled]
"""

from __future__ import annotations

import math
import sys
import warnings
from typing import Any

from _harness import main, table

#: The prediction weights compared (the composite law's default is 100).
KAPPAS = (1.0, 3.0, 10.0, 30.0, 100.0)
#: The matrix's arms and payloads [kg].
ARMS = {
    "kinova": 1.0,
    "panda": 1.0,
    "planar_2r": 1.0,
    "so101": 0.1,
    "ur3": 1.0,
    "ur5": 1.0,
    "ur10": 1.0,
    "xarm7": 1.0,
    "z1": 1.0,
}
#: The figures of a row compared: the after-payload RMS [rad] and ‖θ̂ − θ‖ at the end.
FIGURES = ("rms_after", "parameter_error")
#: The matrix's sampled loops (benchmarks/matrix.toml).
LOOPS = {
    "zoh": {"control_rate": 1000.0},
    "filtered": {"control_rate": 1000.0, "position_noise": 1e-4, "velocity_filter": 50.0},
}


def _run(settings: dict[str, Any]) -> dict[str, Any]:
    from pinadapt.scenario import scenario_id
    from pinadapt.sweeps.runner import run_task

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the arms' own warnings are the matrix's to report
        row = run_task(settings, scenario_id(settings), (), None)
    numbers = {k: float(row[k]) if row[k] not in ("", None) else math.nan for k in FIGURES}
    return {"status": row["status"], **numbers}


def sampled(quick: bool) -> dict[str, Any]:
    arms = ("panda", "so101", "ur10") if quick else tuple(ARMS)
    cells: dict[str, Any] = {}
    for arm in arms:
        base = {"robot": arm, "payload_mass": ARMS[arm], "t_final": 10.0}
        for loop, options in LOOPS.items():
            gradient = _run({**base, **options, "law": "gradient"})
            row: dict[str, Any] = {"gradient": gradient}
            for kappa in KAPPAS:
                run = _run({**base, **options, "law": "composite", "law_options": {"kappa": kappa}})
                run["rms_ratio"] = run["rms_after"] / gradient["rms_after"]
                run["parameter_ratio"] = run["parameter_error"] / gradient["parameter_error"]
                run["passes"] = (
                    run["status"] == "ok"
                    and run["rms_ratio"] <= 1.0
                    and run["parameter_ratio"] <= 1 / 3
                )
                row[f"{kappa:g}"] = run
            cells[f"{arm}/{loop}"] = row
    return {"kappas": list(KAPPAS), "cells": cells}


CASES = {"sampled": sampled}


def _cell(run: dict[str, Any]) -> str:
    if run["status"] != "ok":
        return "diverged" if run["status"] == "diverged" else run["status"]
    mark = " ✓" if run["passes"] else ""
    return f"{run['rms_ratio']:.2f} / {run['parameter_ratio']:.2f}{mark}"


def render(cases: dict[str, Any]) -> str:
    if "sampled" not in cases:
        return ""
    c = cases["sampled"]
    header = ["arm / loop", *(f"κ = {k:g}" for k in c["kappas"])]
    rows = [
        [name, *(_cell(row[f"{k:g}"]) for k in c["kappas"])] for name, row in c["cells"].items()
    ]
    note = (
        "Each cell: composite / gradient after-payload RMS, then parameter error "
        "(✓: both checks of the matrix pass, ≤ 1 and ≤ ⅓)."
    )
    return f"{note}\n\n{table(header, rows)}"


if __name__ == "__main__":
    sys.exit(main())

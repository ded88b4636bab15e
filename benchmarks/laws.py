#!/usr/bin/env python
"""Adaptation laws measured against the numbers of issue 10 (not timed; convergence figures).

Usage::

    python benchmarks/laws.py           # replay --physical: gradient, Γ = I, composite
    python benchmarks/laws.py --panda   # also Panda, 20 s, composite on the base parameters
    python benchmarks/laws.py --json out.json

Prints one table per scenario; the ratios the issue asks for are computed here from the runs.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

import numpy as np

import pinadapt
from pinadapt.lesson.experiment import physical_lesson_experiment

#: The composite law's options used here (its defaults: κ = 100, λ_f = 15, λ0 = 2).
COMPOSITE: dict[str, Any] = {}


def _error_at(result: Any, t: float) -> float:
    i = int(np.argmin(np.abs(result.t - t)))
    return float(np.linalg.norm(result.theta_hat[i] - result.theta_true[i]))


def replay(options: dict[str, Any]) -> dict[str, Any]:
    """Gradient, gradient with Γ = I, composite on the scenario of `replay --physical`."""
    runs = {
        "gradient": physical_lesson_experiment(),
        "gradient:Gamma=1": physical_lesson_experiment(law_options={"Gamma": 1.0}),
        "composite": physical_lesson_experiment(law="composite", law_options=options),
    }
    out: dict[str, Any] = {}
    for label, setup in runs.items():
        start = time.perf_counter()
        result = setup.run(lyapunov=False)
        out[label] = {
            "rms_after": result.summary.rms_after.tolist(),
            "parameter_error_8s": _error_at(result, 8.0),
            "wall_s": time.perf_counter() - start,
        }
        print(f"  {label}: {out[label]}", file=sys.stderr)
    base = out["gradient"]
    comp = out["composite"]
    out["ratios"] = {
        "rms_after_composite_over_gradient": (
            np.array(comp["rms_after"]) / np.array(base["rms_after"])
        ).tolist(),
        "parameter_error_composite_over_gradient": comp["parameter_error_8s"]
        / base["parameter_error_8s"],
    }
    return out


def panda(options: dict[str, Any], t_final: float = 20.0) -> dict[str, Any]:
    """Composite on Panda's base parameters with the default exciting trajectory, 20 s."""
    robot = pinadapt.Robot.from_example("panda")
    setup = pinadapt.arm_experiment(
        robot, t_final=t_final, law="composite", law_options=options, initial_scale=0.7
    )
    result = setup.run(lyapunov=False, log_every=100)
    truth, estimate = result.theta_true[-1], result.theta_hat[-1]
    relative = np.abs(estimate - truth) / np.maximum(np.abs(truth), 1e-9)
    # Excited: the parameter's column carries at least 1 % of the mean information along the
    # desired motion (normalised by the parameter's own scale).
    param = setup.controller.parameterization
    W = np.zeros((len(param.names),) * 2)
    for t in np.linspace(0.0, t_final, 400):
        point = setup.trajectory(float(t))
        Y = param(robot.configuration(point.q), point.qdot, point.qdot, point.qddot)
        W += Y.T @ Y
    scale = np.maximum(np.abs(truth), 1e-3)
    information = np.diag(W) * scale**2
    excited = information >= 1e-2 * float(np.mean(information))
    within = relative[excited] <= 0.10
    return {
        "excited": int(excited.sum()),
        "of": len(truth),
        "excited_within_10pct": int(within.sum()),
        "worst_excited_relative_error": float(relative[excited].max()),
        "wall_s": result.summary.wall_time_s,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--panda", action="store_true")
    parser.add_argument("--json")
    args = parser.parse_args()
    report: dict[str, Any] = {"composite": COMPOSITE, "replay_physical": replay(COMPOSITE)}
    if args.panda:
        report["panda"] = panda(COMPOSITE)
    text = json.dumps(report, indent=2)
    print(text)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as file:
            file.write(text + "\n")


if __name__ == "__main__":
    main()

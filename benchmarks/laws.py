"""Adaptation laws compared on convergence (not timed): gradient against composite.

Cases:

- ``replay_physical``: the scenario of ``pinadapt replay --physical`` (the 2R through
  Pinocchio, 0.5 kg at the tip at 3 s, 8 s) with the gradient law, the gradient law with
  Γ = I, and the composite law with its defaults. Per run: the after-payload RMS tracking error
  per joint and ‖θ̂ − θ‖ at 8 s; the ratios composite / gradient.
- ``panda``: the composite law on the Panda's base parameters with the default exciting
  trajectory, θ̂(0) = 0.7·θ, 20 s (``--quick``: 5 s). The excited parameters are those whose
  column carries at least 1 % of the mean information along the desired motion (normalised
  by the parameter's own size); reported: how many, and how many of them end within 10 %.

    python benchmarks/laws.py [--quick] [replay_physical panda]
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
from _harness import Target, main, table

import pinadapt
from pinadapt.simulation.options import PriorOptions

TARGETS = (
    Target(
        "`replay --physical`: composite / gradient ‖θ̂ − θ‖ at 8 s",
        "replay_physical.ratios.parameter_error",
        "<=",
        1 / 3,
        "",
    ),
    Target(
        "`replay --physical`: composite / gradient (Γ = I) ‖θ̂ − θ‖ at 8 s",
        "replay_physical.ratios.parameter_error_gamma_1",
        "<=",
        1 / 2,
        "",
    ),
    Target(
        "`replay --physical`: composite / gradient after-payload RMS, worst joint",
        "replay_physical.ratios.rms_after_worst",
        "<=",
        1 / 5,
        "",
    ),
)


def _error_at(result: Any, t: float) -> float:
    i = int(np.argmin(np.abs(result.t - t)))
    return float(np.linalg.norm(result.theta_hat[i] - result.theta_true[i]))


def replay_physical(quick: bool) -> dict[str, Any]:
    experiments = {
        "gradient": pinadapt.physical_lesson_experiment(),
        "gradient_gamma_1": pinadapt.physical_lesson_experiment(law_options={"Gamma": 1.0}),
        "composite": pinadapt.physical_lesson_experiment(law="composite"),
    }
    out: dict[str, Any] = {}
    for label, experiment in experiments.items():
        result = experiment.run(lyapunov=False)
        out[label] = {
            "rms_after": result.summary.rms_after.tolist(),
            "parameter_error_8s": _error_at(result, 8.0),
        }
    composite = out["composite"]
    out["ratios"] = {
        "rms_after": np.divide(composite["rms_after"], out["gradient"]["rms_after"]).tolist(),
        "parameter_error": composite["parameter_error_8s"] / out["gradient"]["parameter_error_8s"],
        "parameter_error_gamma_1": composite["parameter_error_8s"]
        / out["gradient_gamma_1"]["parameter_error_8s"],
    }
    out["ratios"]["rms_after_worst"] = max(out["ratios"]["rms_after"])
    return out


def panda(quick: bool) -> dict[str, Any]:
    robot = pinadapt.Robot.from_example("panda")
    t_final = 5.0 if quick else 20.0
    experiment = pinadapt.arm_experiment(
        robot, t_final=t_final, law="composite", prior=PriorOptions(initial_scale=0.7)
    )
    result = experiment.run(lyapunov=False, log_every=100)
    truth, estimate = result.theta_true[-1], result.theta_hat[-1]
    relative = np.abs(estimate - truth) / np.maximum(np.abs(truth), 1e-9)
    parameterization = experiment.controller.parameterization
    W = np.zeros((len(parameterization.names),) * 2)
    for t in np.linspace(0.0, t_final, 400):
        point = experiment.trajectory(float(t))
        Y = parameterization(robot.configuration(point.q), point.qdot, point.qdot, point.qddot)
        W += Y.T @ Y
    information = np.diag(W) * np.maximum(np.abs(truth), 1e-3) ** 2
    excited = information >= 1e-2 * float(np.mean(information))
    return {
        "t_final": t_final,
        "parameters": len(truth),
        "excited": int(excited.sum()),
        "excited_within_10pct": int((relative[excited] <= 0.10).sum()),
        "worst_excited_relative_error": float(relative[excited].max()),
    }


CASES = {"replay_physical": replay_physical, "panda": panda}


def render(cases: dict[str, Any]) -> str:
    parts = []
    if "replay_physical" in cases:
        c = cases["replay_physical"]
        labels = {
            "gradient": "gradient",
            "gradient_gamma_1": "gradient, Γ = I",
            "composite": "composite",
        }
        rows = [[labels[k], *c[k]["rms_after"], c[k]["parameter_error_8s"]] for k in labels]
        r = c["ratios"]
        rows.append(["composite / gradient", *r["rms_after"], r["parameter_error"]])
        rows.append(["composite / gradient (Γ = I)", "", "", r["parameter_error_gamma_1"]])
        header = ["`replay --physical`", "after-payload RMS, joint 1 [rad]", "joint 2 [rad]"]
        parts.append(table([*header, "‖θ̂ − θ‖ at 8 s"], rows))
    if "panda" in cases:
        c = cases["panda"]
        rows = [
            [
                c["t_final"],
                c["parameters"],
                c["excited"],
                c["excited_within_10pct"],
                c["worst_excited_relative_error"],
            ]
        ]
        header = ["Panda composite, simulated [s]", "base params", "excited"]
        parts.append(table([*header, "excited within 10 %", "worst excited rel. error"], rows))
    return "\n\n".join(parts)


if __name__ == "__main__":
    sys.exit(main())

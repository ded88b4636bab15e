#!/usr/bin/env python
"""Physically consistent adaptation on the Panda carrying a payload (not timed: estimates).

A 1 kg payload at ``panda_link8`` with its centre of mass at (0.02, 0.01, 0.05) m, carried from
t = 0, the sum-of-sines trajectory (``trajectory="sines"``), the URDF's values as prior for
``--adapt standard`` (``prior="true"``), gains from ``suggest_gains`` with λ = 5, κ = 20,
ρ = 1 (pinned here), dt = 1 ms, 20 s (``--quick``: 8 s), every 10th step logged. ``bregman``
starts from the payload prior of ``PayloadParameterization.default_prior()`` (a 0.1 kg uniform
sphere of radius 0.1 m at the frame origin) with its defaults (γ = 1000, Γ the suggested gain)
and no box; ``gradient`` from the same prior with ``arm_experiment``'s box. Cases:

- ``bregman-payload``: ``--law bregman --adapt payload`` with a point-mass payload (what the
  command line attaches; its true pseudo-inertia is singular, so V is infinite);
- ``bregman-payload-sphere``: the same with a 1 kg sphere of radius 3.16 cm (inertia
  4e-4 kg·m² about its centre), so that the log-det divergence, hence V, is finite;
- ``gradient-payload``: the Euclidean gradient law on the same 10 parameters;
- ``gradient-standard``: the gradient law on all 70 standard parameters;
- ``bregman-standard`` (only when named: slow): bregman on all 70 standard parameters.

Per run: the payload's mass and COM errors at 8 s and at the end, the share of logged steps at
which every adapted body's pseudo-inertia is positive definite (``physical``), the largest
rise of V between logged steps, and the wall time.

    python benchmarks/bregman.py [--quick] [bregman-payload ... bregman-standard]
"""

from __future__ import annotations

import dataclasses
import sys
import time
from typing import Any

import numpy as np
from _harness import Target, main, table

import pinadapt
from pinadapt import Payload, PayloadEvent, PinocchioPlant, consistent_fraction
from pinadapt.control.adaptation.options import LawOptions
from pinadapt.control.gains import GainOptions
from pinadapt.simulation.options import PayloadOptions

LINK = "panda_link8"
MASS = 1.0
COM = (0.02, 0.01, 0.05)
SPHERE_INERTIA = 4e-4  # [kg·m²] about the COM: a 1 kg uniform sphere of radius 3.16 cm
RUNS: dict[str, tuple[str, str, float]] = {  # law, adapt, payload inertia
    "bregman-payload": ("bregman", "payload", 0.0),
    "bregman-payload-sphere": ("bregman", "payload", SPHERE_INERTIA),
    "gradient-payload": ("gradient", "payload", 0.0),
    "gradient-standard": ("gradient", "standard", 0.0),
    "bregman-standard": ("bregman", "standard", 0.0),  # not in the default set (slow)
}
DEFAULT = tuple(name for name in RUNS if name != "bregman-standard")
TARGETS = (
    Target(
        "bregman payload: physically consistent share of logged steps",
        "bregman-payload.physically_consistent_fraction",
        ">=",
        1.0,
        "",
    ),
    Target(
        "bregman payload: mass error at the end", "bregman-payload.mass_error_final", "<=", 0.05, ""
    ),
    Target(
        "bregman payload: COM error at the end",
        "bregman-payload.com_error_final_m",
        "<=",
        0.01,
        "m",
    ),
)


def _experiment(law: str, adapt: str, inertia: float, t_final: float) -> Any:
    robot = pinadapt.Robot.from_example("panda")
    ex = pinadapt.arm_experiment(
        robot,
        t_final=t_final,
        trajectory="sines",
        prior="true",
        payload=PayloadOptions(mass=MASS, link=LINK, com=COM, time=0.0),
        law=LawOptions(law=law, adapt=adapt),
        # Pinned (see the module docs): sum of sines, nominal prior, λ = 5, κ = 20, ρ = 1.
        gains=GainOptions(bandwidth=5.0, damping_rate=20.0, adaptation_rate=1.0),
    )
    if inertia:
        payload = Payload(mass=MASS, link=LINK, com=np.array(COM), inertia=inertia * np.eye(3))
        event = PayloadEvent(0.0, payload)
        ex = dataclasses.replace(ex, plant=PinocchioPlant(robot, [event]), payload=event)
    return ex


def _payload_errors(ex: Any, theta: np.ndarray) -> tuple[float, float] | tuple[None, None]:
    physical = getattr(ex.controller.parameterization, "physical", None)
    if physical is None:
        return None, None
    estimate = physical(theta)
    return abs(estimate.mass - MASS) / MASS, float(np.linalg.norm(estimate.com - np.array(COM)))


def measure(name: str, t_final: float) -> dict[str, Any]:
    """One run's figures."""
    law, adapt, inertia = RUNS[name]
    ex = _experiment(law, adapt, inertia, t_final)
    start = time.perf_counter()
    result = ex.run(log_every=10)
    wall = time.perf_counter() - start
    at8 = int(np.argmin(np.abs(result.t - min(8.0, t_final))))
    mass8, com8 = _payload_errors(ex, result.theta_hat[at8])
    mass, com = _payload_errors(ex, result.theta_hat[-1])
    bodies = ex.controller.parameterization.bodies
    out = {
        "run": name,
        "law": law,
        "adapt": adapt,
        "payload_inertia": inertia,
        "t_final": t_final,
        "mass_error_8s": mass8,
        "com_error_8s_m": com8,
        "mass_error_final": mass,
        "com_error_final_m": com,
        "physically_consistent_fraction": consistent_fraction(result.theta_hat, bodies),
        "lyapunov_max_rise": result.summary.lyapunov_max_rise,
        "lyapunov_initial": float(result.lyapunov[0]),
        "rms_max": float(np.max(result.summary.rms_after)),
        "wall_time_s": wall,
    }
    if getattr(ex.controller.parameterization, "physical", None) is not None:
        out["payload_estimate"] = ex.controller.parameterization.physical(
            result.theta_hat[-1]
        ).as_dict()
    return out


def run_case(name: str) -> Any:
    return lambda quick: measure(name, 8.0 if quick else 20.0)


CASES = {name: run_case(name) for name in RUNS}


def _percent(value: float | None) -> str:
    return "n/a" if value is None else f"{100 * value:.2f} %"


def _mm(value: float | None) -> str:
    return "n/a" if value is None else f"{1000 * value:.1f} mm"


def render(cases: dict[str, Any]) -> str:
    rows = [
        [
            name,
            f"{c['law']}, {c['adapt']}",
            _percent(c["mass_error_8s"]),
            _mm(c["com_error_8s_m"]),
            _percent(c["mass_error_final"]),
            _mm(c["com_error_final_m"]),
            f"{c['physically_consistent_fraction']:.4f}",
            c["lyapunov_max_rise"],
            c["wall_time_s"],
        ]
        for name, c in cases.items()
    ]
    end = f"{next(iter(cases.values()))['t_final']:g} s"
    header = ["run", "law, adapt", "mass err 8 s", "COM err 8 s", f"mass err {end}"]
    return table([*header, f"COM err {end}", "physical", "V rise", "wall [s]"], rows)


if __name__ == "__main__":
    sys.exit(main())

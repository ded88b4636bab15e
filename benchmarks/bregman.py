#!/usr/bin/env python
"""Physically consistent adaptation on the Panda: issue 10's payload figures (not timed).

A 1 kg payload at ``panda_link8`` with its centre of mass at (0.02, 0.01, 0.05) m, carried from
t = 0, the default exciting sum of sines, dt = 1 ms, 20 s. Runs:

- ``bregman-payload``: ``--law bregman --adapt payload`` with a point-mass payload (what the
  command line attaches; its true pseudo-inertia is singular, so V is infinite and unlogged);
- ``bregman-payload-sphere``: the same with a 1 kg sphere of radius 3.16 cm (inertia
  4e-4 kg·m² about its centre), so that the log-det divergence, hence V, is finite;
- ``gradient-payload``: the Euclidean gradient law on the same 10 parameters;
- ``gradient-standard``: the gradient law on all 70 standard parameters (its consistency);
- ``bregman-standard`` (only when asked for): bregman on all 70 standard parameters.

Usage::

    python benchmarks/bregman.py                       # all runs, 20 s each
    python benchmarks/bregman.py --runs bregman-payload --t-final 8
    python benchmarks/bregman.py --json benchmarks/results-bregman.json

Prints, per run, the payload's mass and COM errors at 8 s and at the end, the share of logged
steps at which every adapted body is physical, the largest rise of V and the wall time.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from typing import Any

import numpy as np

import pinadapt
from pinadapt.model.payload import Payload, PayloadEvent
from pinadapt.model.pseudo_inertia import consistent_fraction
from pinadapt.simulation.plant import PinocchioPlant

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
DEFAULT_RUNS = tuple(name for name in RUNS if name != "bregman-standard")


def _experiment(law: str, adapt: str, inertia: float, t_final: float) -> Any:
    robot = pinadapt.Robot.from_example("panda")
    ex = pinadapt.arm_experiment(
        robot,
        t_final=t_final,
        payload_mass=MASS,
        payload_link=LINK,
        payload_com=COM,
        payload_time=0.0,
        law=law,
        adapt=adapt,
        # The scenario as measured (issue 10: the former defaults): sum of sines, nominal
        # prior for base/standard, gains λ = 5, κ = 20, ρ = 1.
        trajectory="sines",
        prior="true",
        bandwidth=5.0,
        damping_rate=20.0,
        adaptation_rate=1.0,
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


def _fmt(value: Any, spec: str) -> str:
    return "n/a" if value is None else format(value, spec)


def main(argv: list[str] | None = None) -> int:
    """Run the selected runs and print one table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--runs", default=",".join(DEFAULT_RUNS), help=f"comma-separated, of {', '.join(RUNS)}"
    )
    parser.add_argument("--t-final", type=float, default=20.0, help="duration [s]")
    parser.add_argument("--json", help="write the figures here")
    args = parser.parse_args(argv)
    print(
        f"{'run':24s} {'mass@8s':>8s} {'COM@8s':>8s} {'mass':>8s} {'COM [m]':>8s}"
        f" {'physical':>8s} {'V rise':>10s} {'wall [s]':>8s}",
        flush=True,
    )
    rows = []
    for name in args.runs.split(","):
        r = measure(name, args.t_final)
        rows.append(r)
        print(
            f"{r['run']:24s} {_fmt(r['mass_error_8s'], '8.2%')} {_fmt(r['com_error_8s_m'], '8.4f')}"
            f" {_fmt(r['mass_error_final'], '8.2%')} {_fmt(r['com_error_final_m'], '8.4f')}"
            f" {r['physically_consistent_fraction']:8.4f} {_fmt(r['lyapunov_max_rise'], '10.2e')}"
            f" {r['wall_time_s']:8.0f}",
            flush=True,
        )
        if args.json:  # after every run, so that a long session keeps what it measured
            with open(args.json, "w", encoding="utf-8") as file:
                json.dump(rows, file, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())

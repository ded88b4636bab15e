"""The Panda arm picks up an unknown 0.5 kg payload and learns it online.

The controller adapts the arm's 43 base parameters, starting from the URDF's nominal values
(it knows the arm, not the payload); at t = 2 s a 0.5 kg mass is fixed to the hand of the true
arm. The tracking error jumps, then recovers as the estimate absorbs the payload.

    python examples/panda_payload.py [--out DIR] [--t-final T]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pinadapt import Robot, arm_experiment
from pinadapt.plots import plot_parameters, plot_tracking
from pinadapt.simulation.options import PayloadOptions


def rms(e: np.ndarray) -> float:
    return float(np.sqrt(np.mean(e**2)))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("pinadapt-runs/example-panda"))
    parser.add_argument("--t-final", type=float, default=5.0)
    args = parser.parse_args(argv)

    robot = Robot.from_example("panda")
    payload_time = min(2.0, 0.4 * args.t_final)
    experiment = arm_experiment(
        robot,
        t_final=args.t_final,
        payload=PayloadOptions(mass=0.5, link="panda_hand", time=payload_time),
    )
    result = experiment.run()
    t, e = result.t, result.e
    window = min(1.0, (args.t_final - payload_time) / 2)
    after = rms(e[(t >= payload_time) & (t < payload_time + window)])
    last = rms(e[t >= args.t_final - window])
    print(f"{robot.name}: {len(result.parameter_names)} base parameters adapted")
    print(f"RMS error in the {window:g} s after the payload: {after:.3e} rad")
    print(f"RMS error in the last {window:g} s:            {last:.3e} rad")
    print("peak |tau| per joint [N·m]:", np.round(result.summary.peak_tau, 2))
    inside = np.all(
        (result.theta_hat >= experiment.controller.lower - 1e-12)
        & (result.theta_hat <= experiment.controller.upper + 1e-12)
    )
    print("estimate stayed inside its bounds:", bool(inside))

    out = args.out

    out.mkdir(parents=True, exist_ok=True)
    plot_tracking(out / "tracking.png", result, title="Panda tracking, 0.5 kg payload")
    plot_parameters(out / "parameters.png", result, title="Panda base-parameter estimates")
    print(f"plots in {out}/")


if __name__ == "__main__":
    main()

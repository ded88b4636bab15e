"""Measurement: Panda + 1 kg with a loop like the robot's, against the ideal run.

Runs ``arm_experiment(panda, payload_mass=1)`` (10 s, payload at 4 s) ideally and with the
controller at 1 kHz, 1e-4 rad position noise, a 50 Hz second-order velocity filter and the
URDF's torque limits, and prints the after-payload RMS tracking error of each, the peak
|τ| against the limits, the share of saturated control periods and the measurement-induced
torque noise. Gains: the experiment's default ones, and the ones limited to what the
filter carries (``LoopOptions.rate_limit``, what ``pinadapt run`` uses with these flags).

    python benchmarks/hardware_loop.py [--t-final T] [--save FILE.json]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from pinadapt import Robot, arm_experiment
from pinadapt.control.actuators import effort_limits
from pinadapt.exceptions import DivergenceError
from pinadapt.simulation.hardware import LoopOptions, with_loop

HARDWARE = LoopOptions(
    control_rate=1000.0, position_noise=1e-4, velocity_filter=50.0, torque_limits="urdf"
)


def run(robot: Robot, t_final: float, options: LoopOptions, rate_limit: float | None) -> dict:
    """One run's numbers (``diverged`` if it blew up)."""
    ex = with_loop(
        arm_experiment(
            robot, payload_mass=1.0, t_final=t_final, trajectory="sines", rate_limit=rate_limit
        ),
        options,
    )
    start = time.perf_counter()
    try:
        result = ex.run(lyapunov=False)
    except DivergenceError as error:
        return {"diverged": str(error)}
    s = result.summary
    return {
        "after_rms_norm": float(np.linalg.norm(s.rms_after)),
        "rms_after": s.rms_after.tolist(),
        "peak_tau": s.peak_tau.tolist(),
        "saturated_fraction": s.saturated_fraction,
        "torque_noise_rms": None if s.torque_noise_rms is None else s.torque_noise_rms.tolist(),
        "wall_s": time.perf_counter() - start,
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-final", type=float, default=10.0)
    parser.add_argument("--save", type=Path)
    args = parser.parse_args(argv)
    robot = Robot.from_example("panda")
    limit = HARDWARE.rate_limit(1e-3)
    rows = {
        "ideal, default gains": run(robot, args.t_final, LoopOptions(), None),
        "hardware, default gains": run(robot, args.t_final, HARDWARE, None),
        "ideal, filter-limited gains": run(robot, args.t_final, LoopOptions(), limit),
        "hardware, filter-limited gains": run(robot, args.t_final, HARDWARE, limit),
    }
    limits = effort_limits(robot)
    for name, row in rows.items():
        if "diverged" in row:
            print(f"{name:32s} diverged: {row['diverged']}")
            continue
        within = all(p <= lim for p, lim in zip(row["peak_tau"], limits, strict=True))
        noise = row["torque_noise_rms"]
        noise_text = None if not noise else np.round(noise, 3).tolist()
        print(
            f"{name:32s} after-payload RMS {row['after_rms_norm']:.4g} rad,"
            f" |τ| within limits: {within}, saturated {row['saturated_fraction']},"
            f" torque noise RMS {noise_text}"
        )
    for gains in ("default gains", "filter-limited gains"):
        ideal, hw = rows[f"ideal, {gains}"], rows[f"hardware, {gains}"]
        if "diverged" not in ideal and "diverged" not in hw:
            ratio = hw["after_rms_norm"] / ideal["after_rms_norm"]
            print(f"ratio hardware / ideal ({gains}): {ratio:.3g}")
    hw, ideal = rows["hardware, filter-limited gains"], rows["ideal, default gains"]
    if "diverged" not in hw:
        print(
            "ratio hardware (filter-limited gains) / ideal (default gains):"
            f" {hw['after_rms_norm'] / ideal['after_rms_norm']:.3g}"
        )
    if args.save:
        args.save.write_text(json.dumps(rows, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()

"""A loop like the robot's against the ideal loop: Panda + 1 kg, the defaults of ``pinadapt run``.

The ``panda`` case runs the experiment of ``pinadapt run panda --payload-mass 1`` (10 s,
payload at 4 s; ``--quick``: 5 s) twice, built as ``run`` builds it (``arm_experiment`` given
the loop, so that the gains keep their margin in it):

- ``ideal``: the continuous loop;
- ``hardware``: the controller at 1 kHz with 1e-4 rad position noise, a 50 Hz second-order
  velocity filter and the URDF's torque limits (``--control-rate 1000 --position-noise 1e-4
  --velocity-filter 50 --torque-limits urdf``).

Per run: the after-payload RMS tracking error (norm over the joints), whether the peak |τ|
stays within the URDF's limits, the share of saturated control periods, the torque noise RMS
(the largest joint's) and the wall time (a compile included where the run is compiled);
``ratio`` is the hardware run's RMS over the ideal's.

    python benchmarks/hardware_loop.py [--quick] [panda]
"""

from __future__ import annotations

import sys
import time
from typing import Any

import numpy as np
from _harness import Target, main, table

import pinadapt

HARDWARE = {
    "control_rate": 1000.0,
    "position_noise": 1e-4,
    "velocity_filter": 50.0,
    "torque_limits": "urdf",
}
TARGETS = (
    Target(
        "Panda + 1 kg, 1 kHz, noise, 50 Hz filter, URDF limits: RMS / ideal",
        "panda.ratio",
        "<=",
        3.0,
        "×",
    ),
)


def run(robot: Any, t_final: float, options: Any) -> dict[str, Any]:
    """One run's figures, as ``pinadapt run`` builds the experiment (``diverged`` if it blew up)."""
    from pinadapt.control.actuators import effort_limits

    experiment = pinadapt.arm_experiment(robot, t_final=t_final, payload=1.0, loop=options)
    start = time.perf_counter()
    try:
        s = experiment.run(lyapunov=False).summary
    except pinadapt.DivergenceError as error:
        return {"diverged": str(error), "wall_s": time.perf_counter() - start}
    noise = s.torque_noise_rms
    return {
        "after_rms": float(np.linalg.norm(s.rms_after)),
        "within_limits": bool(np.all(s.peak_tau <= effort_limits(robot) * (1 + 1e-12))),
        "saturated_fraction": s.saturated_fraction,
        "torque_noise_rms_max": None if noise is None else float(np.max(noise)),
        "wall_s": time.perf_counter() - start,
    }


def panda(quick: bool) -> dict[str, Any]:
    robot = pinadapt.Robot.from_example("panda")
    t_final = 5.0 if quick else 10.0
    ideal = run(robot, t_final, pinadapt.LoopOptions())
    hardware = run(robot, t_final, pinadapt.LoopOptions(**HARDWARE))
    both = "after_rms" in ideal and "after_rms" in hardware
    ratio = hardware["after_rms"] / ideal["after_rms"] if both else None
    return {"t_final": t_final, "ideal": ideal, "hardware": hardware, "ratio": ratio}


CASES = {"panda": panda}


def render(cases: dict[str, Any]) -> str:
    c = cases["panda"]
    rows = []
    for name in ("ideal", "hardware"):
        r = c[name]
        if "diverged" in r:
            rows.append([f"Panda + 1 kg, {name}", "diverged", "", "", ""])
            continue
        saturated = r["saturated_fraction"]
        rows.append(
            [
                f"Panda + 1 kg, {name}",
                r["after_rms"],
                r["within_limits"],
                "—" if saturated is None else f"{100 * saturated:.1f} %",
                r["torque_noise_rms_max"] or "—",
            ]
        )
    header = ["run", "after-payload RMS [rad]", "peak \\|τ\\| within limits", "saturated periods"]
    text = table([*header, "torque noise RMS, largest joint [N·m]"], rows)
    ratio = "n/a" if c["ratio"] is None else f"{c['ratio']:.3g} ×"
    return text + f"\n\nHardware / ideal after-payload RMS: {ratio}."


if __name__ == "__main__":
    sys.exit(main())

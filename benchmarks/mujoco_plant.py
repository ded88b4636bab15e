"""Speed of MuJoCo as the plant: mj_step on the Panda, and a 1 kHz loop with the Python controller.

1. ``mj_step`` from Python on ``robots/panda_plant.xml`` (7 joints, armature and damping), with
   the Euler and the RK4 integrator at 1 ms: the bare call (``mujoco.mj_step(model, data)``,
   state kept in ``data``) and ``MujocoPlant.step`` (which also sets the state it is given,
   the torque, and reads the next state in the robot's joint order).
2. A 1 kHz loop for 10 s of simulated time: the deployable ``DigitalController`` (Python;
   example-robot-data's Panda URDF as its model, base parameters, gradient law,
   ``arm_experiment``'s sum of sines, gains limited to what a 50 Hz velocity filter carries
   and the URDF's torque limits, as ``pinadapt run --control-rate 1000 --velocity-filter 50
   --torque-limits urdf`` chooses them; 1e-4 rad of position noise) drives
   ``MujocoPlant.step`` of the plant Panda with a 1 kg payload at 4 s. Reported: the
   real-time factor (simulated / elapsed time), the share of the time spent in
   ``MujocoPlant.step`` and in the bare ``mj_step`` inside it, and the RMS tracking error of
   the last 2 s. The same loop with a ``PinocchioPlant`` stepped by RK4 (four ``pin.aba``) is
   timed for comparison. There is no compiled form of the digital controller's step, so its
   speed with a compiled controller is not measured.

Times are the process's CPU time (``time.process_time``), so that other work on a shared
machine does not count; on an idle machine elapsed time is about the same.

    python benchmarks/mujoco_plant.py [--seconds 10] [--save benchmarks/results/mujoco_plant.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from pinadapt import PayloadEvent, PinocchioPlant, Robot, arm_experiment, point_mass
from pinadapt.control.digital import DigitalController, Sampling
from pinadapt.simulation.mujoco_plant import MujocoPlant
from pinadapt.simulation.options import LoopOptions, PayloadOptions

#: CPU time of this process [s]: on a shared machine it leaves out the time others take.
_clock = time.process_time
ROOT = Path(__file__).resolve().parents[1]
PLANT = ROOT / "robots" / "panda_plant.xml"
DT = 1e-3


def mj_step_cost(integrator: str, steps: int = 20_000, repeats: int = 3) -> dict[str, float]:
    """Microseconds per bare ``mj_step`` and per ``MujocoPlant.step`` (best of ``repeats``)."""
    import mujoco

    plant = MujocoPlant.from_file(PLANT, integrator=integrator)
    model, data = plant.model, plant.data
    data.qpos[:] = [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.7]
    bare, wrapped = [], []
    q, qdot, tau = data.qpos.copy(), np.zeros(7), np.zeros(7)
    for _ in range(repeats):
        start = _clock()
        for _ in range(steps):
            mujoco.mj_step(model, data)
        bare.append((_clock() - start) / steps)
        start = _clock()
        for k in range(steps):
            q, qdot = plant.step(k * DT, q, qdot, tau, DT)
        wrapped.append((_clock() - start) / steps)
    return {"mj_step_us": 1e6 * min(bare), "MujocoPlant_step_us": 1e6 * min(wrapped)}


def _controller(model: Robot, seconds: float) -> tuple[DigitalController, Any]:
    """The deployable controller of ``benchmarks/hardware_loop.py``'s stable configuration.

    ``arm_experiment``'s sum of sines, gains limited to what a 50 Hz velocity filter carries
    and the URDF's torque limits (as ``pinadapt run --control-rate 1000
    --velocity-filter 50 --torque-limits urdf``).
    """
    options = LoopOptions(control_rate=1.0 / DT, velocity_filter=50.0, torque_limits="urdf")
    experiment = arm_experiment(
        model,
        t_final=seconds,
        dt=DT,
        trajectory="sines",
        payload=PayloadOptions(mass=1.0, time=4.0),
        loop=options,
    )
    sampling = Sampling(rate=1.0 / DT, velocity_filter=50.0)
    digital = DigitalController(
        experiment.controller,
        experiment.trajectory,
        theta_hat0=experiment.theta_hat0,
        sampling=sampling,
    )
    return digital, experiment.trajectory


def _pinocchio_step(plant: PinocchioPlant) -> Callable[..., tuple[np.ndarray, np.ndarray]]:
    """One classical RK4 step of the plant under a held torque (the sampled loop's)."""

    def step(t: float, q: np.ndarray, qdot: np.ndarray, tau: np.ndarray, dt: float) -> Any:
        def f(time: float, x: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return v, plant.acceleration(time, x, v, tau)

        k1 = f(t, q, qdot)
        k2 = f(t + dt / 2, q + dt / 2 * k1[0], qdot + dt / 2 * k1[1])
        k3 = f(t + dt / 2, q + dt / 2 * k2[0], qdot + dt / 2 * k2[1])
        k4 = f(t + dt, q + dt * k3[0], qdot + dt * k3[1])
        return (
            q + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
            qdot + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]),
        )

    return step


def closed_loop(plant: Any, model: Robot, seconds: float, seed: int = 0) -> dict[str, float]:
    """The 1 kHz loop of ``DigitalController`` and ``plant.step``; its times and tracking."""
    digital, trajectory = _controller(model, seconds)
    step = plant.step if hasattr(plant, "step") else _pinocchio_step(plant)
    rng = np.random.default_rng(seed)
    q, qdot = np.array(trajectory(0.0).q, dtype=float), np.zeros(model.nv)
    steps = round(seconds / DT)
    errors = np.zeros((steps, model.nv))
    in_plant = 0.0
    start = _clock()
    for k in range(steps):
        t = k * DT
        tau = digital.step(t, q + rng.normal(0.0, 1e-4, model.nv))
        errors[k] = q - trajectory(t).q
        tic = _clock()
        q, qdot = step(t, q, qdot, tau, DT)
        in_plant += _clock() - tic
        if not np.all(np.isfinite(q)):
            return {"diverged_at_s": t}
    elapsed = _clock() - start
    last = errors[-round(2.0 / DT) :]
    return {
        "cpu_s": elapsed,
        "real_time_factor": seconds / elapsed,
        "plant_step_share": in_plant / elapsed,
        "rms_last_2s_rad": float(np.linalg.norm(np.sqrt(np.mean(last * last, axis=0)))),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--save", type=Path)
    args = parser.parse_args(argv)
    import mujoco

    costs = {name: mj_step_cost(name) for name in ("euler", "rk4")}
    for name, cost in costs.items():
        print(f"mj_step {name:5s}: {cost['mj_step_us']:.1f} µs bare, "
              f"{cost['MujocoPlant_step_us']:.1f} µs as MujocoPlant.step")  # fmt: skip
    model = Robot.from_example("panda")
    payload = [PayloadEvent(4.0, point_mass(1.0, "hand", (0.0, 0.0, 0.1)))]
    truth = Robot.from_mjcf(PLANT)
    loops = {
        "MujocoPlant rk4": closed_loop(MujocoPlant(truth, payload), model, args.seconds),
        "MujocoPlant euler": closed_loop(
            MujocoPlant(truth, payload, integrator="euler"), model, args.seconds
        ),
        "PinocchioPlant rk4": closed_loop(PinocchioPlant(truth, payload), model, args.seconds),
    }
    for name, row in loops.items():
        if "diverged_at_s" in row:
            print(f"{name:18s}: diverged at t = {row['diverged_at_s']:.3f} s")
            continue
        integrator = name.split()[-1]
        share = costs[integrator]["mj_step_us"] * 1e-6 * args.seconds / DT / row["cpu_s"]
        row["mj_step_share"] = share if name.startswith("Mujoco") else None
        print(f"{name:18s}: {row['real_time_factor']:.1f}x real time, plant step "
              f"{100 * row['plant_step_share']:.0f} % of the time"
              + (f" (bare mj_step {100 * share:.0f} %)" if name.startswith("Mujoco") else "")
              + f", RMS error of the last 2 s {row['rms_last_2s_rad']:.4f} rad")  # fmt: skip
    if args.save is not None:
        args.save.parent.mkdir(parents=True, exist_ok=True)
        record = {
            "command": "python benchmarks/mujoco_plant.py --save " + str(args.save),
            "seconds": args.seconds,
            "dt": DT,
            "mujoco": mujoco.__version__,
            "python": platform.python_version(),
            "machine": platform.machine(),
            "load_average_before": os.getloadavg(),
            "mj_step": costs,
            "loop_1kHz_digital_controller": loops,
        }
        args.save.write_text(json.dumps(record, indent=2) + "\n")


if __name__ == "__main__":
    main()

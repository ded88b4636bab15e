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
   timed for comparison. Each loop runs with the Python controller step and with the
   compiled one (``DigitalController(backend="compiled")``, the C of ``pinadapt export``).

Times are the process's CPU time (``time.process_time``), so that other work on a shared
machine does not count; on an idle machine elapsed time is about the same.

    python benchmarks/mujoco_plant.py [--quick] [mj_step mujoco_python mujoco_compiled ...]

``--quick``: 5 s loops.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from _harness import ROOT, NotAvailable, Target, main, table

from pinadapt import PayloadEvent, PinocchioPlant, Robot, arm_experiment, point_mass
from pinadapt.control.digital import DigitalController, Sampling
from pinadapt.simulation.mujoco_plant import MujocoPlant
from pinadapt.simulation.options import LoopOptions, PayloadOptions

#: CPU time of this process [s]: on a shared machine it leaves out the time others take.
_clock = time.process_time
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


def _controller(
    model: Robot, seconds: float, backend: str = "python"
) -> tuple[DigitalController, Any]:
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
        backend=backend,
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


def closed_loop(
    plant: Any, model: Robot, seconds: float, backend: str = "python", seed: int = 0
) -> dict[str, float]:
    """The 1 kHz loop of ``DigitalController`` and ``plant.step``; its times and tracking.

    Only the loop is timed: the noise is drawn before it, the tracking error computed after.
    """
    digital, trajectory = _controller(model, seconds, backend)
    step = plant.step if hasattr(plant, "step") else _pinocchio_step(plant)
    q, qdot = np.array(trajectory(0.0).q, dtype=float), np.zeros(model.nv)
    steps = round(seconds / DT)
    noise = np.random.default_rng(seed).normal(0.0, 1e-4, (steps, model.nv))
    positions = np.zeros((steps, model.nv))
    in_plant = 0.0
    start = _clock()
    for k in range(steps):
        t = k * DT
        positions[k] = q
        tau = digital.step(t, q + noise[k])
        tic = _clock()
        q, qdot = step(t, q, qdot, tau, DT)
        in_plant += _clock() - tic
        if k % 1000 == 999 and not np.all(np.isfinite(q)):
            return {"diverged_at_s": t}
    elapsed = _clock() - start
    tail = range(steps - round(2.0 / DT), steps)
    last = np.array([positions[k] - trajectory(k * DT).q for k in tail])
    return {
        "cpu_s": elapsed,
        "real_time_factor": seconds / elapsed,
        "plant_step_share": in_plant / elapsed,
        "rms_last_2s_rad": float(np.linalg.norm(np.sqrt(np.mean(last * last, axis=0)))),
    }


TARGETS = (
    Target("MuJoCo plant, Python controller step", "mujoco_python.real_time_factor", ">=", 20.0,
           "× real time"),
    Target("MuJoCo plant, compiled controller step", "mujoco_compiled.real_time_factor", ">=",
           50.0, "× real time"),
)  # fmt: skip


def mj_step(quick: bool) -> dict[str, Any]:
    """``mj_step`` and ``MujocoPlant.step`` per call, Euler and RK4 at 1 ms."""
    _needs_mujoco()
    steps = 5_000 if quick else 20_000
    return {name: mj_step_cost(name, steps) for name in ("euler", "rk4")}


def _needs_mujoco() -> None:
    try:
        import mujoco as _  # noqa: F401
    except ImportError as error:
        raise NotAvailable("mujoco is not installed (pip install 'pinadapt[mujoco]')") from error


def _loop(engine: str, integrator: str, backend: str, quick: bool) -> dict[str, Any]:
    """The 1 kHz loop on the plant Panda, ``engine`` stepping it, ``backend`` controlling."""
    seconds = 5.0 if quick else 10.0
    model = Robot.from_example("panda")
    payload = [PayloadEvent(4.0, point_mass(1.0, "hand", (0.0, 0.0, 0.1)))]
    truth = Robot.from_mjcf(PLANT)
    if engine == "mujoco":
        _needs_mujoco()
        plant: Any = MujocoPlant(truth, payload, integrator=integrator)
    else:
        plant = PinocchioPlant(truth, payload)
    row: dict[str, Any] = {"seconds": seconds, **closed_loop(plant, model, seconds, backend)}
    if engine == "mujoco" and "cpu_s" in row:
        bare = mj_step_cost(integrator, 5_000)["mj_step_us"]
        row["mj_step_share"] = bare * 1e-6 * seconds / DT / row["cpu_s"]
    return row


CASES = {
    "mj_step": mj_step,
    "mujoco_python": lambda quick: _loop("mujoco", "rk4", "python", quick),
    "mujoco_compiled": lambda quick: _loop("mujoco", "rk4", "compiled", quick),
    "mujoco_euler_compiled": lambda quick: _loop("mujoco", "euler", "compiled", quick),
    "pinocchio_compiled": lambda quick: _loop("pinocchio", "rk4", "compiled", quick),
}
LABELS = {
    "mujoco_python": "MuJoCo RK4, Python controller step",
    "mujoco_compiled": "MuJoCo RK4, compiled controller step",
    "mujoco_euler_compiled": "MuJoCo Euler, compiled controller step",
    "pinocchio_compiled": "Pinocchio RK4 (four `pin.aba`), compiled controller step",
}


def render(cases: dict[str, Any]) -> str:
    """The loops: real-time factor, the plant's share, the tracking error."""
    rows = []
    for key, label in LABELS.items():
        c = cases.get(key, {})
        rows.append([label, c.get("real_time_factor", c.get("n/a", "n/a")),
                     c.get("plant_step_share"), c.get("mj_step_share"),
                     c.get("rms_last_2s_rad")])  # fmt: skip
    header = ["1 kHz loop, Panda", "× real time", "plant step share", "bare mj_step share",
              "RMS last 2 s [rad]"]  # fmt: skip
    steps = cases.get("mj_step", {})
    lines = [f"{name}: {c['mj_step_us']:.1f} µs bare, {c['MujocoPlant_step_us']:.1f} µs as "
             f"MujocoPlant.step" for name, c in steps.items() if isinstance(c, dict)]  # fmt: skip
    return table(header, rows) + ("\n\nmj_step " + "; ".join(lines) if lines else "")


if __name__ == "__main__":
    sys.exit(main())

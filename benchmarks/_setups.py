"""The closed loops the timing benchmarks share: the lesson's two setups, arms, random chains.

- ``from_experiment(name, experiment)``: any :class:`pinadapt.Experiment` (its loop options
  too), e.g. ``pinadapt.arm_experiment(robot, law="composite")``.
- ``lesson_setup()``: the lesson's experiment in θ-space (``pinadapt replay``).
- ``pin2r_setup()``: the lesson's task on the planar 2R through Pinocchio
  (``pinadapt replay --physical``).
- ``arm_setup(robot, posture)``: a sum-of-sines task around ``posture`` with fixed gains
  (Λ = 5, Γ = 1, K_D = 20·(diag M + 0.1·max diag M)), θ̂(0) = 0.8·θ_b, no bounds, no payload.
  Fixed formulas rather than :func:`pinadapt.suggest_gains`, so that runs stay comparable while
  the gain rule evolves (the cost of a step does not depend on the gains' values).
- ``chain(n)``: a random serial chain of ``n`` revolute joints (random axes, offsets and link
  frames, masses 0.3–2 kg, physically valid inertias), with K_D = 20·M(q*) (a diagonal K_D
  makes M⁻¹K_D too stiff for RK4 at 1 ms on the long chains).
"""

from __future__ import annotations

import functools
import os
import tempfile
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from _harness import NotAvailable

import pinadapt

DT = 1.0e-3
#: Working postures [rad] the arms move around: UR5's, and Panda's "ready".
POSTURES = {
    "planar_2r": (0.3, 0.4),
    "ur5": (0.0, -1.57, 1.57, -1.57, -1.57, 0.0),
    "panda": (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785),
}
ARMS = tuple(POSTURES)


@dataclass
class Setup:
    """A closed loop: plant, controller, trajectory and initial conditions."""

    name: str
    plant: Any
    controller: Any
    trajectory: Any
    theta_hat0: np.ndarray
    q0: np.ndarray | None = None
    robot: Any = None
    loop: dict[str, Any] = field(default_factory=dict)  # sampling and sensors of simulate

    def run(self, t_final: float, backend: str = "python", **options: Any) -> Any:
        """``pinadapt.simulate`` this setup for ``t_final`` simulated seconds at dt = 1 ms."""
        return pinadapt.simulate(
            self.plant,
            self.controller,
            self.trajectory,
            theta_hat0=self.theta_hat0,
            t_final=t_final,
            dt=DT,
            q0=self.q0,
            backend=backend,
            **self.loop,
            **options,
        )


def from_experiment(name: str, experiment: Any) -> Setup:
    """The closed loop of ``experiment`` (its plant, controller, trajectory and loop options)."""
    theta = np.array(experiment.theta_hat0, dtype=float)
    loop = {"sampling": experiment.sampling, "sensors": experiment.sensors}
    return Setup(
        name,
        experiment.plant,
        experiment.controller,
        experiment.trajectory,
        theta,
        experiment.q0,
        experiment.robot,
        loop,
    )


def lesson_setup() -> Setup:
    """The lesson's experiment in θ-space (``pinadapt replay``)."""
    return from_experiment("lesson θ-space", pinadapt.lesson_experiment())


def pin2r_setup() -> Setup:
    """The lesson's task on the planar 2R through Pinocchio (``pinadapt replay --physical``)."""
    return from_experiment("2R through Pinocchio", pinadapt.physical_lesson_experiment())


def arm_setup(robot: Any, posture: Iterable[float], *, full_kd: bool = False) -> Setup:
    """A sum-of-sines task around ``posture`` with the fixed gains of the module's docs."""
    posture = np.asarray(tuple(posture), dtype=float)
    base = pinadapt.BaseParameterization(robot)
    M = robot.mass_matrix(robot.configuration(posture))
    diag = np.diag(M)
    K_D = 20.0 * M if full_kd else 20.0 * (diag + 0.1 * float(np.max(diag)))
    controller = pinadapt.SlotineLi(base, Lambda=5.0, K_D=K_D, Gamma=1.0)
    trajectory = pinadapt.SumOfSines.exciting(posture, 0.3)
    theta = 0.8 * base.true_parameters(robot)
    return Setup(
        robot.name, pinadapt.PinocchioPlant(robot), controller, trajectory, theta, robot=robot
    )


def needs_casadi() -> None:
    """Raise :class:`_harness.NotAvailable` without casadi (the compiled loop needs it)."""
    try:
        import casadi  # noqa: F401
    except ImportError as error:
        raise NotAvailable("casadi is not installed (pip install casadi)") from error


@contextmanager
def fresh_cache() -> Iterator[None]:
    """A new, empty cache (compiled loops, designed trajectories) for the block."""
    saved = os.environ.get("PINADAPT_CACHE_DIR")
    with tempfile.TemporaryDirectory(prefix="pinadapt-cache-") as folder:
        os.environ["PINADAPT_CACHE_DIR"] = folder
        try:
            yield
        finally:
            if saved is None:
                os.environ.pop("PINADAPT_CACHE_DIR")
            else:
                os.environ["PINADAPT_CACHE_DIR"] = saved


@functools.cache
def arm(name: str) -> Setup:
    """The example arm ``name`` (of :data:`ARMS`) around its working posture."""
    return arm_setup(pinadapt.Robot.from_example(name), POSTURES[name])


def step_state(setup: Setup, seed: int = 1) -> tuple[Any, np.ndarray, Any, np.ndarray]:
    """A generic state to time one controller step at: near the task, moving."""
    rng = np.random.default_rng(seed)
    n = setup.plant.nv
    desired = setup.trajectory(0.37)
    angles = desired.q + 0.05 * rng.standard_normal(n)
    q = setup.robot.configuration(angles) if setup.robot is not None else angles
    return q, desired.qdot + 0.1 * rng.standard_normal(n), desired, setup.theta_hat0.copy()


def floor_calls(robot: Any, seed: int = 2) -> tuple[Callable[[], object], Callable[[], object]]:
    """The raw Pinocchio work of a step: 2 × ``computeJointTorqueRegressor``, and one ``aba``."""
    import pinocchio as pin

    rng = np.random.default_rng(seed)
    model = robot.model
    data, data_aba = model.createData(), model.createData()
    model0 = pin.Model(model)
    model0.gravity = pin.Motion.Zero()
    data0 = model0.createData()
    q = robot.configuration(rng.uniform(-1.0, 1.0, robot.nv))
    x, y, a, tau = (rng.standard_normal(robot.nv) for _ in range(4))
    zero = np.zeros(robot.nv)
    regressor = pin.computeJointTorqueRegressor

    def two_regressors() -> None:
        regressor(model, data, q, x, a)
        regressor(model0, data0, q, y, zero)

    return two_regressors, functools.partial(pin.aba, model, data_aba, q, x, tau)


def chain(n: int) -> Setup:
    """The random revolute chain of ``n`` joints (seed ``n``) around a random posture."""
    with tempfile.TemporaryDirectory(prefix="pinadapt-chain-") as folder:
        path = Path(folder) / f"chain{n}.urdf"
        path.write_text(chain_urdf(n, seed=n), encoding="utf-8")
        robot = pinadapt.Robot.from_urdf(path)
    return arm_setup(robot, np.random.default_rng(n).uniform(-0.5, 0.5, n), full_kd=True)


def chain_urdf(n: int, seed: int) -> str:
    """A random serial chain of ``n`` revolute joints: random axes and offsets, valid inertias."""
    rng = np.random.default_rng(seed)

    def vec(values: Iterable[float]) -> str:
        return " ".join(repr(float(v)) for v in values)

    lines = ['<?xml version="1.0"?>', f'<robot name="chain{n}">', '  <link name="base"/>']
    for i in range(1, n + 1):
        parent = "base" if i == 1 else f"link{i - 1}"
        offset = rng.uniform(-0.05, 0.05, 3) + np.array([0.0, 0.0, 0.12])
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        mass = float(rng.uniform(0.3, 2.0))
        # Principal moments from positive second moments: the triangle inequalities hold.
        a, b, c = (float(x) for x in mass * rng.uniform(2e-4, 2e-3, 3))
        lines += [
            f'  <joint name="joint{i}" type="revolute">',
            f'    <parent link="{parent}"/>',
            f'    <child link="link{i}"/>',
            f'    <origin xyz="{vec(offset)}" rpy="{vec(rng.uniform(-np.pi, np.pi, 3))}"/>',
            f'    <axis xyz="{vec(axis)}"/>',
            '    <limit lower="-3.14159" upper="3.14159" effort="1000" velocity="10"/>',
            "  </joint>",
            f'  <link name="link{i}">',
            "    <inertial>",
            f'      <origin xyz="{vec(rng.uniform(-0.05, 0.05, 3))}" '
            f'rpy="{vec(rng.uniform(-np.pi, np.pi, 3))}"/>',
            f'      <mass value="{mass!r}"/>',
            f'      <inertia ixx="{b + c!r}" ixy="0" ixz="0" iyy="{a + c!r}" iyz="0" '
            f'izz="{a + b!r}"/>',
            "    </inertial>",
            "  </link>",
        ]
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def fitted_exponent(sizes: list[int], times: list[float], start: int = 8) -> float | None:
    """Slope of log time against log n for n ≥ ``start`` (where fixed overheads stop ruling)."""
    points = [(n, t) for n, t in zip(sizes, times, strict=True) if n >= start and t]
    if len(points) < 2:
        return None
    slope = np.polyfit(np.log([p[0] for p in points]), np.log([p[1] for p in points]), 1)[0]
    return float(slope)


def max_relative_difference(a: Any, b: Any) -> float:
    """Largest difference of two runs' logged columns, relative to each column's largest value."""
    worst = 0.0
    for name in ("q", "q_d", "e", "qdot", "theta_hat", "tau", "lyapunov"):
        x, y = getattr(a, name), getattr(b, name)
        finite = np.isfinite(y)
        if x.shape != y.shape or not np.array_equal(np.isfinite(x), finite):
            return float("inf")
        if finite.any():
            scale = max(float(np.max(np.abs(y[finite]))), 1e-300)
            worst = max(worst, float(np.max(np.abs(x[finite] - y[finite]))) / scale)
    return worst

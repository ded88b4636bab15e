#!/usr/bin/env python
"""pinadapt benchmarks: controller step, closed loop, the lesson's programs, scaling, memory.

Usage::

    python benchmarks/run.py                      # default suite (about 3-5 minutes)
    python benchmarks/run.py --quick              # smoke run (< 1 minute)
    python benchmarks/run.py --save results.json  # also write every number (and machine info)
    python benchmarks/run.py --markdown           # print only the README results block
    python benchmarks/run.py --load results.json --markdown   # re-render a saved run
    python benchmarks/run.py --compare A.json B.json          # two runs side by side
    python benchmarks/run.py --long               # add the 1-hour, 1 kHz memory run (~10 min)
    python benchmarks/run.py --profile panda      # pyinstrument + cProfile of one closed loop

The report (markdown) goes to stdout, progress to stderr. See benchmarks/README.md for what
each number means and for the targets.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import functools
import gc
import importlib.util
import json
import math
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

import pinadapt
from pinadapt import Robot, lesson
from pinadapt.control.controller import SlotineLi
from pinadapt.control.parameterization import BaseParameterization
from pinadapt.control.trajectory import SumOfSines
from pinadapt.exceptions import DivergenceError
from pinadapt.simulation.loop import simulate
from pinadapt.simulation.plant import PinocchioPlant

ROOT = Path(__file__).resolve().parents[1]
BENCH_DIR = ROOT / "benchmarks"
EXTRACT_SCRIPT = ROOT.parent / "shared" / "lesson" / "extract.sh"
LESSON_PY = "Chapter25_Lesson1.py"
LESSON_CPP = "Chapter25_Lesson1.cpp"

DT = 1.0e-3
#: Typical working postures (joint coordinates [rad]) the arms move around.
POSTURES = {
    "planar_2r": (0.3, 0.4),
    "ur5": (0.0, -1.57, 1.57, -1.57, -1.57, 0.0),
    "panda": (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785),
}
ARMS = ("planar_2r", "ur5", "panda")
CHAIN_SIZES = (2, 4, 8, 16, 32, 60)
#: Chains from this size on enter the fitted exponent.
SLOPE_FROM = 8
#: Payload of the 2R-through-Pinocchio run, attached at the lesson's payload time.
PAYLOAD_2R = (0.2, "tip")

SECTIONS = ("steps", "loop", "reference", "scaling", "memory", "compiled", "digital")


# =============================================================================== settings
@dataclass(frozen=True)
class Settings:
    """How long and how often each measurement runs."""

    quick: bool
    step_seconds: float  # wall time of one repetition of a per-call timing loop
    step_repeats: int
    loop_repeats: int
    loop_t_final: float  # simulated seconds of the UR5/Panda closed loops
    ref_repeats: int
    scaling_steps: int  # RK4 steps per scaling measurement
    scaling_repeats: int
    memory_proxy_t: float  # simulated seconds of the short memory run (log every step)

    @classmethod
    def make(cls, quick: bool) -> Settings:
        """The default settings, or the shorter ones of ``--quick``."""
        if quick:
            return cls(True, 0.02, 3, 1, 1.0, 1, 30, 1, 5.0)
        return cls(False, 0.1, 7, 3, 8.0, 3, 200, 3, 36.0)


# =============================================================================== metrics
@dataclass
class Results:
    """Every number of a run, by key, with machine info and notes."""

    machine: dict[str, Any] = field(default_factory=dict)
    config: dict[str, Any] = field(default_factory=dict)
    metrics: dict[str, dict[str, Any]] = field(default_factory=dict)
    notes: dict[str, str] = field(default_factory=dict)
    scaling: list[dict[str, Any]] = field(default_factory=list)

    def put(
        self, key: str, label: str, value: float | None, unit: str, better: str = "lower"
    ) -> None:
        """Record one number (``better``: "lower", "higher" or "info")."""
        self.metrics[key] = {"label": label, "value": value, "unit": unit, "better": better}

    def get(self, key: str) -> float | None:
        """The value of ``key``, or ``None`` when it was not measured."""
        metric = self.metrics.get(key)
        return None if metric is None else metric["value"]

    def to_json(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "machine": self.machine,
            "config": self.config,
            "metrics": self.metrics,
            "notes": self.notes,
            "scaling": self.scaling,
        }

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Results:
        """Read back ``to_json``'s dictionary."""
        return cls(
            machine=data.get("machine", {}),
            config=data.get("config", {}),
            metrics=data.get("metrics", {}),
            notes=data.get("notes", {}),
            scaling=data.get("scaling", []),
        )


@dataclass(frozen=True)
class Target:
    """A target of the issue: ``metric op value``."""

    label: str
    key: str
    op: str  # ">=", "<=" or "<"
    value: float
    unit: str

    def passed(self, measured: float | None) -> bool | None:
        """Whether ``measured`` meets the target (``None``: not measured)."""
        if measured is None or not math.isfinite(measured):
            return None
        if self.op == ">=":
            return measured >= self.value
        if self.op == "<=":
            return measured <= self.value
        return measured < self.value


TARGETS = (
    Target(
        "`pinadapt replay` whole process vs lesson's Python program",
        "ref.replay.ratio",
        ">=",
        3.0,
        "× faster",
    ),
    Target(
        "θ-space simulation alone vs lesson's `simulate()`",
        "ref.sim.theta_ratio",
        ">=",
        8.0,
        "× faster",
    ),
    Target(
        "θ-space simulation alone vs lesson's C++ whole run",
        "ref.sim.theta_vs_cpp",
        "<=",
        5.0,
        "× slower",
    ),
    Target(
        "2R through Pinocchio, simulation alone vs lesson's `simulate()`",
        "ref.sim.pin2r_ratio",
        ">=",
        3.0,
        "× faster",
    ),
    Target("Panda controller step", "step.panda.controller_us", "<=", 20.0, "µs"),
    Target("Panda closed loop (RK4, 1 kHz)", "loop.panda.rt", ">=", 10.0, "× real time"),
    Target(
        "Panda deployable controller step (1 kHz, 50 Hz filter)",
        "digital.panda.step_us",
        "<=",
        20.0,
        "µs",
    ),
    Target("1-hour run at 1 kHz, peak memory (`--long`)", "mem.long.peak_mb", "<", 200.0, "MB"),
    Target("Panda closed loop, compiled (RK4, 1 kHz)", "fast.panda.rt", ">=", 50.0, "× real time"),
    Target("2R through Pinocchio, compiled", "fast.pin2r.rt", ">=", 500.0, "× real time"),
    Target(
        "Panda closed loop, compiled, CPU time (load-robust)",
        "fast.panda.rt_cpu",
        ">=",
        50.0,
        "× real time",
    ),
    Target(
        "2R through Pinocchio, compiled, CPU time (load-robust)",
        "fast.pin2r.rt_cpu",
        ">=",
        500.0,
        "× real time",
    ),
    Target(
        "`replay --physical` whole process, compiled (warm cache) vs Python",
        "fast.replay.warm_ratio",
        ">=",
        2.0,
        "× faster",
    ),
    Target(
        "`replay --physical` whole process, compiled (warm) vs `--baseline-src` (as filed)",
        "fast.replay.warm_vs_baseline",
        ">=",
        2.0,
        "× faster",
    ),
    Target(
        "compiled = Python loop (max relative difference, all setups)",
        "fast.max_rel_diff",
        "<=",
        1e-10,
        "",
    ),
)


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


# =============================================================================== timing
def per_call_us(fn: Callable[[], object], settings: Settings) -> float:
    """Median time of one call [µs]: warm-up, calibrated loops, ``settings.step_repeats`` runs.

    The garbage collector is off inside the loops (as ``timeit``).
    """
    for _ in range(20):
        fn()
    start = time.perf_counter()
    for _ in range(20):
        fn()
    once = max((time.perf_counter() - start) / 20, 1e-9)
    calls = max(20, int(settings.step_seconds / once))
    samples = []
    enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(settings.step_repeats):
            start = time.perf_counter()
            for _ in range(calls):
                fn()
            samples.append((time.perf_counter() - start) / calls * 1e6)
    finally:
        if enabled:
            gc.enable()
    return statistics.median(samples)


def wall(fn: Callable[[], object]) -> float:
    """Wall seconds of ``fn()``."""
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def timed(fn: Callable[[], Any]) -> tuple[float, float, Any]:
    """Wall and CPU seconds of ``fn()`` (CPU: this process), and its result.

    CPU time barely grows when other processes compete for the cores; wall time does, so
    their ratio tells how disturbed a measurement was.
    """
    wall0, cpu0 = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - wall0, time.process_time() - cpu0, out


def medians(samples: list[tuple[float, ...]]) -> tuple[float, ...]:
    """Column-wise medians of equal-length tuples."""
    return tuple(statistics.median(column) for column in zip(*samples, strict=True))


# =============================================================================== setups
@dataclass
class Setup:
    """A closed loop: plant, controller, trajectory and initial conditions."""

    name: str
    plant: Any
    controller: SlotineLi
    trajectory: Any
    theta_hat0: np.ndarray
    q0: np.ndarray | None = None
    qdot0: np.ndarray | None = None
    robot: Robot | None = None
    posture: np.ndarray | None = None

    def run(self, t_final: float, **kwargs: Any) -> Any:
        """``simulate`` this setup for ``t_final`` simulated seconds at dt = 1 ms.

        The Python backend unless ``backend=`` says otherwise (sections 1-5 measure it; the
        compiled backend has its own section).
        """
        kwargs.setdefault("backend", "python")
        return simulate(
            self.plant,
            self.controller,
            self.trajectory,
            theta_hat0=self.theta_hat0,
            t_final=t_final,
            dt=DT,
            q0=self.q0,
            qdot0=self.qdot0,
            **kwargs,
        )


def _from_experiment(name: str, experiment: Any) -> Setup:
    return Setup(
        name,
        experiment.plant,
        experiment.controller,
        experiment.trajectory,
        np.array(experiment.theta_hat0, dtype=float),
        experiment.q0,
        None,
        robot=experiment.robot,
    )


def lesson_setup() -> Setup:
    """The lesson's experiment in θ-space (``pinadapt replay``'s setup)."""
    from pinadapt.lesson.experiment import lesson_experiment

    return _from_experiment("lesson θ-space", lesson_experiment())


def pin2r_setup() -> Setup:
    """The lesson's task on the planar 2R through Pinocchio (``pinadapt replay --physical``)."""
    from pinadapt.lesson.experiment import physical_lesson_experiment

    return _from_experiment(
        "2R through Pinocchio (replay --physical)", physical_lesson_experiment()
    )


def arm_setup(robot: Robot, posture: Iterable[float], *, full_kd: bool = False) -> Setup:
    """A sum-of-sines task around ``posture``: Λ = 5, Γ = 1, K_D = 20·(diag M + 0.1·max diag M).

    θ̂(0) = 0.8·θ_b (true base parameters); no bounds, no payload. With ``full_kd`` (the long
    random chains, whose M is too ill-conditioned for a diagonal K_D at dt = 1 ms),
    K_D = 20·M(posture).
    """
    posture = np.asarray(tuple(posture), dtype=float)
    base = BaseParameterization(robot)
    M = robot.mass_matrix(robot.configuration(posture))
    diag = np.diag(M)
    K_D = 20.0 * M if full_kd else 20.0 * (diag + 0.1 * float(np.max(diag)))
    controller = SlotineLi(base, Lambda=5.0, K_D=K_D, Gamma=1.0)
    return Setup(
        robot.name,
        PinocchioPlant(robot),
        controller,
        SumOfSines.exciting(posture, 0.3),
        0.8 * base.true_parameters(robot),
        robot=robot,
        posture=posture,
    )


def step_state(setup: Setup, seed: int = 1) -> tuple[np.ndarray, np.ndarray, Any, np.ndarray]:
    """A generic state to time one controller step at: near the task, moving."""
    rng = np.random.default_rng(seed)
    n = setup.plant.nv
    desired = setup.trajectory(0.37)
    angles = desired.q + 0.05 * rng.standard_normal(n)
    q = setup.robot.configuration(angles) if setup.robot is not None else angles
    qdot = desired.qdot + 0.1 * rng.standard_normal(n)
    return q, qdot, desired, setup.theta_hat0.copy()


def floor_calls(robot: Robot, seed: int = 2) -> tuple[Callable[[], object], Callable[[], object]]:
    """The raw Pinocchio work of a step: 2 × computeJointTorqueRegressor, and one aba."""
    rng = np.random.default_rng(seed)
    model = robot.model
    data = model.createData()
    model0 = pin.Model(model)
    model0.gravity = pin.Motion.Zero()
    data0 = model0.createData()
    data_aba = model.createData()
    q = robot.configuration(rng.uniform(-1.0, 1.0, robot.nv))
    x, y, a, tau = (rng.standard_normal(robot.nv) for _ in range(4))
    zero = np.zeros(robot.nv)
    regressor = pin.computeJointTorqueRegressor

    def two_regressors() -> None:
        regressor(model, data, q, x, a)
        regressor(model0, data0, q, y, zero)

    return two_regressors, functools.partial(pin.aba, model, data_aba, q, x, tau)


# =============================================================================== 1. steps
def bench_steps(results: Results, settings: Settings, arms: dict[str, Setup]) -> None:
    for name in ARMS:
        setup = arms[name]
        log(f"[steps] {name}")
        q, qdot, desired, theta = step_state(setup)
        controller = setup.controller
        parameterization = controller.parameterization
        qdot_r, qddot_r = controller(q, qdot, desired, theta)[5:7]
        two, aba = floor_calls(setup.robot)
        prefix = f"step.{name}"
        results.put(f"{prefix}.nv", f"{name} nv", setup.robot.nv, "", "info")
        results.put(
            f"{prefix}.params", f"{name} base parameters", len(parameterization.names), "", "info"
        )
        results.put(
            f"{prefix}.controller_us",
            f"{name} controller step",
            per_call_us(lambda c=controller, s=(q, qdot, desired, theta): c(*s), settings),
            "µs",
        )
        results.put(
            f"{prefix}.regressor_us",
            f"{name} Y_b alone",
            per_call_us(lambda p=parameterization, s=(q, qdot, qdot_r, qddot_r): p(*s), settings),
            "µs",
        )
        results.put(
            f"{prefix}.floor_us", f"{name} floor 2× pin regressor", per_call_us(two, settings), "µs"
        )
        results.put(f"{prefix}.aba_us", f"{name} pin.aba", per_call_us(aba, settings), "µs")
    log("[steps] lesson θ-space")
    setup = lesson_setup()
    q, qdot = np.array([0.1, 0.45]), np.array([0.3, -0.2])
    desired, theta = setup.trajectory(0.37), setup.theta_hat0.copy()
    controller = setup.controller
    qdot_r, qddot_r = controller(q, qdot, desired, theta)[5:7]
    results.put(
        "step.lesson.controller_us",
        "lesson θ-space controller step",
        per_call_us(lambda: controller(q, qdot, desired, theta), settings),
        "µs",
    )
    results.put(
        "step.lesson.regressor_us",
        "lesson θ-space Y alone",
        per_call_us(lambda: lesson.regressor(q, qdot, qdot_r, qddot_r), settings),
        "µs",
    )
    plant = setup.plant
    tau = np.array([5.0, 2.0])
    results.put(
        "step.lesson.plant_us",
        "lesson θ-space plant acceleration",
        per_call_us(lambda: plant.acceleration(0.5, q, qdot, tau), settings),
        "µs",
    )


# ============================================================================ 7. digital
def bench_digital(results: Results, settings: Settings) -> None:
    """``DigitalController.step`` on Panda: what a 1 kHz hardware loop calls, and its parts."""
    from pinadapt.control.digital import DigitalController, Sampling
    from pinadapt.control.velocity import VelocityFilter

    log("[digital] panda")
    setup = arm_setup(Robot.from_example("panda"), POSTURES["panda"])
    q, qdot, desired, theta = step_state(setup)
    readings = [q + 1e-4 * k for k in range(64)]  # a slowly moving reading
    variants = {
        "step_us": Sampling(1000.0, velocity_filter=50.0),
        "step_ideal_us": Sampling(1000.0),
        "step_rk4_us": Sampling(1000.0, velocity_filter=50.0, update="rk4"),
    }
    labels = {
        "step_us": "panda step, 50 Hz filter, Euler",
        "step_ideal_us": "panda step, measured velocity, Euler",
        "step_rk4_us": "panda step, 50 Hz filter, RK4 update",
    }
    for key, sampling in variants.items():
        digital = DigitalController(
            setup.controller, setup.trajectory, theta_hat0=theta, sampling=sampling
        )
        counter = [0]
        with_velocity = sampling.velocity_filter is None

        def call(d: Any = digital, c: list[int] = counter, v: bool = with_velocity) -> object:
            k = c[0] = (c[0] + 1) % 64
            t = 1e-3 * k
            return d.step(t, readings[k], qdot) if v else d.step(t, readings[k])

        results.put(f"digital.panda.{key}", labels[key], per_call_us(call, settings), "µs")
    controller = setup.controller
    out = controller(q, qdot, desired, theta)
    results.put(
        "digital.panda.controller_us",
        "panda SlotineLi call (regressor + law + projection)",
        per_call_us(lambda: controller(q, qdot, desired, theta), settings),
        "µs",
    )
    results.put(
        "digital.panda.law_us",
        "panda gradient law alone",
        per_call_us(lambda: controller.law_rates(out.law_input, theta), settings),  # type: ignore[arg-type]
        "µs",
    )
    velocity = VelocityFilter(50.0, 1e-3)
    results.put(
        "digital.panda.filter_us",
        "panda velocity filter alone",
        per_call_us(lambda: velocity(q), settings),
        "µs",
    )
    results.put(
        "digital.panda.trajectory_us",
        "panda desired point (sum of sines)",
        per_call_us(lambda: setup.trajectory(0.37), settings),
        "µs",
    )


def digital_table(results: Results) -> str:
    keys = (
        "step_us",
        "step_ideal_us",
        "step_rk4_us",
        "controller_us",
        "law_us",
        "filter_us",
        "trajectory_us",
    )
    rows = []
    for key in keys:
        metric = results.metrics.get(f"digital.panda.{key}")
        if metric is not None:
            rows.append([metric["label"], fmt(metric["value"])])
    return table(["what", "median [µs]"], rows)


# =============================================================================== 2. loop
def closed_loop(setup: Setup, t_final: float, repeats: int) -> tuple[float, float]:
    """Median wall and CPU seconds of ``repeats`` runs of ``t_final`` simulated seconds."""
    setup.run(0.05)  # warm-up
    runs = [timed(lambda: setup.run(t_final))[:2] for _ in range(repeats)]
    wall_s, cpu_s = medians(runs)
    return wall_s, cpu_s


def bare_loop(setup: Setup, t_final: float) -> float:
    """Wall seconds of the leanest Python RK4 loop making the same Pinocchio calls.

    The same law and dynamics as ``simulate`` for an arm setup (diagonal gains, no bounds),
    written as one function with all the vector algebra of a stage in a single matrix-vector
    product, and without logging, statistics or checks: a floor for any Python
    implementation that calls Pinocchio from NumPy.
    """
    robot = setup.robot
    assert robot is not None
    model, n = robot.model, robot.nv
    data, data_aba = model.createData(), model.createData()
    model_0 = pin.Model(model)
    model_0.gravity = pin.Motion.Zero()
    data_0 = model_0.createData()
    columns = np.asarray(setup.controller.parameterization.base.independent)
    lam = float(setup.controller.Lambda[0, 0])
    k_d = np.diag(setup.controller.K_D).copy()
    minus_gamma = -np.diag(setup.controller.Gamma).copy()
    eye, zero_block, zero = np.eye(n), np.zeros((n, n)), np.zeros(n)
    # [x, y, a, s] = G [q, qdot, q_d, qdot_d, qddot_d], with s = ė + Λe, y = s/2, x = q̇ - y.
    s_rows = np.hstack([lam * eye, eye, -lam * eye, -eye, zero_block])
    x_rows = np.hstack([zero_block, eye, zero_block, zero_block, zero_block]) - 0.5 * s_rows
    a_rows = np.hstack([zero_block, -lam * eye, zero_block, lam * eye, eye])
    G = np.vstack([x_rows, 0.5 * s_rows, a_rows, s_rows])
    trajectory = setup.trajectory

    def stage(t: float, state: np.ndarray) -> np.ndarray:
        q, qdot, theta = state[:n], state[n : 2 * n], state[2 * n :]
        point = trajectory(t)
        v = G @ np.concatenate((state[: 2 * n], point.q, point.qdot, point.qddot))
        x, y, a, s = v[:n], v[n : 2 * n], v[2 * n : 3 * n], v[3 * n :]
        Y = pin.computeJointTorqueRegressor(model, data, q, x, a)
        Y -= pin.computeJointTorqueRegressor(model_0, data_0, q, y, zero)
        Y = Y.take(columns, axis=1)
        tau = Y @ theta - k_d * s
        return np.concatenate(
            (qdot, pin.aba(model, data_aba, q, qdot, tau), minus_gamma * (Y.T @ s))
        )

    start = np.concatenate((robot.configuration(trajectory(0.0).q), zero, setup.theta_hat0))
    h = DT

    def run() -> None:
        state = start.copy()
        for k in range(round(t_final / h)):
            t = k * h
            k1 = stage(t, state)
            k2 = stage(t + 0.5 * h, state + 0.5 * h * k1)
            k3 = stage(t + 0.5 * h, state + 0.5 * h * k2)
            k4 = stage(t + h, state + h * k3)
            state = state + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    return min(wall(run) for _ in range(3))


def bench_loop(results: Results, settings: Settings, arms: dict[str, Setup]) -> None:
    pin2r = pin2r_setup()
    results.notes["pin2r"] = pin2r.name
    runs = [
        ("lesson", lesson_setup(), lesson.T_FINAL),
        ("pin2r", pin2r, lesson.T_FINAL),
        ("ur5", arms["ur5"], settings.loop_t_final),
        ("panda", arms["panda"], settings.loop_t_final),
    ]
    if settings.quick:
        runs = [(key, setup, min(t, 2.0)) for key, setup, t in runs]
    for key, setup, t_final in runs:
        log(f"[loop] {setup.name}, {t_final:g} s simulated x {settings.loop_repeats}")
        seconds, cpu = closed_loop(setup, t_final, settings.loop_repeats)
        steps = round(t_final / DT)
        results.put(f"loop.{key}.cpu_s", f"{setup.name} CPU", cpu, "s")
        results.put(f"loop.{key}.simulated_s", f"{setup.name} simulated", t_final, "s", "info")
        results.put(f"loop.{key}.wall_s", f"{setup.name} wall", seconds, "s")
        results.put(
            f"loop.{key}.rt",
            f"{setup.name} closed loop",
            t_final / seconds,
            "× real time",
            "higher",
        )
        results.put(f"loop.{key}.step_us", f"{setup.name} RK4 step", seconds / steps * 1e6, "µs")
    t_final = min(settings.loop_t_final, 2.0)
    log(f"[loop] Panda, bare loop with the same Pinocchio calls, {t_final:g} s simulated")
    seconds = bare_loop(arms["panda"], t_final)
    steps = round(t_final / DT)
    results.put("loop.panda_bare.simulated_s", "bare loop simulated", t_final, "s", "info")
    results.put("loop.panda_bare.wall_s", "bare loop wall", seconds, "s")
    results.put("loop.panda_bare.rt", "bare loop", t_final / seconds, "× real time", "higher")
    results.put("loop.panda_bare.step_us", "bare loop RK4 step", seconds / steps * 1e6, "µs")


# =============================================================================== 3. reference
def reference_dir(given: str | None, scratch: Path) -> tuple[Path | None, str]:
    """The folder of the lesson's programs: ``given``, or extracted into ``scratch``."""
    if given:
        folder = Path(given)
        if not (folder / LESSON_PY).is_file():
            return None, f"{folder} has no {LESSON_PY}"
        return folder, str(folder)
    if not EXTRACT_SCRIPT.is_file():
        return None, f"no --reference and no {EXTRACT_SCRIPT}"
    folder = scratch / "lesson"
    done = subprocess.run(
        ["bash", str(EXTRACT_SCRIPT), str(folder)], capture_output=True, text=True, check=False
    )
    if done.returncode != 0 or not (folder / LESSON_PY).is_file():
        return None, f"extract.sh failed: {done.stderr.strip()[-200:]}"
    return folder, f"extracted by {EXTRACT_SCRIPT.name}"


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["MPLBACKEND"] = "Agg"  # both programs plot headless, the same backend
    env.pop("PYTHONPROFILEIMPORTTIME", None)
    return env


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_process(command: list[str], cwd: Path) -> tuple[float, float, subprocess.CompletedProcess]:
    """Wall and CPU seconds of a subprocess (CPU: user + system of the waited child)."""
    cpu0 = _children_cpu()
    start = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, env=_env(), capture_output=True, text=True, check=False)
    return time.perf_counter() - start, _children_cpu() - cpu0, done


def replay_command(out: Path) -> list[str]:
    return [sys.executable, "-m", "pinadapt", "replay", "--out", str(out), "--quiet"]


def replay_once(scratch: Path) -> tuple[float, float, subprocess.CompletedProcess]:
    out = Path(tempfile.mkdtemp(prefix="replay-", dir=scratch))
    measured = run_process(replay_command(out), scratch)
    shutil.rmtree(out, ignore_errors=True)
    return measured


def lesson_program_once(
    folder: Path, scratch: Path
) -> tuple[float, float, subprocess.CompletedProcess]:
    work = Path(tempfile.mkdtemp(prefix="lesson-", dir=scratch))
    shutil.copy(folder / LESSON_PY, work / LESSON_PY)
    measured = run_process([sys.executable, LESSON_PY], work)
    shutil.rmtree(work, ignore_errors=True)
    return measured


def load_lesson_module(folder: Path) -> Any:
    spec = importlib.util.spec_from_file_location("_lesson_reference", folder / LESSON_PY)
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _tail(done: subprocess.CompletedProcess) -> str:
    text = (done.stderr or done.stdout or "").strip().splitlines()
    return text[-1][:200] if text else f"exit code {done.returncode}"


def bench_reference(
    results: Results, settings: Settings, given: str | None, arms: dict[str, Setup]
) -> None:
    repeats = settings.ref_repeats
    with tempfile.TemporaryDirectory(prefix="pinadapt-bench-") as tmp:
        scratch = Path(tmp)
        folder, where = reference_dir(given, scratch)
        results.notes["reference"] = where
        if folder is None:
            log(f"[reference] n/a: {where}")
            return
        _bench_processes(results, repeats, folder, scratch)
        _bench_simulations(results, repeats, folder, arms)
        _bench_cpp(results, max(5, repeats), folder, scratch)
    theta = results.get("ref.sim.theta_s")
    cpp = results.get("ref.cpp.whole_s")
    if theta is not None and cpp is not None:
        results.put(
            "ref.sim.theta_vs_cpp", "θ-space simulation / C++ whole run", theta / cpp, "× slower"
        )


def _put_pair(
    results: Results,
    key: str,
    labels: tuple[str, str, str],
    lesson_runs: list[tuple[float, float]],
    our_runs: list[tuple[float, float]],
) -> None:
    """Medians of alternated (wall, CPU) runs and of the per-pair ratios lesson / ours."""
    lesson_label, our_label, ratio_label = labels
    results.put(f"{key}.lesson_s", lesson_label, medians(lesson_runs)[0], "s")
    results.put(f"{key}.lesson_cpu_s", f"{lesson_label} (CPU)", medians(lesson_runs)[1], "s")
    if not our_runs:
        return
    wall_s, cpu_s = medians(our_runs)
    results.put(f"{key}.ours_s", our_label, wall_s, "s")
    results.put(f"{key}.ours_cpu_s", f"{our_label} (CPU)", cpu_s, "s")
    pairs = list(zip(lesson_runs, our_runs, strict=False))
    results.put(
        f"{key}.ratio",
        ratio_label,
        statistics.median(a[0] / b[0] for a, b in pairs),
        "× faster",
        "higher",
    )
    results.put(
        f"{key}.ratio_cpu",
        f"{ratio_label} (CPU)",
        statistics.median(a[1] / b[1] for a, b in pairs),
        "× faster",
        "higher",
    )


def _bench_processes(results: Results, repeats: int, folder: Path, scratch: Path) -> None:
    """Whole processes, alternated: ``pinadapt replay`` and the lesson's Python program."""
    log("[reference] checking `python -m pinadapt replay`")
    available = importlib.util.find_spec("pinadapt.__main__") is not None
    if available:
        done = replay_once(scratch)[2]  # also the warm-up (imports, disk cache)
        if done.returncode != 0:
            available = False
            results.notes["replay"] = f"`pinadapt replay` failed: {_tail(done)}"
    else:
        results.notes["replay"] = "`python -m pinadapt` does not exist yet"
    if not available:
        log(f"[reference] replay n/a: {results.notes['replay']}")
    done = lesson_program_once(folder, scratch)[2]  # warm-up
    if done.returncode != 0:
        results.notes["lesson_program"] = f"the lesson's program failed: {_tail(done)}"
        log(f"[reference] {results.notes['lesson_program']}")
        return
    lesson_runs, our_runs = [], []
    for i in range(repeats):
        log(f"[reference] whole processes, repetition {i + 1}/{repeats}")
        lesson_runs.append(lesson_program_once(folder, scratch)[:2])
        if available:
            our_runs.append(replay_once(scratch)[:2])
    labels = (
        "lesson's Python program, whole process",
        "`pinadapt replay`, whole process",
        "whole process, lesson / ours",
    )
    _put_pair(results, "ref.replay", labels, lesson_runs, our_runs)


def _bench_simulations(
    results: Results, repeats: int, folder: Path, arms: dict[str, Setup]
) -> None:
    """Simulations alone, alternated: lesson ``simulate()``, ours in θ-space, ours on the 2R."""
    module = load_lesson_module(folder)
    theta_setup = lesson_setup()
    pin_setup = pin2r_setup()
    t_final = float(module.T_FINAL)
    # Warm-up: the lesson's simulate() for a short horizon, ours likewise.
    module.T_FINAL = 0.05
    module.simulate()
    module.T_FINAL = t_final
    theta_setup.run(0.05)
    pin_setup.run(0.05)
    reference = ours = None
    lesson_runs, theta_runs, pin_runs = [], [], []
    for i in range(repeats):
        log(f"[reference] simulations alone, repetition {i + 1}/{repeats}")
        *lesson_run, reference = timed(module.simulate)
        *theta_run, ours = timed(lambda: theta_setup.run(t_final))
        lesson_runs.append(tuple(lesson_run))
        theta_runs.append(tuple(theta_run))
        pin_runs.append(timed(lambda: pin_setup.run(t_final))[:2])
    _put_pair(
        results,
        "ref.sim",
        ("lesson simulate()", "our simulate(), θ-space", "θ-space simulation, lesson / ours"),
        lesson_runs,
        theta_runs,
    )
    # The θ-space keys keep their historical names.
    for old, new in (
        ("ours_s", "theta_s"),
        ("ours_cpu_s", "theta_cpu_s"),
        ("ratio", "theta_ratio"),
        ("ratio_cpu", "theta_ratio_cpu"),
    ):
        results.metrics[f"ref.sim.{new}"] = results.metrics.pop(f"ref.sim.{old}")
    pin = Results()
    _put_pair(
        pin,
        "x",
        ("", "our simulate(), 2R through Pinocchio", "2R Pinocchio simulation, lesson / ours"),
        lesson_runs,
        pin_runs,
    )
    for old, new in (
        ("ours_s", "pin2r_s"),
        ("ours_cpu_s", "pin2r_cpu_s"),
        ("ratio", "pin2r_ratio"),
        ("ratio_cpu", "pin2r_ratio_cpu"),
    ):
        results.metrics[f"ref.sim.{new}"] = pin.metrics[f"x.{old}"]
    if reference is not None and ours is not None:
        table_ours = ours.table(lyapunov=False)[1]
        if table_ours.shape == reference.shape:
            results.put(
                "ref.sim.max_abs_diff",
                "max |ours − lesson| over the θ-space log",
                float(np.max(np.abs(table_ours - reference))),
                "",
                "info",
            )


def _bench_cpp(results: Results, repeats: int, folder: Path, scratch: Path) -> None:
    """The lesson's C++ program, compiled once with ``g++ -std=c++17 -O2``: its whole run."""
    compiler = shutil.which("g++")
    source = folder / LESSON_CPP
    if compiler is None or not source.is_file():
        results.notes["cpp"] = "no g++" if compiler is None else f"no {LESSON_CPP}"
        log(f"[reference] C++ n/a: {results.notes['cpp']}")
        return
    binary = scratch / "lesson_cpp"
    log("[reference] compiling the C++ program (g++ -std=c++17 -O2)")
    done = subprocess.run(
        [compiler, "-std=c++17", "-O2", "-o", str(binary), str(source)],
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        results.notes["cpp"] = f"g++ failed: {_tail(done)}"
        return
    work = scratch / "cpp-run"
    work.mkdir()
    run_process([str(binary)], work)  # warm-up
    times = [run_process([str(binary)], work)[0] for _ in range(repeats)]
    results.put(
        "ref.cpp.whole_s", "lesson's C++ program, whole run (-O2)", statistics.median(times), "s"
    )


# =============================================================================== 4. scaling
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


def fitted_exponent(sizes: list[int], times: list[float]) -> float | None:
    points = [(n, t) for n, t in zip(sizes, times, strict=True) if n >= SLOPE_FROM and t]
    if len(points) < 2:
        return None
    x = np.log([n for n, _ in points])
    y = np.log([t for _, t in points])
    return float(np.polyfit(x, y, 1)[0])


def bench_scaling(results: Results, settings: Settings, plot: Path | None) -> None:
    rows = []
    with tempfile.TemporaryDirectory(prefix="pinadapt-chains-") as tmp:
        for n in CHAIN_SIZES:
            log(f"[scaling] chain of {n} revolute joints")
            path = Path(tmp) / f"chain{n}.urdf"
            path.write_text(chain_urdf(n, seed=n), encoding="utf-8")
            robot = Robot.from_urdf(path)
            rng = np.random.default_rng(n)
            setup = arm_setup(robot, rng.uniform(-0.5, 0.5, n), full_kd=True)
            q, qdot, desired, theta = step_state(setup)
            controller = setup.controller
            two, aba = floor_calls(robot)
            steps = settings.scaling_steps
            setup.run(5 * DT)  # warm-up
            note = ""
            samples = []
            for _ in range(settings.scaling_repeats):
                try:
                    samples.append(wall(lambda s=setup, k=steps: s.run(k * DT)) / steps * 1e6)
                except DivergenceError as error:  # keep what ran
                    done = max(1, error.partial.summary.steps)
                    samples.append(error.partial.summary.wall_time_s / done * 1e6)
                    note = "diverged"
            row = {
                "n": n,
                "params": len(controller.parameterization.names),
                "controller_us": per_call_us(
                    lambda c=controller, s=(q, qdot, desired, theta): c(*s), settings
                ),
                "rk4_us": statistics.median(samples),
                "floor_us": per_call_us(two, settings),
                "aba_us": per_call_us(aba, settings),
                "note": note,
            }
            rows.append(row)
            for name in ("controller_us", "rk4_us", "floor_us", "aba_us"):
                results.put(f"scale.n{n}.{name}", f"chain n={n} {name[:-3]}", row[name], "µs")
    results.scaling = rows
    sizes = [r["n"] for r in rows]
    for name in ("controller_us", "rk4_us", "floor_us", "aba_us"):
        slope = fitted_exponent(sizes, [r[name] for r in rows])
        results.put(
            f"scale.slope.{name[:-3]}",
            f"exponent of {name[:-3]} (n ≥ {SLOPE_FROM})",
            slope,
            "",
            "info",
        )
    if plot is not None:
        write_plot(rows, plot)
        results.notes["scaling_plot"] = str(plot)


def write_plot(rows: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sizes = np.array([r["n"] for r in rows], dtype=float)
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    fig, ax = plt.subplots(figsize=(7.0, 6.0))
    curves = (
        ("rk4_us", "one RK4 step (4 controller calls + 4 aba + log)", "o-"),
        ("controller_us", "controller step", "s-"),
        ("floor_us", "floor: 2 × computeJointTorqueRegressor", "^--"),
        ("aba_us", "pin.aba", "v--"),
    )
    for key, label, style in curves:
        times = [r[key] for r in rows]
        slope = fitted_exponent([r["n"] for r in rows], times)
        suffix = f" (slope {slope:.2f})" if slope is not None else ""
        ax.loglog(sizes, times, style, label=label + suffix)
    reference = np.array([r["rk4_us"] for r in rows])
    for power, style in ((1, ":"), (2, "-.")):
        guide = reference[-1] * (sizes / sizes[-1]) ** power
        ax.loglog(sizes, guide, style, color="grey", linewidth=0.8, label=f"∝ n^{power}")
    ax.set_xticks(sizes)
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("joints n (random revolute chain)")
    ax.set_ylabel("time [µs]")
    ax.set_title(f"pinadapt cost growth (slopes fitted for n ≥ {SLOPE_FROM})")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    log(f"[scaling] wrote {path}")


# =============================================================================== 5. memory
def peak_rss_kib() -> int:
    """Peak resident memory of this process [KiB]: ``VmHWM`` of ``/proc/self/status``.

    ``getrusage(RUSAGE_SELF).ru_maxrss`` is only the fallback: on Linux it keeps the
    high-water mark of the image before ``exec``, i.e. of the (v)forking parent.
    """
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def memory_child(t_final: float, log_every: int) -> None:
    """Run in a subprocess: the 2R through Pinocchio for ``t_final`` s; print JSON to stdout."""
    setup = pin2r_setup()
    setup.run(0.01)
    baseline = peak_rss_kib()
    start = time.perf_counter()
    result = setup.run(t_final, log_every=log_every)
    seconds = time.perf_counter() - start
    peak = peak_rss_kib()
    print(
        json.dumps(
            {
                "wall_s": seconds,
                "rows": int(result.t.shape[0]),
                "baseline_kib": baseline,
                "peak_kib": peak,
                "rms": result.summary.rms_before.tolist(),
            }
        )
    )


def memory_run(results: Results, key: str, label: str, t_final: float, log_every: int) -> None:
    log(f"[memory] {label}: {t_final:g} s simulated, log_every={log_every}")
    command = [
        sys.executable,
        str(Path(__file__).resolve()),
        "--_memory-child",
        repr(t_final),
        str(log_every),
    ]
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, check=False, env=_env())
    total = time.perf_counter() - start
    if done.returncode != 0:
        results.notes[key] = f"memory run failed: {_tail(done)}"
        log(f"[memory] {results.notes[key]}")
        return
    data = json.loads(done.stdout.strip().splitlines()[-1])
    results.put(f"mem.{key}.simulated_s", f"{label} simulated", t_final, "s", "info")
    results.put(f"mem.{key}.rows", f"{label} logged rows", data["rows"], "", "info")
    results.put(f"mem.{key}.wall_s", f"{label} simulation wall", data["wall_s"], "s")
    results.put(f"mem.{key}.process_s", f"{label} whole process", total, "s")
    results.put(
        f"mem.{key}.rt", f"{label} speed", t_final / data["wall_s"], "× real time", "higher"
    )
    results.put(
        f"mem.{key}.baseline_mb", f"{label} RSS before the run", data["baseline_kib"] / 1024, "MB"
    )
    results.put(f"mem.{key}.peak_mb", f"{label} peak RSS", data["peak_kib"] / 1024, "MB")


def bench_memory(results: Results, settings: Settings, long: bool) -> None:
    # The log is preallocated, so a run with as many rows has the same footprint: this short
    # run (every step logged) is the default proxy for the 1-hour run.
    t_proxy = settings.memory_proxy_t
    memory_run(results, "proxy", f"{t_proxy:g} s, every step logged", t_proxy, 1)
    if long:
        memory_run(results, "long", "1 h at 1 kHz, log_every=100", 3600.0, 100)


# =============================================================================== 6. compiled
#: Chains of the compiled cost growth (each size is compiled once; n = 60 takes minutes).
COMPILED_CHAIN_SIZES = (2, 4, 8, 16, 32, 60)
#: A chain size is skipped once compiling the previous one took longer than this [s].
COMPILE_BUDGET_S = 300.0


def _max_relative_difference(a: Any, b: Any) -> float:
    """Largest difference of two runs' logged columns, relative to each column's scale."""
    worst = 0.0
    for name in ("q", "q_d", "e", "qdot", "theta_hat", "tau", "lyapunov"):
        x, y = getattr(a, name), getattr(b, name)
        finite = np.isfinite(y)
        if x.shape != y.shape or not np.array_equal(np.isfinite(x), finite):
            return math.inf
        if finite.any():
            scale = max(float(np.max(np.abs(y[finite]))), 1e-300)
            worst = max(worst, float(np.max(np.abs(x[finite] - y[finite]))) / scale)
    return worst


def _compiled_loop(
    results: Results, key: str, setup: Setup, t_final: float, python_t: float, repeats: int
) -> float:
    """Compile (cold cache), then time the compiled and the Python loop; return the diff."""
    start = time.perf_counter()
    setup.run(0.05, backend="compiled", status=lambda message: log(f"[compiled] {message}"))
    results.put(f"fast.{key}.compile_s", f"{setup.name} first use", time.perf_counter() - start,
                "s", "info")  # fmt: skip
    runs = [timed(lambda: setup.run(t_final, backend="compiled"))[:2] for _ in range(repeats)]
    wall_s, cpu_s = medians(runs)
    steps = round(t_final / DT)
    results.put(f"fast.{key}.wall_s", f"{setup.name} compiled wall", wall_s, "s")
    results.put(f"fast.{key}.cpu_s", f"{setup.name} compiled CPU", cpu_s, "s")
    results.put(f"fast.{key}.rt", f"{setup.name} compiled", t_final / wall_s, "× real time",
                "higher")  # fmt: skip
    results.put(f"fast.{key}.step_us", f"{setup.name} compiled RK4 step", wall_s / steps * 1e6,
                "µs")  # fmt: skip
    results.put(f"fast.{key}.step_cpu_us", f"{setup.name} compiled RK4 step CPU",
                cpu_s / steps * 1e6, "µs")  # fmt: skip
    results.put(f"fast.{key}.rt_cpu", f"{setup.name} compiled (CPU time)", t_final / cpu_s,
                "× real time", "higher")  # fmt: skip
    python_runs = [timed(lambda: setup.run(python_t))[:2] for _ in range(max(1, repeats - 1))]
    py_wall, _ = medians(python_runs)
    py_steps = round(python_t / DT)
    results.put(f"fast.{key}.python_step_us", f"{setup.name} Python RK4 step",
                py_wall / py_steps * 1e6, "µs")  # fmt: skip
    results.put(f"fast.{key}.speedup", f"{setup.name} compiled vs Python",
                (py_wall / py_steps) / (wall_s / steps), "×", "higher")  # fmt: skip
    compiled_run = setup.run(python_t, backend="compiled")
    python_run = setup.run(python_t)
    diff = _max_relative_difference(compiled_run, python_run)
    results.put(f"fast.{key}.rel_diff", f"{setup.name} compiled vs Python, max rel. diff",
                diff, "", "info")  # fmt: skip
    return diff


#: ``--baseline-src DIR``: another checkout's ``src`` whose `replay --physical` is timed too.
BASELINE_SRC: Path | None = None


def _replay_physical(
    backend: str, scratch: Path, cache: Path | None, *, src: Path | None = None
) -> tuple[float, float]:
    out = Path(tempfile.mkdtemp(prefix="replay-", dir=scratch))
    command = [*replay_command(out), "--physical"]
    if src is None:
        command += ["--backend", backend]
    env = _env()
    env.pop("PINADAPT_BACKEND", None)
    if src is not None:  # that checkout's code (same interpreter and dependencies)
        env["PYTHONPATH"] = str(src)
    if cache is not None:
        env["PINADAPT_CACHE_DIR"] = str(cache)
    cpu0 = _children_cpu()
    start = time.perf_counter()
    done = subprocess.run(command, cwd=scratch, env=env, capture_output=True, text=True,
                          check=False)  # fmt: skip
    wall_s, cpu_s = time.perf_counter() - start, _children_cpu() - cpu0
    shutil.rmtree(out, ignore_errors=True)
    if done.returncode != 0:
        raise RuntimeError(f"replay --physical --backend {backend} failed: {_tail(done)}")
    return wall_s, cpu_s


def _bench_replay_processes(results: Results, repeats: int) -> None:
    """`pinadapt replay --physical` whole processes: Python, compiled cold, compiled warm."""
    with tempfile.TemporaryDirectory(prefix="pinadapt-replay-") as tmp:
        scratch = Path(tmp)
        warm = scratch / "warm-cache"
        _replay_physical("compiled", scratch, warm)  # fills the warm cache
        samples: dict[str, list[tuple[float, float]]] = {"python": [], "cold": [], "warm": []}
        if BASELINE_SRC is not None:
            samples["baseline"] = []
        for i in range(repeats):  # alternated, so that load drifts hit all of them
            log(f"[compiled] replay --physical processes, round {i + 1}/{repeats}")
            samples["python"].append(_replay_physical("python", scratch, warm))
            samples["cold"].append(_replay_physical("compiled", scratch, scratch / f"cold{i}"))
            samples["warm"].append(_replay_physical("compiled", scratch, warm))
            if BASELINE_SRC is not None:
                samples["baseline"].append(
                    _replay_physical("python", scratch, scratch / f"base{i}", src=BASELINE_SRC)
                )
    for name, runs in samples.items():
        wall_s, cpu_s = medians(runs)
        results.put(f"fast.replay.{name}_wall_s", f"replay --physical {name} wall", wall_s, "s")
        results.put(f"fast.replay.{name}_cpu_s", f"replay --physical {name} CPU", cpu_s, "s")
    python = results.get("fast.replay.python_wall_s") or math.nan
    for name in ("cold", "warm"):
        value = results.get(f"fast.replay.{name}_wall_s") or math.nan
        results.put(f"fast.replay.{name}_ratio", f"replay --physical {name} vs Python",
                    python / value, "× faster", "higher")  # fmt: skip
    if BASELINE_SRC is not None:
        results.notes["replay_baseline_src"] = str(BASELINE_SRC)
        baseline = results.get("fast.replay.baseline_wall_s") or math.nan
        for name in ("cold", "warm"):
            value = results.get(f"fast.replay.{name}_wall_s") or math.nan
            results.put(f"fast.replay.{name}_vs_baseline", f"replay --physical {name} vs baseline",
                        baseline / value, "× faster", "higher")  # fmt: skip


def _bench_compiled_chains(results: Results, settings: Settings) -> None:
    rows = []
    skipped = None
    with tempfile.TemporaryDirectory(prefix="pinadapt-chains-") as tmp:
        for n in COMPILED_CHAIN_SIZES[:3] if settings.quick else COMPILED_CHAIN_SIZES:
            if skipped is not None:
                rows.append({"n": n, "note": skipped})
                continue
            log(f"[compiled] chain of {n} revolute joints")
            path = Path(tmp) / f"chain{n}.urdf"
            path.write_text(chain_urdf(n, seed=n), encoding="utf-8")
            robot = Robot.from_urdf(path)
            setup = arm_setup(robot, np.random.default_rng(n).uniform(-0.5, 0.5, n), full_kd=True)
            start = time.perf_counter()
            setup.run(5 * DT, backend="compiled", status=lambda m: log(f"[compiled] {m}"))
            compile_s = time.perf_counter() - start
            steps = 10 * settings.scaling_steps
            samples, py_samples, note = [], [], ""
            for _ in range(settings.scaling_repeats):
                try:
                    run = setup.run(steps * DT, backend="compiled")
                    samples.append(run.summary.wall_time_s / steps * 1e6)
                except DivergenceError as error:
                    done = max(1, error.partial.summary.steps)
                    samples.append(error.partial.summary.wall_time_s / done * 1e6)
                    note = "diverged"
                py_steps = settings.scaling_steps
                try:
                    run = setup.run(py_steps * DT)
                    py_samples.append(run.summary.wall_time_s / py_steps * 1e6)
                except DivergenceError as error:
                    done = max(1, error.partial.summary.steps)
                    py_samples.append(error.partial.summary.wall_time_s / done * 1e6)
            row = {
                "n": n,
                "params": len(setup.controller.parameterization.names),
                "compile_s": compile_s,
                "compiled_us": statistics.median(samples),
                "python_us": statistics.median(py_samples),
                "note": note,
            }
            rows.append(row)
            results.put(f"fast.chain.n{n}.compiled_us", f"chain n={n} compiled step",
                        row["compiled_us"], "µs")  # fmt: skip
            results.put(f"fast.chain.n{n}.python_us", f"chain n={n} Python step",
                        row["python_us"], "µs")  # fmt: skip
            results.put(f"fast.chain.n{n}.compile_s", f"chain n={n} compile", compile_s, "s",
                        "info")  # fmt: skip
            if compile_s > COMPILE_BUDGET_S:
                skipped = f"skipped: n={n} took {compile_s:.0f} s to compile"
    results.notes["compiled_chains"] = json.dumps(rows)
    measured = [r for r in rows if "compiled_us" in r]
    sizes = [r["n"] for r in measured]
    for name in ("compiled_us", "python_us", "compile_s"):
        slope = fitted_exponent(sizes, [r[name] for r in measured])
        results.put(f"fast.chain.slope.{name}", f"exponent of {name} (n ≥ {SLOPE_FROM})", slope,
                    "", "info")  # fmt: skip


def bench_compiled(results: Results, settings: Settings, arms: dict[str, Setup]) -> None:
    """The compiled backend: closed loops, replay processes, cost growth (cold cache)."""
    try:
        import casadi  # noqa: F401
    except ImportError:
        results.notes["compiled"] = "casadi is not installed: section 6 not measured"
        return
    with tempfile.TemporaryDirectory(prefix="pinadapt-cache-") as cache:
        saved = os.environ.get("PINADAPT_CACHE_DIR")
        os.environ["PINADAPT_CACHE_DIR"] = cache
        try:
            t_final = 2.0 if settings.quick else 10.0
            python_t = 0.5 if settings.quick else 2.0
            worst = 0.0
            for key, setup, sim_t in (
                ("lesson", lesson_setup(), lesson.T_FINAL),
                ("pin2r", pin2r_setup(), lesson.T_FINAL),
                ("ur5", arms.get("ur5") or arm_setup(Robot.from_example("ur5"), POSTURES["ur5"]),
                 t_final),
                ("panda", arms.get("panda")
                 or arm_setup(Robot.from_example("panda"), POSTURES["panda"]), t_final),
            ):  # fmt: skip
                log(f"[compiled] {setup.name}: compile, {sim_t:g} s compiled, Python, compare")
                diff = _compiled_loop(results, key, setup, sim_t, python_t, settings.loop_repeats)
                worst = max(worst, diff)
            results.put("fast.max_rel_diff", "compiled vs Python, max rel. diff", worst, "",
                        "info")  # fmt: skip
            _bench_replay_processes(results, 1 if settings.quick else 3)
            _bench_compiled_chains(results, settings)
        finally:
            if saved is None:
                os.environ.pop("PINADAPT_CACHE_DIR", None)
            else:
                os.environ["PINADAPT_CACHE_DIR"] = saved


def compiled_table(results: Results) -> str:
    rows = []
    for key, label in (("lesson", "lesson θ-space"), ("pin2r", "2R through Pinocchio"),
                       ("ur5", "UR5"), ("panda", "Panda")):  # fmt: skip
        get = results.get
        rows.append([
            label, fmt(get(f"fast.{key}.compile_s")), fmt(get(f"fast.{key}.step_us")),
            fmt(get(f"fast.{key}.step_cpu_us")), fmt(get(f"fast.{key}.rt")),
            fmt(get(f"fast.{key}.rt_cpu")),
            fmt(get(f"fast.{key}.python_step_us")), fmt(get(f"fast.{key}.speedup")),
            fmt(get(f"fast.{key}.rel_diff")),
        ])  # fmt: skip
    parts = [table(["setup", "first use [s]", "step [µs]", "step CPU [µs]", "× real time",
                    "× real time (CPU)",
                    "Python step [µs]", "speed-up", "max rel. diff"], rows)]  # fmt: skip
    baseline = results.notes.get("replay_baseline_src")
    keys = [("python", "Python backend"), ("cold", "compiled, cold cache"),
            ("warm", "compiled, warm cache")]  # fmt: skip
    if baseline:
        keys.append(("baseline", f"`{baseline}` (Python loop)"))
    replay = [
        [name, fmt(results.get(f"fast.replay.{key}_wall_s")),
         fmt(results.get(f"fast.replay.{key}_cpu_s")),
         fmt(results.get(f"fast.replay.{key}_ratio")) if key != "python" else "1"]
        + ([fmt(results.get(f"fast.replay.{key}_vs_baseline")) if key in ("cold", "warm")
            else ("1" if key == "baseline" else "")] if baseline else [])
        for key, name in keys
    ]  # fmt: skip
    header = ["backend", "wall [s]", "CPU [s]", "vs Python backend"]
    parts += ["", "`pinadapt replay --physical` whole process:", "",
              table(header + (["vs baseline"] if baseline else []), replay)]  # fmt: skip
    chains = json.loads(results.notes.get("compiled_chains", "[]"))
    if chains:
        chain_rows = [
            [str(r["n"]), str(r.get("params", "")), fmt(r.get("compile_s")),
             fmt(r.get("compiled_us")), fmt(r.get("python_us")),
             fmt(r["python_us"] / r["compiled_us"]) if r.get("compiled_us") else "",
             r.get("note", "")]
            for r in chains
        ]  # fmt: skip
        slopes = ", ".join(
            f"{name} {fmt(results.get(f'fast.chain.slope.{name}'), 2)}"
            for name in ("compiled_us", "python_us", "compile_s")
        )
        parts += ["", f"Random revolute chains (exponents for n ≥ {SLOPE_FROM}: {slopes}):", "",
                  table(["n", "params", "compile [s]", "compiled step [µs]",
                         "Python step [µs]", "speed-up", "note"], chain_rows)]  # fmt: skip
    return "\n".join(parts)


# =============================================================================== reports
def fmt(value: float | None, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    if isinstance(value, int) or (float(value).is_integer() and abs(value) >= 1):
        return f"{int(value)}"
    magnitude = abs(value)
    if magnitude >= 100:
        return f"{value:.0f}"
    if magnitude >= 10:
        return f"{value:.1f}"
    if magnitude >= 1e-3:
        return f"{value:.{digits}g}" if magnitude < 1 else f"{value:.2f}"
    return f"{value:.2g}"


def table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(["---"] * len(header)) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def machine_info() -> dict[str, Any]:
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    commit = "unknown"
    try:
        head = subprocess.run(
            ["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=False,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(ROOT), "status", "--porcelain", "src"],
            capture_output=True,
            text=True,
            check=False,
        ).stdout.strip()
        commit = head + ("+dirty src" if dirty else "") if head else commit
    except OSError:
        pass
    return {
        "date": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "platform": platform.platform(),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "pinocchio": pin.__version__,
        "pinadapt": pinadapt.__version__,
        "commit": commit,
        "load_average": _load_average(),
    }


def _load_average() -> list[float] | None:
    """1, 5 and 15-minute load averages (other processes make timings noisy)."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def machine_line(machine: dict[str, Any]) -> str:
    if not machine:
        return "machine: unknown"
    return (
        f"{machine.get('date', '?')} · {machine.get('cpu', '?')}, {machine.get('cores', '?')} "
        f"cores · {machine.get('platform', '?')} · Python {machine.get('python', '?')}, numpy "
        f"{machine.get('numpy', '?')}, Pinocchio {machine.get('pinocchio', '?')} · pinadapt "
        f"{machine.get('pinadapt', '?')} @ {machine.get('commit', '?')}"
        + (f" · load average at start {load[0]}" if (load := machine.get("load_average")) else "")
        + (f", at end {end[0]}" if (end := machine.get("load_average_end")) else "")
    )


def status(target: Target, value: float | None) -> str:
    passed = target.passed(value)
    return "n/a" if passed is None else ("pass" if passed else "**FAIL**")


def targets_table(results: Results) -> str:
    rows = []
    for target in TARGETS:
        value = results.get(target.key)
        measured = "n/a" if value is None else f"{fmt(value)} {target.unit}"
        if target.key == "mem.long.peak_mb" and value is None:
            proxy = results.get("mem.proxy.peak_mb")
            if proxy is not None:
                measured = f"n/a (proxy with as many rows: {fmt(proxy)} MB)"
        rows.append(
            [
                target.label,
                f"{target.op} {fmt(target.value)} {target.unit}",
                measured,
                status(target, value),
            ]
        )
    return table(["target", "goal", "measured", "status"], rows)


def steps_table(results: Results) -> str:
    rows = []
    for name in ARMS:
        p = f"step.{name}"
        controller, floor = results.get(f"{p}.controller_us"), results.get(f"{p}.floor_us")
        ratio = controller / floor if controller and floor else None
        rows.append(
            [
                name,
                fmt(results.get(f"{p}.nv")),
                fmt(results.get(f"{p}.params")),
                fmt(controller),
                fmt(results.get(f"{p}.regressor_us")),
                fmt(floor),
                fmt(results.get(f"{p}.aba_us")),
                fmt(ratio),
            ]
        )
    rows.append(
        [
            "lesson θ-space",
            "2",
            "5",
            fmt(results.get("step.lesson.controller_us")),
            fmt(results.get("step.lesson.regressor_us")),
            "—",
            fmt(results.get("step.lesson.plant_us")) + " (plant)",
            "—",
        ]
    )
    return table(
        [
            "arm",
            "nv",
            "params",
            "controller step [µs]",
            "Y_b alone [µs]",
            "floor 2× regressor [µs]",
            "pin.aba [µs]",
            "step / floor",
        ],
        rows,
    )


LOOP_NAMES = (
    ("lesson", "lesson replay, θ-space (LessonPlant)"),
    ("pin2r", "planar 2R through Pinocchio, payload at 3 s"),
    ("ur5", "UR5, sum of sines"),
    ("panda", "Panda, sum of sines"),
    ("panda_bare", "Panda, bare loop: same Pinocchio calls, no logging or checks"),
)


def loop_table(results: Results) -> str:
    rows = []
    for key, label in LOOP_NAMES:
        p = f"loop.{key}"
        rows.append(
            [
                label,
                fmt(results.get(f"{p}.simulated_s")),
                fmt(results.get(f"{p}.wall_s")),
                fmt(results.get(f"{p}.cpu_s")),
                fmt(results.get(f"{p}.rt")),
                fmt(results.get(f"{p}.step_us")),
            ]
        )
    header = ["closed loop (RK4, dt = 1 ms)", "simulated [s]", "wall [s]", "CPU [s]"]
    return table([*header, "sim s / wall s", "µs per step (wall)"], rows)


def reference_table(results: Results) -> str:
    def row(label: str, lesson: str, ours: str, ratio: str) -> list[str]:
        return [
            label,
            fmt(results.get(f"{lesson}_s")),
            fmt(results.get(f"{ours}_s")),
            fmt(results.get(ratio)),
            f"{fmt(results.get(f'{lesson}_cpu_s'))} / {fmt(results.get(f'{ours}_cpu_s'))}",
            fmt(results.get(f"{ratio}_cpu")),
        ]

    rows = [
        row(
            "whole process: lesson `python Chapter25_Lesson1.py` vs `pinadapt replay`",
            "ref.replay.lesson",
            "ref.replay.ours",
            "ref.replay.ratio",
        ),
        row(
            "simulation alone: lesson `simulate()` vs ours, θ-space",
            "ref.sim.lesson",
            "ref.sim.theta",
            "ref.sim.theta_ratio",
        ),
        row(
            "simulation alone: lesson `simulate()` vs ours, 2R through Pinocchio",
            "ref.sim.lesson",
            "ref.sim.pin2r",
            "ref.sim.pin2r_ratio",
        ),
    ]
    cpp, theta = results.get("ref.cpp.whole_s"), results.get("ref.sim.theta_s")
    rows.append(
        [
            "compiled floor: lesson C++ whole run (-O2) vs our θ-space simulation",
            fmt(cpp),
            fmt(theta),
            fmt(cpp / theta) if cpp and theta else "n/a",
            "",
            "",
        ]
    )
    header = ["comparison", "lesson [s]", "ours [s]", "lesson / ours"]
    text = table([*header, "CPU [s] lesson / ours", "lesson / ours (CPU)"], rows)
    diff = results.get("ref.sim.max_abs_diff")
    if diff is not None:
        text += f"\n\nSame work check: max |ours − lesson| over the θ-space log = {diff:.2g}."
    notes = [results.notes[k] for k in ("replay", "lesson_program", "cpp") if k in results.notes]
    if notes:
        text += "\n\nNotes: " + "; ".join(notes) + "."
    return text


def scaling_table(results: Results) -> str:
    rows = []
    for r in results.scaling:
        rows.append(
            [
                str(r["n"]),
                str(r["params"]),
                fmt(r["controller_us"]),
                fmt(r["rk4_us"]),
                fmt(r["floor_us"]),
                fmt(r["aba_us"]),
                r.get("note", ""),
            ]
        )
    rows.append(
        [
            f"exponent (n ≥ {SLOPE_FROM})",
            "",
            fmt(results.get("scale.slope.controller")),
            fmt(results.get("scale.slope.rk4")),
            fmt(results.get("scale.slope.floor")),
            fmt(results.get("scale.slope.aba")),
            "",
        ]
    )
    return table(
        [
            "n",
            "base params",
            "controller step [µs]",
            "RK4 step [µs]",
            "floor 2× regressor [µs]",
            "pin.aba [µs]",
            "note",
        ],
        rows,
    )


def memory_table(results: Results) -> str:
    rows = []
    for key, label in (
        ("proxy", "short run, every step logged (default)"),
        ("long", "1 h at 1 kHz, log_every = 100 (`--long`)"),
    ):
        p = f"mem.{key}"
        if results.get(f"{p}.peak_mb") is None:
            rows.append([label, "not run", "", "", "", "", ""])
            continue
        rows.append(
            [
                label,
                fmt(results.get(f"{p}.simulated_s")),
                fmt(results.get(f"{p}.rows")),
                fmt(results.get(f"{p}.wall_s")),
                fmt(results.get(f"{p}.rt")),
                fmt(results.get(f"{p}.baseline_mb")),
                fmt(results.get(f"{p}.peak_mb")),
            ]
        )
    return table(
        [
            "2R through Pinocchio",
            "simulated [s]",
            "rows",
            "wall [s]",
            "× real time",
            "RSS before run [MB]",
            "peak RSS [MB]",
        ],
        rows,
    )


def report(results: Results, *, compact: bool) -> str:
    parts = [f"Machine: {machine_line(results.machine)}", ""]
    if results.config.get("quick"):
        parts += [
            "**Quick run** (`--quick`): fewer repetitions, shorter runs; smoke test only.",
            "",
        ]
    parts += ["### Targets", "", targets_table(results), ""]
    sections = [
        ("### 1. Controller step", "step.", steps_table),
        ("### 2. Closed-loop speed", "loop.", loop_table),
        ("### 3. Against the lesson's programs", "ref.", reference_table),
        ("### 4. Cost growth on random revolute chains", "scale.", scaling_table),
        ("### 5. Memory", "mem.", memory_table),
        ("### 6. Compiled backend", "fast.", compiled_table),
        ("### 7. Deployable controller step", "digital.", digital_table),
    ]
    for title, prefix, render in sections:
        if not any(k.startswith(prefix) for k in results.metrics):
            continue
        if compact and prefix == "scale.":
            parts += [title, "", scaling_table(results), "", "Plot: `benchmarks/scaling.png`.", ""]
            continue
        parts += [title, "", render(results), ""]
    return "\n".join(parts).rstrip() + "\n"


def compare(path_a: Path, path_b: Path) -> str:
    a = Results.from_json(json.loads(path_a.read_text(encoding="utf-8")))
    b = Results.from_json(json.loads(path_b.read_text(encoding="utf-8")))
    lines = [
        f"A = `{path_a}`: {machine_line(a.machine)}",
        f"B = `{path_b}`: {machine_line(b.machine)}",
        "",
    ]
    rows = []
    keys = list(a.metrics) + [k for k in b.metrics if k not in a.metrics]
    for key in keys:
        meta = a.metrics.get(key) or b.metrics[key]
        va, vb = a.get(key), b.get(key)
        change = ""
        if meta["better"] in ("lower", "higher") and va and vb:
            factor = va / vb if meta["better"] == "lower" else vb / va
            change = f"{factor:.2f}×" + (
                " better" if factor > 1.02 else " worse" if factor < 0.98 else " same"
            )
        rows.append([meta["label"], meta["unit"], fmt(va), fmt(vb), change])
    lines.append(table(["metric", "unit", "A", "B", "B vs A"], rows))
    return "\n".join(lines) + "\n"


# =============================================================================== profile
def profile(name: str, seconds: float) -> None:
    """Profile one closed loop with pyinstrument (and cProfile for C-level calls)."""
    import cProfile
    import io
    import pstats

    if name == "replay":
        with tempfile.TemporaryDirectory(prefix="pinadapt-profile-") as tmp:
            report_file = Path(tmp) / "profile.txt"
            command = [sys.executable, "-m", "pyinstrument", "-i", "0.0005", "-r", "text"]
            command += ["-o", str(report_file), *replay_command(Path(tmp) / "out")[1:]]
            done = subprocess.run(command, env=_env(), capture_output=True, text=True, check=False)
            if done.returncode != 0 or not report_file.is_file():
                print(f"profiling `pinadapt replay` failed: {_tail(done)}")
                return
            print("## pyinstrument: `pinadapt replay` whole process\n")
            print(report_file.read_text(encoding="utf-8"))
        return
    if name == "lesson":
        setup = lesson_setup()
    elif name == "pin2r":
        setup = pin2r_setup()
    else:
        setup = arm_setup(Robot.from_example(name), POSTURES[name])
    setup.run(0.05)
    try:
        from pyinstrument import Profiler
    except ImportError:
        print("pyinstrument is not installed (pip install pyinstrument); cProfile only.")
    else:
        profiler = Profiler(interval=0.0001)
        profiler.start()
        setup.run(seconds)
        profiler.stop()
        # The flat view first: rendering the tree processes the session's frames in place.
        flat = profiler.output_text(unicode=True, flat=True, time="percent_of_total")
        tree = profiler.output_text(unicode=True, time="percent_of_total")
        print(f"## pyinstrument: {setup.name}, {seconds:g} s simulated\n")
        print(tree)
        print("## pyinstrument, flat self time ('[self] file' sums a file's own lines)\n")
        print(flat)
    stats_file = io.StringIO()
    cp = cProfile.Profile()
    cp.enable()
    setup.run(seconds)
    cp.disable()
    pstats.Stats(cp, stream=stats_file).sort_stats("tottime").print_stats(25)
    print(
        f"## cProfile (tottime, C calls included; overhead inflates Python frames): {setup.name}\n"
    )
    print(stats_file.getvalue())


# =============================================================================== main
def parse(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--save", metavar="FILE.json", help="write every number as JSON")
    parser.add_argument(
        "--compare",
        nargs=2,
        metavar=("A.json", "B.json"),
        help="print two saved runs side by side and exit",
    )
    parser.add_argument("--load", metavar="FILE.json", help="render a saved run, run nothing")
    parser.add_argument(
        "--reference",
        metavar="DIR",
        help="folder with the lesson's programs (default: extract them)",
    )
    parser.add_argument("--quick", action="store_true", help="smoke run (< 1 minute)")
    parser.add_argument(
        "--baseline-src",
        metavar="DIR",
        help="also time `replay --physical` with another checkout's src/ on PYTHONPATH (e.g. a"
        " git worktree of the commit an issue was filed at)",
    )
    parser.add_argument(
        "--compile-budget",
        type=float,
        default=COMPILE_BUDGET_S,
        metavar="S",
        help="compiled cost growth: skip the larger chains once one took longer than S"
        f" seconds to compile (default {COMPILE_BUDGET_S:g})",
    )
    parser.add_argument(
        "--long", action="store_true", help="add the 1-hour 1 kHz memory run (several minutes)"
    )
    parser.add_argument(
        "--markdown", action="store_true", help="print only the README results block"
    )
    parser.add_argument(
        "--sections",
        default=",".join(SECTIONS),
        help=f"comma-separated subset of {','.join(SECTIONS)}",
    )
    parser.add_argument(
        "--plot",
        metavar="FILE.png",
        help="scaling plot (default benchmarks/scaling.png; none with --quick)",
    )
    parser.add_argument(
        "--profile",
        metavar="SETUP",
        choices=("lesson", "pin2r", "planar_2r", "ur5", "panda", "replay"),
        help="profile one closed loop and exit",
    )
    parser.add_argument(
        "--profile-seconds", type=float, default=4.0, help="simulated seconds of the profiled run"
    )
    parser.add_argument(
        "--_memory-child",
        nargs=2,
        metavar=("T", "LOG_EVERY"),
        dest="memory_child",
        help=argparse.SUPPRESS,
    )
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    if args.memory_child:
        memory_child(float(args.memory_child[0]), int(args.memory_child[1]))
        return 0
    if args.compare:
        print(compare(Path(args.compare[0]), Path(args.compare[1])), end="")
        return 0
    if args.profile:
        profile(args.profile, args.profile_seconds)
        return 0
    if args.load:
        results = Results.from_json(json.loads(Path(args.load).read_text(encoding="utf-8")))
        print(report(results, compact=args.markdown), end="")
        return 0

    sections = {s.strip() for s in args.sections.split(",") if s.strip()}
    unknown = sections - set(SECTIONS)
    if unknown:
        print(f"unknown sections {sorted(unknown)}; known: {', '.join(SECTIONS)}", file=sys.stderr)
        return 2
    settings = Settings.make(args.quick)
    global COMPILE_BUDGET_S, BASELINE_SRC  # command-line settings of this script
    COMPILE_BUDGET_S = args.compile_budget
    BASELINE_SRC = Path(args.baseline_src).resolve() if args.baseline_src else None
    plot = Path(args.plot) if args.plot else (None if args.quick else BENCH_DIR / "scaling.png")
    results = Results(machine=machine_info())
    results.config = {
        "quick": args.quick,
        "long": args.long,
        "sections": sorted(sections),
        "settings": settings.__dict__,
    }
    start = time.perf_counter()
    arms: dict[str, Setup] = {}
    if sections & {"steps", "loop", "reference"}:
        log("[setup] loading planar_2r, ur5, panda and their base parameters")
        for name in ARMS:
            arms[name] = arm_setup(Robot.from_example(name), POSTURES[name])
    if "steps" in sections:
        bench_steps(results, settings, arms)
    if "loop" in sections:
        bench_loop(results, settings, arms)
    if "reference" in sections:
        bench_reference(results, settings, args.reference, arms)
    if "scaling" in sections:
        bench_scaling(results, settings, plot)
    if "memory" in sections or args.long:
        bench_memory(results, settings, args.long)
    if "compiled" in sections:
        bench_compiled(results, settings, arms)
    if "digital" in sections:
        bench_digital(results, settings)
    results.config["total_wall_s"] = time.perf_counter() - start
    results.machine["load_average_end"] = _load_average()
    log(f"[done] {results.config['total_wall_s']:.0f} s")
    if args.save:
        Path(args.save).write_text(
            json.dumps(results.to_json(), indent=2, ensure_ascii=False) + "\n", encoding="utf-8"
        )
        log(f"[done] wrote {args.save}")
    print(report(results, compact=args.markdown), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())

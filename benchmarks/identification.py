"""Identification from logs: the simulated round trip, a realistic stand-in, speed, a real log.

Cases (all by default; name some to run only those):

- ``accuracy``: the simulated round trip. A Panda (example-robot-data, fingers locked) with
  viscous 0.5 N·m·s/rad and Coulomb 0.3 N·m friction and a 0.05 kg·m² armature on every
  joint follows its shipped exciting trajectory (``cached_design``, 10 s period); torques by
  inverse dynamics (``pin.rnea`` with ``model.armature``, plus the friction), position noise
  1e-4 rad, torque noise 0.05 N·m, timestamps jittered ±30 % around 1 ms, no velocities logged.
  Fitted on one log, validated on another (same motion, other noise, later times), for logs
  of 20 s and 60 s (``--quick``: 10 s). Reported: the largest base-parameter error along an
  excited direction (scale-aware, as a share of the sizes) and the largest of those errors in
  standard deviations, friction and armature errors, held-out torque RMS against the injected
  noise, the physically consistent estimate (every body physical, held-out RMS against the
  unconstrained one) and the online composite estimator against the batch estimate.
- ``standin``: a realistic stand-in for a real Panda log. The arm's inertials and its
  sigmoid friction are those published by Gaz, Cognetti, Oliva, Robuffo Giordano and De Luca
  ("Dynamic identification of the Franka Emika Panda robot with retrieval of feasible
  parameters using penalty-based optimization", IEEE RA-L 4(4), 2019; Tables VIII-IX of its
  supplementary material and its friction constants, as the authors' repository
  marcocognetti/FrankaEmikaPandaDynModel states them); torque-sensor offsets; positions
  quantised to 1e-4 rad, velocities logged with noise; steps of 0.7-1.3 ms with dropped
  samples up to 8.8 ms; 40 s (``--quick``: 20 s). First half fitted, second half held out;
  the held-out relative error per joint of the URDF's nominal model, of least squares with
  friction and offset, and of the physically consistent estimate.
- ``speed``: 20 s of 1 kHz data of the 7-joint Panda (least squares; physical), each in a
  fresh process (wall time of the first ``identify`` with its imports and of a second one,
  and the peak resident memory), and how the least-squares time grows with the log's length
  and the joint count.
- ``real``: a recorded log of a real Panda in the format of the authors' repository above:
  the folder named by the environment variable ``PINADAPT_REAL_LOG``, holding
  ``exciting_traj_{time,positions,velocity,torques}.txt`` (seven values per sample; not
  shipped). Second half held out; the held-out relative error per joint of the URDF's model,
  of least squares (base parameters only; with friction and offset; physical) and of the
  published model. Without the variable the case is ``n/a``.

Usage::

    python benchmarks/identification.py [--quick] [accuracy|standin|speed|real ...]
    PINADAPT_REAL_LOG=DIR python benchmarks/identification.py

Timings are under whatever load the machine has (its load average is recorded); the workers
run with one BLAS thread unless ``OPENBLAS_NUM_THREADS`` is set (the speed case also times
the default once, not with ``--quick``).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

# Multi-threaded OpenBLAS on this shared 2-core machine spends up to 100x longer on the small
# solves of an identification (threads spin against the neighbours' load); one thread unless
# the caller says otherwise. Set before NumPy loads.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
from _harness import ROOT, NotAvailable, Target, fmt, main, table

NOISE = {"position_noise": 1e-4, "torque_noise": 0.05, "jitter": 0.3}
TERMS = {"viscous": 0.5, "coulomb": 0.3, "armature": 0.05}

# Gaz et al. 2019, supplementary Tables VIII-IX: mass [kg], centre of mass in the link frame [m],
# inertia about the centre of mass (xx, xy, xz, yy, yz, zz) [kg·m²]; friction
# phi1 / (1 + exp(-phi2 (qdot + phi3))) - phi1 / (1 + exp(-phi2 phi3)) [N·m].
GAZ_MASS = [4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522]
GAZ_COM = [
    [3.875e-03, 2.081e-03, 0.0],
    [-3.141e-03, -2.872e-02, 3.495e-03],
    [2.7518e-02, 3.9252e-02, -6.6502e-02],
    [-5.317e-02, 1.04419e-01, 2.7454e-02],
    [-1.1953e-02, 4.1065e-02, -3.8437e-02],
    [6.0149e-02, -1.4117e-02, -1.0517e-02],
    [1.0517e-02, -4.252e-03, 6.1597e-02],
]
GAZ_INERTIA = [
    [7.0337e-01, -1.3900e-04, 6.7720e-03, 7.0661e-01, 1.9169e-02, 9.1170e-03],
    [7.9620e-03, -3.9250e-03, 1.0254e-02, 2.8110e-02, 7.0400e-04, 2.5995e-02],
    [3.7242e-02, -4.7610e-03, -1.1396e-02, 3.6155e-02, -1.2805e-02, 1.0830e-02],
    [2.5853e-02, 7.7960e-03, -1.3320e-03, 1.9552e-02, 8.6410e-03, 2.8323e-02],
    [3.5549e-02, -2.1170e-03, -4.0370e-03, 2.9474e-02, 2.2900e-04, 8.6270e-03],
    [1.9640e-03, 1.0900e-04, -1.1580e-03, 4.3540e-03, 3.4100e-04, 5.4330e-03],
    [1.2516e-02, -4.2800e-04, -1.1960e-03, 1.0027e-02, -7.4100e-04, 4.8150e-03],
]
GAZ_PHI1 = [0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.56489]
GAZ_PHI2 = [5.1181, 9.0657, 10.136, 5.5903, 8.3469, 17.133, 10.336]
GAZ_PHI3 = [0.039533, 0.025882, -0.04607, 0.036194, 0.026226, -0.021047, 0.0035526]
#: Torque-sensor offsets of the stand-in [N·m].
OFFSETS = [0.3, -0.5, 0.2, 0.4, -0.1, 0.05, -0.02]

_RT = "round trip, 20 s"
_SPEED = "20 s of 1 kHz data, 7 joints, fresh process"
TARGETS = (
    Target(
        f"{_RT}: base parameters, largest error along an excited direction",
        "accuracy.20s.percent.excited_error_max",
        "<=",
        2.0,
        "%",
    ),
    Target(f"{_RT}: viscous friction, largest error", "accuracy.20s.percent.viscous", "<=", 5, "%"),
    Target(f"{_RT}: Coulomb friction, largest error", "accuracy.20s.percent.coulomb", "<=", 5, "%"),
    Target(f"{_RT}: armature, largest error", "accuracy.20s.percent.armature", "<=", 5.0, "%"),
    Target(
        f"{_RT}: held-out torque RMS / injected noise, worst joint",
        "accuracy.20s.held_out_unfiltered_rms_over_noise_max",
        "<=",
        1.2,
        "×",
    ),
    Target(
        f"{_RT}: physical estimate physical on every body (1 = yes)",
        "accuracy.20s.physical_every_body",
        ">=",
        1,
        "",
    ),
    Target(
        f"{_RT}: physical / unconstrained held-out RMS, worst joint",
        "accuracy.20s.physical_over_unconstrained_max",
        "<=",
        1.1,
        "×",
    ),
    Target(
        f"{_RT}: online composite vs batch, largest excited error",
        "accuracy.20s.percent.online_vs_batch",
        "<=",
        5.0,
        "%",
    ),
    Target(
        "stand-in log: physical / unconstrained held-out error, worst joint",
        "standin.physical_over_least_squares_max",
        "<=",
        1.2,
        "×",
    ),
    Target(
        "real Panda log: least squares + friction + offset / published model, worst joint",
        "real.least_squares_over_published_max",
        "<=",
        1.0,
        "×",
    ),
    Target(
        "real Panda log: physical / unconstrained held-out error, worst joint",
        "real.physical_over_least_squares_max",
        "<=",
        1.2,
        "×",
    ),
    Target(f"{_SPEED}: least squares", "speed.panda_20s.least_squares.seconds", "<=", 10.0, "s"),
    Target(f"{_SPEED}: physical", "speed.panda_20s.physical.seconds", "<=", 60.0, "s"),
    Target(f"{_SPEED}: peak memory", "speed.panda_20s_peak_mb", "<=", 1000.0, "MB"),
)


# --------------------------------------------------------------------------- helpers
def panda() -> Any:
    from pinadapt import Robot

    return Robot.from_example("panda")


def design(robot: Any) -> Any:
    from pinadapt.control.parameterization import BaseParameterization
    from pinadapt.excitation.cache import cached_design

    return cached_design(robot, duration=10.0, parameterization=BaseParameterization(robot))


def round_trip_logs(duration: float) -> tuple[Any, Any, Any]:
    from pinadapt.identification import Sampling, synthetic_log

    robot = panda()
    trajectory = design(robot)  # the torques include TERMS' armature through model.armature
    fit = synthetic_log(robot, trajectory, duration, Sampling(seed=1, **NOISE), **TERMS)
    held = synthetic_log(
        robot, trajectory, duration, Sampling(seed=2, start=duration, **NOISE), **TERMS
    )
    return robot, fit, held


def with_armature(robot: Any) -> Any:
    """``robot`` with the round trip's armature in ``model.armature`` (``rnea`` includes it)."""
    import pinocchio as pin

    from pinadapt import Robot

    model = pin.Model(robot.model)
    model.armature[:] = TERMS["armature"]
    return Robot(model, name=robot.name)


def truth(identification: Any, robot: Any) -> np.ndarray:
    theta = identification.model.true_parameters(with_armature(robot))
    for k, (kind, _) in enumerate(identification.model.terms):
        theta[identification.model.n_base + k] = TERMS.get(kind, 0.0)
    return theta


def gaz_robot() -> Any:
    import pinocchio as pin

    from pinadapt import Robot

    model = pin.Model(panda().model)
    for j in range(7):
        xx, xy, xz, yy, yz, zz = GAZ_INERTIA[j]
        tensor = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        model.inertias[j + 1] = pin.Inertia(GAZ_MASS[j], np.array(GAZ_COM[j]), tensor)
    return Robot(model, name="panda")


def gaz_friction(qdot: np.ndarray) -> np.ndarray:
    phi1, phi2, phi3 = (np.array(v) for v in (GAZ_PHI1, GAZ_PHI2, GAZ_PHI3))
    return phi1 / (1 + np.exp(-phi2 * (qdot + phi3))) - phi1 / (1 + np.exp(-phi2 * phi3))


# --------------------------------------------------------------------------- accuracy
def accuracy(quick: bool) -> dict[str, Any]:
    """The simulated round trip per log duration, keyed ``"20s"`` (``--quick``: 10 s only)."""
    return {f"{d:g}s": round_trip(d) for d in ((10.0,) if quick else (20.0, 60.0))}


def round_trip(duration: float) -> dict[str, Any]:
    """Fit ``duration`` seconds, validate on as many later ones: the accuracy figures."""
    from pinadapt.identification import identify, online

    robot, fit, held = round_trip_logs(duration)
    start = time.perf_counter()
    ident = identify(robot, fit, friction="both", armature=True, physical=True)
    elapsed = time.perf_counter() - start
    ls = ident.unconstrained
    errors = _direction_errors(ls, truth(ls, robot))
    terms = _term_errors(ls)
    held_ls, held_phys = ls.validate(held), ident.validate(held)
    start = time.perf_counter()
    estimate = online(ls, fit)
    online_time = time.perf_counter() - start
    over_noise = held_ls.unfiltered_rms / NOISE["torque_noise"]
    over_unconstrained = held_phys.rms / held_ls.rms
    online_error = ls.excited_error(estimate.final)
    return {
        "duration_s": duration,
        "excited_directions": int(errors["count"]),
        "base_parameters": ls.model.n_base,
        "excited_error_max": errors["max"],
        "excited_error_max_sigmas": errors["max_sigmas"],
        "excited_error_by_eigenvalue": errors["by_eigenvalue"],
        "term_error_max": terms,
        "absorbed": list(ls.model.absorbed),
        "held_out_unfiltered_rms_over_noise": over_noise.tolist(),
        "held_out_unfiltered_rms_over_noise_max": float(np.max(over_noise)),
        "held_out_filtered_rms": held_ls.rms.tolist(),
        "physical_every_body": bool(ident.physical),
        "physical_over_unconstrained": over_unconstrained.tolist(),
        "physical_over_unconstrained_max": float(np.max(over_unconstrained)),
        "least_squares_physical": ls.physical,
        "online_excited_error_vs_batch": online_error,
        "online_s": online_time,
        "identify_with_physical_s": elapsed,
        # The same errors in percent, for the targets.
        "percent": {
            "excited_error_max": 100 * errors["max"],
            **{kind: 100 * value for kind, value in terms.items()},
            "online_vs_batch": 100 * online_error,
        },
    }


def _term_errors(identification: Any) -> dict[str, float]:
    """The largest relative error of each friction and armature term (absorbed ones left out)."""
    return {
        kind: float(np.max(np.abs(identification.term(kind)[mask] / value - 1.0)))
        for kind, value in TERMS.items()
        for mask in [identification.term(kind) != 0.0]
    }


def _direction_errors(identification: Any, reference: np.ndarray) -> dict[str, Any]:
    ex = identification.excitation
    b = len(ex.names)
    values, vectors = np.linalg.eigh(ex.normalized)
    error = (identification.theta[:b] - reference[:b]) / ex.scales
    covariance = identification.covariance[:b, :b] / np.outer(ex.scales, ex.scales)
    excited = values >= ex.threshold
    along = np.abs(vectors[:, excited].T @ error)
    sigma = np.sqrt(np.einsum("ik,ij,jk->k", vectors[:, excited], covariance, vectors[:, excited]))
    bands = [(1e-4, 1e-3), (1e-3, 1e-2), (1e-2, np.inf)]
    by_band = {
        f"[{low:g}, {high:g})": float(
            np.max(along[(values[excited] >= low) & (values[excited] < high)], initial=0.0)
        )
        for low, high in bands
    }
    return {
        "count": int(np.count_nonzero(excited)),
        "max": float(np.max(along)),
        "max_sigmas": float(np.max(along / sigma)),
        "by_eigenvalue": by_band,
    }


# --------------------------------------------------------------------------- stand-in
def standin_log(robot: Any, duration: float, seed: int = 3) -> Any:
    from pinadapt.identification import Log

    trajectory = design(robot)
    rng = np.random.default_rng(seed)
    steps = 1e-3 * (1 + rng.uniform(-0.3, 0.3, int(duration * 1200)))
    dropped = rng.random(steps.size) < 0.004
    steps[dropped] = rng.uniform(2e-3, 8.8e-3, int(np.count_nonzero(dropped)))
    t = np.concatenate(([0.0], np.cumsum(steps)))
    t = t[t <= duration]
    q, qdot, tau = (np.empty((t.size, 7)) for _ in range(3))
    for k, time_k in enumerate(t):
        point = trajectory(float(time_k))
        q[k], qdot[k] = point.q, point.qdot
        tau[k] = robot.inverse_dynamics(point.q, point.qdot, point.qddot)
    tau += gaz_friction(qdot) + np.array(OFFSETS) + 0.05 * rng.standard_normal(tau.shape)
    quantised = np.round(q, 4)  # encoder output with 4 decimals, as the real log's
    measured_qdot = qdot + 0.002 * rng.standard_normal(qdot.shape)
    return Log(t, quantised, tau, measured_qdot, robot.joint_names, ((0, t.size),), "stand-in")


def standin(quick: bool) -> dict[str, Any]:
    """The stand-in log (40 s, ``--quick``: 20 s): held-out errors of three models."""
    from dataclasses import replace

    from pinadapt.identification import identify

    duration = 20.0 if quick else 40.0
    robot = gaz_robot()
    fit, held = standin_log(robot, duration).split(0.5)
    nominal_robot = panda()
    start = time.perf_counter()
    ls = identify(nominal_robot, fit, friction="both", offset=True)
    ls_time = time.perf_counter() - start
    start = time.perf_counter()
    phys = identify(nominal_robot, fit, friction="both", offset=True, physical=True)
    phys_time = time.perf_counter() - start
    nominal = replace(ls, theta=ls.model.true_parameters(nominal_robot))
    ls_relative, phys_relative = ls.validate(held).relative, phys.validate(held).relative
    return {
        "duration_s": duration,
        "nominal_relative": nominal.validate(held).relative.tolist(),
        "least_squares_relative": ls_relative.tolist(),
        "physical_relative": phys_relative.tolist(),
        "physical_over_least_squares_max": float(np.max(phys_relative / ls_relative)),
        "physical_every_body": bool(phys.physical),
        "least_squares_s": ls_time,
        "physical_s": phys_time,
    }


# --------------------------------------------------------------------------- speed
WORKER = r"""
import json, sys, time
import numpy as np
sys.path.insert(0, {bench!r})
import identification as bench
from pinadapt import Robot
from pinadapt.identification import Sampling, synthetic_log, identify
robot = Robot.from_example({arm!r})
trajectory = bench.design(robot)
log = synthetic_log(robot, trajectory, {duration},
                    Sampling(seed=1, **bench.NOISE), **bench.TERMS)
start = time.perf_counter()
ident = identify(robot, log, friction="both", armature=True, physical={physical})
elapsed = time.perf_counter() - start
start = time.perf_counter()  # again, the imports done: the work itself
identify(robot, log, friction="both", armature=True, physical={physical})
warm = time.perf_counter() - start
# VmHWM: this process's own peak (ru_maxrss would carry the parent's across fork + exec).
status = open("/proc/self/status").read().split("VmHWM:")[1].split()
peak = float(status[0]) / 1024
print(json.dumps({{"seconds": elapsed, "warm_seconds": warm, "peak_mb": peak,
                   "samples": log.samples, "parameters": len(ident.names),
                   "joints": robot.model.nv}}))
"""


def worker(arm: str, duration: float, physical: bool, threads: str | None = "1") -> dict[str, Any]:
    """One timed identification of a synthetic log of ``arm`` in a fresh process."""
    code = WORKER.format(
        bench=str(Path(__file__).parent), arm=arm, duration=duration, physical=physical
    )
    env = dict(os.environ)
    env.setdefault("PYTHONPATH", str(ROOT / "src"))
    if threads is not None:
        env.setdefault("OPENBLAS_NUM_THREADS", threads)
    else:
        env.pop("OPENBLAS_NUM_THREADS", None)
    completed = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
    )
    result = json.loads(completed.stdout.strip().splitlines()[-1])
    result.update({"arm": arm, "duration_s": duration, "physical": physical, "threads": threads})
    return result


def speed(quick: bool) -> dict[str, Any]:
    """20 s of the Panda (least squares, physical) and the growth with log length and joints."""
    panda_20s = {
        "least_squares": worker("panda", 20.0, False),
        "physical": worker("panda", 20.0, True),
    }
    if not quick:
        panda_20s["least_squares_default_blas"] = worker("panda", 20.0, False, threads=None)
    lengths = [worker("panda", d, False) for d in ((5.0, 10.0) if quick else (5.0, 10.0, 40.0))]
    joints = [worker(arm, 20.0, False) for arm in ("planar_2r", "ur5")]
    return {
        "panda_20s": panda_20s,
        "panda_20s_peak_mb": max(row["peak_mb"] for row in panda_20s.values()),
        "length": lengths,
        "joints": joints,
    }


# --------------------------------------------------------------------------- real log
#: The files of a real log in the format of Gaz et al.'s repository, seven values per sample.
REAL_FILES = tuple(f"exciting_traj_{n}.txt" for n in ("time", "positions", "velocity", "torques"))


def real(quick: bool) -> dict[str, Any]:
    """The real log in ``$PINADAPT_REAL_LOG``: held-out errors per joint of five models."""
    folder = os.environ.get("PINADAPT_REAL_LOG")
    if not folder:
        raise NotAvailable(
            "no real log: set PINADAPT_REAL_LOG to a folder holding " + ", ".join(REAL_FILES)
        )
    return _real(Path(folder))


def read_real_log(folder: Path, robot: Any) -> Any:
    """The log in ``folder`` (:data:`REAL_FILES`) for the joints of ``robot``."""
    from pinadapt.identification import Log

    missing = [name for name in REAL_FILES if not (folder / name).is_file()]
    if missing:
        raise FileNotFoundError(f"PINADAPT_REAL_LOG={folder} lacks {', '.join(missing)}")

    def read(name: str) -> np.ndarray:
        return np.loadtxt(folder / f"exciting_traj_{name}.txt")

    t = read("time")
    q, qdot, tau = (read(n).reshape(-1, 7) for n in ("positions", "velocity", "torques"))
    return Log(t, q, tau, qdot, robot.joint_names, ((0, t.size),), str(folder))


def published_relative(ls: Any, held: Any) -> np.ndarray:
    """The held-out relative error per joint of Gaz et al.'s model, filtered as ``ls``'s."""
    from pinadapt.identification.rows import filtered_prediction
    from pinadapt.identification.signals import lowpass, segments

    published = ls.model.true_parameters(gaz_robot())
    published[ls.model.n_base :] = 0.0
    error2, measured2 = np.zeros(7), np.zeros(7)
    for segment in segments(held, ls.cutoff):
        inner = segment.inner
        predicted = filtered_prediction(ls.model, published, segment, ls.formulation, ls.cutoff)
        predicted += lowpass(gaz_friction(segment.qdot), ls.cutoff, segment.step)
        error2 += np.sum((segment.tau[inner] - predicted[inner]) ** 2, axis=0)
        measured2 += np.sum(segment.tau[inner] ** 2, axis=0)
    return np.sqrt(error2 / measured2)


def _real(folder: Path) -> dict[str, Any]:
    from dataclasses import replace

    from pinadapt.identification import identify

    robot = panda()
    log = read_real_log(folder, robot)
    fit, held = log.split(0.5)
    base = identify(robot, fit)
    ls = identify(robot, fit, friction="both", offset=True)
    phys = identify(robot, fit, friction="both", offset=True, physical=True)
    nominal = replace(base, theta=base.model.true_parameters(robot))
    published = published_relative(ls, held)
    ls_relative, phys_relative = ls.validate(held).relative, phys.validate(held).relative
    relative = {
        "URDF nominal": nominal.validate(held).relative.tolist(),
        "least squares, base only": base.validate(held).relative.tolist(),
        "published (Gaz et al. 2019)": published.tolist(),
        "least squares + friction + offset": ls_relative.tolist(),
        "physical + friction + offset": phys_relative.tolist(),
    }
    return {
        "source": str(folder),
        "samples": log.samples,
        "relative": relative,
        "least_squares_over_published_max": float(np.max(ls_relative / published)),
        "physical_over_least_squares_max": float(np.max(phys_relative / ls_relative)),
        "least_squares_physical": ls.physical,
        "physical_every_body": bool(phys.physical),
    }


CASES = {"accuracy": accuracy, "standin": standin, "speed": speed, "real": real}


# --------------------------------------------------------------------------- tables
TERM_LABELS = {"viscous": "viscous friction", "coulomb": "Coulomb friction", "armature": "armature"}


def _accuracy_column(r: dict[str, Any]) -> dict[str, Any]:
    """One log duration's cells of the accuracy table, by row label."""
    directions = f"{r['excited_directions']} / {r['base_parameters']}"
    column: dict[str, Any] = {
        "excited directions / base parameters": directions,
        "base parameters: largest error along an excited direction [%]": (
            100 * r["excited_error_max"]
        ),
        "… the same in standard deviations": r["excited_error_max_sigmas"],
    }
    for band, value in r["excited_error_by_eigenvalue"].items():
        column[f"… along directions of normalised eigenvalue in {band} [%]"] = 100 * value
    for kind, value in r["term_error_max"].items():
        column[f"{TERM_LABELS.get(kind, kind)}: largest error [%]"] = 100 * value
    noise = r["held_out_unfiltered_rms_over_noise_max"]
    column["held-out torque RMS / injected noise, worst joint"] = noise
    column["least squares already physical"] = r["least_squares_physical"]
    column["physical estimate: every body physical"] = r["physical_every_body"]
    ratio = f"{r['physical_over_unconstrained_max']:.4f}"  # near 1: four decimals
    column["physical / unconstrained held-out RMS, worst joint"] = ratio
    online = 100 * r["online_excited_error_vs_batch"]
    column["online composite vs batch: largest excited error [%]"] = online
    column["`identify` with friction, armature, physical [s]"] = r["identify_with_physical_s"]
    column["online estimator along the log [s]"] = r["online_s"]
    return column


def render_accuracy(accuracy: dict[str, Any]) -> str:
    """The round trip: one column per log duration, then the held-out error per joint."""
    runs = list(accuracy.values())
    columns = [_accuracy_column(r) for r in runs]
    durations = [f"{r['duration_s']:g} s" for r in runs]
    rows = [[label, *(c.get(label, "n/a") for c in columns)] for label in columns[0]]
    text = table(["round trip, Panda (fitted = held out)", *durations], rows)
    joints = range(len(runs[0]["held_out_unfiltered_rms_over_noise"]))
    per_joint = [
        [j + 1, *(r["held_out_unfiltered_rms_over_noise"][j] for r in runs)]
        + [r["held_out_filtered_rms"][j] for r in runs]
        for j in joints
    ]
    header = ["joint"] + [f"held-out RMS / noise, {d}" for d in durations]
    header += [f"held-out filtered RMS [N·m], {d}" for d in durations]
    absorbed = sorted({name for r in runs for name in r["absorbed"]})
    note = (
        "Errors along the excited directions are scale-aware, as a share of the parameters' "
        "sizes. Absorbed into the base parameters (left out of the term errors): "
        + (", ".join(f"`{name}`" for name in absorbed) or "none")
        + "."
    )
    return f"{text}\n\n{table(header, per_joint)}\n\n{note}"


def render_standin(c: dict[str, Any]) -> str:
    """The stand-in log: the held-out relative error per joint of each model."""
    models = {
        "URDF nominal [%]": c["nominal_relative"],
        "least squares + friction + offset [%]": c["least_squares_relative"],
        "physical + friction + offset [%]": c["physical_relative"],
    }
    rows = [
        [j + 1, *(100 * values[j] for values in models.values())]
        for j in range(len(c["nominal_relative"]))
    ]
    half = c["duration_s"] / 2
    return table(["stand-in log, joint", *models], rows) + (
        f"\n\nStand-in for a real Panda log (Gaz et al. 2019 inertials and sigmoid friction), "
        f"{c['duration_s']:g} s: {half:g} s fitted, {half:g} s held out. Physical estimate "
        f"physical on every body: {fmt(c['physical_every_body'])}; physical / least squares, "
        f"worst joint: {fmt(c['physical_over_least_squares_max'])}; least squares "
        f"{fmt(c['least_squares_s'])} s, physical {fmt(c['physical_s'])} s."
    )


def render_speed(c: dict[str, Any]) -> str:
    """The Panda's 20 s log by estimate, then the growth with log length and joint count."""
    labels = {
        "least_squares": "least squares",
        "physical": "physical",
        "least_squares_default_blas": "least squares",
    }
    rows = [
        [
            labels.get(key, key),
            r["threads"] or "default",
            r["seconds"],
            r["warm_seconds"],
            r["peak_mb"],
        ]
        for key, r in c["panda_20s"].items()
    ]
    header = ["Panda, 20 s of 1 kHz data", "BLAS threads", "first `identify` [s]"]
    first = table([*header, "second [s]", "peak memory [MB]"], rows)
    growth = sorted(
        [*c["length"], c["panda_20s"]["least_squares"]], key=lambda r: r["duration_s"]
    ) + sorted(c["joints"], key=lambda r: r["parameters"])
    rows = [
        [
            r["arm"],
            r.get("joints", "n/a"),
            r["duration_s"],
            r["samples"],
            r["parameters"],
            r["seconds"],
            r["warm_seconds"],
            1e3 * r["warm_seconds"] / r["samples"] * 1e3,
            r["peak_mb"],
        ]
        for r in growth
    ]
    header = ["least squares, one BLAS thread", "joints", "log [s]", "samples", "parameters"]
    header += ["first `identify` [s]", "second [s]", "second per 1000 samples [ms]"]
    second = table([*header, "peak memory [MB]"], rows)
    note = (
        "Each run in a fresh process: the first `identify` includes the imports, the second "
        "is the work alone; peak memory is the process's resident peak."
    )
    return f"{first}\n\n{second}\n\n{note}"


def render_real(c: dict[str, Any]) -> str:
    """The real log: the held-out relative error per joint of each model."""
    models = list(c["relative"])
    rows = [
        [j + 1, *(100 * c["relative"][m][j] for m in models)]
        for j in range(len(c["relative"][models[0]]))
    ]
    text = table(["real Panda log, joint", *(f"{m} [%]" for m in models)], rows)
    return text + (
        f"\n\n`{c['source']}` ({c.get('samples', 'n/a')} samples): first half fitted, second "
        "half held out; the published model as rebuilt in Pinocchio from the paper's tables "
        "(its authors' own code may differ slightly). Least squares + friction + offset / "
        "published model, worst joint: "
        f"{fmt(c['least_squares_over_published_max'])}; physical / least squares, worst joint: "
        f"{fmt(c['physical_over_least_squares_max'])}; least squares already physical: "
        f"{fmt(c['least_squares_physical'])}."
    )


RENDERERS = {
    "accuracy": render_accuracy,
    "standin": render_standin,
    "speed": render_speed,
    "real": render_real,
}


def render(cases: dict[str, Any]) -> str:
    """The tables of the cases that ran, in the order of :data:`CASES`."""
    return "\n\n".join(RENDERERS[name](cases[name]) for name in CASES if name in cases)


if __name__ == "__main__":
    sys.exit(main())

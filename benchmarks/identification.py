"""Issue 23: identification from logs: round-trip accuracy, a realistic stand-in, speed.

Sections (``--sections``, default all but ``real``):

- ``accuracy``: the simulated round trip. A Panda (example-robot-data, fingers locked) with
  viscous 0.5 N·m·s/rad and Coulomb 0.3 N·m friction and a 0.05 kg·m² armature on every
  joint follows its shipped exciting trajectory (``cached_design``, 10 s period); torques by
  inverse dynamics (``pin.rnea`` with ``model.armature``, plus the friction), position noise
  1e-4 rad, torque noise 0.05 N·m, timestamps jittered ±30 % around 1 ms, no velocities logged.
  Fitted on one log, validated on another (same motion, other noise, later times). Reported:
  the largest base-parameter error along an excited direction (scale-aware, as a share of the
  sizes) and the largest of those errors in standard deviations, friction and armature
  errors, held-out torque RMS against the injected noise, the physically consistent estimate
  (every body physical, held-out RMS against the unconstrained one) and the online composite
  estimator against the batch estimate.
- ``standin``: a realistic stand-in for a real Panda log. The arm's inertials and its
  sigmoid friction are those published by Gaz, Cognetti, Oliva, Robuffo Giordano and De Luca
  ("Dynamic identification of the Franka Emika Panda robot with retrieval of feasible
  parameters using penalty-based optimization", IEEE RA-L 4(4), 2019; Tables VIII-IX of its
  supplementary material and its friction constants, as the authors' repository
  marcocognetti/FrankaEmikaPandaDynModel states them); torque-sensor offsets; positions
  quantised to 1e-4 rad, velocities logged with noise; steps of 0.7-1.3 ms with dropped
  samples up to 8.8 ms. First half fitted, second half held out; the held-out relative error
  per joint of the URDF's nominal model, of least squares with friction and offset, and of the
  physically consistent estimate.
- ``speed``: 20 s of 1 kHz data of the 7-joint Panda (least squares; physical), each in a
  fresh process (wall time and peak resident memory), and how the least-squares time grows
  with the log's length and the joint count.
- ``real`` (``--real DIR``): a recorded log of a real Panda in the format of the authors'
  repository above (``DIR`` holding ``exciting_traj_{time,positions,velocity,torques}.txt``,
  seven values per sample): second half held out; the same table with the published model.

Usage: ``python benchmarks/identification.py [--quick] [--sections accuracy,standin,speed]
[--real DIR] [--out benchmarks/results/identification.json]``. Timings are under whatever
load the machine has (its load average is recorded); the workers run with one BLAS thread
unless ``OPENBLAS_NUM_THREADS`` is set (the speed section also times the default once).
"""

from __future__ import annotations

import argparse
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

REPO = Path(__file__).resolve().parents[1]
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


def load_average() -> float:
    return float(os.getloadavg()[0])


# --------------------------------------------------------------------------- accuracy
def accuracy(durations: list[float]) -> list[dict[str, Any]]:
    from pinadapt.identification import identify, online

    out = []
    for duration in durations:
        robot, fit, held = round_trip_logs(duration)
        start = time.perf_counter()
        ident = identify(robot, fit, friction="both", armature=True, physical=True)
        elapsed = time.perf_counter() - start
        ls = ident.unconstrained
        reference = truth(ls, robot)
        b = ls.model.n_base
        errors = _direction_errors(ls, reference)
        terms = {
            kind: float(np.max(np.abs(ls.term(kind)[mask] / value - 1.0)))
            for kind, value in TERMS.items()
            for mask in [ls.term(kind) != 0.0]
        }
        held_ls, held_phys = ls.validate(held), ident.validate(held)
        start = time.perf_counter()
        estimate = online(ls, fit)
        online_time = time.perf_counter() - start
        out.append(
            {
                "duration_s": duration,
                "excited_directions": int(errors["count"]),
                "base_parameters": b,
                "excited_error_max": errors["max"],
                "excited_error_max_sigmas": errors["max_sigmas"],
                "excited_error_by_eigenvalue": errors["by_eigenvalue"],
                "term_error_max": terms,
                "absorbed": list(ls.model.absorbed),
                "held_out_unfiltered_rms_over_noise": (held_ls.unfiltered_rms / 0.05).tolist(),
                "held_out_filtered_rms": held_ls.rms.tolist(),
                "physical_every_body": bool(ident.physical),
                "physical_over_unconstrained": (held_phys.rms / held_ls.rms).tolist(),
                "least_squares_physical": ls.physical,
                "online_excited_error_vs_batch": ls.excited_error(estimate.final),
                "online_s": online_time,
                "identify_with_physical_s": elapsed,
            }
        )
        print_accuracy(out[-1])
    return out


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


def print_accuracy(row: dict[str, Any]) -> None:
    print(f"\n## Round trip, {row['duration_s']:g} s fitted, {row['duration_s']:g} s held out")
    print(f"excited directions {row['excited_directions']} of {row['base_parameters']}")
    print(
        f"largest error along an excited direction {100 * row['excited_error_max']:.2f} % "
        f"({row['excited_error_max_sigmas']:.2f} sigma); by eigenvalue band: "
        + ", ".join(f"{k} {100 * v:.2f} %" for k, v in row["excited_error_by_eigenvalue"].items())
    )
    print(
        "friction / armature largest relative error: "
        + ", ".join(f"{k} {100 * v:.2f} %" for k, v in row["term_error_max"].items())
        + f" (absorbed: {', '.join(row['absorbed'])})"
    )
    ratio = np.array(row["held_out_unfiltered_rms_over_noise"])
    print(f"held-out RMS / injected noise: max {ratio.max():.3f} (per joint {np.round(ratio, 3)})")
    phys = np.array(row["physical_over_unconstrained"])
    print(
        f"physical: every body {row['physical_every_body']}; held-out RMS physical / "
        f"unconstrained max {phys.max():.3f}; least squares was physical: "
        f"{row['least_squares_physical']}"
    )
    print(
        f"online composite vs batch, largest excited error "
        f"{100 * row['online_excited_error_vs_batch']:.2f} % ({row['online_s']:.1f} s)"
    )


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


def standin(duration: float) -> dict[str, Any]:
    from dataclasses import replace

    from pinadapt.identification import identify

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
    row = {
        "duration_s": duration,
        "nominal_relative": nominal.validate(held).relative.tolist(),
        "least_squares_relative": ls.validate(held).relative.tolist(),
        "physical_relative": phys.validate(held).relative.tolist(),
        "physical_every_body": bool(phys.physical),
        "least_squares_s": ls_time,
        "physical_s": phys_time,
    }
    print(f"\n## Stand-in (Gaz et al. 2019 inertials and sigmoid friction), {duration:g} s")
    print("held-out relative error per joint [%]:")
    for key in ("nominal_relative", "least_squares_relative", "physical_relative"):
        print(f"  {key:24s}", " ".join(f"{100 * v:6.2f}" for v in row[key]))
    ratio = np.array(row["physical_relative"]) / np.array(row["least_squares_relative"])
    print(
        f"physical / least squares max {ratio.max():.3f}; every body physical "
        f"{row['physical_every_body']}"
    )
    return row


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
                   "samples": log.samples, "parameters": len(ident.names)}}))
"""


def worker(arm: str, duration: float, physical: bool, threads: str | None = "1") -> dict[str, Any]:
    code = WORKER.format(
        bench=str(Path(__file__).parent), arm=arm, duration=duration, physical=physical
    )
    env = dict(os.environ)
    env.setdefault("PYTHONPATH", str(REPO / "src"))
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
    print(
        "\n## Speed (fresh process each; wall time of the first identify() with its imports, "
        "of a second one, and the peak resident memory)"
    )
    rows = [worker("panda", 20.0, False), worker("panda", 20.0, True)]
    if not quick:
        rows.append(worker("panda", 20.0, False, threads=None))
    lengths = [worker("panda", d, False) for d in ((5.0, 10.0) if quick else (5.0, 10.0, 40.0))]
    joints = [worker(arm, 20.0, False) for arm in ("planar_2r", "ur5")]
    for row in [*rows, *lengths, *joints]:
        print(
            f"  {row['arm']:10s} {row['duration_s']:5.0f} s  physical={row['physical']!s:5s} "
            f"BLAS threads={row['threads'] or 'default':7s} {row['seconds']:7.2f} s "
            f"(again: {row['warm_seconds']:5.2f} s)  "
            f"{row['peak_mb']:7.0f} MB  ({row['parameters']} parameters)"
        )
    return {"panda_20s": rows, "length": lengths, "joints": joints}


# --------------------------------------------------------------------------- real log
def real(folder: Path) -> dict[str, Any]:
    from dataclasses import replace

    from pinadapt.identification import Log, identify
    from pinadapt.identification.rows import filtered_prediction
    from pinadapt.identification.signals import lowpass, segments

    def read(name: str) -> np.ndarray:
        return np.loadtxt(folder / f"exciting_traj_{name}.txt")

    t = read("time")
    q, qdot, tau = (read(n).reshape(-1, 7) for n in ("positions", "velocity", "torques"))
    robot = panda()
    log = Log(t, q, tau, qdot, robot.joint_names, ((0, t.size),), str(folder))
    fit, held = log.split(0.5)
    base = identify(robot, fit)
    ls = identify(robot, fit, friction="both", offset=True)
    phys = identify(robot, fit, friction="both", offset=True, physical=True)
    nominal = replace(base, theta=base.model.true_parameters(robot))
    published = ls.model.true_parameters(gaz_robot())
    published[ls.model.n_base :] = 0.0
    error2, measured2 = np.zeros(7), np.zeros(7)
    for segment in segments(held, ls.cutoff):
        inner = segment.inner
        predicted = filtered_prediction(ls.model, published, segment, ls.formulation, ls.cutoff)
        predicted += lowpass(gaz_friction(segment.qdot), ls.cutoff, segment.step)
        error2 += np.sum((segment.tau[inner] - predicted[inner]) ** 2, axis=0)
        measured2 += np.sum(segment.tau[inner] ** 2, axis=0)
    table = {
        "URDF nominal": nominal.validate(held).relative.tolist(),
        "least squares, base only": base.validate(held).relative.tolist(),
        "published (Gaz et al. 2019)": np.sqrt(error2 / measured2).tolist(),
        "least squares + friction + offset": ls.validate(held).relative.tolist(),
        "physical + friction + offset": phys.validate(held).relative.tolist(),
    }
    print(f"\n## Real Panda log {folder} ({log.samples} samples), second half held out [%]")
    for key, values in table.items():
        print(f"  {key:34s}", " ".join(f"{100 * v:6.2f}" for v in values))
    return {"source": str(folder), "relative": table, "least_squares_physical": ls.physical}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shorter logs, fewer timings")
    parser.add_argument("--sections", default="accuracy,standin,speed")
    parser.add_argument("--real", type=Path, help="folder of a real Panda log (see docstring)")
    parser.add_argument("--out", type=Path, default=REPO / "benchmarks/results/identification.json")
    args = parser.parse_args()
    sections = set(args.sections.split(","))
    # Sections not run keep their earlier results in the file.
    earlier = json.loads(args.out.read_text(encoding="utf-8")) if args.out.is_file() else {}
    results: dict[str, Any] = {**earlier, "load_average_start": load_average()}
    if "accuracy" in sections:
        results["accuracy"] = accuracy([10.0] if args.quick else [20.0, 60.0])
    if "standin" in sections:
        results["standin"] = standin(20.0 if args.quick else 40.0)
    if "speed" in sections:
        results["speed"] = speed(args.quick)
    if args.real is not None:
        results["real"] = real(args.real)
    results["load_average_end"] = load_average()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    print(f"\nWrote {args.out}")


if __name__ == "__main__":
    main()

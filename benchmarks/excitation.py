"""Issue 12: designed trajectories and default runs on every example arm and two foreign ones.

For each arm: design its exciting trajectory (timed), compare its condition number with the
former sum of sines', then run ``arm_experiment`` with every default (wrong prior, designed
trajectory, suggested gains) and a 1 kg payload (0.1 kg on so101) for 10 s, and record
boundedness, the after-payload RMS per joint and the final error norm.

Foreign arms (written by nobody here):

- ``puma560``: a URDF generated from the PUMA 560's standard DH table and the inertial
  parameters of Armstrong, Khatib & Burdick (1986), "The explicit dynamic model and inertial
  parameters of the PUMA 560 arm", IEEE ICRA, as tabulated in Corke's Robotics Toolbox
  (``mdl_puma560``); link 1's zero mass is given 1 g (a URDF link needs mass) and
  Ixx = Izz = 0.175 (they cannot act: link 1 only turns about its y axis), and, the paper
  giving no speeds, every joint a 2 rad/s velocity limit.
- ``kuka_iiwa``: ``kuka_iiwa/model.urdf`` shipped by the ``pybullet`` wheel (pybullet_data),
  when pybullet is installed (``pip install pybullet``); skipped otherwise.

Usage: ``python benchmarks/excitation.py [ARM ...] [--out benchmarks/excitation-results.json]``
(timings are under whatever load the machine has; the cache folder is a temporary one unless
PINADAPT_CACHE_DIR is set).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

PUMA_DH = [  # a [m], d [m], alpha [rad], q limits [deg]
    (0.0, 0.0, np.pi / 2, (-160, 160)),
    (0.4318, 0.0, 0.0, (-45, 225)),
    (0.0203, 0.15005, -np.pi / 2, (-225, 45)),
    (0.0, 0.4318, np.pi / 2, (-110, 170)),
    (0.0, 0.0, -np.pi / 2, (-100, 100)),
    (0.0, 0.0, 0.0, (-266, 266)),
]
PUMA_INERTIA = [  # mass [kg], COM in the DH link frame [m], (Ixx, Iyy, Izz) about the COM
    (1e-3, (0.0, 0.0, 0.0), (0.0, 0.35, 0.0)),
    (17.4, (-0.3638, 0.006, 0.2275), (0.13, 0.524, 0.539)),
    (4.8, (-0.0203, -0.0141, 0.070), (0.066, 0.086, 0.0125)),
    (0.82, (0.0, 0.019, 0.0), (1.8e-3, 1.3e-3, 1.8e-3)),
    (0.34, (0.0, 0.0, 0.0), (0.3e-3, 0.4e-3, 0.3e-3)),
    (0.09, (0.0, 0.0, 0.032), (0.15e-3, 0.15e-3, 0.04e-3)),
]
EXAMPLE_ARMS = ["panda", "ur3", "ur5", "ur10", "z1", "xarm7", "so101", "kinova", "planar_2r"]


def puma560_urdf(path: Path) -> Path:
    """Write the PUMA 560 (standard DH) as a URDF.

    Joint i turns about z_{i-1}; a fixed joint then applies d, a, alpha to reach DH frame i,
    where link i's inertia is given.
    """
    parts = ['<robot name="puma560">', '<link name="base"/>']
    parent = "base"
    for i, ((a, d, alpha, (lo, hi)), (m, com, inertia)) in enumerate(
        zip(PUMA_DH, PUMA_INERTIA, strict=True), start=1
    ):
        ixx, iyy, izz = inertia if i > 1 else (0.175, 0.35, 0.175)  # only Iyy acts on link 1
        parts += [
            f'<link name="turn{i}"/>',
            f'<joint name="joint{i}" type="revolute"><parent link="{parent}"/>'
            f'<child link="turn{i}"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>'
            f'<limit lower="{np.radians(lo)}" upper="{np.radians(hi)}" effort="100"'
            ' velocity="2"/></joint>',
            f'<link name="link{i}"><inertial><origin xyz="{com[0]} {com[1]} {com[2]}"'
            f' rpy="0 0 0"/><mass value="{m}"/><inertia ixx="{ixx}" iyy="{iyy}"'
            f' izz="{izz}" ixy="0" ixz="0" iyz="0"/></inertial></link>',
            f'<joint name="dh{i}" type="fixed"><parent link="turn{i}"/><child link="link{i}"/>'
            f'<origin xyz="{a} 0 {d}" rpy="{alpha} 0 0"/></joint>',
        ]
        parent = f"link{i}"
    parts.append("</robot>")
    path.write_text("\n".join(parts), encoding="utf-8")
    return path


def kuka_iiwa_urdf() -> Path | None:
    """pybullet_data's KUKA iiwa URDF, or None without pybullet."""
    try:
        import pybullet_data  # type: ignore[import-not-found]
    except ImportError:
        return None
    path = Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf"
    return path if path.is_file() else None


def load(name: str, folder: Path):
    from pinadapt import Robot

    if name == "puma560":
        return Robot.from_urdf(puma560_urdf(folder / "puma560.urdf"), name="puma560")
    if name == "kuka_iiwa":
        path = kuka_iiwa_urdf()
        return None if path is None else Robot.from_urdf(path, name="kuka_iiwa")
    return Robot.from_example(name)


def measure(name: str, folder: Path) -> dict[str, object] | None:
    from pinadapt import arm_experiment
    from pinadapt.control.parameterization import BaseParameterization
    from pinadapt.control.trajectory import SumOfSines
    from pinadapt.excitation.cache import cached_design
    from pinadapt.excitation.diagnostics import result_excitation, trajectory_excitation
    from pinadapt.simulation.experiment import DESIGN_PERIOD, exciting_amplitude, safe_posture

    robot = load(name, folder)
    if robot is None:
        return None
    param = BaseParameterization(robot)
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        designed = cached_design(robot, duration=DESIGN_PERIOD, parameterization=param)
    design_s = time.perf_counter() - start
    sines = SumOfSines.exciting(safe_posture(robot), exciting_amplitude(robot), base_frequency=0.6)
    ex_design = trajectory_excitation(robot, designed, DESIGN_PERIOD, parameterization=param)
    ex_sines = trajectory_excitation(robot, sines, DESIGN_PERIOD, parameterization=param)
    mass = 0.1 if name == "so101" else 1.0
    setup = arm_experiment(robot, t_final=10.0, payload_mass=mass)
    start = time.perf_counter()
    try:
        result = setup.run(log_every=5)
        bounded = bool(np.all(np.isfinite(result.q)) and not result.summary.partial)
    except Exception as error:  # a diverged run is a result here
        return {"arm": name, "bounded": False, "error": str(error)}
    run_s = time.perf_counter() - start
    s = result.summary
    actual = result_excitation(robot, result, parameterization=param)
    theta_true, theta_hat = result.theta_true[-1], result.theta_hat[-1]
    return {
        "arm": name,
        "dof": robot.nv,
        "base_parameters": len(param.names),
        "payload_kg": mass,
        "design_s": round(design_s, 1),
        "design_converged": bool(designed.design.get("converged", True)),
        "design_warnings": [str(w.message) for w in caught],
        "cond_designed": ex_design.condition_number,
        "cond_sines": ex_sines.condition_number,
        "unexcited_designed": len(ex_design.unexcited),
        "unexcited_sines": len(ex_sines.unexcited),
        "bounded": bounded,
        "rms_after": [float(x) for x in s.rms_after],
        "rms_after_max": float(np.max(s.rms_after)),
        "final_error_norm": float(s.final_error_norm),
        "unexcited_actual": list(actual.unexcited),
        "parameters_within_5pct": int(
            np.sum(np.abs(theta_hat - theta_true) <= 0.05 * np.abs(theta_true) + 1e-9)
        ),
        "run_s": round(run_s, 1),
        "pass": bounded and float(np.max(s.rms_after)) <= 0.02 and s.final_error_norm <= 0.01,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("arms", nargs="*", default=[*EXAMPLE_ARMS, "puma560", "kuka_iiwa"])
    parser.add_argument(
        "--out", type=Path, default=Path(__file__).with_name("excitation-results.json")
    )
    args = parser.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="pinadapt-bench-"))
    os.environ.setdefault("PINADAPT_CACHE_DIR", str(folder / "cache"))
    rows = []
    for name in args.arms:
        row = measure(name, folder)
        if row is None:
            print(f"{name}: skipped (pybullet not installed)", file=sys.stderr)
            continue
        rows.append(row)
        print(json.dumps(row), flush=True)
    previous = json.loads(args.out.read_text()) if args.out.is_file() else []
    kept = [r for r in previous if r["arm"] not in {row["arm"] for row in rows}]
    args.out.write_text(json.dumps(kept + rows, indent=1) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())

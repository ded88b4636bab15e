"""Issue 12: designed trajectories and default runs on every example arm and two foreign ones.

For each arm: design its exciting trajectory (timed), compare its condition number with the
former sum of sines', then run ``arm_experiment`` with every default (wrong prior, designed
trajectory, suggested gains) and a 1 kg payload (0.1 kg on so101) for 10 s, and record
boundedness, the after-payload RMS per joint and the final error norm.

Foreign arms (written by nobody here):

- ``puma560``: generated from the PUMA 560's DH table and the inertial parameters of
  Armstrong, Khatib & Burdick (1986) (details and sources in ``tests/_foreign.py``).
- ``kuka_iiwa``: ``kuka_iiwa/model.urdf`` shipped by the ``pybullet`` wheel (pybullet_data),
  when pybullet is installed (``pip install pybullet``); skipped otherwise.
- ``xarm6``: pybullet_data's ``xarm/xarm6_robot.urdf`` (skipped without pybullet).
- ``finger_edu``, ``tiago_pro_left_arm``, ``talos_left_arm``: example-robot-data's FingerEdu
  and the left arms of TIAGo Pro and TALOS, every other joint locked.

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

EXAMPLE_ARMS = ["panda", "ur3", "ur5", "ur10", "z1", "xarm7", "so101", "kinova", "planar_2r"]

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from _foreign import (  # noqa: E402 - the tests' generators
    FINGER_EDU,
    TALOS_LEFT_ARM,
    TIAGO_PRO_LEFT_ARM,
    example_robot_data_arm,
    kuka_iiwa_urdf,
    puma560_urdf,
    xarm6_urdf,
)

FOREIGN_ARMS = [
    "puma560",
    "kuka_iiwa",
    "xarm6",
    "finger_edu",
    "tiago_pro_left_arm",
    "talos_left_arm",
]
EXAMPLE_ROBOT_DATA = {
    "finger_edu": FINGER_EDU,
    "tiago_pro_left_arm": TIAGO_PRO_LEFT_ARM,
    "talos_left_arm": TALOS_LEFT_ARM,
}


def load(name: str, folder: Path):
    from pinadapt import Robot

    if name == "puma560":
        return Robot.from_urdf(puma560_urdf(folder / "puma560.urdf"), name="puma560")
    if name in ("kuka_iiwa", "xarm6"):
        path = kuka_iiwa_urdf() if name == "kuka_iiwa" else xarm6_urdf()
        return None if path is None else Robot.from_urdf(path, name=name)
    if name in EXAMPLE_ROBOT_DATA:
        path, locked = example_robot_data_arm(*EXAMPLE_ROBOT_DATA[name])
        return Robot.from_urdf(path, locked_joints=locked, name=name)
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


def convergence_2r() -> list[dict[str, object]]:
    """The 2R with the gradient law for 20 s from the wrong prior, slow and fast.

    On a slow (0.1 rad/s) and on a designed full-speed motion: per base parameter, excited (by
    the actual motion) and converged (final error within 5 % of its size σ_j).
    """
    from pinadapt import Robot, arm_experiment, excite
    from pinadapt.control.information import parameter_scales
    from pinadapt.excitation.diagnostics import result_excitation

    robot = Robot.from_example("planar_2r")
    rows = []
    for label, speed in (("slow", 0.1), ("designed", 1.5)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            trajectory = excite(robot, duration=20.0, max_velocity=speed, max_iterations=30)
        result = arm_experiment(robot, t_final=20.0, trajectory=trajectory).run(log_every=10)
        truth = result.theta_true[-1]
        sigma = parameter_scales(robot, truth, result.parameter_names)
        error = np.abs(result.theta_hat[-1] - truth) / sigma
        excitation = result_excitation(robot, result)
        for name, e, ok, sens in zip(
            result.parameter_names,
            error,
            excitation.excited,
            excitation.sensitivities,
            strict=True,
        ):
            rows.append(
                {
                    "motion": label,
                    "parameter": name,
                    "excited": bool(ok),
                    "sensitivity": float(sens),
                    "final_error_over_sigma": float(e),
                    "converged_5pct": bool(e <= 0.05),
                }
            )
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("arms", nargs="*", default=[*EXAMPLE_ARMS, *FOREIGN_ARMS])
    parser.add_argument(
        "--out", type=Path, default=Path(__file__).with_name("excitation-results.json")
    )
    args = parser.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="pinadapt-bench-"))
    os.environ.setdefault("PINADAPT_CACHE_DIR", str(folder / "cache"))
    rows: list[dict[str, object]] = []
    if args.arms == ["convergence"]:
        rows = convergence_2r()
        for row in rows:
            print(json.dumps(row), flush=True)
        path = args.out.with_name("excitation-convergence.json")
        path.write_text(json.dumps(rows, indent=1) + "\n", encoding="utf-8")
        return 0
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

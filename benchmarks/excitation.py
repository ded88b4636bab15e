"""Designed exciting trajectories, and the default runs on every example arm and two foreign ones.

Per arm: its exciting trajectory (``cached_design``, 10 s period: shipped with pinadapt for the
example arms, else designed now, in a fresh cache; ``design_source`` says which, ``design_s``
how long it took), its condition number (scale-aware, ``pinadapt.trajectory_excitation``)
against the sum of sines' over 10 s, then ``arm_experiment`` with every default (wrong prior,
the designed trajectory, suggested gains) and a 1 kg payload (0.1 kg on so101) for 10 s
(``--quick``: 4 s; the payload at 40 % of the run). ``pass``: bounded, after-payload RMS
≤ 0.02 rad on every joint, final error norm ≤ 0.01 rad. "unexcited" counts base parameters
below the scale-aware threshold (a 100 % error, after the others compensate, changes the
torques by less than 1 % of their RMS).

Foreign arms (written by nobody here):

- ``puma560``: generated from the PUMA 560's DH table and the inertial parameters of
  Armstrong, Khatib & Burdick (1986) (details and sources in ``tests/_foreign.py``);
- ``kuka_iiwa``: ``kuka_iiwa/model.urdf`` of the ``pybullet`` wheel (``pip install
  'pinadapt[arms]'``; ``n/a`` without it), and its ``xarm/xarm6_robot.urdf``;
- ``finger_edu``, ``tiago_pro_left_arm``, ``talos_left_arm``: example-robot-data's FingerEdu
  and the left arms of TIAGo Pro and TALOS, every other joint locked.

The ``convergence`` case: the 2R with the gradient law for 20 s (``--quick``: 10 s) from the
wrong prior on a slow
(0.1 rad/s) and on a designed full-speed (1.5 rad/s) motion: per base parameter, whether the
actual motion excites it, its sensitivity, and whether the final estimate is within 5 % of
the parameter's size σ_j (relative errors mean nothing for the ``my`` terms, whose true value
is 0).

    python benchmarks/excitation.py [--quick] [panda ur3 ... kuka_iiwa convergence]
"""

from __future__ import annotations

import sys
import tempfile
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
from _harness import ROOT, NotAvailable, Target, main, table
from _setups import fresh_cache

import pinadapt

sys.path.insert(0, str(ROOT / "tests"))
from _foreign import (
    FINGER_EDU,
    TALOS_LEFT_ARM,
    TIAGO_PRO_LEFT_ARM,
    example_robot_data_arm,
    kuka_iiwa_urdf,
    puma560_urdf,
    xarm6_urdf,
)

#: Arms of example-robot-data that are not pinadapt examples: URDF and the joints that move.
EXAMPLE_ROBOT_DATA = {
    "finger_edu": FINGER_EDU,
    "tiago_pro_left_arm": TIAGO_PRO_LEFT_ARM,
    "talos_left_arm": TALOS_LEFT_ARM,
}

ARMS = (
    "panda",
    "ur3",
    "ur5",
    "ur10",
    "z1",
    "xarm7",
    "so101",
    "kinova",
    "planar_2r",
    "puma560",
    "kuka_iiwa",
    "xarm6",
    "finger_edu",
    "tiago_pro_left_arm",
    "talos_left_arm",
)
TARGETS = tuple(
    Target(f"{arm}: designed condition number over the sines'", f"{arm}.cond_ratio", "<=", 0.1, "")
    for arm in ("panda", "ur5")
)


def load(name: str, folder: Path) -> Any:
    if name == "puma560":
        return pinadapt.Robot.from_urdf(puma560_urdf(folder / "puma560.urdf"), name="puma560")
    if name in ("kuka_iiwa", "xarm6"):
        path = kuka_iiwa_urdf() if name == "kuka_iiwa" else xarm6_urdf()
        if path is None:
            raise NotAvailable("pybullet is not installed (pip install 'pinadapt[arms]')")
        return pinadapt.Robot.from_urdf(path, name=name)
    if name in EXAMPLE_ROBOT_DATA:
        path, locked = example_robot_data_arm(*EXAMPLE_ROBOT_DATA[name])
        return pinadapt.Robot.from_urdf(path, locked_joints=locked, name=name)
    return pinadapt.Robot.from_example(name)


def design(robot: Any, parameterization: Any) -> tuple[Any, dict[str, Any]]:
    """The arm's designed trajectory, where it came from and how long it took."""
    from pinadapt.excitation.cache import SHIPPED, cache_dir, cached_design, design_file_name
    from pinadapt.simulation.experiment import DESIGN_PERIOD

    name = design_file_name(robot, {"duration": DESIGN_PERIOD})
    source = "cached" if (cache_dir() / "trajectories" / name).is_file() else "designed"
    source = "shipped" if source == "designed" and (SHIPPED / name).is_file() else source
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        designed = cached_design(robot, duration=DESIGN_PERIOD, parameterization=parameterization)
    return designed, {
        "design_source": source,
        "design_s": time.perf_counter() - start,
        "design_converged": bool(designed.design.get("converged", True)),
        "design_warnings": [str(w.message) for w in caught],
    }


def conditioning(robot: Any, designed: Any, parameterization: Any) -> dict[str, Any]:
    """Condition numbers and unexcited counts of the design and of the sum of sines."""
    from pinadapt.simulation.experiment import DESIGN_PERIOD, exciting_amplitude, safe_posture

    sines = pinadapt.SumOfSines.exciting(
        safe_posture(robot), exciting_amplitude(robot), base_frequency=0.6
    )
    ours, theirs = (
        pinadapt.trajectory_excitation(robot, t, DESIGN_PERIOD, parameterization=parameterization)
        for t in (designed, sines)
    )
    return {
        "cond_designed": ours.condition_number,
        "cond_sines": theirs.condition_number,
        "cond_ratio": ours.condition_number / theirs.condition_number,
        "unexcited_designed": len(ours.unexcited),
        "unexcited_sines": len(theirs.unexcited),
    }


def default_run(robot: Any, mass: float, t_final: float) -> dict[str, Any]:
    """``arm_experiment`` with every default and a payload: tracking and boundedness."""
    start = time.perf_counter()
    try:
        result = pinadapt.arm_experiment(robot, t_final=t_final, payload=mass).run(log_every=5)
    except pinadapt.DivergenceError as error:  # a diverged run is a result here
        return {"bounded": False, "error": str(error)}
    s = result.summary
    bounded = bool(np.all(np.isfinite(result.q)) and not s.partial)
    worst = float(np.max(s.rms_after))
    return {
        "bounded": bounded,
        "rms_after": s.rms_after.tolist(),
        "rms_after_max": worst,
        "rms_after_joint": int(np.argmax(s.rms_after)) + 1,
        "final_error_norm": float(s.final_error_norm),
        "run_s": time.perf_counter() - start,
        "pass": bounded and worst <= 0.02 and s.final_error_norm <= 0.01,
    }


def arm_case(name: str) -> Any:
    def measure(quick: bool) -> dict[str, Any]:
        with tempfile.TemporaryDirectory(prefix="pinadapt-arm-") as folder:
            robot = load(name, Path(folder))
        parameterization = pinadapt.BaseParameterization(robot)
        with fresh_cache():  # the design and the run do not depend on earlier runs
            designed, out = design(robot, parameterization)
            mass, seconds = 0.1 if name == "so101" else 1.0, 4.0 if quick else 10.0
            result = default_run(robot, mass, seconds)
        out |= {
            "dof": robot.nv,
            "base_parameters": len(parameterization.names),
            "payload_kg": mass,
            "t_final": seconds,
        }
        return out | conditioning(robot, designed, parameterization) | result

    return measure


def convergence(quick: bool) -> dict[str, Any]:
    """The 2R, gradient law, 20 s (``--quick``: 10 s) from the wrong prior, slow and fast."""
    from pinadapt.control.information import parameter_scales

    robot = pinadapt.Robot.from_example("planar_2r")
    seconds = 10.0 if quick else 20.0
    rows = []
    for label, speed in (("slow", 0.1), ("designed", 1.5)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            trajectory = pinadapt.excite(
                robot, duration=seconds, max_velocity=speed, max_iterations=30
            )
        experiment = pinadapt.arm_experiment(robot, t_final=seconds, trajectory=trajectory)
        result = experiment.run(log_every=10)
        truth = result.theta_true[-1]
        sigma = parameter_scales(robot, truth, result.parameter_names)
        error = np.abs(result.theta_hat[-1] - truth) / sigma
        excitation = pinadapt.result_excitation(robot, result)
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
    return {"t_final": seconds, "rows": rows}


CASES = {**{name: arm_case(name) for name in ARMS}, "convergence": convergence}


def render(cases: dict[str, Any]) -> str:
    rows = []
    for name, c in cases.items():
        if name == "convergence":
            continue
        design = f"{c['design_s']:.3g} ({c['design_source']})"
        rows.append(
            [
                name,
                f"{c['dof']} / {c['base_parameters']}",
                f"{c['payload_kg']:g} kg",
                design,
                c["design_converged"],
                f"{c['cond_designed']:.0f}",
                f"{c['cond_sines']:.0f}",
                f"{1 / c['cond_ratio']:.0f} ×",
                f"{c['unexcited_designed']} / {c['unexcited_sines']}",
                c["bounded"],
                f"{c.get('rms_after_max', float('nan')):.4f} ({c.get('rms_after_joint')})",
                f"{c.get('final_error_norm', float('nan')):.4f}",
                c.get("pass", False),
            ]
        )
    header = ["arm", "DOF / base params", "payload", "design [s]", "converged", "cond designed"]
    header += ["cond sines", "ratio", "unexcited designed / sines", "bounded"]
    header += ["max after-payload RMS [rad] (joint)", "final error [rad]", "pass"]
    parts = [table(header, rows)] if rows else []
    if "convergence" in cases:
        rows = [
            [
                r["motion"],
                f"`{r['parameter']}`",
                r["excited"],
                r["sensitivity"],
                r["final_error_over_sigma"],
                r["converged_5pct"],
            ]
            for r in cases["convergence"]["rows"]
        ]
        header = ["motion", "base parameter", "excited (actual motion)", "sensitivity"]
        parts.append(table([*header, "final error / σ", "within 5 %"], rows))
    return "\n\n".join(parts)


if __name__ == "__main__":
    sys.exit(main())

"""Arms nobody here wrote (PUMA 560 from published tables; pybullet_data and example-robot-data).

The default gains and prior give a bounded run that learns a payload; the full 10 s runs with
the designed trajectory are in benchmarks/excitation.py. The designed runs here use the
trajectory ``arm_experiment`` designs by default, read from ``tests/data/designs`` (see
``tests/_foreign.py``), for a shorter time.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from _foreign import (
    FINGER_EDU,
    TIAGO_PRO_LEFT_ARM,
    example_robot_data_arm,
    kuka_iiwa_urdf,
    puma560_urdf,
    xarm6_urdf,
)
from pinadapt import Robot, arm_experiment
from pinadapt.simulation.options import PayloadOptions

DESIGNS = Path(__file__).with_name("data") / "designs"


def _robot(name: str, folder: Path) -> Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # published inertias that break the triangle inequality
        if name == "puma560":
            return Robot.from_urdf(puma560_urdf(folder / "puma560.urdf"), name="puma560")
        if name in ("finger_edu", "tiago_pro_left_arm"):
            spec = FINGER_EDU if name == "finger_edu" else TIAGO_PRO_LEFT_ARM
            path, locked = example_robot_data_arm(*spec)
            return Robot.from_urdf(path, locked_joints=locked)
        path = kuka_iiwa_urdf() if name == "kuka_iiwa" else xarm6_urdf()
        if path is None:
            pytest.skip("pybullet is not installed")
        return Robot.from_urdf(path)


@pytest.mark.parametrize("name", ["puma560", "kuka_iiwa"])
def test_foreign_arm_learns_a_payload(name: str, tmp_path: Path) -> None:
    """Wrong prior, 1 kg payload at 1 s: bounded, after-payload RMS <= 0.02 rad per joint."""
    robot = _robot(name, tmp_path)
    setup = arm_experiment(
        robot, t_final=3.0, trajectory="sines", payload=PayloadOptions(mass=1.0, time=1.0)
    )
    nominal = setup.controller.parameterization.true_parameters(robot)
    assert not np.allclose(setup.theta_hat0, nominal)
    result = setup.run(log_every=10)
    assert not result.summary.partial
    assert np.all(np.isfinite(result.q))
    assert result.summary.rms_after is not None
    assert np.max(result.summary.rms_after) <= 0.02


@pytest.mark.parametrize(("name", "t_final"), [("xarm6", 2.0), ("finger_edu", 3.0)])
def test_light_wrist_and_light_arm_hold_a_payload(
    name: str, t_final: float, tmp_path: Path
) -> None:
    """Every default, designed motion, 1 kg at 40 %: after-payload RMS <= 0.02 rad per joint."""
    robot = _robot(name, tmp_path)
    setup = arm_experiment(robot, t_final=t_final, payload=1.0, trajectory=DESIGNS / f"{name}.toml")
    result = setup.run(log_every=10)
    assert not result.summary.partial
    assert result.summary.rms_after is not None
    assert np.max(result.summary.rms_after) <= 0.02


def test_arm_through_an_aligned_shoulder_stays_bounded(tmp_path: Path) -> None:
    """TIAGo Pro's arm stays bounded for 1.5 s on its designed motion, which aligns joints 1, 3."""
    robot = _robot("tiago_pro_left_arm", tmp_path)
    setup = arm_experiment(
        robot, t_final=1.5, payload=1.0, trajectory=DESIGNS / "tiago_pro_left_arm.toml"
    )
    result = setup.run(log_every=10)
    assert not result.summary.partial
    assert np.all(np.isfinite(result.q))
    assert result.summary.final_error_norm < 0.2  # it diverged at 1.18 s before the posture clip

"""Arms nobody here wrote (PUMA 560 from published tables; pybullet's KUKA iiwa).

The default gains and prior give a bounded run that learns a payload; the full 10 s runs with
the designed trajectory are in benchmarks/excitation.py.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from _foreign import kuka_iiwa_urdf, puma560_urdf
from pinadapt import Robot, arm_experiment
from pinadapt.simulation.options import PayloadOptions


def _robot(name: str, folder: Path) -> Robot:
    if name == "puma560":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # link 3's published inertia (see _foreign)
            return Robot.from_urdf(puma560_urdf(folder / "puma560.urdf"), name="puma560")
    path = kuka_iiwa_urdf()
    if path is None:
        pytest.skip("pybullet is not installed")
    return Robot.from_urdf(path, name="kuka_iiwa")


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

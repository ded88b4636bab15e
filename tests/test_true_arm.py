"""The true arm: the model itself, or a plant file in Pinocchio or MuJoCo, the payload moved."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pinadapt import Robot, arm_experiment
from pinadapt.exceptions import InvalidValueError, UnknownNameError
from pinadapt.model.payload import PayloadEvent, point_mass
from pinadapt.simulation.options import LoopOptions, PlantOptions
from pinadapt.simulation.plant import PinocchioPlant
from pinadapt.simulation.true_arm import moved_payload, plant_robot, true_arm

PLANT = Path(__file__).resolve().parents[1] / "robots" / "panda_plant.xml"


def test_without_a_plant_the_model_is_its_own_rigid_plant(panda: Robot) -> None:
    """No plant file: a PinocchioPlant of the model itself, its joint damping left out."""
    plant = true_arm(panda, PlantOptions(), [], 1e-3)
    assert isinstance(plant, PinocchioPlant)
    assert plant.robot is panda
    np.testing.assert_array_equal(plant.damping, np.zeros(panda.nv))
    assert np.any(panda.damping)  # the URDF has some


def test_a_plant_file_is_its_own_arm_with_its_armature_and_damping(panda: Robot) -> None:
    """The MJCF Panda (joint1..7): paired by order, armature 0.1 and damping 1 applied."""
    with pytest.warns(UserWarning, match="joint1"):  # the pairing by order, on one line
        plant = true_arm(panda, PlantOptions(robot=str(PLANT)), [], 1e-3)
    assert isinstance(plant, PinocchioPlant)
    np.testing.assert_allclose(plant.damping, 1.0)
    np.testing.assert_allclose(plant.robot.armature, 0.1)
    q = plant.robot.configuration(np.full(7, 0.2))
    M_plant, M_model = plant.mass_matrix(0.0, q), panda.mass_matrix(q)
    assert not np.allclose(M_plant, M_model, rtol=0.05)  # another arm
    np.testing.assert_allclose(
        np.diag(M_plant) - np.diag(plant.robot.mass_matrix(q)), 0, atol=1e-12
    )


def test_a_payload_moves_to_the_plant_s_body_of_the_same_joint(panda: Robot) -> None:
    """The model's hand payload sits on the plant's body of joint 7, at the same place."""
    plant = plant_robot(panda, PlantOptions(robot=str(PLANT)))
    event = PayloadEvent(1.0, point_mass(1.0, "panda_hand", (0.02, 0.0, 0.05)))
    moved = moved_payload(event, panda, plant)
    joint, _ = plant.frame_placement(moved.payload.link)
    assert joint == panda.frame_placement("panda_hand")[0] == 7
    # the payload's world position is the same on both arms at a posture
    q = panda.configuration(np.full(7, 0.3))
    import pinocchio as pin

    def world(robot: Robot, payload: object) -> np.ndarray:
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, q)
        j, placement = robot.frame_placement(payload.link)  # type: ignore[attr-defined]
        return data.oMi[j].act(placement.act(np.asarray(payload.com)))  # type: ignore[attr-defined]

    np.testing.assert_allclose(world(plant, moved.payload), world(panda, event.payload), atol=1e-9)


def test_a_plant_that_pairs_in_another_order_or_count_is_refused(
    planar_2r: Robot, panda: Robot
) -> None:
    """Another number of joints lists both sides; an unknown engine lists the engines."""
    with pytest.raises(InvalidValueError, match=r"has 7 joints .* the model has 2"):
        plant_robot(planar_2r, PlantOptions(robot=panda))
    with pytest.raises(UnknownNameError, match="pinocchio, mujoco"):
        true_arm(panda, PlantOptions(engine="bullet"), [], 1e-3)


def test_arm_experiment_runs_on_the_plant_file(panda: Robot) -> None:
    """arm_experiment(plant=FILE): the plant's arm, its own θ_true (same bodies), bounded."""
    with pytest.warns(UserWarning, match="paired by order"):
        ex = arm_experiment(panda, t_final=0.2, trajectory="sines", payload=1.0, plant=str(PLANT))
    assert ex.plant.robot is not panda
    result = ex.run(log_every=20)
    assert np.all(np.isfinite(result.q))
    nominal = ex.controller.parameterization.true_parameters(panda)
    assert np.all(np.isfinite(result.theta_true))
    assert not np.allclose(result.theta_true[0], nominal, rtol=0.05)


def test_mujoco_engine_runs_the_controller_sampled(panda: Robot) -> None:
    """engine='mujoco': MuJoCo steps the arm, the deployable controller runs at every step."""
    pytest.importorskip("mujoco")
    from pinadapt.simulation.mujoco_plant import MujocoPlant

    ex = arm_experiment(
        panda, t_final=0.1, trajectory="sines", plant=PlantOptions(engine="mujoco"),
        loop=LoopOptions(),
    )  # fmt: skip
    assert isinstance(ex.plant, MujocoPlant)
    assert ex.sampling is not None
    assert ex.sampling.rate == pytest.approx(1000.0)
    result = ex.run(log_every=10)
    assert np.all(np.isfinite(result.q))


def _tail_rms(settings: dict[str, object]) -> float:
    """The worst joint's RMS error over the last second of a scenario, as benchmarks/plant.py."""
    from pinadapt.scenario import run_scenario
    from pinadapt.simulation.statistics import window_statistics

    outcome = run_scenario(settings)
    assert outcome.status == "ok", outcome.message
    assert outcome.result is not None
    (window,) = window_statistics(outcome.result)
    return float(np.max(window.rms))


@pytest.mark.slow  # three 3 s runs of the 1 kHz Python controller on the Panda (12-20 s)
def test_the_readme_plant_example_on_a_short_horizon() -> None:
    """benchmarks/plant.py's ordering holds on 3 s: none worst, armature and friction best."""
    base = {  # benchmarks/plant.py's BASE, on 3 s with the payload at 1 s
        "robot": "panda",
        "plant": str(Path(__file__).resolve().parents[1] / "robots" / "panda_plant.xml"),
        "control_rate": 1000.0,
        "position_noise": 1e-4,
        "velocity_filter": 50.0,
        "payload_mass": 1.0,
        "t_final": 3.0,
        "payload_time": 1.0,
    }
    adaptive = _tail_rms(base)
    none = _tail_rms({**base, "law": "none"})
    extended = _tail_rms({**base, "adapt_armature": True, "adapt_friction": True})
    assert none > 2.0 * adaptive
    assert extended < adaptive

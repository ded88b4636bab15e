r"""The true arm a run drives: the model itself, or a plant of its own, in Pinocchio or MuJoCo.

Adaptive control exists because the real arm is not its model. :func:`true_arm` builds the
plant from :class:`~pinadapt.simulation.options.PlantOptions`:

- no plant file: the model as its own plant, rigid bodies only (a URDF's joint damping is a
  simulator's joint friction, and without the rotor inertia a real arm has it makes light
  wrists stiff beyond any step), in Pinocchio, or in MuJoCo with the file's damping;
- a plant file (URDF or MJCF): that arm, with its armature and joint damping exactly as MuJoCo
  applies them (:class:`~pinadapt.simulation.plant.PinocchioPlant` or
  :class:`~pinadapt.simulation.mujoco_plant.MujocoPlant`), its joints paired with the model's
  (:func:`~pinadapt.model.matching.match_joints`: by name, else by order with the pairing
  reported), and the payload moved to the plant's body carried by the same joint, at the same
  place in that joint's frame.

The plant's true parameters (:math:`\theta_{true}` and the Lyapunov function) are known where
its bodies are the model's (:func:`~pinadapt.model.matching.same_bodies`), and logged as
unknown otherwise.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..exceptions import InvalidValueError
from ..model.matching import match_joints
from ..model.payload import Payload, PayloadEvent
from ..model.robot import Robot
from .options import PlantOptions
from .plant import PinocchioPlant

__all__ = ["ENGINES", "moved_payload", "plant_robot", "true_arm"]

#: Plant engines.
ENGINES = ("pinocchio", "mujoco")


def plant_robot(model: Robot, options: PlantOptions) -> Robot:
    """The arm the plant simulates: the model, or the plant file (joints paired and checked).

    Raises:
        InvalidValueError: The plant's joints do not pair with the model's (both listed), or
            pair in another order.
        URDFError: The file is not a usable arm.
    """
    given = options.robot
    if given is None:
        return model
    robot = given if isinstance(given, Robot) else _load(str(given))
    indices = match_joints(model, robot)
    if indices != tuple(range(model.nv)):
        pairs = ", ".join(f"{model.joint_names[i]}={robot.joint_names[j]}" for i, j in
                          enumerate(indices))  # fmt: skip
        raise InvalidValueError(
            "plant", f"pairs its joints with the model's in another order ({pairs})"
        )
    return robot


def true_arm(model: Robot, options: PlantOptions, events: Sequence[PayloadEvent], dt: float) -> Any:
    """The plant of a run (module docs), carrying ``events`` (given on the model's links)."""
    if options.engine not in ENGINES:
        from ..exceptions import UnknownNameError

        raise UnknownNameError("engine", options.engine, ENGINES)
    robot = plant_robot(model, options)
    moved = [moved_payload(event, model, robot) for event in events]
    if options.engine == "mujoco":
        from .mujoco_plant import MujocoPlant

        return MujocoPlant(
            robot, moved, timestep=dt, integrator=options.integrator,
            contacts=options.contacts, meshes=False,
        )  # fmt: skip
    if options.robot is None:
        return PinocchioPlant(robot, moved, damping=0.0)
    return PinocchioPlant(robot, moved)


def moved_payload(event: PayloadEvent, model: Robot, plant: Robot) -> PayloadEvent:
    """``event`` on the plant's body carried by the joint that carries its link on the model.

    The payload keeps its place and orientation in that joint's frame.
    """
    if plant is model:
        return event
    payload = event.payload
    joint, on_model = model.frame_placement(payload.link)
    link = plant.body_names[joint - 1]
    plant_joint, on_plant = plant.frame_placement(link)
    if plant_joint != joint:
        raise InvalidValueError(
            "payload", f"the plant's body '{link}' is not moved by its joint {joint}"
        )
    to_plant = on_plant.inverse() * on_model
    rotation = to_plant.rotation
    com = to_plant.act(np.asarray(payload.com, dtype=float))
    inertia = rotation @ payload.inertia @ rotation.T
    return PayloadEvent(event.time, Payload(payload.mass, link, com, inertia))


def _load(path: str) -> Robot:
    from ..model.loading import load_robot

    return load_robot(path)

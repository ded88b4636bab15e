"""Helpers of the identification tests: synthetic logs of known arms, written as files."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pinocchio as pin

from pinadapt import Robot
from pinadapt.control.parameterization import BaseParameterization
from pinadapt.excitation.cache import cached_design
from pinadapt.identification import Log, Sampling, synthetic_log

#: The round trip of issue 23: friction, armature and noise of the simulated Panda.
TERMS = {"viscous": 0.5, "coulomb": 0.3, "armature": 0.05}
NOISE = {"position_noise": 1e-4, "torque_noise": 0.05, "jitter": 0.3}
_SAMPLING = ("rate", "jitter", "position_noise", "torque_noise", "velocities", "start", "seed")


@functools.cache
def design(robot: Robot) -> object:
    """The arm's shipped exciting trajectory (10 s period)."""
    return cached_design(robot, duration=10.0, parameterization=BaseParameterization(robot))


def log_of(robot: Robot, duration: float, **options: object) -> Log:
    """A synthetic log of the designed motion: sampling and terms in one set of keywords."""
    sampling = Sampling(**{k: v for k, v in options.items() if k in _SAMPLING})  # type: ignore[arg-type]
    terms = {k: v for k, v in options.items() if k not in _SAMPLING}
    return synthetic_log(robot, design(robot), duration, sampling, **terms)  # type: ignore[arg-type]


def clean_log(
    robot: Robot, duration: float = 4.0, *, rate: float = 500.0, **options: object
) -> Log:
    """A log of the designed motion at 500 Hz with velocities (noise-free unless asked)."""
    return log_of(robot, duration, rate=rate, velocities=True, **options)


def with_armature(robot: Robot, value: float) -> Robot:
    """``robot`` with ``model.armature`` set on every joint."""
    model = pin.Model(robot.model)
    model.armature[:] = value
    return Robot(model, name=robot.name)


def truth(identification: object, robot: Robot, terms: dict[str, float]) -> np.ndarray:
    """The true parameters in the identification's coordinates."""
    model = identification.model  # type: ignore[attr-defined]
    theta = model.true_parameters(robot)
    for k, (kind, _) in enumerate(model.terms):
        if kind != "armature":
            theta[model.n_base + k] = terms.get(kind, 0.0)
    return theta


def write_csv(
    path: Path, log: Log, *, names: list[str] | None = None, delimiter: str = ","
) -> Path:
    """Write ``log`` as text: ``t, q1.., [qdot1..,] tau1..`` unless ``names`` are given."""
    n = log.nv
    columns = [log.t[:, None], log.q] + ([log.qdot] if log.qdot is not None else []) + [log.tau]
    header = names or (
        ["t"]
        + [f"q{i + 1}" for i in range(n)]
        + ([f"qdot{i + 1}" for i in range(n)] if log.qdot is not None else [])
        + [f"tau{i + 1}" for i in range(n)]
    )
    rows = np.hstack(columns)
    text = delimiter.join(header) + "\n"
    text += "".join(delimiter.join(repr(float(v)) for v in row) + "\n" for row in rows)
    path.write_text(text, encoding="utf-8")
    return path

"""pinadapt: Slotine–Li adaptive control of robot manipulators on Pinocchio.

The public API is re-exported here and loaded on first use (PEP 562), so that
``import pinadapt`` is cheap and has no side effects: Pinocchio, SciPy and yourdfpy load only
when a name that needs them is used, and meshcat and matplotlib only inside the functions
that draw. See the README for a tour.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

#: Where each public name lives.
_EXPORTS: dict[str, str] = {
    "EXAMPLES": "model.robot",
    "BaseParameterization": "control.parameterization",
    "BaseParameters": "model.base_parameters",
    "ClusterError": "exceptions",
    "ConfigError": "exceptions",
    "ConstantPosture": "control.trajectory",
    "ControlOutput": "control.controller",
    "DimensionError": "exceptions",
    "DivergenceError": "exceptions",
    "Experiment": "simulation.experiment",
    "FloatingBaseError": "exceptions",
    "Gains": "control.gains",
    "InertiaError": "exceptions",
    "InertiaWarning": "model.urdf",
    "InvalidValueError": "exceptions",
    "JointInfo": "model.robot",
    "LessonParameterization": "lesson.parameterization",
    "LessonPlant": "lesson.plant",
    "LessonTrajectory": "lesson.trajectory",
    "MissingDependencyError": "exceptions",
    "NotIdentifiableError": "exceptions",
    "OutputError": "exceptions",
    "Parameterization": "control.parameterization",
    "Payload": "model.payload",
    "PayloadEvent": "model.payload",
    "PayloadWarning": "model.payload",
    "PinadaptError": "exceptions",
    "PinocchioPlant": "simulation.plant",
    "Plant": "simulation.plant",
    "Robot": "model.robot",
    "SimulationInterrupted": "exceptions",
    "SimulationResult": "simulation.loop",
    "ScenarioResult": "scenario",
    "SlotineLi": "control.controller",
    "SlotineLiRegressor": "model.regressor",
    "StandardParameterization": "control.parameterization",
    "StandardParameters": "model.robot",
    "SumOfSines": "control.trajectory",
    "Summary": "simulation.loop",
    "SweepSpec": "sweeps.spec",
    "Trajectory": "control.trajectory",
    "TrajectoryPoint": "control.trajectory",
    "URDFError": "exceptions",
    "UnknownLinkError": "exceptions",
    "UnknownNameError": "exceptions",
    "UnknownRobotError": "exceptions",
    "UnsupportedJointError": "exceptions",
    "ViewerError": "exceptions",
    "arm_experiment": "simulation.experiment",
    "lesson": "",
    "lesson_experiment": "lesson.experiment",
    "physical_lesson_experiment": "lesson.experiment",
    "point_mass": "model.payload",
    "run_scenario": "scenario",
    "simulate": "simulation.loop",
    "suggest_gains": "control.gains",
    "sweep": "sweeps.runner",
}

__all__ = [
    "EXAMPLES",
    "BaseParameterization",
    "BaseParameters",
    "ClusterError",
    "ConfigError",
    "ConstantPosture",
    "ControlOutput",
    "DimensionError",
    "DivergenceError",
    "Experiment",
    "FloatingBaseError",
    "Gains",
    "InertiaError",
    "InertiaWarning",
    "InvalidValueError",
    "JointInfo",
    "LessonParameterization",
    "LessonPlant",
    "LessonTrajectory",
    "MissingDependencyError",
    "NotIdentifiableError",
    "OutputError",
    "Parameterization",
    "Payload",
    "PayloadEvent",
    "PayloadWarning",
    "PinadaptError",
    "PinocchioPlant",
    "Plant",
    "Robot",
    "ScenarioResult",
    "SimulationInterrupted",
    "SimulationResult",
    "SlotineLi",
    "SlotineLiRegressor",
    "StandardParameterization",
    "StandardParameters",
    "SumOfSines",
    "Summary",
    "SweepSpec",
    "Trajectory",
    "TrajectoryPoint",
    "URDFError",
    "UnknownLinkError",
    "UnknownNameError",
    "UnknownRobotError",
    "UnsupportedJointError",
    "ViewerError",
    "__version__",
    "arm_experiment",
    "lesson",
    "lesson_experiment",
    "physical_lesson_experiment",
    "point_mass",
    "run_scenario",
    "simulate",
    "suggest_gains",
    "sweep",
]


def __getattr__(name: str) -> Any:
    """Import a public name on first use."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'pinadapt' has no attribute '{name}'")
    value: Any = importlib.import_module(f".{module or name}", __name__)
    if module:
        value = getattr(value, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


if TYPE_CHECKING:  # the same names, for type checkers and IDEs
    from . import lesson
    from .control.controller import ControlOutput, SlotineLi
    from .control.gains import Gains, suggest_gains
    from .control.parameterization import (
        BaseParameterization,
        Parameterization,
        StandardParameterization,
    )
    from .control.trajectory import ConstantPosture, SumOfSines, Trajectory, TrajectoryPoint
    from .exceptions import (
        ClusterError,
        ConfigError,
        DimensionError,
        DivergenceError,
        FloatingBaseError,
        InertiaError,
        InvalidValueError,
        MissingDependencyError,
        NotIdentifiableError,
        OutputError,
        PinadaptError,
        SimulationInterrupted,
        UnknownLinkError,
        UnknownNameError,
        UnknownRobotError,
        UnsupportedJointError,
        URDFError,
        ViewerError,
    )
    from .lesson.experiment import lesson_experiment, physical_lesson_experiment
    from .lesson.parameterization import LessonParameterization
    from .lesson.plant import LessonPlant
    from .lesson.trajectory import LessonTrajectory
    from .model.base_parameters import BaseParameters
    from .model.payload import Payload, PayloadEvent, PayloadWarning, point_mass
    from .model.regressor import SlotineLiRegressor
    from .model.robot import EXAMPLES, JointInfo, Robot, StandardParameters
    from .model.urdf import InertiaWarning
    from .scenario import ScenarioResult, run_scenario
    from .simulation.experiment import Experiment, arm_experiment
    from .simulation.loop import SimulationResult, Summary, simulate
    from .simulation.plant import PinocchioPlant, Plant
    from .sweeps.runner import sweep
    from .sweeps.spec import SweepSpec

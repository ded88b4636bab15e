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
    "ADAPT": "control.parameterization",
    "AdaptationLaw": "control.adaptation",
    "ArmatureParameterization": "control.armature",
    "BackendError": "exceptions",
    "BaseParameterization": "control.parameterization",
    "BaseParameters": "model.base_parameters",
    "Bregman": "control.adaptation",
    "ClusterError": "exceptions",
    "Composite": "control.adaptation",
    "ConfigError": "exceptions",
    "ConstantPosture": "control.trajectory",
    "ControlOutput": "control.controller",
    "DeadZone": "control.adaptation",
    "DigitalController": "control.digital",
    "DimensionError": "exceptions",
    "DivergenceError": "exceptions",
    "EXAMPLES": "model.examples",
    "Excitation": "excitation.diagnostics",
    "ExcitationWarning": "excitation.design",
    "Experiment": "simulation.experiment",
    "FloatingBaseError": "exceptions",
    "FourierTrajectory": "control.fourier",
    "FrictionParameterization": "control.friction",
    "FrictionPlant": "simulation.friction",
    "Gains": "control.gains",
    "Gradient": "control.adaptation",
    "Identification": "identification",
    "IdentifiedPrior": "identification",
    "InertiaError": "exceptions",
    "InertiaWarning": "model.urdf",
    "InvalidValueError": "exceptions",
    "JointInfo": "model.robot",
    "LAWS": "control.adaptation",
    "LawInput": "control.adaptation",
    "Leakage": "control.adaptation",
    "LessonParameterization": "lesson.parameterization",
    "LessonPlant": "lesson.plant",
    "LessonTrajectory": "lesson.trajectory",
    "Log": "identification",
    "LogError": "exceptions",
    "LoopOptions": "simulation.hardware",
    "MJCFError": "exceptions",
    "MissingDependencyError": "exceptions",
    "MujocoPlant": "simulation.mujoco_plant",
    "MujocoWarning": "simulation.mujoco_model",
    "NoAdaptation": "control.adaptation",
    "NotExcitingError": "exceptions",
    "NotIdentifiableError": "exceptions",
    "OutputError": "exceptions",
    "Parameterization": "control.parameterization",
    "Payload": "model.payload",
    "PayloadEstimate": "control.payload_parameterization",
    "PayloadEvent": "model.payload",
    "PayloadParameterization": "control.payload_parameterization",
    "PayloadWarning": "model.payload",
    "PinadaptError": "exceptions",
    "PinadaptWarning": "exceptions",
    "PinocchioPlant": "simulation.plant",
    "Plant": "simulation.plant",
    "Robot": "model.robot",
    "Sampling": "control.digital",
    "ScenarioResult": "scenario",
    "Sensors": "simulation.sensors",
    "SimulationInterrupted": "exceptions",
    "SimulationResult": "simulation.result",
    "SlotineLi": "control.controller",
    "SlotineLiRegressor": "model.regressor",
    "StandardParameterization": "control.parameterization",
    "StandardParameters": "model.robot",
    "SumOfSines": "control.trajectory",
    "Summary": "simulation.result",
    "SweepSpec": "sweeps.spec",
    "Trajectory": "control.trajectory",
    "TrajectoryPoint": "control.trajectory",
    "TruthWarning": "simulation.plant",
    "URDFError": "exceptions",
    "UnknownLinkError": "exceptions",
    "UnknownNameError": "exceptions",
    "UnknownRobotError": "exceptions",
    "UnsupportedJointError": "exceptions",
    "UserBasisParameterization": "control.parameterization",
    "Validation": "identification",
    "VelocityFilter": "control.velocity",
    "ViewerError": "exceptions",
    "WindowStatistics": "simulation.statistics",
    "arm_experiment": "simulation.experiment",
    "consistent_fraction": "model.pseudo_inertia",
    "excite": "excitation.design",
    "identification": "",
    "identify": "identification",
    "is_physically_consistent": "model.pseudo_inertia",
    "lesson": "",
    "lesson_experiment": "lesson.experiment",
    "make_law": "control.adaptation",
    "make_parameterization": "control.parameterization",
    "physical_lesson_experiment": "lesson.experiment",
    "point_mass": "model.payload",
    "pseudo_inertia": "model.pseudo_inertia",
    "read_identified": "identification",
    "read_log": "identification",
    "result_excitation": "excitation.diagnostics",
    "run_scenario": "scenario",
    "simulate": "simulation.loop",
    "suggest_gains": "control.gains",
    "sweep": "sweeps.runner",
    "trajectory_excitation": "excitation.diagnostics",
    "window_statistics": "simulation.statistics",
    "with_loop": "simulation.hardware",
}

__all__ = [
    "ADAPT",
    "EXAMPLES",
    "LAWS",
    "AdaptationLaw",
    "ArmatureParameterization",
    "BackendError",
    "BaseParameterization",
    "BaseParameters",
    "Bregman",
    "ClusterError",
    "Composite",
    "ConfigError",
    "ConstantPosture",
    "ControlOutput",
    "DeadZone",
    "DigitalController",
    "DimensionError",
    "DivergenceError",
    "Excitation",
    "ExcitationWarning",
    "Experiment",
    "FloatingBaseError",
    "FourierTrajectory",
    "FrictionParameterization",
    "FrictionPlant",
    "Gains",
    "Gradient",
    "Identification",
    "IdentifiedPrior",
    "InertiaError",
    "InertiaWarning",
    "InvalidValueError",
    "JointInfo",
    "LawInput",
    "Leakage",
    "LessonParameterization",
    "LessonPlant",
    "LessonTrajectory",
    "Log",
    "LogError",
    "LoopOptions",
    "MJCFError",
    "MissingDependencyError",
    "MujocoPlant",
    "MujocoWarning",
    "NoAdaptation",
    "NotExcitingError",
    "NotIdentifiableError",
    "OutputError",
    "Parameterization",
    "Payload",
    "PayloadEstimate",
    "PayloadEvent",
    "PayloadParameterization",
    "PayloadWarning",
    "PinadaptError",
    "PinadaptWarning",
    "PinocchioPlant",
    "Plant",
    "Robot",
    "Sampling",
    "ScenarioResult",
    "Sensors",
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
    "TruthWarning",
    "URDFError",
    "UnknownLinkError",
    "UnknownNameError",
    "UnknownRobotError",
    "UnsupportedJointError",
    "UserBasisParameterization",
    "Validation",
    "VelocityFilter",
    "ViewerError",
    "WindowStatistics",
    "__version__",
    "arm_experiment",
    "consistent_fraction",
    "excite",
    "identification",
    "identify",
    "is_physically_consistent",
    "lesson",
    "lesson_experiment",
    "make_law",
    "make_parameterization",
    "physical_lesson_experiment",
    "point_mass",
    "pseudo_inertia",
    "read_identified",
    "read_log",
    "result_excitation",
    "run_scenario",
    "simulate",
    "suggest_gains",
    "sweep",
    "trajectory_excitation",
    "window_statistics",
    "with_loop",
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
    from . import identification, lesson
    from .control.adaptation import (
        LAWS,
        AdaptationLaw,
        Bregman,
        Composite,
        DeadZone,
        Gradient,
        LawInput,
        Leakage,
        NoAdaptation,
        make_law,
    )
    from .control.armature import ArmatureParameterization
    from .control.controller import ControlOutput, SlotineLi
    from .control.digital import DigitalController, Sampling
    from .control.fourier import FourierTrajectory
    from .control.friction import FrictionParameterization
    from .control.gains import Gains, suggest_gains
    from .control.parameterization import (
        ADAPT,
        BaseParameterization,
        Parameterization,
        StandardParameterization,
        UserBasisParameterization,
        make_parameterization,
    )
    from .control.payload_parameterization import PayloadEstimate, PayloadParameterization
    from .control.trajectory import ConstantPosture, SumOfSines, Trajectory, TrajectoryPoint
    from .control.velocity import VelocityFilter
    from .exceptions import (
        BackendError,
        ClusterError,
        ConfigError,
        DimensionError,
        DivergenceError,
        FloatingBaseError,
        InertiaError,
        InvalidValueError,
        LogError,
        MissingDependencyError,
        MJCFError,
        NotExcitingError,
        NotIdentifiableError,
        OutputError,
        PinadaptError,
        PinadaptWarning,
        SimulationInterrupted,
        UnknownLinkError,
        UnknownNameError,
        UnknownRobotError,
        UnsupportedJointError,
        URDFError,
        ViewerError,
    )
    from .excitation.design import ExcitationWarning, excite
    from .excitation.diagnostics import Excitation, result_excitation, trajectory_excitation
    from .identification import (
        Identification,
        IdentifiedPrior,
        Log,
        Validation,
        identify,
        read_identified,
        read_log,
    )
    from .lesson.experiment import lesson_experiment, physical_lesson_experiment
    from .lesson.parameterization import LessonParameterization
    from .lesson.plant import LessonPlant
    from .lesson.trajectory import LessonTrajectory
    from .model.base_parameters import BaseParameters
    from .model.examples import EXAMPLES
    from .model.payload import Payload, PayloadEvent, PayloadWarning, point_mass
    from .model.pseudo_inertia import consistent_fraction, is_physically_consistent, pseudo_inertia
    from .model.regressor import SlotineLiRegressor
    from .model.robot import JointInfo, Robot, StandardParameters
    from .model.urdf import InertiaWarning
    from .scenario import ScenarioResult, run_scenario
    from .simulation.experiment import Experiment, arm_experiment
    from .simulation.friction import FrictionPlant
    from .simulation.hardware import LoopOptions, with_loop
    from .simulation.loop import simulate
    from .simulation.mujoco_model import MujocoWarning
    from .simulation.mujoco_plant import MujocoPlant
    from .simulation.plant import PinocchioPlant, Plant, TruthWarning
    from .simulation.result import SimulationResult, Summary
    from .simulation.sensors import Sensors
    from .simulation.statistics import WindowStatistics, window_statistics
    from .sweeps.runner import sweep
    from .sweeps.spec import SweepSpec

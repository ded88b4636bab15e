# The public names of pinadapt, read by type checkers and, at run time, by pinadapt._lazy.
# __all__ is the top-level API; the other names imported here stay importable from pinadapt
# and are documented in their subpackages.
from . import identification as identification
from . import lesson as lesson
from .control.adaptation import LAWS as LAWS
from .control.adaptation import AdaptationLaw as AdaptationLaw
from .control.adaptation import Bregman as Bregman
from .control.adaptation import Composite as Composite
from .control.adaptation import DeadZone as DeadZone
from .control.adaptation import Gradient as Gradient
from .control.adaptation import LawInput as LawInput
from .control.adaptation import Leakage as Leakage
from .control.adaptation import NoAdaptation as NoAdaptation
from .control.adaptation import make_law as make_law
from .control.adaptation.options import LawOptions as LawOptions
from .control.armature import ArmatureParameterization as ArmatureParameterization
from .control.controller import ControlOutput as ControlOutput
from .control.controller import SlotineLi as SlotineLi
from .control.digital import DigitalController as DigitalController
from .control.digital import Sampling as Sampling
from .control.fourier import FourierTrajectory as FourierTrajectory
from .control.friction import FrictionParameterization as FrictionParameterization
from .control.gains import GainOptions as GainOptions
from .control.gains import Gains as Gains
from .control.gains import GainWarning as GainWarning
from .control.gains import suggest_gains as suggest_gains
from .control.parameterization import ADAPT as ADAPT
from .control.parameterization import BaseParameterization as BaseParameterization
from .control.parameterization import Parameterization as Parameterization
from .control.parameterization import StandardParameterization as StandardParameterization
from .control.parameterization import UserBasisParameterization as UserBasisParameterization
from .control.parameterization import make_parameterization as make_parameterization
from .control.payload_parameterization import PayloadEstimate as PayloadEstimate
from .control.payload_parameterization import PayloadParameterization as PayloadParameterization
from .control.trajectory import ConstantPosture as ConstantPosture
from .control.trajectory import SumOfSines as SumOfSines
from .control.trajectory import Trajectory as Trajectory
from .control.trajectory import TrajectoryPoint as TrajectoryPoint
from .control.velocity import VelocityFilter as VelocityFilter
from .exceptions import BackendError as BackendError
from .exceptions import ClusterError as ClusterError
from .exceptions import ConfigError as ConfigError
from .exceptions import DimensionError as DimensionError
from .exceptions import DivergenceError as DivergenceError
from .exceptions import FloatingBaseError as FloatingBaseError
from .exceptions import InertiaError as InertiaError
from .exceptions import InvalidValueError as InvalidValueError
from .exceptions import LogError as LogError
from .exceptions import MissingDependencyError as MissingDependencyError
from .exceptions import MJCFError as MJCFError
from .exceptions import NotExcitingError as NotExcitingError
from .exceptions import NotIdentifiableError as NotIdentifiableError
from .exceptions import OutputError as OutputError
from .exceptions import PinadaptError as PinadaptError
from .exceptions import PinadaptWarning as PinadaptWarning
from .exceptions import SimulationInterrupted as SimulationInterrupted
from .exceptions import UnknownLinkError as UnknownLinkError
from .exceptions import UnknownNameError as UnknownNameError
from .exceptions import UnknownRobotError as UnknownRobotError
from .exceptions import UnsupportedJointError as UnsupportedJointError
from .exceptions import URDFError as URDFError
from .exceptions import ViewerError as ViewerError
from .excitation.design import ExcitationWarning as ExcitationWarning
from .excitation.design import excite as excite
from .excitation.diagnostics import Excitation as Excitation
from .excitation.diagnostics import result_excitation as result_excitation
from .excitation.diagnostics import trajectory_excitation as trajectory_excitation
from .identification import Identification as Identification
from .identification import IdentifiedPrior as IdentifiedPrior
from .identification import Log as Log
from .identification import Validation as Validation
from .identification import identify as identify
from .identification import read_identified as read_identified
from .identification import read_log as read_log
from .lesson.experiment import lesson_experiment as lesson_experiment
from .lesson.experiment import physical_lesson_experiment as physical_lesson_experiment
from .lesson.parameterization import LessonParameterization as LessonParameterization
from .lesson.plant import LessonPlant as LessonPlant
from .lesson.trajectory import LessonTrajectory as LessonTrajectory
from .model.base_parameters import BaseParameters as BaseParameters
from .model.examples import EXAMPLES as EXAMPLES
from .model.payload import Payload as Payload
from .model.payload import PayloadEvent as PayloadEvent
from .model.payload import PayloadWarning as PayloadWarning
from .model.payload import point_mass as point_mass
from .model.pseudo_inertia import consistent_fraction as consistent_fraction
from .model.pseudo_inertia import is_physically_consistent as is_physically_consistent
from .model.pseudo_inertia import pseudo_inertia as pseudo_inertia
from .model.regressor import SlotineLiRegressor as SlotineLiRegressor
from .model.robot import JointInfo as JointInfo
from .model.robot import Robot as Robot
from .model.robot import StandardParameters as StandardParameters
from .model.urdf import InertiaWarning as InertiaWarning
from .scenario import ScenarioResult as ScenarioResult
from .scenario import run_scenario as run_scenario
from .simulation.experiment import Experiment as Experiment
from .simulation.experiment import arm_experiment as arm_experiment
from .simulation.friction import FrictionPlant as FrictionPlant
from .simulation.hardware import with_loop as with_loop
from .simulation.loop import RunOptions as RunOptions
from .simulation.loop import simulate as simulate
from .simulation.mujoco_model import MujocoWarning as MujocoWarning
from .simulation.mujoco_plant import MujocoPlant as MujocoPlant
from .simulation.options import LoopOptions as LoopOptions
from .simulation.options import PayloadOptions as PayloadOptions
from .simulation.options import PlantOptions as PlantOptions
from .simulation.options import PriorOptions as PriorOptions
from .simulation.options import TrajectoryOptions as TrajectoryOptions
from .simulation.plant import PinocchioPlant as PinocchioPlant
from .simulation.plant import Plant as Plant
from .simulation.plant import TruthWarning as TruthWarning
from .simulation.result import SimulationResult as SimulationResult
from .simulation.result import Summary as Summary
from .simulation.sensors import Sensors as Sensors
from .simulation.statistics import WindowStatistics as WindowStatistics
from .simulation.statistics import window_statistics as window_statistics
from .sweeps.runner import sweep as sweep
from .sweeps.spec import SweepSpec as SweepSpec

__version__: str

__all__ = [
    "EXAMPLES",
    "DigitalController",
    "Experiment",
    "GainOptions",
    "Gains",
    "LawOptions",
    "LoopOptions",
    "Payload",
    "PayloadEvent",
    "PayloadOptions",
    "PinadaptError",
    "PinadaptWarning",
    "PlantOptions",
    "PriorOptions",
    "Robot",
    "RunOptions",
    "SimulationResult",
    "SlotineLi",
    "SweepSpec",
    "TrajectoryOptions",
    "__version__",
    "arm_experiment",
    "excite",
    "identify",
    "make_law",
    "make_parameterization",
    "run_scenario",
    "simulate",
    "suggest_gains",
    "sweep",
]

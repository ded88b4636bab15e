# The public names of pinadapt.simulation, read by type checkers and by pinadapt._lazy.
from .experiment import Experiment as Experiment
from .experiment import arm_experiment as arm_experiment
from .friction import FrictionPlant as FrictionPlant
from .hardware import with_loop as with_loop
from .loop import RunOptions as RunOptions
from .loop import simulate as simulate
from .mujoco_model import MujocoWarning as MujocoWarning
from .mujoco_plant import MujocoPlant as MujocoPlant
from .options import LoopOptions as LoopOptions
from .options import PayloadOptions as PayloadOptions
from .options import PlantOptions as PlantOptions
from .options import PriorOptions as PriorOptions
from .options import TrajectoryOptions as TrajectoryOptions
from .plant import PinocchioPlant as PinocchioPlant
from .plant import Plant as Plant
from .plant import TruthWarning as TruthWarning
from .result import SimulationResult as SimulationResult
from .result import Summary as Summary
from .sensors import Sensors as Sensors
from .statistics import WindowStatistics as WindowStatistics
from .statistics import window_statistics as window_statistics

__all__ = [
    "Experiment",
    "FrictionPlant",
    "LoopOptions",
    "MujocoPlant",
    "MujocoWarning",
    "PayloadOptions",
    "PinocchioPlant",
    "Plant",
    "PlantOptions",
    "PriorOptions",
    "RunOptions",
    "Sensors",
    "SimulationResult",
    "Summary",
    "TrajectoryOptions",
    "TruthWarning",
    "WindowStatistics",
    "arm_experiment",
    "simulate",
    "window_statistics",
    "with_loop",
]

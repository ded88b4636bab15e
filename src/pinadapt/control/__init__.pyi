# The public names of pinadapt.control, read by type checkers and by pinadapt._lazy.
from .armature import ArmatureParameterization as ArmatureParameterization
from .controller import ControlOutput as ControlOutput
from .controller import SlotineLi as SlotineLi
from .digital import DigitalController as DigitalController
from .digital import Sampling as Sampling
from .fourier import FourierTrajectory as FourierTrajectory
from .friction import FrictionParameterization as FrictionParameterization
from .gains import GainOptions as GainOptions
from .gains import Gains as Gains
from .gains import GainWarning as GainWarning
from .gains import suggest_gains as suggest_gains
from .known import KnownTorque as KnownTorque
from .parameterization import ADAPT as ADAPT
from .parameterization import BaseParameterization as BaseParameterization
from .parameterization import Parameterization as Parameterization
from .parameterization import StandardParameterization as StandardParameterization
from .parameterization import UserBasisParameterization as UserBasisParameterization
from .parameterization import make_parameterization as make_parameterization
from .payload_parameterization import PayloadEstimate as PayloadEstimate
from .payload_parameterization import PayloadParameterization as PayloadParameterization
from .stability import LoopCheck as LoopCheck
from .stability import check_loop as check_loop
from .stability import gain_margin as gain_margin
from .trajectory import ConstantPosture as ConstantPosture
from .trajectory import SumOfSines as SumOfSines
from .trajectory import Trajectory as Trajectory
from .trajectory import TrajectoryPoint as TrajectoryPoint
from .velocity import VelocityFilter as VelocityFilter

__all__ = [
    "ADAPT",
    "ArmatureParameterization",
    "BaseParameterization",
    "ConstantPosture",
    "ControlOutput",
    "DigitalController",
    "FourierTrajectory",
    "FrictionParameterization",
    "GainOptions",
    "GainWarning",
    "Gains",
    "KnownTorque",
    "LoopCheck",
    "Parameterization",
    "PayloadEstimate",
    "PayloadParameterization",
    "Sampling",
    "SlotineLi",
    "StandardParameterization",
    "SumOfSines",
    "Trajectory",
    "TrajectoryPoint",
    "UserBasisParameterization",
    "VelocityFilter",
    "check_loop",
    "gain_margin",
    "make_parameterization",
    "suggest_gains",
]

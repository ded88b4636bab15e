# The public names of pinadapt.model, read by type checkers and by pinadapt._lazy.
from .base_parameters import BaseParameters as BaseParameters
from .examples import EXAMPLES as EXAMPLES
from .loading import load_robot as load_robot
from .matching import JointOrderWarning as JointOrderWarning
from .matching import match_joints as match_joints
from .momentum import MomentumRegressor as MomentumRegressor
from .momentum import MomentumRegressors as MomentumRegressors
from .momentum import MomentumTerms as MomentumTerms
from .payload import Payload as Payload
from .payload import PayloadEvent as PayloadEvent
from .payload import PayloadWarning as PayloadWarning
from .payload import point_mass as point_mass
from .pseudo_inertia import consistent_fraction as consistent_fraction
from .pseudo_inertia import is_physically_consistent as is_physically_consistent
from .pseudo_inertia import pseudo_inertia as pseudo_inertia
from .regressor import SlotineLiRegressor as SlotineLiRegressor
from .robot import JointInfo as JointInfo
from .robot import Robot as Robot
from .robot import StandardParameters as StandardParameters
from .urdf import InertiaWarning as InertiaWarning

__all__ = [
    "EXAMPLES",
    "BaseParameters",
    "InertiaWarning",
    "JointInfo",
    "JointOrderWarning",
    "MomentumRegressor",
    "MomentumRegressors",
    "MomentumTerms",
    "Payload",
    "PayloadEvent",
    "PayloadWarning",
    "Robot",
    "SlotineLiRegressor",
    "StandardParameters",
    "consistent_fraction",
    "is_physically_consistent",
    "load_robot",
    "match_joints",
    "point_mass",
    "pseudo_inertia",
]

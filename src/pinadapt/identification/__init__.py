"""Identification: a model of the arm from its own logs (see docs/guide/identification.md).

:func:`read_log` reads a log, :func:`identify` fits the base parameters (with friction,
offset and armature if asked, physically consistent if asked) and returns an
:class:`Identification` that predicts and validates; :func:`online` runs the composite
adaptation law's estimator along a log; :func:`write_identified` and :func:`read_identified`
store the model and read it back as a controller's prior.
"""

from .columns import ColumnMap
from .files import IdentifiedPrior, read_identified, write_identified, write_urdf
from .identify import identify
from .log import Log, combine, read_log
from .model import FRICTION, IdentificationModel
from .online import OnlineEstimate, online
from .result import Identification, Validation
from .rows import FORMULATIONS
from .synthetic import Sampling, synthetic_log

__all__ = [
    "FORMULATIONS",
    "FRICTION",
    "ColumnMap",
    "Identification",
    "IdentificationModel",
    "IdentifiedPrior",
    "Log",
    "OnlineEstimate",
    "Sampling",
    "Validation",
    "combine",
    "identify",
    "online",
    "read_identified",
    "read_log",
    "synthetic_log",
    "write_identified",
    "write_urdf",
]

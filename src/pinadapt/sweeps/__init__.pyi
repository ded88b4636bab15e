# The public names of pinadapt.sweeps, read by type checkers and by pinadapt._lazy.
from .cluster import local_client as local_client
from .cluster import remote_client as remote_client
from .runner import SweepOutcome as SweepOutcome
from .runner import execute as execute
from .runner import sweep as sweep
from .spec import Distribution as Distribution
from .spec import SweepSpec as SweepSpec

__all__ = [
    "Distribution",
    "SweepOutcome",
    "SweepSpec",
    "execute",
    "local_client",
    "remote_client",
    "sweep",
]

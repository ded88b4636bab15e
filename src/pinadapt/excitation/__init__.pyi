# The public names of pinadapt.excitation, read by type checkers and by pinadapt._lazy.
from .design import ExcitationWarning as ExcitationWarning
from .design import excite as excite
from .diagnostics import Excitation as Excitation
from .diagnostics import result_excitation as result_excitation
from .diagnostics import trajectory_excitation as trajectory_excitation

__all__ = [
    "Excitation",
    "ExcitationWarning",
    "excite",
    "result_excitation",
    "trajectory_excitation",
]

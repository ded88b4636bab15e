# The public names of pinadapt.plots, read by type checkers and by pinadapt._lazy.
from ..excitation.plot import plot_excitation as plot_excitation
from . import run as run
from . import style as style
from .run import PlotInfo as PlotInfo
from .run import RunLog as RunLog
from .run import plot_parameters as plot_parameters
from .run import plot_payload as plot_payload
from .run import plot_run as plot_run
from .run import plot_tracking as plot_tracking
from .style import log_floor as log_floor
from .style import save as save

__all__ = [
    "PlotInfo",
    "RunLog",
    "log_floor",
    "plot_excitation",
    "plot_parameters",
    "plot_payload",
    "plot_run",
    "plot_tracking",
    "save",
]

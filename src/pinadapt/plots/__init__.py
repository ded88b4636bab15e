"""Plots for control engineers: tracking error, parameter estimates, payload, excitation.

Every figure names its joints as the URDF does, gives units, explains each line in its
legend and marks the payload event (:mod:`~pinadapt.plots.run`); log axes start where the data
are (:func:`~pinadapt.plots.style.log_floor`). matplotlib is imported on use.
"""

from __future__ import annotations

from ..excitation.plot import plot_excitation
from .run import PlotInfo, plot_parameters, plot_payload, plot_run, plot_tracking
from .style import log_floor, save

__all__ = [
    "PlotInfo",
    "log_floor",
    "plot_excitation",
    "plot_parameters",
    "plot_payload",
    "plot_run",
    "plot_tracking",
    "save",
]

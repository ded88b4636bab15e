"""Plots for control engineers: tracking error, parameter estimates, payload, excitation.

Every figure names its joints as the URDF does, gives units, explains each line in its
legend and marks the payload event (:mod:`~pinadapt.plots.run`); log axes start where the data
are (:func:`~pinadapt.plots.style.log_floor`). matplotlib is imported on use.

The names are listed in ``__init__.pyi`` and imported on first use, so that a plot worker can
import :mod:`~pinadapt.plots.run` without Pinocchio (see :class:`~pinadapt.cli.output.PlotWorker`).
"""

from __future__ import annotations

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, __file__)

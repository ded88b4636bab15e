"""The controller: Slotine–Li with its parameterisations, gains, trajectories, the loop's checks.

The adaptation laws are a family of their own: :mod:`pinadapt.control.adaptation`.

The names are listed in ``__init__.pyi`` and imported on first use.
"""

from __future__ import annotations

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, __file__)

"""Robots and their dynamics: the arm, the Slotine–Li regressor, base parameters, payloads.

The names are listed in ``__init__.pyi`` and imported on first use.
"""

from __future__ import annotations

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, __file__)

"""Sweeps of scenarios on Dask: the sweep file, running it, its table and plot.

Dask is imported only to run one.

The names are listed in ``__init__.pyi`` and imported on first use.
"""

from __future__ import annotations

from .._lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, __file__)

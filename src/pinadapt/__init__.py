"""pinadapt: Slotine–Li adaptive control of robot manipulators on Pinocchio.

The top-level API (``__all__``): robots, the experiment and its option objects, the loop,
the controller, gains, laws, excitation, identification and sweeps. The families live in
their subpackages, each with its own ``__all__``: :mod:`pinadapt.model`,
:mod:`pinadapt.control` (laws in :mod:`pinadapt.control.adaptation`),
:mod:`pinadapt.excitation`, :mod:`pinadapt.identification`, :mod:`pinadapt.simulation`,
:mod:`pinadapt.scenario`, :mod:`pinadapt.sweeps`, :mod:`pinadapt.plots`,
:mod:`pinadapt.visualization`, :mod:`pinadapt.lesson`; errors in :mod:`pinadapt.exceptions`.

The names are listed once, in ``__init__.pyi``, and imported on first use, so that
``import pinadapt`` is cheap and has no side effects: Pinocchio, SciPy and yourdfpy load only
when a name that needs them is used, and meshcat and matplotlib only inside the functions
that draw.
"""

from __future__ import annotations

from ._lazy import attach

__version__ = "0.1.0"

__getattr__, __dir__, __all__ = attach(__name__, __file__)

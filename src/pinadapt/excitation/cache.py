"""The designed exciting trajectory of each arm, cached in the user's cache folder.

Designing takes seconds to a minute, so ``run`` designs once per arm and keeps the result in
``$PINADAPT_CACHE_DIR``, else ``$XDG_CACHE_HOME/pinadapt``, else ``~/.cache/pinadapt``, under
``trajectories/<arm>-<key>.toml``. The key hashes everything the design depends on (the arm's
kinematics, inertias and limits, the design settings and the pinadapt version), so a changed
URDF gets a new design. Files are written atomically; an unwritable cache only costs time.
The example arms' designs for the default settings ship with pinadapt (:data:`SHIPPED`).
"""

from __future__ import annotations

import hashlib
import os
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..control.fourier import FourierTrajectory
from ..control.parameterization import BaseParameterization
from ..exceptions import ConfigError, OutputError
from ..model.robot import Robot
from .design import ExcitationWarning, excite


def cache_dir() -> Path:
    """The pinadapt cache folder (see the module docstring); not created here."""
    override = os.environ.get("PINADAPT_CACHE_DIR")
    if override:
        return Path(override)
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg else Path.home() / ".cache"
    return base / "pinadapt"


def design_key(robot: Robot, settings: dict[str, Any]) -> str:
    """A hash of the arm's model and the design settings (16 hex digits)."""
    from .. import __version__

    model = robot.model
    digest = hashlib.sha256()
    digest.update(f"{__version__}|{sorted(settings.items())}|{robot.joint_names}".encode())
    for array in (
        model.lowerPositionLimit,
        model.upperPositionLimit,
        model.velocityLimit,
        robot.gravity,
        *(model.jointPlacements[j].homogeneous for j in range(1, model.njoints)),
        *(model.inertias[j].toDynamicParameters() for j in range(1, model.njoints)),
    ):
        digest.update(np.round(np.asarray(array, dtype=float), 12).tobytes())
    return digest.hexdigest()[:16]


#: Designs of the example arms for :func:`~pinadapt.arm_experiment`'s default settings,
#: shipped with pinadapt (``python benchmarks/designs.py`` writes them again), so that their
#: first run does not wait for an optimisation.
SHIPPED = Path(__file__).with_name("designs")


def design_file_name(robot: Robot, settings: dict[str, Any]) -> str:
    """``<arm>-<key>.toml``: where the design of ``robot`` for ``settings`` is kept."""
    slug = "".join(c if c.isalnum() or c in "-_" else "_" for c in robot.name) or "robot"
    return f"{slug}-{design_key(robot, settings)}.toml"


def cached_design(
    robot: Robot,
    *,
    quiet: bool = True,
    parameterization: BaseParameterization | None = None,
    **settings: Any,
) -> FourierTrajectory:
    """The designed trajectory of ``robot`` for ``settings`` (of :func:`excite`).

    Read from the cache when there (or from the designs shipped for the example arms), else
    designed now and cached.
    """
    name = design_file_name(robot, settings)
    path = cache_dir() / "trajectories" / name
    if not path.is_file() and (SHIPPED / name).is_file():
        path = SHIPPED / name  # the example arms' designs come with pinadapt
    if path.is_file():
        origin = "shipped" if path.parent == SHIPPED else "cached"
        try:
            trajectory = FourierTrajectory.read(path)
            if trajectory.nv == robot.nv:
                if trajectory.design.get("converged") is False:
                    warnings.warn(
                        f"the {origin} exciting trajectory of {robot.name} is the best feasible"
                        " one of an optimisation that did not converge",
                        ExcitationWarning,
                        stacklevel=2,
                    )
                return trajectory
        except ConfigError:
            pass  # a damaged cache entry: design again
    if not quiet:
        print(
            f"pinadapt: designing an exciting trajectory for {robot.name} (once)", file=sys.stderr
        )
    trajectory = excite(robot, parameterization=parameterization, **settings)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        trajectory.write(path)
    except (OSError, OutputError):
        pass  # no cache: the next run designs again
    return trajectory

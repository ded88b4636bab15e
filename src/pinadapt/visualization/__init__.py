"""3-D views of arms and runs in meshcat: live in a browser, or as one self-contained HTML file.

* :func:`visual_model` builds Pinocchio's visual ``GeometryModel`` of a :class:`Robot` (meshes
  resolved against ``robot.package_dirs``, e.g. example-robot-data's share folder).
* :func:`show` draws an arm at a configuration.
* :func:`animate` turns a :class:`~pinadapt.simulation.result.SimulationResult` into a meshcat
  animation at real speed: the arm following ``result.q``, a translucent ghost following
  ``result.q_d``, the payload from its attachment time, and the tip's path.
* :func:`export_html` writes that animation as one offline HTML file (meshcat's JavaScript,
  the meshes and the animation are all inlined; nothing is fetched from the network).
* :func:`serve` starts a meshcat server bound to 127.0.0.1 only, :func:`view_result` loads a
  run into one and returns its URL.

The modules: :mod:`.arm` (the visual geometry and the arm's copies in a scene), :mod:`.scene`
(the frames, the payload, the tip's paths, the camera), :mod:`.server` (the local server and
the meshcat import) and :mod:`.player` (the functions above).

meshcat (the ``viz`` extra) is imported only when a function needs it; without it they raise
:class:`~pinadapt.exceptions.MissingDependencyError`.
"""

from __future__ import annotations

from ..exceptions import ViewerError
from .arm import GHOST_RGBA, visual_model
from .player import animate, export_html, show, view_result
from .scene import (
    DESIRED_PATH_COLOR,
    PATH_COLOR,
    PAYLOAD_COLOR,
    PAYLOAD_DENSITY,
    PAYLOAD_RADIUS_RANGE,
    PayloadSpec,
)
from .server import SERVER_TIMEOUT, LiveView, serve
from .server import import_meshcat as import_meshcat  # the CLI checks for meshcat before a run

__all__ = [
    "DESIRED_PATH_COLOR",
    "GHOST_RGBA",
    "PATH_COLOR",
    "PAYLOAD_COLOR",
    "PAYLOAD_DENSITY",
    "PAYLOAD_RADIUS_RANGE",
    "SERVER_TIMEOUT",
    "LiveView",
    "PayloadSpec",
    "ViewerError",
    "animate",
    "export_html",
    "serve",
    "show",
    "view_result",
    "visual_model",
]

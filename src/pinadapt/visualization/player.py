"""What users call: draw an arm, animate a run, export it as HTML, or view it live.

* :func:`show` draws an arm at a configuration.
* :func:`animate` turns a :class:`~pinadapt.simulation.result.SimulationResult` into a meshcat
  animation at real speed: the arm following ``result.q``, a translucent ghost following
  ``result.q_d``, the payload from its attachment time, and the tip's path.
* :func:`export_html` writes that animation as one offline HTML file (meshcat's JavaScript,
  the meshes and the animation are all inlined; nothing is fetched from the network).
* :func:`view_result` loads a run into a live server and returns its URL.
"""

from __future__ import annotations

import os
import webbrowser
from html import escape
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .._files import atomic_open
from .._validation import FloatArray, as_positive_float, as_vector
from ..exceptions import DimensionError, InvalidValueError, OutputError, ViewerError
from ..model.robot import Robot
from . import server
from .arm import GHOST_RGBA, Arm
from .scene import (
    DESIRED_PATH_COLOR,
    MAX_PATH_POINTS,
    PATH_COLOR,
    PayloadSpec,
    add_path,
    add_payload,
    check_result,
    frame_rows,
    payload_spec,
    point_camera,
    tip_frame_id,
)
from .server import serve, viewer_errors, visualizer

if TYPE_CHECKING:
    from ..simulation.loop import SimulationResult


def show(
    robot: Robot,
    q: ArrayLike,
    *,
    viewer: Any = None,
    name: str = "robot",
    camera: bool = True,
) -> Any:
    """Draw ``robot`` at a configuration in a meshcat viewer.

    Args:
        robot: The arm.
        q: A configuration (size ``nq``) or joint coordinates (size ``nv``; they coincide
            unless the arm has continuous joints).
        viewer: A ``meshcat.Visualizer`` or :class:`LiveView`; default: start one with
            :func:`serve` (stopped at interpreter exit).
        name: The scene node to draw under (replaced if it exists).
        camera: Point the camera at the arm.

    Returns:
        The ``meshcat.Visualizer`` drawn into (``.url()`` gives its page).

    Raises:
        MissingDependencyError: meshcat is not installed.
        DimensionError: ``q`` has neither size ``nq`` nor ``nv``.
        URDFError: The visual geometry cannot be loaded.
        ViewerError: The viewer failed.
    """
    server.import_meshcat()
    configuration = _as_configuration(robot, q)
    vis, started = visualizer(viewer)
    try:
        with viewer_errors():
            vis[name].delete()
            arm = Arm(robot, vis, f"{name}/arm")
            arm.set_static(configuration)
            if camera:
                point_camera(vis, arm.extent_points([configuration]))
    except BaseException:
        if started is not None:
            started.close()
        raise
    return vis


# The scene's parts, each a switch of its own, as meshcat's viewer shows them.
def animate(
    robot: Robot,
    result: SimulationResult,
    *,
    viewer: Any = None,
    fps: float = 30.0,
    payload: PayloadSpec | None = None,
    ghost: bool = True,
    path: bool = True,
    tip_frame: str | None = None,
    name: str = "robot",
    camera: bool = True,
    play: bool = True,
    repetitions: int = 1,
) -> Any:
    """Load a run into a meshcat viewer as an animation that plays at real speed.

    The scene holds the arm following ``result.q``, a translucent ghost following
    ``result.q_d``, the payload (a sphere sized by its mass at its link frame, visible from
    its attachment time) and the paths of the tip (actual, and desired with the ghost).
    Logged rows are downsampled to about ``fps`` frames per simulated second; the static
    scene shows the first frame.

    Args:
        robot: The arm that was simulated (without payload).
        result: The run.
        viewer: A ``meshcat.Visualizer`` or :class:`LiveView`; default: start one with
            :func:`serve` (stopped at interpreter exit).
        fps: Frames per simulated second, > 0.
        payload: The payload to draw: a :class:`PayloadEvent`, a ``(Payload, time)`` pair,
            or a :class:`Payload` (attached at ``result.event_times[0]``, else from the start).
        ghost: Draw the desired trajectory's ghost arm.
        path: Draw the tip paths.
        tip_frame: The frame whose path is drawn; default ``tip`` if the robot has one, else
            the model's last frame.
        name: The scene node to draw under (replaced if it exists).
        camera: Point the camera at the motion.
        play: Start playing at once.
        repetitions: How many times the animation plays.

    Returns:
        The ``meshcat.Visualizer`` drawn into.

    Raises:
        MissingDependencyError: meshcat is not installed.
        DimensionError: The result's joints do not match the robot's.
        InvalidValueError: No logged rows, or a bad ``fps`` or ``repetitions``.
        UnknownLinkError: ``tip_frame`` or the payload's link does not exist.
        URDFError: The visual geometry cannot be loaded.
        ViewerError: The viewer failed.
    """
    meshcat = server.import_meshcat()
    fps = as_positive_float("fps", fps)
    if not isinstance(repetitions, int) or repetitions < 1:
        raise InvalidValueError("repetitions", f"must be a whole number >= 1, got {repetitions!r}")
    times, actual, desired = check_result(robot, result)
    rows = frame_rows(times, fps)
    keys = ((times[rows] - times[0]) * fps).tolist()  # meshcat key times are in frames
    configurations = [robot.configuration(actual[i]) for i in rows]
    targets = [robot.configuration(desired[i]) for i in rows] if ghost else []
    tip = tip_frame_id(robot, tip_frame) if path else None
    attached = payload_spec(payload, result, robot)

    vis, started = visualizer(viewer)
    try:
        with viewer_errors():
            vis[name].delete()
            animation = meshcat.animation.Animation(default_framerate=fps)
            arm = Arm(robot, vis, f"{name}/arm")
            arm.set_static(configurations[0])
            arm.add_tracks(animation, keys, configurations, fps)
            if ghost:
                shadow = Arm(robot, vis, f"{name}/desired", rgba=GHOST_RGBA)
                shadow.set_static(targets[0])
                shadow.add_tracks(animation, keys, targets, fps)
            if attached is not None:
                add_payload(
                    vis,
                    f"{name}/payload",
                    robot,
                    attached,
                    animation,
                    times,
                    keys,
                    configurations,
                    fps,
                )
            if tip is not None:
                stride = max(1, len(times) // MAX_PATH_POINTS)
                dense = np.unique(np.r_[np.arange(0, len(times), stride), len(times) - 1])
                add_path(vis, f"{name}/tip_path", robot, tip, actual[dense], PATH_COLOR, 1.0)
                if ghost:
                    add_path(
                        vis,
                        f"{name}/desired_tip_path",
                        robot,
                        tip,
                        desired[dense],
                        DESIRED_PATH_COLOR,
                        0.6,
                    )
            if camera:
                point_camera(vis, arm.extent_points(configurations + targets))
            vis.set_animation(animation, play=play, repetitions=repetitions)
    except BaseException:
        if started is not None:
            started.close()
        raise
    return vis


def export_html(
    robot: Robot, result: SimulationResult, path: str | os.PathLike[str], /, **kwargs: Any
) -> Path:
    """Write a run's animation as one self-contained HTML file.

    The scene is built with :func:`animate` in a private meshcat server (stopped after) and
    its ``static_html()`` is written atomically (a temporary file in the same folder, then
    renamed). meshcat's JavaScript and every mesh are inlined: the file opens offline.

    Args:
        robot: The arm that was simulated.
        result: The run.
        path: The HTML file to write (its folder must exist). Positional, so that ``path=``
            in ``kwargs`` is :func:`animate`'s.
        **kwargs: Passed to :func:`animate` (``fps``, ``payload``, ``ghost``, ``path``, ...).

    Returns:
        The path written.

    Raises:
        MissingDependencyError: meshcat is not installed.
        OutputError: The file cannot be written.
        ViewerError: The meshcat server failed.
    """
    server.import_meshcat()
    if "viewer" in kwargs:
        raise InvalidValueError("viewer", "is not accepted: export_html uses its own server")
    target = Path(path)
    if target.is_dir():
        raise OutputError(target, "is a folder")
    if not target.parent.is_dir():
        raise OutputError(target, f"folder '{target.parent}' does not exist")
    with serve() as live:
        animate(robot, result, viewer=live.visualizer, **kwargs)
        try:
            html = live.visualizer.static_html()
        except Exception as error:  # zmq errors
            raise ViewerError(f"cannot get the scene from the server ({error})") from None
    title = f"<title>{escape(robot.name)} - pinadapt</title>"
    html = html.replace("<title>MeshCat</title>", title, 1)
    with atomic_open(target, "wb") as file:
        file.write(html.encode("utf-8"))
    return target


def view_result(
    robot: Robot,
    result: SimulationResult,
    *,
    viewer: Any = None,
    open_browser: bool = False,
    **kwargs: Any,
) -> str:
    """Load a run's animation into a live meshcat server and return the page's URL.

    Args:
        robot: The arm that was simulated.
        result: The run.
        viewer: A :class:`LiveView` or ``meshcat.Visualizer``; default: start a server with
            :func:`serve` (stopped at interpreter exit).
        open_browser: Open the page in the default browser.
        **kwargs: Passed to :func:`animate`.

    Returns:
        The URL, e.g. ``http://127.0.0.1:7000/static/`` (only reachable from this machine).

    Raises:
        MissingDependencyError: meshcat is not installed.
        ViewerError: The server did not start.
    """
    vis = animate(robot, result, viewer=viewer, **kwargs)
    url = str(vis.url())
    if open_browser:
        webbrowser.open(url, new=2)
    return url


def _as_configuration(robot: Robot, q: ArrayLike) -> FloatArray:
    vector = np.asarray(q, dtype=float)
    if vector.ndim == 1 and vector.shape[0] == robot.nq:
        return robot.check_configuration("q", vector)
    if vector.ndim == 1 and vector.shape[0] == robot.nv:
        return robot.configuration(as_vector("q", vector, robot.nv))
    raise DimensionError("q", (robot.nq,), vector.shape)

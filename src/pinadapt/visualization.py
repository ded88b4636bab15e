"""3-D views of arms and runs in meshcat: live in a browser, or as one self-contained HTML file.

* :func:`visual_model` builds Pinocchio's visual ``GeometryModel`` of a :class:`Robot` (meshes
  resolved against ``robot.package_dirs``, e.g. example-robot-data's share folder).
* :func:`show` draws an arm at a configuration.
* :func:`animate` turns a :class:`~pinadapt.simulation.SimulationResult` into a meshcat
  animation at real speed: the arm following ``result.q``, a translucent ghost following
  ``result.q_d``, the payload from its attachment time, and the tip's path.
* :func:`export_html` writes that animation as one offline HTML file (meshcat's JavaScript,
  the meshes and the animation are all inlined; nothing is fetched from the network).
* :func:`serve` starts a meshcat server bound to 127.0.0.1 only, :func:`view_result` loads a
  run into one and returns its URL.

meshcat (the ``viz`` extra) is imported only when a function needs it; without it they raise
:class:`~pinadapt.exceptions.MissingDependencyError`.

meshcat 0.3.2's own server (``meshcat.Visualizer()``) serves HTTP on every interface (tornado's
``listen`` without an address); :func:`serve` starts the same server with its HTTP and ZeroMQ
sockets both bound to 127.0.0.1.
"""

from __future__ import annotations

import atexit
import contextlib
import io
import itertools
import math
import os
import queue
import subprocess
import sys
import tempfile
import threading
import time
import webbrowser
from collections import OrderedDict
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from html import escape
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ._files import atomic_open
from ._validation import FloatArray, as_positive_float, as_vector
from .exceptions import (
    DimensionError,
    InvalidValueError,
    MissingDependencyError,
    OutputError,
    URDFError,
    ViewerError,
)
from .model.payload import Payload, PayloadEvent
from .model.robot import Robot

if TYPE_CHECKING:
    from .simulation.loop import SimulationResult

#: A payload for :func:`animate`: an event, a ``(payload, attach time [s])`` pair, or a bare
#: payload (attached at ``result.event_times[0]``, or from the start without events).
PayloadSpec = PayloadEvent | tuple[Payload, float] | Payload

#: Colour and opacity (RGBA in [0, 1]) of the ghost arm that follows the desired trajectory.
GHOST_RGBA = (0.15, 0.7, 0.3, 0.35)
#: Colours (0xRRGGBB) of the actual and desired tip paths and of the payload.
PATH_COLOR = 0xD62728
DESIRED_PATH_COLOR = 0x2CA02C
PAYLOAD_COLOR = 0xF2B01E
#: Density [kg/m³] that sizes the payload sphere from its mass, and the radius bounds [m].
PAYLOAD_DENSITY = 300.0
PAYLOAD_RADIUS_RANGE = (0.02, 0.3)
#: Seconds to wait for a meshcat server to start.
SERVER_TIMEOUT = 20.0
_SERVER_REPLY_TIMEOUT_MS = 60_000

_MAX_PATH_POINTS = 4000
_CAMERA_FOV_DEG = 75.0  # meshcat's default camera (vertical field of view)
_CAMERA_ASPECT = 4.0 / 3.0  # the narrowest window framed for
_CAMERA_DIRECTION = np.array([0.45, -1.0, 0.45])  # camera seen from the base, world frame
_CACHE_SIZE = 8
_GHOST_GRID = 48  # cells along a ghost mesh's longest side
_GHOST_MAX_FACES = 2000  # ghost meshes with more faces are simplified
_cache: OrderedDict[tuple[Any, ...], pin.GeometryModel] = OrderedDict()
_cache_lock = threading.Lock()

# Runs meshcat's server with tornado's HTTP socket bound to 127.0.0.1 (its ZeroMQ socket
# already is). Arguments are passed through to meshcat's command line.
_SERVER_SCRIPT = """\
import sys
import tornado.web

_listen = tornado.web.Application.listen


def _listen_local(self, port, address=None, **kwargs):
    return _listen(self, port, "127.0.0.1", **kwargs)


tornado.web.Application.listen = _listen_local
sys.argv = ["meshcat-server", *sys.argv[1:]]
from meshcat.servers.zmqserver import main

main()
"""


# --------------------------------------------------------------------------- geometry
def visual_model(robot: Robot) -> pin.GeometryModel:
    """Pinocchio's visual geometry of ``robot``, from its URDF (a new copy on each call).

    Meshes (``package://`` or relative paths) are resolved against ``robot.package_dirs``
    and loaded with coal. Models are cached per URDF and model structure, so repeated calls
    are cheap.

    Raises:
        URDFError: The robot has no URDF text, or a mesh cannot be found or loaded.
    """
    if robot.urdf is None:
        raise URDFError(robot.source, "the robot has no URDF text, which visualisation needs")
    model = robot.model
    dirs = [str(p) for p in robot.package_dirs]
    key = (
        robot.urdf,
        tuple(dirs),
        tuple(model.names),
        tuple((f.name, int(f.parentJoint)) for f in model.frames),
    )
    with _cache_lock:
        cached = _cache.get(key)
        if cached is not None:
            _cache.move_to_end(key)
            return cached.copy()
    try:
        geometry = pin.buildGeomFromUrdfString(
            model, robot.urdf, pin.GeometryType.VISUAL, package_dirs=dirs
        )
    except (RuntimeError, ValueError, OSError) as error:
        raise URDFError(robot.source, f"cannot load the visual geometry ({error})") from None
    with _cache_lock:
        _cache[key] = geometry
        while len(_cache) > _CACHE_SIZE:
            _cache.popitem(last=False)
    return geometry.copy()


# --------------------------------------------------------------------------- server
@dataclass(frozen=True)
class LiveView:
    """A meshcat server started by :func:`serve`, and a visualiser connected to it.

    Both sockets of the server (HTTP/WebSocket and ZeroMQ) listen on 127.0.0.1 only. The
    server is stopped by :meth:`close`, on leaving a ``with`` block, or at interpreter exit.

    Attributes:
        visualizer: The ``meshcat.Visualizer`` drawing into the server's scene.
        url: The page to open in a browser, e.g. ``http://127.0.0.1:7000/static/``.
        zmq_url: The server's ZeroMQ address.
        process: The server process.
    """

    visualizer: Any
    url: str
    zmq_url: str
    process: subprocess.Popen[bytes] = field(repr=False)

    def close(self) -> None:
        """Stop the server (idempotent)."""
        with contextlib.suppress(Exception):
            self.visualizer.window.zmq_socket.close(linger=0)
        if self.process.poll() is None:
            self.process.kill()
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.process.wait(timeout=5.0)
        atexit.unregister(self.close)

    def __enter__(self) -> LiveView:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __str__(self) -> str:
        return self.url


def serve(*, open_browser: bool = False, timeout: float = SERVER_TIMEOUT) -> LiveView:
    """Start a meshcat server on 127.0.0.1 and connect a visualiser to it.

    Args:
        open_browser: Open the viewer page in the default browser.
        timeout: Seconds to wait for the server to start.

    Returns:
        The running server; call :meth:`LiveView.close` (or use ``with``) to stop it.

    Raises:
        MissingDependencyError: meshcat is not installed.
        ViewerError: The server did not start in time or exited.
    """
    meshcat = _meshcat()
    import zmq

    timeout = as_positive_float("timeout", timeout)
    env = dict(os.environ)
    # The child must import the same meshcat, wherever it was found.
    site = str(Path(str(meshcat.__file__)).resolve().parent.parent)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (site, env.get("PYTHONPATH")) if p)
    # The server's stderr goes to a file (read if it fails); its stdout is drained by a thread.
    with tempfile.TemporaryFile() as stderr:
        try:
            process = subprocess.Popen(
                [sys.executable, "-u", "-c", _SERVER_SCRIPT],
                stdin=subprocess.DEVNULL,
                stdout=subprocess.PIPE,
                stderr=stderr,
                env=env,
                start_new_session=True,
            )
        except OSError as error:
            raise ViewerError(f"cannot start the server ({error})") from None
        try:
            zmq_url, web_url = _read_server_urls(process, stderr, timeout)
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL
                visualizer = meshcat.Visualizer(zmq_url=zmq_url)
        except BaseException:
            process.kill()
            process.wait()
            raise
    visualizer.window.server_proc = process
    # A dead server must not block the caller forever.
    visualizer.window.zmq_socket.setsockopt(zmq.RCVTIMEO, _SERVER_REPLY_TIMEOUT_MS)
    live = LiveView(
        visualizer=visualizer, url=visualizer.url() or web_url, zmq_url=zmq_url, process=process
    )
    atexit.register(live.close)
    if open_browser:
        webbrowser.open(live.url, new=2)
    return live


def _read_server_urls(
    process: subprocess.Popen[bytes], stderr: Any, timeout: float
) -> tuple[str, str]:
    """Wait for the server's ``zmq_url=`` and ``web_url=`` lines, then keep draining stdout."""
    lines: queue.Queue[str | None] = queue.Queue()

    def pump() -> None:
        assert process.stdout is not None
        for raw in process.stdout:
            lines.put(raw.decode("utf-8", "replace").strip())
        lines.put(None)

    threading.Thread(target=pump, name="meshcat-server-stdout", daemon=True).start()
    urls: dict[str, str] = {}
    deadline = time.monotonic() + timeout
    while len(urls) < 2:
        try:
            line = lines.get(timeout=max(deadline - time.monotonic(), 0.0))
        except queue.Empty:
            line, what = None, f"did not start within {timeout:g} s"
        else:
            what = "exited"
        if line is None:
            process.kill()
            process.wait()
            stderr.seek(0)
            tail = stderr.read()[-500:].decode("utf-8", "replace").strip()
            raise ViewerError(f"the server {what}" + (f": {tail}" if tail else ""))
        for key in ("zmq_url", "web_url"):
            if line.startswith(key + "="):
                urls[key] = line.removeprefix(key + "=")
    return urls["zmq_url"], urls["web_url"]


# --------------------------------------------------------------------------- public API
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
    _meshcat()
    configuration = _as_configuration(robot, q)
    vis, started = _visualizer(viewer)
    try:
        with _viewer_errors():
            vis[name].delete()
            arm = _Arm(robot, vis, f"{name}/arm")
            arm.set_static(configuration)
            if camera:
                _point_camera(vis, arm.extent_points([configuration]))
    except BaseException:
        if started is not None:
            started.close()
        raise
    return vis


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
    meshcat = _meshcat()
    fps = as_positive_float("fps", fps)
    if not isinstance(repetitions, int) or repetitions < 1:
        raise InvalidValueError("repetitions", f"must be a whole number >= 1, got {repetitions!r}")
    times, actual, desired = _check_result(robot, result)
    rows = _frame_rows(times, fps)
    keys = ((times[rows] - times[0]) * fps).tolist()  # meshcat key times are in frames
    configurations = [robot.configuration(actual[i]) for i in rows]
    targets = [robot.configuration(desired[i]) for i in rows] if ghost else []
    tip = _tip_frame_id(robot, tip_frame) if path else None
    attached = _payload_spec(payload, result, robot)

    vis, started = _visualizer(viewer)
    try:
        with _viewer_errors():
            vis[name].delete()
            animation = meshcat.animation.Animation(default_framerate=fps)
            arm = _Arm(robot, vis, f"{name}/arm")
            arm.set_static(configurations[0])
            arm.add_tracks(animation, keys, configurations, fps)
            if ghost:
                shadow = _Arm(robot, vis, f"{name}/desired", rgba=GHOST_RGBA)
                shadow.set_static(targets[0])
                shadow.add_tracks(animation, keys, targets, fps)
            if attached is not None:
                _add_payload(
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
                stride = max(1, len(times) // _MAX_PATH_POINTS)
                dense = np.unique(np.r_[np.arange(0, len(times), stride), len(times) - 1])
                _add_path(vis, f"{name}/tip_path", robot, tip, actual[dense], PATH_COLOR, 1.0)
                if ghost:
                    _add_path(
                        vis,
                        f"{name}/desired_tip_path",
                        robot,
                        tip,
                        desired[dense],
                        DESIRED_PATH_COLOR,
                        0.6,
                    )
            if camera:
                _point_camera(vis, arm.extent_points(configurations + targets))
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
    _meshcat()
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


# --------------------------------------------------------------------------- helpers
def _meshcat() -> ModuleType:
    """Import meshcat and the submodules used here, or raise MissingDependencyError."""
    from ._interrupts import deferred_sigint

    try:
        with deferred_sigint():
            import meshcat
            import meshcat.animation
            import meshcat.geometry
            import meshcat.visualizer
    except ImportError:
        raise MissingDependencyError("meshcat", "viz", "visualisation") from None
    return meshcat


def _visualizer(viewer: Any) -> tuple[Any, LiveView | None]:
    """The meshcat visualiser to draw into, and the server if one was started for it."""
    if viewer is None:
        live = serve()
        return live.visualizer, live
    if isinstance(viewer, LiveView):
        return viewer.visualizer, None
    if not hasattr(viewer, "set_object") or not hasattr(viewer, "window"):
        raise InvalidValueError(
            "viewer", f"must be a meshcat.Visualizer or LiveView, got {type(viewer).__name__}"
        )
    return viewer, None


@contextlib.contextmanager
def _viewer_errors() -> Iterator[None]:
    """Turn the viewer's communication errors into :class:`ViewerError`."""
    import zmq

    try:
        yield
    except zmq.ZMQError as error:
        raise ViewerError(f"the server did not answer ({error})") from None


def _as_configuration(robot: Robot, q: ArrayLike) -> FloatArray:
    vector = np.asarray(q, dtype=float)
    if vector.ndim == 1 and vector.shape[0] == robot.nq:
        return robot.check_configuration("q", vector)
    if vector.ndim == 1 and vector.shape[0] == robot.nv:
        return robot.configuration(as_vector("q", vector, robot.nv))
    raise DimensionError("q", (robot.nq,), vector.shape)


def _check_result(robot: Robot, result: SimulationResult) -> tuple[FloatArray, ...]:
    times = np.asarray(result.t, dtype=float).reshape(-1)
    actual = np.asarray(result.q, dtype=float)
    desired = np.asarray(result.q_d, dtype=float)
    if times.size == 0:
        raise InvalidValueError("result", "has no logged rows")
    for label, array in (("result.q", actual), ("result.q_d", desired)):
        if array.shape != (times.size, robot.nv):
            raise DimensionError(label, (times.size, robot.nv), array.shape)
    finite = np.isfinite(times) & np.all(np.isfinite(actual), axis=1)
    finite &= np.all(np.isfinite(desired), axis=1)
    if not finite.all():  # a diverged run: draw what is finite
        times, actual, desired = times[finite], actual[finite], desired[finite]
        if times.size == 0:
            raise InvalidValueError("result", "has no finite rows")
    if np.any(np.diff(times) < 0):
        raise InvalidValueError("result.t", "must be non-decreasing")
    return times, actual, desired


def _frame_rows(times: FloatArray, fps: float) -> np.ndarray:
    """Indices of the rows nearest to ``t0 + k / fps``, without repeats, last row included."""
    if len(times) == 1:
        return np.zeros(1, dtype=int)
    count = math.floor((times[-1] - times[0]) * fps + 1e-9) + 1
    wanted = times[0] + np.arange(count) / fps
    right = np.clip(np.searchsorted(times, wanted), 1, len(times) - 1)
    left = right - 1
    nearest = np.where(wanted - times[left] <= times[right] - wanted, left, right)
    return np.unique(np.r_[nearest, len(times) - 1])


def _tip_frame_id(robot: Robot, name: str | None) -> int:
    model = robot.model
    if name is not None:
        robot.frame_placement(name)  # raises UnknownLinkError with the options
        return int(model.getFrameId(name))
    if model.existFrame("tip"):
        return int(model.getFrameId("tip"))
    return len(model.frames) - 1


def _payload_spec(
    payload: PayloadSpec | None, result: SimulationResult, robot: Robot
) -> tuple[Payload, float] | None:
    if payload is None:
        return None
    if isinstance(payload, PayloadEvent):
        body, when = payload.payload, payload.time
    elif isinstance(payload, Payload):
        body = payload
        when = float(result.event_times[0]) if result.event_times else -math.inf
    elif isinstance(payload, tuple) and len(payload) == 2 and isinstance(payload[0], Payload):
        body, when = payload[0], float(payload[1])
    else:
        raise InvalidValueError(
            "payload", f"must be a PayloadEvent, (Payload, time) or Payload, got {payload!r}"
        )
    robot.frame_placement(body.link)  # raises UnknownLinkError
    return body, when


class _Arm:
    """One copy of the arm's visuals in the viewer, under ``vis[root]`` (private).

    The arm itself is drawn by Pinocchio's ``MeshcatVisualizer`` from the mesh files (their
    own colours and textures). A ghost (``rgba`` given) is drawn from coal's meshes,
    simplified, with one translucent material: meshcat ignores the material of Collada files.
    """

    def __init__(self, robot: Robot, vis: Any, root: str, rgba: Sequence[float] | None = None):
        from pinocchio.visualize import MeshcatVisualizer

        self.model = robot.model
        self.data = self.model.createData()
        self.geometry = visual_model(robot)
        self.geometry_data = self.geometry.createData()
        self.vis = vis
        viz = MeshcatVisualizer(self.model, None, self.geometry)
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                viz.initViewer(viewer=vis)
                if rgba is None:
                    viz.loadViewerModel(rootNodeName=root)
                    self.nodes = [
                        viz.getViewerNodeName(obj, pin.GeometryType.VISUAL)
                        for obj in self.geometry.geometryObjects
                    ]
                    self.indices = list(range(len(self.nodes)))
                    self.scales = [
                        np.asarray(o.meshScale, dtype=float).reshape(3)
                        for o in self.geometry.geometryObjects
                    ]
                else:
                    self._load_ghost(viz, root, rgba)
        except (OSError, ValueError, RuntimeError) as error:  # unreadable mesh files
            raise ViewerError(f"cannot load the arm's visuals ({error})") from None

    def _load_ghost(self, viz: Any, root: str, rgba: Sequence[float]) -> None:
        import coal
        import meshcat.geometry as mg
        from pinocchio.visualize.meshcat_visualizer import loadMesh

        red, green, blue, alpha = (float(c) for c in rgba)
        material = mg.MeshPhongMaterial(
            color=(int(red * 255) << 16) + (int(green * 255) << 8) + int(blue * 255),
            opacity=alpha,
            transparent=True,
            depthWrite=False,
        )
        self.nodes, self.scales, self.indices = [], [], []
        for index, obj in enumerate(self.geometry.geometryObjects):
            node = f"{root}/visuals/{obj.name}"
            geometry = obj.geometry
            scale = np.asarray(obj.meshScale, dtype=float).reshape(3)
            if isinstance(geometry, (coal.BVHModelBase, coal.ConvexBase)):
                shape = loadMesh(geometry)
                if isinstance(shape, mg.TriangularMeshGeometry):
                    vertices, faces = _simplify(
                        np.asarray(shape.vertices, dtype=float), np.asarray(shape.faces)
                    )
                    shape = mg.TriangularMeshGeometry(vertices.astype(np.float32), faces)
                scale = np.ones(3)  # coal's vertices are already scaled
            else:
                shape = viz.loadPrimitive(obj)
            if shape is None:  # Pinocchio has warned
                continue
            if isinstance(shape, mg.Object):
                self.vis[node].set_object(shape)
            else:
                self.vis[node].set_object(shape, material)
            self.nodes.append(node)
            self.scales.append(scale)
            self.indices.append(index)

    def placements(self, q: FloatArray) -> list[pin.SE3]:
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateGeometryPlacements(self.model, self.data, self.geometry, self.geometry_data)
        return [pin.SE3(self.geometry_data.oMg[i]) for i in self.indices]

    def set_static(self, q: FloatArray) -> None:
        for node, scale, placement in zip(self.nodes, self.scales, self.placements(q), strict=True):
            self.vis[node].set_transform(placement.homogeneous @ np.diag([*scale, 1.0]))

    def add_tracks(
        self, animation: Any, keys: list[float], configurations: Sequence[FloatArray], fps: float
    ) -> None:
        from meshcat.animation import AnimationClip, AnimationTrack

        count = len(self.nodes)
        positions: list[list[list[float]]] = [[] for _ in range(count)]
        rotations: list[list[list[float]]] = [[] for _ in range(count)]
        for q in configurations:
            for i, placement in enumerate(self.placements(q)):
                positions[i].append(placement.translation.tolist())
                # three.js order (x, y, z, w), as Pinocchio's coeffs()
                rotations[i].append(pin.Quaternion(placement.rotation).coeffs().tolist())
        for i, node in enumerate(self.nodes):
            clip = AnimationClip(fps=fps)
            clip.tracks["position"] = AnimationTrack(
                "position", "vector3", list(keys), positions[i]
            )
            clip.tracks["quaternion"] = AnimationTrack(
                "quaternion", "quaternion", list(keys), rotations[i]
            )
            animation.clips[self.vis[node].path] = clip

    def extent_points(self, configurations: Sequence[FloatArray]) -> FloatArray:
        """Corners of every visual's bounding box over the configurations (world frame)."""
        corners = []
        for i in self.indices:
            geometry = self.geometry.geometryObjects[i].geometry
            geometry.computeLocalAABB()
            box = geometry.aabb_local
            low, high = np.asarray(box.min_), np.asarray(box.max_)
            if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
                low = high = np.zeros(3)
            corners.append(np.array(list(itertools.product(*zip(low, high, strict=True)))))
        points = [np.zeros((1, 3))]
        for q in configurations:
            for box, placement in zip(corners, self.placements(q), strict=True):
                points.append(box @ placement.rotation.T + placement.translation)
        return np.concatenate(points)


def _simplify(
    vertices: FloatArray, faces: np.ndarray, cells: int = _GHOST_GRID
) -> tuple[FloatArray, np.ndarray]:
    """Simplify a triangle mesh by vertex clustering: merge the vertices in each grid cell.

    The grid has ``cells`` cells along the mesh's longest side; small meshes are kept.
    """
    if len(faces) <= _GHOST_MAX_FACES or len(vertices) == 0:
        return vertices, faces
    low = vertices.min(axis=0)
    size = float(np.max(vertices.max(axis=0) - low))
    if size <= 0.0:
        return vertices, faces
    keys = np.floor((vertices - low) * (cells / size)).astype(np.int64)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    merged = (
        np.column_stack(
            [np.bincount(inverse, weights=vertices[:, k], minlength=counts.size) for k in range(3)]
        )
        / counts[:, None]
    )
    triangles = inverse[np.asarray(faces, dtype=np.int64)]
    a, b, c = triangles.T
    triangles = triangles[(a != b) & (b != c) & (a != c)]
    _, first = np.unique(np.sort(triangles, axis=1), axis=0, return_index=True)
    return merged, triangles[np.sort(first)]


def _add_payload(
    vis: Any,
    node: str,
    robot: Robot,
    attached: tuple[Payload, float],
    animation: Any,
    times: FloatArray,
    keys: list[float],
    configurations: Sequence[FloatArray],
    fps: float,
) -> None:
    import meshcat.geometry as mg
    from meshcat.animation import AnimationClip, AnimationTrack

    body, when = attached
    low, high = PAYLOAD_RADIUS_RANGE
    radius = float(
        np.clip((3.0 * body.mass / (4.0 * math.pi * PAYLOAD_DENSITY)) ** (1 / 3), low, high)
    )
    joint, placement = robot.frame_placement(body.link)
    model = robot.model
    data = model.createData()
    centres = []
    for q in configurations:
        pin.forwardKinematics(model, data, q)
        centres.append((data.oMi[joint] * placement).act(np.asarray(body.com)).tolist())
    target = vis[node]
    target.set_object(mg.Sphere(radius), mg.MeshPhongMaterial(color=PAYLOAD_COLOR))
    start = np.eye(4)
    start[:3, 3] = centres[0]
    target.set_transform(start)
    visible_from = (when - times[0]) * fps  # in frames
    target.set_property("visible", bool(visible_from <= 0.0))
    clip = AnimationClip(fps=fps)
    clip.tracks["position"] = AnimationTrack("position", "vector3", list(keys), centres)
    # Discrete track: the value of the last key at or before the time; switch exactly at `when`.
    frames = sorted({*keys, visible_from}) if 0.0 < visible_from <= keys[-1] else list(keys)
    flags = [bool(k >= visible_from) for k in frames]
    clip.tracks["visible"] = AnimationTrack("visible", "boolean", frames, flags)
    animation.clips[target.path] = clip


def _add_path(
    vis: Any,
    node: str,
    robot: Robot,
    frame: int,
    angles: FloatArray,
    color: int,
    opacity: float,
) -> None:
    import meshcat.geometry as mg

    model = robot.model
    data = model.createData()
    points = np.empty((3, len(angles)))
    for i, row in enumerate(angles):
        q = robot.configuration(row)
        pin.forwardKinematics(model, data, q)
        points[:, i] = pin.updateFramePlacement(model, data, frame).translation
    material = mg.LineBasicMaterial(color=color, linewidth=2.0, opacity=opacity)
    vis[node].set_object(mg.Line(mg.PointsGeometry(points.astype(np.float32)), material))


def _point_camera(vis: Any, points: FloatArray) -> None:
    """Place meshcat's default camera so that it sees all ``points`` (world frame).

    meshcat 0.3.2's camera always looks at the world origin (the arm's base), so only its
    position can be chosen: along ``_CAMERA_DIRECTION``, far enough for every point to be
    in the view of a 4:3 window.
    """
    u = _CAMERA_DIRECTION / np.linalg.norm(_CAMERA_DIRECTION)
    forward = -u
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    tan_v = 0.9 * math.tan(math.radians(_CAMERA_FOV_DEG) / 2.0)
    tan_h = tan_v * _CAMERA_ASPECT
    along = points @ u
    needed = along + np.maximum(np.abs(points @ right) / tan_h, np.abs(points @ up) / tan_v)
    distance = float(np.clip(max(float(np.max(needed)), float(np.max(along)) + 0.3, 0.5), 0.5, 80))
    offset = distance * u
    # The camera's position is in meshcat's y-up frame: (x, z, -y) of the world.
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [float(offset[0]), float(offset[2]), float(-offset[1])]
    )

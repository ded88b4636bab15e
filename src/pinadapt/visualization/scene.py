"""What is drawn around the arm, and when: the frames, the payload, the tip's paths, the camera.

* The run's logged rows are checked and downsampled to the animation's frames.
* The payload is a sphere sized by its mass at its link frame, visible from its attachment
  time (a discrete ``visible`` track of the animation).
* The tip's paths (actual, and desired) are lines through the tip frame's positions.
* meshcat's default camera is placed to see the whole motion.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..exceptions import DimensionError, InvalidValueError
from ..model.payload import Payload, PayloadEvent
from ..model.robot import Robot

if TYPE_CHECKING:
    from ..simulation.loop import SimulationResult

#: A payload for :func:`~pinadapt.visualization.animate`: an event, a ``(payload, attach time
#: [s])`` pair, or a bare payload (attached at ``result.event_times[0]``, or from the start
#: without events).
PayloadSpec = PayloadEvent | tuple[Payload, float] | Payload

#: Colours (0xRRGGBB) of the actual and desired tip paths and of the payload.
PATH_COLOR = 0xD62728
DESIRED_PATH_COLOR = 0x2CA02C
PAYLOAD_COLOR = 0xF2B01E
#: Density [kg/m³] that sizes the payload sphere from its mass, and the radius bounds [m].
PAYLOAD_DENSITY = 300.0
PAYLOAD_RADIUS_RANGE = (0.02, 0.3)

MAX_PATH_POINTS = 4000
_CAMERA_FOV_DEG = 75.0  # meshcat's default camera (vertical field of view)
_CAMERA_ASPECT = 4.0 / 3.0  # the narrowest window framed for
_CAMERA_DIRECTION = np.array([0.45, -1.0, 0.45])  # camera seen from the base, world frame


def check_result(robot: Robot, result: SimulationResult) -> tuple[FloatArray, ...]:
    """``result``'s times, actual and desired angles, its finite rows only, checked."""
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


def frame_rows(times: FloatArray, fps: float) -> np.ndarray:
    """Indices of the rows nearest to ``t0 + k / fps``, without repeats, last row included."""
    if len(times) == 1:
        return np.zeros(1, dtype=int)
    count = math.floor((times[-1] - times[0]) * fps + 1e-9) + 1
    wanted = times[0] + np.arange(count) / fps
    right = np.clip(np.searchsorted(times, wanted), 1, len(times) - 1)
    left = right - 1
    nearest = np.where(wanted - times[left] <= times[right] - wanted, left, right)
    return np.unique(np.r_[nearest, len(times) - 1])


def tip_frame_id(robot: Robot, name: str | None) -> int:
    """The frame whose path is drawn: ``name``, else ``tip``, else the last frame."""
    model = robot.model
    if name is not None:
        robot.frame_placement(name)  # raises UnknownLinkError with the options
        return int(model.getFrameId(name))
    if model.existFrame("tip"):
        return int(model.getFrameId("tip"))
    return len(model.frames) - 1


def payload_spec(
    payload: PayloadSpec | None, result: SimulationResult, robot: Robot
) -> tuple[Payload, float] | None:
    """The payload to draw and when it attaches [s], from any form ``animate`` accepts."""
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


def add_payload(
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
    """A sphere for the payload, moving with its link and shown from its attach time on."""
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


def add_path(
    vis: Any,
    node: str,
    robot: Robot,
    frame: int,
    angles: FloatArray,
    color: int,
    opacity: float,
) -> None:
    """The path of ``frame`` along ``angles`` as a line of ``color``."""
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


def point_camera(vis: Any, points: FloatArray) -> None:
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

r"""Reading MJCF (MuJoCo XML) arms with Pinocchio's ``buildModelFromMJCF``, checked and corrected.

Pinocchio 4.1 reads an MJCF's bodies, joints, inertials, joint armature, damping and friction
loss (``model.armature``, ``model.damping``, ``model.friction``); this module makes sure the
file is safe XML with a ``<mujoco>`` root, that Pinocchio saw the whole arm, and that what it
built is the arm MuJoCo builds from the same file:

- the ``<worldbody>`` must hold exactly one body (Pinocchio reads only the first), and there
  must be no ``<include>`` or ``<frame>`` (Pinocchio skips them);
- free, ball and several joints in one body are refused with the joint named
  (:class:`~pinadapt.exceptions.FloatingBaseError`,
  :class:`~pinadapt.exceptions.UnsupportedJointError`);
- a fixed root body (one without a joint) keeps its pose: Pinocchio 4.1 places it at the world
  origin whatever its ``pos`` and orientation, so everything fixed to the world is moved by
  the pose the file gives (:func:`root_body_pose`, MuJoCo's conventions: ``quat``,
  ``axisangle``, ``euler`` with ``<compiler eulerseq>``, ``xyaxes``, ``zaxis``, and
  ``<compiler angle>``, degrees by default).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from lxml import etree

from .._validation import FloatArray
from ..exceptions import FloatingBaseError, MJCFError, UnsupportedJointError
from .joints import body_name
from .urdf import read_xml_text

_PARSER = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False)
#: Pinocchio joints MJCF writes as free or ball joints, by the name MJCF users know them by.
_FLOATING = {"JointModelFreeFlyer": "a free joint", "JointModelSpherical": "a ball joint"}
_ARM_JOINTS = "hinge and slide joints, one per body"
#: Elements Pinocchio 4.1 skips without a word, and what to do instead.
_UNREAD = {
    "include": "load one file that holds the whole model (MuJoCo writes one: "
    "mujoco.MjSpec.from_file(path).to_xml())",
    "frame": "move their pose into the bodies inside",
}


def read_mjcf_text(path: str | Path) -> str:
    """Read an MJCF file and check that it is safe, well-formed XML with a ``<mujoco>`` root.

    Raises:
        MJCFError: The file is missing, too large, empty, not XML or not an MJCF.
    """
    return read_xml_text(path, root="mujoco", kind="MJCF")


def build_mjcf_model(path: Path, text: str) -> pin.Model:
    """Pinocchio's model of the MJCF ``path`` (whose checked content is ``text``), corrected.

    Raises:
        MJCFError: No single root body, or Pinocchio cannot read the file.
        FloatingBaseError: A free or ball joint (named).
        UnsupportedJointError: Several joints in one body, or another joint Pinocchio built.
    """
    root = etree.fromstring(text.encode("utf-8"), parser=_PARSER)
    for tag, advice in _UNREAD.items():
        if next(iter(root.iter(tag)), None) is not None:
            raise MJCFError(path, f"it has <{tag}> elements, which Pinocchio skips; {advice}")
    body = _root_body(root, path)
    try:
        _check_readable(root, body, path)
        model = pin.buildModelFromMJCF(str(path))
        check_mjcf_joints(model, path, root)
        if not _has_joint(body):
            _place_root(model, str(body.get("name", "")), root_body_pose(root, body))
    except (RuntimeError, ValueError) as error:
        message = str(error).strip().splitlines()[-1]
        raise MJCFError(path, f"Pinocchio cannot build a model ({message})") from None
    except MJCFError as error:
        if error.path is None:  # a number of an element, reported without the file
            raise MJCFError(path, error.reason) from None
        raise
    return model


def check_mjcf_joints(model: pin.Model, path: Path | None, root: Any = None) -> None:
    """Refuse free, ball and composite joints, naming them as the MJCF does.

    Raises:
        FloatingBaseError: A free or ball joint.
        UnsupportedJointError: Several joints in one body, or another kind Pinocchio built.
    """
    for j in range(1, model.njoints):
        shortname = model.joints[j].shortname()
        name = str(model.names[j])
        if shortname in _FLOATING:
            raise FloatingBaseError(
                path,
                f"joint '{name}' is {_FLOATING[shortname]}; pinadapt supports fixed-base arms "
                f"only ({_ARM_JOINTS})",
                kind="MJCF",
            )
        if shortname == "JointModelComposite":
            body = body_name(model, j)
            names = _joint_names_of(root, body) or [name]
            raise UnsupportedJointError(
                path,
                f"body '{body}' has {len(names)} joints ({', '.join(names)}); pinadapt supports "
                f"{_ARM_JOINTS}",
                kind="MJCF",
            )
        if not shortname.startswith(("JointModelR", "JointModelP")):
            raise UnsupportedJointError(
                path, f"joint '{name}' has type {shortname}; supported: {_ARM_JOINTS}", kind="MJCF"
            )


def _root_body(root: Any, path: Path) -> Any:
    bodies = [b for w in root.iter("worldbody") for b in w.findall("body")]
    if len(bodies) != 1:
        names = ", ".join(b.get("name", "(unnamed)") for b in bodies) or "none"
        raise MJCFError(
            path,
            f"its <worldbody> holds {len(bodies)} bodies ({names}); pinadapt reads one arm: "
            "one body in <worldbody> (Pinocchio reads only the first)",
        )
    return bodies[0]


def _check_readable(root: Any, body: Any, path: Path) -> None:
    """Refuse orientations Pinocchio 4.1 misreads without a word (MuJoCo reads them otherwise).

    ``axisangle`` with an axis that is not a unit vector (taken unnormalised) and ``euler``
    angles under an ``eulerseq`` other than ``xyz`` (read as ``xyz``); ``<frame>`` elements,
    whose bodies Pinocchio drops, are refused before. The root body's own pose is read here,
    not by Pinocchio.
    """
    sequence = _compiler(root)["eulerseq"]
    for element in root.iter("body", "inertial", "site"):
        if element is body:
            continue
        where = f"<{element.tag} name='{element.get('name', '')}'>"
        if element.get("axisangle") is not None:
            length = float(np.linalg.norm(_numbers(element, "axisangle", 4)[:3]))
            if abs(length - 1.0) > 1e-9:
                raise MJCFError(
                    path,
                    f"{where} has axisangle with an axis of length {length:.6g}, which "
                    "Pinocchio reads unnormalised; give a unit axis or a quat",
                )
        if element.get("euler") is not None and sequence != "xyz":
            raise MJCFError(
                path,
                f"{where} has euler angles under <compiler eulerseq='{sequence}'>, which "
                "Pinocchio reads as 'xyz'; write the orientation as a quat",
            )


def _has_joint(body: Any) -> bool:
    return body.find("joint") is not None or body.find("freejoint") is not None


def _joint_names_of(root: Any, body: str) -> list[str]:
    if root is None:
        return []
    for element in root.iter("body"):
        if element.get("name") == body:
            return [str(j.get("name", "(unnamed)")) for j in element.findall("joint")]
    return []


def _place_root(model: pin.Model, name: str, pose: pin.SE3) -> None:
    """Move everything fixed to the world by the root body's pose where Pinocchio lost it."""
    frames = [f for f in model.frames if f.name == name and f.type == pin.FrameType.BODY]
    if not frames or int(frames[0].parentJoint) != 0:
        return
    correction = pose * frames[0].placement.inverse()
    if correction.isIdentity(1e-12):
        return  # a Pinocchio that keeps the pose
    for j in range(1, model.njoints):
        if int(model.parents[j]) == 0:
            model.jointPlacements[j] = correction * model.jointPlacements[j]
    for i, frame in enumerate(model.frames):
        if i > 0 and int(frame.parentJoint) == 0:
            frame.placement = correction * frame.placement
            model.frames[i] = frame


def root_body_pose(root: Any, body: Any) -> pin.SE3:
    """The pose of ``body`` (a child of ``<worldbody>``) in the world, as MuJoCo reads it."""
    compiler = _compiler(root)
    position = _numbers(body, "pos", 3, "0 0 0")
    return pin.SE3(_orientation(body, compiler), position)


def _compiler(root: Any) -> dict[str, str]:
    settings = {"angle": "degree", "eulerseq": "xyz"}
    for element in root.iter("compiler"):
        for key in settings:
            if element.get(key) is not None:
                settings[key] = str(element.get(key))
    return settings


def _numbers(element: Any, name: str, size: int, default: str | None = None) -> FloatArray:
    text = element.get(name, default)
    try:
        values = np.array([float(v) for v in str(text).split()], dtype=float)
    except ValueError:
        values = np.zeros(0)
    if values.shape != (size,) or not np.all(np.isfinite(values)):
        raise MJCFError(
            None, f"body '{element.get('name')}': {name}='{text}' is not {size} numbers"
        )
    return values


def _orientation(body: Any, compiler: dict[str, str]) -> FloatArray:
    """The rotation of an element's ``quat``, ``axisangle``, ``euler``, ``xyaxes`` or ``zaxis``."""
    scale = np.pi / 180.0 if compiler["angle"] == "degree" else 1.0
    if body.get("axisangle") is not None:
        values = _numbers(body, "axisangle", 4)
        return _axis_rotation(values[:3], values[3] * scale)
    if body.get("euler") is not None:
        angles = _numbers(body, "euler", 3) * scale
        rotation = np.eye(3)
        for axis_name, angle in zip(compiler["eulerseq"], angles, strict=True):
            step = _axis_rotation(np.eye(3)["xyz".index(axis_name.lower())], angle)
            # lower case: axes that rotate with the frame; upper case: the fixed axes
            rotation = rotation @ step if axis_name.islower() else step @ rotation
        return rotation
    if body.get("xyaxes") is not None:
        values = _numbers(body, "xyaxes", 6)
        x = values[:3] / np.linalg.norm(values[:3])
        y = values[3:] - (values[3:] @ x) * x
        y = y / np.linalg.norm(y)
        return np.column_stack((x, y, np.cross(x, y)))
    if body.get("zaxis") is not None:
        z = _numbers(body, "zaxis", 3)
        z = z / np.linalg.norm(z)
        axis = np.cross([0.0, 0.0, 1.0], z)
        sine = float(np.linalg.norm(axis))
        angle = float(np.arctan2(sine, z[2]))
        if sine < 1e-15:
            return np.eye(3) if z[2] > 0 else _axis_rotation(np.array([1.0, 0.0, 0.0]), np.pi)
        return _axis_rotation(axis, angle)
    w, x, y, z = _numbers(body, "quat", 4, "1 0 0 0")
    return np.asarray(pin.Quaternion(w, x, y, z).normalized().toRotationMatrix())


def _axis_rotation(axis: FloatArray, angle: float) -> FloatArray:
    unit = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return np.asarray(pin.AngleAxis(float(angle), unit).toRotationMatrix())

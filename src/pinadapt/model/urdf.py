"""Reading, checking and editing URDF files (lxml; yourdfpy to edit), before Pinocchio sees them.

Pinocchio does all the dynamics; this module makes sure what it is handed is a safe,
well-formed URDF whose inertials are physical, and turns problems into readable
:class:`~pinadapt.exceptions.URDFError` and :class:`~pinadapt.exceptions.InertiaError` messages.
"""

from __future__ import annotations

import io
import logging
import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any

import numpy as np
from lxml import etree

from .._validation import FloatArray
from ..exceptions import InertiaError, MJCFError, PinadaptWarning, URDFError, did_you_mean

if TYPE_CHECKING:  # yourdfpy pulls in trimesh: about a second, so it is imported on use
    import yourdfpy

    from .payload import Payload

#: Largest URDF accepted [bytes]; real robot descriptions are far smaller.
MAX_URDF_BYTES = 32 * 1024 * 1024

_DTD = re.compile(rb"<!\s*(DOCTYPE|ENTITY)", re.IGNORECASE)
_PARSER = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False)


class InertiaWarning(PinadaptWarning):
    """A link's inertia is not physically realisable (not PSD or fails the triangle inequality)."""


@dataclass(frozen=True)
class LinkInertial:
    """The inertial of one URDF link, as written in the file.

    Attributes:
        link: Link name.
        mass: Mass [kg].
        com: Centre of mass in the link frame [m].
        inertia: Inertia about the centre of mass, in the inertial frame [kg·m²].
    """

    link: str
    mass: float
    com: FloatArray
    inertia: FloatArray


def read_urdf_text(path: str | Path) -> str:
    """Read a URDF file and check that it is safe, well-formed XML with a ``<robot>`` root.

    Document type declarations are refused outright: URDF never needs them, and they are the
    door to entity-expansion ("billion laughs") and external-entity attacks.

    Raises:
        URDFError: The file is missing, too large, empty, not XML or not a URDF.
    """
    return read_xml_text(path, root="robot", kind="URDF")


def check_urdf_text(raw: bytes | str, path: str | Path | None = None) -> str:
    """Check URDF content (see :func:`read_urdf_text`) and return it as text."""
    return check_xml_text(raw, path, root="robot", kind="URDF")


def read_xml_text(path: str | Path, *, root: str, kind: str) -> str:
    """Read a robot file: safe, well-formed XML whose root element is ``<root>``.

    Args:
        path: The file.
        root: The expected root element (``"robot"`` for URDF, ``"mujoco"`` for MJCF).
        kind: The format's name in messages (``"URDF"``, ``"MJCF"``).

    Raises:
        URDFError: The file is missing, too large, empty, not XML or has another root
            (an :class:`~pinadapt.exceptions.MJCFError` for ``kind="MJCF"``).
    """
    file = Path(path)
    if not file.is_file():
        reason = "is a directory, not a file" if file.exists() else "no such file"
        raise _error(kind, file, reason)
    try:
        size = file.stat().st_size
        if size > MAX_URDF_BYTES:
            raise _error(kind, file, f"file is {size} bytes, larger than {MAX_URDF_BYTES}")
        raw = file.read_bytes()
    except OSError as error:
        raise _error(kind, file, f"cannot read it ({error.strerror})") from None
    return check_xml_text(raw, file, root=root, kind=kind)


def check_xml_text(raw: bytes | str, path: str | Path | None, *, root: str, kind: str) -> str:
    """Check robot-file content (see :func:`read_xml_text`) and return it as text."""
    data = raw.encode() if isinstance(raw, str) else raw
    if not data.strip():
        raise _error(kind, path, "file is empty")
    if _DTD.search(data):
        raise _error(
            kind, path, "document type declarations (<!DOCTYPE>/<!ENTITY>) are not allowed"
        )
    try:
        element = etree.fromstring(data, parser=_PARSER)
    except etree.XMLSyntaxError as error:
        raise _error(kind, path, f"not well-formed XML ({error})") from None
    if element.tag != root:
        raise _error(kind, path, f"root element is <{element.tag}>, expected <{root}>")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise _error(kind, path, "not UTF-8 text") from None


def _error(kind: str, path: str | Path | None, reason: str) -> URDFError:
    return MJCFError(path, reason) if kind == "MJCF" else URDFError(path, reason, kind=kind)


def parse_urdf(text: str, path: str | Path | None = None) -> yourdfpy.URDF:
    """Parse checked URDF text with yourdfpy (no meshes loaded, no scene graph)."""
    yourdfpy = _yourdfpy()

    # yourdfpy logs parse problems at ERROR level before raising; we report them ourselves.
    logger = logging.getLogger("yourdfpy")
    level = logger.level
    logger.setLevel(logging.CRITICAL)
    try:
        urdf = yourdfpy.URDF.load(
            io.BytesIO(text.encode("utf-8")), build_scene_graph=False, load_meshes=False
        )
    except Exception as error:  # yourdfpy raises bare ValueError/KeyError/... on bad content
        raise URDFError(path, f"invalid URDF ({type(error).__name__}: {error})") from None
    finally:
        logger.setLevel(level)
    if not urdf.robot.links:
        raise URDFError(path, "it has no links")
    return urdf


def describe_urdf(text: str, path: str | Path | None = None) -> Any:
    """The links, joints and inertials of checked URDF text, read with lxml.

    What :func:`check_structure` and :func:`link_inertials` read, in the attributes of
    yourdfpy's ``URDF`` (``.robot.links``, ``.robot.joints``, ``origin`` as 4 x 4), without
    importing yourdfpy: its trimesh costs about two seconds of every command's start-up.

    Raises:
        URDFError: An element without its name or link, or a number that is not one.
    """
    root = etree.fromstring(text.encode("utf-8"), parser=_PARSER)
    try:
        links = [_link(element) for element in root.iterfind("link")]
        joints = [_joint(element) for element in root.iterfind("joint")]
    except (KeyError, ValueError, TypeError) as error:
        raise URDFError(path, f"invalid URDF ({type(error).__name__}: {error})") from None
    if not links:
        raise URDFError(path, "it has no links")
    return SimpleNamespace(robot=SimpleNamespace(links=links, joints=joints))


def _required(element: Any, name: str) -> str:
    value = element.get(name)
    if value is None:
        raise KeyError(f"<{element.tag}> without its '{name}' attribute")
    return str(value)


def _numbers(element: Any, name: str, default: str, size: int) -> FloatArray:
    text = default if element is None else (element.get(name) or default)
    values = np.array([float(v) for v in text.split()], dtype=float)
    if values.shape != (size,):
        raise ValueError(f"{name}='{text}' is not {size} numbers")
    return values


def _origin(element: Any) -> FloatArray:
    """The 4 x 4 transform of an ``<origin xyz rpy>`` (URDF's fixed-axis roll, pitch, yaw)."""
    xyz = _numbers(element, "xyz", "0 0 0", 3)
    roll, pitch, yaw = _numbers(element, "rpy", "0 0 0", 3)
    cr, sr, cp, sp, cy, sy = (f(a) for a in (roll, pitch, yaw) for f in (np.cos, np.sin))
    transform = np.eye(4)
    transform[:3, :3] = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    transform[:3, 3] = xyz
    return transform


def _link(element: Any) -> SimpleNamespace:
    inertial = element.find("inertial")
    if inertial is not None:
        mass = inertial.find("mass")
        tensor = inertial.find("inertia")
        matrix = None
        if tensor is not None:
            i = {k: float(tensor.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            matrix = np.array(
                [
                    [i["ixx"], i["ixy"], i["ixz"]],
                    [i["ixy"], i["iyy"], i["iyz"]],
                    [i["ixz"], i["iyz"], i["izz"]],
                ]
            )
        inertial = SimpleNamespace(
            origin=_origin(inertial.find("origin")),
            mass=None if mass is None else float(_required(mass, "value")),
            inertia=matrix,
        )
    return SimpleNamespace(name=_required(element, "name"), inertial=inertial)


def _joint(element: Any) -> SimpleNamespace:
    parent, child, axis = element.find("parent"), element.find("child"), element.find("axis")
    for role, link in (("parent", parent), ("child", child)):
        if link is None:
            raise KeyError(f"joint '{element.get('name')}' without its <{role}>")
    return SimpleNamespace(
        name=_required(element, "name"),
        type=_required(element, "type"),
        parent=_required(parent, "link"),
        child=_required(child, "link"),
        axis=None if axis is None else _numbers(axis, "xyz", "1 0 0", 3),
    )


_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


def check_structure(urdf: Any, path: str | Path | None = None) -> None:
    """Check that links and joints form one tree, with readable messages.

    Raises:
        URDFError: Duplicate names, a joint naming a missing link or of an unknown type, a link
            with two parents, or more than one root link.
    """
    links = [link.name for link in urdf.robot.links]
    known = ", ".join(links)
    duplicates = sorted({name for name in links if links.count(name) > 1})
    if duplicates:
        raise URDFError(path, f"links defined twice: {', '.join(duplicates)}")
    joint_names = [joint.name for joint in urdf.robot.joints]
    duplicates = sorted({name for name in joint_names if joint_names.count(name) > 1})
    if duplicates:
        raise URDFError(path, f"joints defined twice: {', '.join(duplicates)}")
    parents: dict[str, str] = {}
    for joint in urdf.robot.joints:
        if joint.type not in _JOINT_TYPES:
            raise URDFError(
                path,
                f"joint '{joint.name}' has type '{joint.type}'"
                f"{did_you_mean(str(joint.type), _JOINT_TYPES)}; types are: "
                + ", ".join(_JOINT_TYPES),
            )
        axis = joint.axis
        moving = joint.type in ("revolute", "continuous", "prismatic")
        if moving and axis is not None and not float(np.linalg.norm(axis)) > 1e-12:  # NaN too
            raise URDFError(
                path, f"joint '{joint.name}' has axis {[float(v) for v in axis]}: not a direction"
            )
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in links:
                raise URDFError(
                    path,
                    f"joint '{joint.name}' has {role} link '{link}'"
                    f"{did_you_mean(link, links)}; links are: {known}",
                )
        if joint.child in parents:
            raise URDFError(
                path,
                f"link '{joint.child}' has two parent joints: '{parents[joint.child]}' "
                f"and '{joint.name}'",
            )
        parents[joint.child] = joint.name
    roots = [name for name in links if name not in parents]
    if len(roots) != 1:
        raise URDFError(
            path, f"expected one root link, found {len(roots)}: {', '.join(roots) or '(none)'}"
        )


def link_inertials(urdf: Any) -> list[LinkInertial]:
    """The inertials of all links that have one, in file order."""
    result = []
    for link in urdf.robot.links:
        inertial = link.inertial
        if inertial is None:
            continue
        origin = np.eye(4) if inertial.origin is None else np.asarray(inertial.origin, float)
        inertia = np.zeros((3, 3)) if inertial.inertia is None else inertial.inertia
        mass = 0.0 if inertial.mass is None else float(inertial.mass)
        rotation = origin[:3, :3]
        result.append(
            LinkInertial(
                link=link.name,
                mass=mass,
                com=origin[:3, 3].copy(),
                inertia=rotation @ np.asarray(inertia, float) @ rotation.T,
            )
        )
    return result


def check_inertial(inertial: LinkInertial, *, tolerance: float = 1e-9) -> None:
    """Refuse non-finite or negative masses and inertias; warn on the triangle inequality.

    A negative principal moment (a tensor that is not positive semidefinite) is refused: the
    arm would have no valid mass matrix. Principal moments that break the triangle inequality
    (each at most the sum of the other two) cannot belong to a rigid body either, but such
    URDFs are common (rounded CAD exports) and still simulate, so they load with an
    :class:`InertiaWarning`.

    Raises:
        InertiaError: On a non-finite or negative mass, a non-finite inertia or centre of
            mass, or a negative principal moment.
    """
    if not np.isfinite(inertial.mass):
        raise InertiaError(inertial.link, f"mass is {inertial.mass}")
    if inertial.mass < 0.0:
        raise InertiaError(inertial.link, f"mass is negative ({inertial.mass} kg)")
    if not (np.all(np.isfinite(inertial.inertia)) and np.all(np.isfinite(inertial.com))):
        raise InertiaError(inertial.link, "inertia or centre of mass is not finite")
    inertia = 0.5 * (inertial.inertia + inertial.inertia.T)
    moments = np.linalg.eigvalsh(inertia)
    scale = max(float(np.max(np.abs(moments))), 1e-300)
    if moments[0] < -tolerance * scale:
        raise InertiaError(
            inertial.link,
            f"not positive semidefinite (principal moments {moments.tolist()} kg·m²)",
        )
    if np.any(2.0 * moments > moments.sum() + tolerance * scale):
        warnings.warn(
            f"inertia of '{inertial.link}' breaks the triangle inequality "
            f"(principal moments {moments.tolist()})",
            InertiaWarning,
            stacklevel=3,
        )


def attach_payload_link(
    text: str,
    parent: str,
    mass: float,
    com: FloatArray,
    inertia: FloatArray,
    *,
    name: str = "payload",
) -> str:
    """Return URDF text with a rigid payload attached to ``parent`` by a fixed joint.

    Args:
        text: URDF content.
        parent: The link the payload is fixed to.
        mass: Payload mass [kg].
        com: Centre of mass in the parent link's frame [m].
        inertia: Inertia about the centre of mass [kg·m²], 3 x 3.
        name: Name of the new link (the joint is ``<name>_joint``).

    Raises:
        UnknownLinkError: ``parent`` is not a link of the URDF.
    """
    from ..exceptions import UnknownLinkError

    yourdfpy = _yourdfpy()

    urdf = parse_urdf(text)
    links = [link.name for link in urdf.robot.links]
    if parent not in links:
        raise UnknownLinkError(parent, links)
    if name in links:
        raise URDFError(None, f"a link named '{name}' exists already")
    origin = np.eye(4)
    origin[:3, 3] = com
    urdf.robot.links.append(
        yourdfpy.Link(
            name=name,
            inertial=yourdfpy.Inertial(origin=np.eye(4), mass=float(mass), inertia=inertia),
        )
    )
    urdf.robot.joints.append(
        yourdfpy.Joint(name=f"{name}_joint", type="fixed", parent=parent, child=name, origin=origin)
    )
    edited = yourdfpy.URDF(robot=urdf.robot, build_scene_graph=False, load_meshes=False)
    return edited.write_xml_string().decode("utf-8")


def write_urdf_with_payload(
    source: str | Path, payload: Payload, destination: str | Path, *, name: str = "payload"
) -> Path:
    """Write a copy of the URDF ``source`` with ``payload`` fixed to its link.

    The edited file loads with :meth:`pinadapt.Robot.from_urdf` and has the dynamics of
    ``Robot.with_payload(payload)``. It is written atomically.

    Args:
        source: The URDF file.
        payload: The payload (``payload.link`` must be a link of the URDF).
        destination: The file to write.
        name: Name of the payload link.

    Raises:
        URDFError: ``source`` is unreadable or invalid.
        UnknownLinkError: ``payload.link`` is not one of its links.
        OutputError: ``destination`` cannot be written.
    """
    from .._files import atomic_open

    text = attach_payload_link(
        read_urdf_text(source), payload.link, payload.mass, payload.com, payload.inertia, name=name
    )
    with atomic_open(destination) as file:
        file.write(text)
    return Path(destination)


def _yourdfpy() -> Any:
    """Import yourdfpy, holding Ctrl-C until done: the trimesh it imports swallows it."""
    from .._interrupts import import_deferred

    return import_deferred("yourdfpy")

r"""Files of an identification: ``identified.toml`` (written, and read back as a prior) and a URDF.

``identified.toml`` holds the named base parameters (in
:meth:`BaseParameters.from_robot(robot) <pinadapt.BaseParameters.from_robot>`'s
coordinates, so that a controller of the same arm starts from them directly), each with its
standard deviation and whether the data excited it; per joint the friction (viscous, Coulomb
and its smoothing velocity), offset and armature; the standard parameters when the estimate is
physically consistent; a summary of the data; and the validations. :func:`read_identified`
reads what a controller needs from it. :func:`write_urdf` writes the robot's URDF with the
identified inertials (physically consistent estimates only).
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._files import atomic_open, read_toml
from .._validation import FloatArray
from ..exceptions import ConfigError, InvalidValueError, did_you_mean
from ..model.base_parameters import BaseParameters
from ..model.robot import Robot
from .model import FRICTION, TERMS
from .result import Identification, Validation

#: The ``format`` key of ``identified.toml``.
FORMAT = "pinadapt-identified"
#: Its version.
VERSION = 1
#: Units of the terms, for the file's comments.
_UNITS = {
    "viscous": "N·m·s/rad (N·s/m)",
    "coulomb": "N·m (N)",
    "offset": "N·m (N)",
    "armature": "kg·m² (kg)",
}
_BARE = re.compile(r"[A-Za-z0-9_-]+")


@dataclass(frozen=True)
class IdentifiedPrior:
    """What a controller needs to start from an identified model.

    Attributes:
        names: The base parameters' names (those of ``BaseParameters.from_robot(robot)``).
        base: Their values, in that order.
        joint_names: The joints.
        friction: The friction model (``none``, ``viscous``, ``coulomb``, ``both``).
        viscous: :math:`F_v` per joint (0 where none).
        coulomb: :math:`F_c` per joint (0 where none).
        smoothing: :math:`v_s` of :math:`\\tanh(\\dot q / v_s)` per joint [rad/s, m/s].
        offset: Torque offset per joint (0 where none).
        armature: Armature per joint (0 where none or absorbed into the base parameters).
        standard: The standard parameters, for a physically consistent estimate, else ``None``.
        physical: Whether the estimate is physically consistent (``None``: unknown).
        source: The file.
    """

    names: tuple[str, ...]
    base: FloatArray
    joint_names: tuple[str, ...]
    friction: str
    viscous: FloatArray
    coulomb: FloatArray
    smoothing: FloatArray
    offset: FloatArray
    armature: FloatArray
    standard: FloatArray | None
    physical: bool | None
    source: str


# --------------------------------------------------------------------------- writing
def identified_text(
    identification: Identification,
    *,
    validations: Sequence[tuple[str, Validation]] = (),
    extra: Mapping[str, Any] | None = None,
) -> str:
    """The text of ``identified.toml`` (module docstring).

    Args:
        identification: The identified model.
        validations: ``(label, validation)`` pairs, e.g. ``("fit", ...)``.
        extra: More tables to append (name to a table of plain values).
    """
    ident, model = identification, identification.model
    sigma = np.sqrt(np.maximum(np.diag(ident.covariance), 0.0))
    excited = ident.assessment.excited
    unconstrained = ident.unconstrained.physical if ident.unconstrained is not None else None
    lines = [
        "# pinadapt identified model (pinadapt identify). Read it with",
        "# pinadapt.identification.read_identified(path, robot); start a run from it with",
        "# pinadapt run ROBOT --prior identified.toml",
        f"format = {_value(FORMAT)}",
        f"version = {VERSION}",
        "",
        "[model]",
        f"robot = {_value(model.robot.name)}",
        f"joints = {_value(list(model.joint_names))}",
        f"friction = {_value(model.friction)}",
        f"offset = {_value(model.offset)}",
        f"armature = {_value(model.armature)}",
        "# v_s of the Coulomb term tanh(qdot / v_s) [rad/s, m/s], per joint",
        f"smoothing = {_value(model.smoothing.tolist())}",
        f"formulation = {_value(ident.formulation)}",
        f"cutoff_hz = {_value(ident.cutoff)}",
        "# physically consistent: every body's pseudo-inertia positive definite, friction and",
        "# armature >= 0 (absent: could not be checked)",
        *_optional("physical", ident.physical),
        *_optional("unconstrained_physical", unconstrained),
        *_optional("solver", ident.solver),
        f"condition_number = {_value(ident.condition_number)}",
        "",
        "# base parameters (BaseParameters.from_robot coordinates): value, standard deviation,",
        "# sigma as % of |value|, excited by the data",
        "[base]",
    ]
    for k, name in enumerate(model.base.names):
        lines.append(f"{_key(name)} = {_parameter(ident.theta[k], sigma[k], excited[k])}")
    lines += _term_tables(ident, sigma, excited)
    if ident.standard is not None:
        lines += ["", "# standard parameters of the physically consistent estimate", "[standard]"]
        for name, value in zip(model.robot.parameter_names, ident.standard, strict=True):
            lines.append(f"{_key(name)} = {_value(float(value))}")
    lines += _data_table(ident)
    for label, validation in validations:
        lines += ["", f"[validation.{_key(label)}]"]
        lines += [f"{_key(k)} = {_value(v)}" for k, v in validation.as_dict().items()]
    for table, content in (extra or {}).items():
        lines += ["", f"[{_key(table)}]"]
        lines += [f"{_key(k)} = {_value(v)}" for k, v in content.items()]
    return "\n".join(lines) + "\n"


def write_identified(
    path: str | Path,
    identification: Identification,
    *,
    validations: Sequence[tuple[str, Validation]] = (),
    extra: Mapping[str, Any] | None = None,
) -> Path:
    """Write ``identified.toml`` atomically (see :func:`identified_text`)."""
    text = identified_text(identification, validations=validations, extra=extra)
    with atomic_open(path) as file:
        file.write(text)
    return Path(path)


def _term_tables(ident: Identification, sigma: FloatArray, excited: Sequence[bool]) -> list[str]:
    model, lines = ident.model, []
    b = model.n_base
    for kind in TERMS:
        rows = [
            f"{_key(model.joint_names[j])} = "
            + _parameter(ident.theta[b + k], sigma[b + k], excited[b + k])
            for k, (name, j) in enumerate(model.terms)
            if name == kind
        ]
        for name in model.absorbed:
            joint, term = name.rsplit(".", 1)
            if term == kind:
                rows.append(f"{_key(joint)} = {_value({'absorbed': _absorbed_into(model, name)})}")
        if rows:
            lines += ["", f"# {kind} [{_UNITS[kind]}] per joint", f"[{kind}]", *rows]
    return lines


def _absorbed_into(model: Any, name: str) -> str:
    coefficients = model.absorbed[name]
    picked = [model.names[i] for i in np.flatnonzero(coefficients)]
    return " and ".join(picked) if picked else "(none)"


def _data_table(ident: Identification) -> list[str]:
    names = ident.model.joint_names
    lines = ["", "# the fitted data", "[data]"]
    lines += [f"{_key(k)} = {_value(v)}" for k, v in ident.data.items()]
    lines.append(f"noise = {_value(dict(zip(names, ident.noise.tolist(), strict=True)))}")
    lines.append(f"poorly_identified = {_value(list(ident.poorly_identified))}")
    return lines


def _parameter(value: float, sigma: float, excited: bool) -> str:
    relative = 100.0 * sigma / abs(value) if value != 0.0 else math.inf
    content = {
        "value": float(value),
        "sigma": float(sigma),
        "relative_sigma_percent": relative,
        "excited": bool(excited),
    }
    return _value(content)


def _optional(key: str, value: Any) -> list[str]:
    return [] if value is None else [f"{key} = {_value(value)}"]


def _key(name: str) -> str:
    return name if _BARE.fullmatch(name) else json.dumps(name, ensure_ascii=False)


def _value(value: Any) -> str:
    """A TOML value: bool, number (nan and inf too), string, list or inline table."""
    if isinstance(value, bool | np.bool_):
        return "true" if value else "false"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        number = float(value)
        if math.isnan(number):
            return "nan"
        if math.isinf(number):
            return "inf" if number > 0 else "-inf"
        return repr(number)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, Mapping):
        return "{ " + ", ".join(f"{_key(str(k))} = {_value(v)}" for k, v in value.items()) + " }"
    if isinstance(value, list | tuple | np.ndarray):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    return json.dumps(str(value), ensure_ascii=False)


# --------------------------------------------------------------------------- reading
def read_identified(path: str | Path, robot: Robot) -> IdentifiedPrior:
    """Read ``identified.toml`` as the prior of a controller of ``robot``.

    Raises:
        ConfigError: The file is unreadable, not an identified model, or was identified for
            other joints or another base (the message names the parameter, with the closest).
    """
    source = str(path)
    data = read_toml(path)
    if data.get("format") != FORMAT:
        raise ConfigError(source, f'not an identified model (no format = "{FORMAT}")')
    model = _table(data, "model", source)
    joints = tuple(model.get("joints", ()))
    if joints != tuple(robot.joint_names):
        raise ConfigError(
            source,
            f"identified for the joints {', '.join(joints)}; '{robot.name}' has "
            f"{', '.join(robot.joint_names)}",
        )
    names = tuple(BaseParameters.from_robot(robot).names)
    base = _base_values(_table(data, "base", source), names, source)
    friction = str(model.get("friction", "none"))
    if friction not in FRICTION:
        raise ConfigError(source, f"friction '{friction}'{did_you_mean(friction, FRICTION)}")
    smoothing = np.asarray(model.get("smoothing", [0.01] * robot.nv), dtype=float)
    if smoothing.shape != (robot.nv,) or not np.all(smoothing > 0):
        raise ConfigError(source, f"smoothing must be {robot.nv} positive numbers")
    terms = {kind: _joint_values(data.get(kind, {}), joints, kind, source) for kind in TERMS}
    standard = None
    if "standard" in data:
        table = _table(data, "standard", source)
        standard = np.array([_number(table, n, source, "standard") for n in robot.parameter_names])
    return IdentifiedPrior(
        names=names,
        base=base,
        joint_names=joints,
        friction=friction,
        viscous=terms["viscous"],
        coulomb=terms["coulomb"],
        smoothing=smoothing,
        offset=terms["offset"],
        armature=terms["armature"],
        standard=standard,
        physical=model.get("physical"),
        source=source,
    )


def _table(data: Mapping[str, Any], key: str, source: str) -> Mapping[str, Any]:
    table = data.get(key)
    if not isinstance(table, Mapping):
        raise ConfigError(source, f"has no [{key}] table")
    return table


def _number(table: Mapping[str, Any], name: str, source: str, where: str) -> float:
    if name not in table:
        raise ConfigError(source, f"[{where}] has no value for '{name}'{did_you_mean(name, table)}")
    entry = table[name]
    value = entry.get("value") if isinstance(entry, Mapping) else entry
    if not isinstance(value, int | float) or isinstance(value, bool) or not math.isfinite(value):
        raise ConfigError(source, f"[{where}] '{name}' must be a finite number, got {value!r}")
    return float(value)


def _base_values(table: Mapping[str, Any], names: tuple[str, ...], source: str) -> FloatArray:
    extra = [name for name in table if name not in names]
    if extra:
        raise ConfigError(
            source,
            f"base parameter '{extra[0]}'{did_you_mean(extra[0], names)} is not one of this "
            "robot's (identified for another arm or base?)",
        )
    return np.array([_number(table, name, source, "base") for name in names])


def _joint_values(
    table: Mapping[str, Any], joints: tuple[str, ...], kind: str, source: str
) -> FloatArray:
    out = np.zeros(len(joints))
    for name, entry in table.items():
        if name not in joints:
            raise ConfigError(source, f"[{kind}]: no joint '{name}'{did_you_mean(name, joints)}")
        if isinstance(entry, Mapping) and "absorbed" in entry:
            continue  # its effect is inside the base parameters
        out[joints.index(name)] = _number(table, name, source, kind)
    return out


# --------------------------------------------------------------------------- URDF
def urdf_text(identification: Identification) -> str:
    """The robot's URDF with the identified inertials (a physically consistent estimate).

    Each moving body's first link gets the body's identified inertial (expressed in that
    link's frame); the links merged into it (by fixed or locked joints) lose theirs, so that
    the file, loaded with the same locked joints, has exactly the identified dynamics.

    Raises:
        InvalidValueError: The estimate has no standard parameters (not ``physical=True``),
            or the robot has no URDF text.
    """
    import pinocchio as pin
    from lxml import etree

    robot, standard = identification.model.robot, identification.standard
    if standard is None:
        raise InvalidValueError("identification", "has no standard parameters (physical=True)")
    if robot.urdf is None:
        raise InvalidValueError("robot", "has no URDF text to edit")
    root = etree.fromstring(robot.urdf.encode("utf-8"))
    links = {link.get("name"): link for link in root.iter("link")}
    frames = [f for f in robot.model.frames if f.type == pin.FrameType.BODY]
    for b, name in enumerate(robot.body_names):
        inertia = pin.Inertia.FromDynamicParameters(np.asarray(standard[10 * b : 10 * b + 10]))
        for frame in frames:
            if int(frame.parentJoint) != b + 1 or frame.name not in links:
                continue
            element = links[frame.name]
            for old in element.findall("inertial"):
                element.remove(old)
            if frame.name == name:
                element.insert(0, _inertial(etree, frame.placement.actInv(inertia)))
    return str(etree.tostring(root, pretty_print=True, encoding="unicode"))


def write_urdf(path: str | Path, identification: Identification) -> Path:
    """Write :func:`urdf_text` atomically."""
    text = urdf_text(identification)
    with atomic_open(path) as file:
        file.write(text)
    return Path(path)


def _inertial(etree: Any, inertia: Any) -> Any:
    element = etree.Element("inertial")
    com = np.asarray(inertia.lever)
    etree.SubElement(element, "origin", xyz=" ".join(repr(float(c)) for c in com), rpy="0 0 0")
    etree.SubElement(element, "mass", value=repr(float(inertia.mass)))
    tensor = np.asarray(inertia.inertia)
    entries = {"ixx": (0, 0), "ixy": (0, 1), "ixz": (0, 2), "iyy": (1, 1), "iyz": (1, 2)}
    entries["izz"] = (2, 2)
    etree.SubElement(
        element, "inertia", **{k: repr(float(tensor[i, j])) for k, (i, j) in entries.items()}
    )
    return element

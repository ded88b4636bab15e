"""A scenario's flat settings as the option objects of :func:`~pinadapt.arm_experiment`.

Each setting of :mod:`pinadapt.settings` belongs to a group; the groups ``payload``,
``trajectory``, ``prior``, ``gains``, ``law`` and ``loop`` are the option objects of the same
names, ``t_final`` and ``dt`` its own keywords. Only the settings given are passed, so every
other field keeps its default (the table's).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..settings import SETTINGS

#: Settings whose option field has another name: setting → field.
FIELDS = {
    "payload_mass": "mass",
    "payload_link": "link",
    "payload_com": "com",
    "payload_time": "time",
    "law_options": "options",
    "plant": "robot",
    "mujoco_integrator": "integrator",
}


def experiment_options(settings: Mapping[str, Any]) -> dict[str, Any]:
    """The keywords of :func:`~pinadapt.arm_experiment` for checked flat ``settings``.

    Settings of the ``robot``, ``run`` and ``output`` groups are not the experiment's and are
    left out.
    """
    from ..control.adaptation.options import LawOptions
    from ..control.gains import GainOptions
    from ..simulation.options import (
        LoopOptions,
        PayloadOptions,
        PlantOptions,
        PriorOptions,
        TrajectoryOptions,
    )

    classes: dict[str, Any] = {
        "payload": PayloadOptions,
        "trajectory": TrajectoryOptions,
        "prior": PriorOptions,
        "gains": GainOptions,
        "law": LawOptions,
        "loop": LoopOptions,
        "plant": PlantOptions,
    }
    fields: dict[str, dict[str, Any]] = {group: {} for group in classes}
    out: dict[str, Any] = {}
    for name, value in settings.items():
        group = SETTINGS[name].group
        if group == "scenario":
            out[name] = value
        elif group in classes:
            fields[group][FIELDS.get(name, name)] = _value(name, value)
    for group, given in fields.items():
        if given:
            out[group] = classes[group](**given)
    return out


def _value(name: str, value: Any) -> Any:
    """A TOML value as its option field takes it."""
    if name == "friction" and isinstance(value, list):
        return tuple(value)
    if name == "payload_com":
        return tuple(value)
    return value

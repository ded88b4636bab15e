"""Adaptation laws: one law per module, all with the interface of :class:`AdaptationLaw`.

- :class:`Gradient` (``gradient``, the default): Slotine and Li 1987.
- :class:`Composite` (``composite``): tracking plus filtered prediction error, optionally
  least squares with bounded-gain forgetting; Slotine and Li 1989.
- :class:`Bregman` (``bregman``): mirror descent on the log-det divergence of each body's
  pseudo-inertia, physically consistent at every step; Wensing and Slotine 2020, Lee, Kwon
  and Park 2018.
- :class:`NoAdaptation` (``none``): a fixed estimate, the baseline.
- :class:`Leakage`, :class:`DeadZone`: robust modifications of any law.

:func:`make_law` builds a law from its name and options, as the command line does.
"""

from __future__ import annotations

import importlib
from typing import Any

from ...exceptions import InvalidValueError, UnknownNameError
from .base import AdaptationLaw, LawInput
from .bregman import Bregman
from .composite import Composite
from .gradient import Gradient
from .none import NoAdaptation
from .robust import DeadZone, Leakage

__all__ = [
    "LAWS",
    "AdaptationLaw",
    "Bregman",
    "Composite",
    "DeadZone",
    "Gradient",
    "LawInput",
    "Leakage",
    "NoAdaptation",
    "make_law",
]

#: The laws by name: ``module:class`` inside this package.
LAWS: dict[str, str] = {
    "gradient": "gradient:Gradient",
    "composite": "composite:Composite",
    "bregman": "bregman:Bregman",
    "none": "none:NoAdaptation",
}


def law_class(name: str) -> type[AdaptationLaw]:
    """The class of the law called ``name``.

    Raises:
        UnknownNameError: No such law (the message lists the laws).
    """
    if name not in LAWS:
        raise UnknownNameError("adaptation law", name, sorted(LAWS))
    module, _, cls = LAWS[name].partition(":")
    law: type[AdaptationLaw] = getattr(importlib.import_module(f".{module}", __name__), cls)
    return law


def make_law(
    name: str,
    *,
    Gamma: Any = None,
    options: dict[str, Any] | None = None,
    leakage: float = 0.0,
    dead_zone: float = 0.0,
) -> AdaptationLaw:
    """Build the law called ``name`` with ``options``, wrapped by the robust modifications.

    Args:
        name: One of :data:`LAWS`.
        Gamma: The adaptation gain (used by laws that take one, unless ``options`` sets it).
        options: The law's own options (see each law's ``options``).
        leakage: :math:`\\sigma` of :class:`Leakage` (0: none).
        dead_zone: :math:`\\delta` of :class:`DeadZone` (0: none).

    Raises:
        UnknownNameError: Unknown law.
        InvalidValueError: An option that does not apply to this law.
    """
    cls = law_class(name)
    given = dict(options or {})
    unknown = sorted(set(given) - set(cls.options) - {"Gamma"})
    if unknown or ("Gamma" in given and "Gamma" not in cls.options):
        bad = unknown or ["Gamma"]
        valid = ", ".join(o for o in cls.options) or "none"
        raise InvalidValueError(
            "law options",
            f"{', '.join(bad)} {'does' if len(bad) == 1 else 'do'} not apply to law '{name}'"
            f" (its options: {valid})",
        )
    if "Gamma" in cls.options:
        given.setdefault("Gamma", Gamma)
        if given["Gamma"] is None:
            raise InvalidValueError("Gamma", f"law '{name}' needs an adaptation gain")
    law: AdaptationLaw = cls(**given)
    if leakage:
        law = Leakage(law, leakage)
    if dead_zone:
        law = DeadZone(law, dead_zone)
    return law

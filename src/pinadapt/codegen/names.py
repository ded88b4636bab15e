"""Names from a robot's file in generated C: only ever inside comments, escaped.

Generated code uses identifiers of its own (``pinadapt_...``); a joint, link or robot name
(``x*/ system("..."); /*`` is a valid URDF joint name) appears only in a comment, with every
character outside printable ASCII, and every ``*`` and ``/`` and ``\\``, written as an escape, so
that no name can end the comment, start a new one or continue a line.
"""

from __future__ import annotations

__all__ = ["c_comment"]

_SAFE = frozenset(
    "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789 _-.:,;=+()[]{}<>#'\"|~!@$%^&"
)


def c_comment(text: str) -> str:
    """``text`` as one C block comment, ``/* ... */``, that cannot be escaped from.

    Characters outside a small printable set are written as ``\\uXXXX`` (so ``*/``, ``/*``,
    ``//``, a backslash and line breaks never reach the compiler as themselves).
    """
    out = "".join(ch if ch in _SAFE else f"\\u{ord(ch):04x}" for ch in str(text))
    return f"/* {out} */"

"""Generated C: CasADi functions and hand-written kernels compiled, cached and loaded safely.

Layer 2 of :mod:`pinadapt` (used by the compiled loop, :mod:`pinadapt.simulation.compiled`,
and by the deployable controller's compiled form and its C export, :mod:`pinadapt.control`):

- :mod:`~pinadapt.codegen.compiler`: the system C compiler and its flags;
- :mod:`~pinadapt.codegen.cache`: the private cache folder and trusted loading;
- :mod:`~pinadapt.codegen.functions`: CasADi functions as C;
- :mod:`~pinadapt.codegen.names`: names from a robot's file, only in escaped comments;
- :func:`source`: the hand-written C kept next to the modules (``c/*.c`` and ``*.h``).
"""

from __future__ import annotations

import os
from pathlib import Path

from .cache import cache_dir, file_stamp, load_library, private_folder, untrusted
from .compiler import CompileError, CompilerMissingError, compiler
from .names import c_comment

__all__ = [
    "CompileError",
    "CompilerMissingError",
    "c_comment",
    "cache_dir",
    "compiler",
    "load_library",
    "private_folder",
    "source",
    "untrusted",
]


def source(package_file: str, name: str) -> str:
    """The text of the C file ``c/<name>`` next to the module ``package_file``.

    Read once per process and again only when the file changes (:func:`.cache.file_stamp`),
    so that building a run's libraries' keys does not read the engine each time.
    """
    path = os.path.join(os.path.dirname(package_file), "c", name)
    stamp = file_stamp(path)
    known = _SOURCES.get(path)
    if known is None or known[0] != stamp:
        known = _SOURCES[path] = (stamp, Path(path).read_text(encoding="utf-8"))
    return known[1]


#: The text of each C file read, with the stamp it was read at.
_SOURCES: dict[str, tuple[tuple[int, int, int], str]] = {}

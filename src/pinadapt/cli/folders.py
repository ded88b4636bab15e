"""Where a run writes: its own folder by default, never mixed with another run's files."""

from __future__ import annotations

import contextlib
import os
import time
from pathlib import Path

DEFAULT_OUT = Path("pinadapt-runs")

#: The files a run writes in its folder (``payload.png`` only when a payload is estimated).
RUN_FILES = (
    "results.csv",
    "tracking.png",
    "parameters.png",
    "payload.png",
    "excitation.png",
    "summary.json",
)


def slug(name: str) -> str:
    """``name`` as a folder name: letters, digits, ``-`` and ``_`` (others become ``_``)."""
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name) or "robot"


#: The files ``compare`` writes in its folder.
COMPARE_FILES = ("comparison.csv", "comparison.json", "comparison.png")


def output_folder(out: Path | None, name: str, files: tuple[str, ...] = RUN_FILES) -> Path:
    """The folder a run writes to, checked for writing, holding no other run's files.

    With ``out`` (``--out DIR``) it is that folder, and the files of an earlier run in it
    (``files``: :data:`RUN_FILES`, or :data:`COMPARE_FILES` for ``compare``) are removed
    first. Without, each run gets a new folder ``pinadapt-runs/<name>/<YYYYmmdd-HHMMSS>``
    (``-2``, ``-3``, ... when taken), and ``pinadapt-runs/<name>/latest`` points at it.

    Raises:
        OutputError: The folder cannot be created or written.
    """
    from .._files import prepare_directory
    from ..exceptions import OutputError

    if out is not None:
        folder = prepare_directory(out)
        for file in files:
            try:
                (folder / file).unlink(missing_ok=True)
            except OSError as error:
                raise OutputError(folder / file, f"cannot remove it ({error.strerror})") from None
        return folder
    parent = prepare_directory(DEFAULT_OUT / slug(name))
    stamp = time.strftime("%Y%m%d-%H%M%S")
    for attempt in range(1, 1000):
        folder = parent / (stamp if attempt == 1 else f"{stamp}-{attempt}")
        try:
            folder.mkdir()
            break
        except FileExistsError:
            continue
        except OSError as error:
            raise OutputError(folder, error.strerror or str(error)) from None
    prepare_directory(folder)
    _point_latest(parent, folder.name)
    return folder


def _point_latest(parent: Path, name: str) -> None:
    """Make ``parent/latest`` a relative symbolic link to ``name`` (atomically; best effort)."""
    temporary = parent / f".latest-{os.getpid()}"
    try:
        temporary.unlink(missing_ok=True)
        temporary.symlink_to(name, target_is_directory=True)
        os.replace(temporary, parent / "latest")
    except OSError:  # no symbolic links here (or `latest` is a real folder): the path is printed
        with contextlib.suppress(OSError):
            temporary.unlink()


def run_folder(path: Path) -> Path:
    """``path`` itself if it holds a run, else its ``latest`` run (for ``view``)."""
    if not (path / "summary.json").exists() and (path / "latest" / "summary.json").exists():
        return path / "latest"
    return path

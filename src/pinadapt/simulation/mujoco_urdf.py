"""A URDF as MuJoCo's URDF importer can read it: resolved mesh paths, no visuals.

MuJoCo's importer knows no ``package://`` paths and reads ``.stl``, ``.obj`` and ``.msh``
meshes only. :func:`urdf_for_mujoco` resolves each collision mesh the way Pinocchio does
(``package://<package>/<path>`` under one of the robot's package folders, a relative path
under the URDF's folder), keeps it with its absolute path where MuJoCo can read it, and drops
the ``<collision>`` otherwise; ``<visual>`` elements are dropped (MuJoCo's importer discards
them by default). A ``<mujoco><compiler>`` element keeps the absolute paths
(``strippath="false"``) and every link a body (``fusestatic="false"``).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from lxml import etree

#: Mesh files MuJoCo reads.
READABLE = (".stl", ".obj", ".msh")

_PARSER = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False)


def urdf_for_mujoco(
    text: str, package_dirs: Sequence[Path], source: Path | None, *, meshes: bool = True
) -> tuple[str, list[str]]:
    """The URDF ``text`` for MuJoCo, and the mesh files left out (as the URDF names them).

    ``meshes=False`` leaves every mesh out (not listed).
    """
    root = etree.fromstring(text.encode("utf-8"), parser=_PARSER)
    for visual in list(root.iter("visual")):
        visual.getparent().remove(visual)
    folder = source.resolve().parent if source is not None else Path.cwd()
    dropped = []
    for collision in list(root.iter("collision")):
        mesh = collision.find("geometry/mesh")
        if mesh is None:
            continue
        name = str(mesh.get("filename", ""))
        path = resolve_mesh(name, package_dirs, folder) if meshes else None
        if path is None or path.suffix.lower() not in READABLE:
            if meshes:
                dropped.append(name)
            collision.getparent().remove(collision)
        else:
            mesh.set("filename", str(path))
    extension = root.find("mujoco")
    if extension is None:
        extension = etree.SubElement(root, "mujoco")
    compiler = extension.find("compiler")
    if compiler is None:
        compiler = etree.SubElement(extension, "compiler")
    compiler.set("strippath", "false")
    compiler.set("fusestatic", "false")
    return etree.tostring(root, encoding="unicode"), dropped


def resolve_mesh(name: str, package_dirs: Sequence[Path], folder: Path) -> Path | None:
    """The file a URDF mesh name denotes, or ``None`` where it resolves to no file."""
    if name.startswith("package://"):
        relative = name.removeprefix("package://")
        _, _, rest = relative.partition("/")
        for directory in package_dirs:
            # a folder holding the package, or the package's own folder
            for candidate in (Path(directory) / relative, Path(directory) / rest):
                if candidate.is_file():
                    return candidate.resolve()
        return None
    path = Path(name.removeprefix("file://"))
    path = path if path.is_absolute() else folder / path
    return path.resolve() if path.is_file() else None

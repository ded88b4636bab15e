"""The arm as drawn in meshcat: its visual geometry, and one copy of it in a scene.

:func:`visual_model` builds Pinocchio's visual ``GeometryModel`` of a :class:`Robot` (meshes
resolved against ``robot.package_dirs``, e.g. example-robot-data's share folder), cached per
URDF. ``Arm`` draws one copy of the arm under a scene node, either from the mesh files (the
arm itself) or as a translucent ghost of simplified meshes (the desired trajectory), and turns
configurations into meshcat animation tracks.
"""

from __future__ import annotations

import contextlib
import io
import itertools
import threading
from collections import OrderedDict
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..exceptions import URDFError, ViewerError
from ..model.robot import Robot

#: Colour and opacity (RGBA in [0, 1]) of the ghost arm that follows the desired trajectory.
GHOST_RGBA = (0.15, 0.7, 0.3, 0.35)

_CACHE_SIZE = 8
_GHOST_GRID = 48  # cells along a ghost mesh's longest side
_GHOST_MAX_FACES = 2000  # ghost meshes with more faces are simplified
_cache: OrderedDict[tuple[Any, ...], pin.GeometryModel] = OrderedDict()
_cache_lock = threading.Lock()


def visual_model(robot: Robot) -> pin.GeometryModel:
    """Pinocchio's visual geometry of ``robot``, from its URDF (a new copy on each call).

    Meshes (``package://`` or relative paths) are resolved against ``robot.package_dirs``
    and loaded with coal. Models are cached per URDF and model structure, so repeated calls
    are cheap.

    Raises:
        URDFError: The robot has no URDF text, or a mesh cannot be found or loaded.
    """
    if robot.urdf is None:
        raise URDFError(robot.source, "the robot has no URDF text, which visualisation needs")
    model = robot.model
    dirs = [str(p) for p in robot.package_dirs]
    key = (
        robot.urdf,
        tuple(dirs),
        tuple(model.names),
        tuple((f.name, int(f.parentJoint)) for f in model.frames),
    )
    with _cache_lock:
        cached = _cache.get(key)
        if cached is not None:
            _cache.move_to_end(key)
            return cached.copy()
    try:
        geometry = pin.buildGeomFromUrdfString(
            model, robot.urdf, pin.GeometryType.VISUAL, package_dirs=dirs
        )
    except (RuntimeError, ValueError, OSError) as error:
        raise URDFError(robot.source, f"cannot load the visual geometry ({error})") from None
    with _cache_lock:
        _cache[key] = geometry
        while len(_cache) > _CACHE_SIZE:
            _cache.popitem(last=False)
    return geometry.copy()


class Arm:
    """One copy of the arm's visuals in the viewer, under ``vis[root]`` (private).

    The arm itself is drawn by Pinocchio's ``MeshcatVisualizer`` from the mesh files (their
    own colours and textures). A ghost (``rgba`` given) is drawn from coal's meshes,
    simplified, with one translucent material: meshcat ignores the material of Collada files.
    """

    def __init__(self, robot: Robot, vis: Any, root: str, rgba: Sequence[float] | None = None):
        from pinocchio.visualize import MeshcatVisualizer

        self.model = robot.model
        self.data = self.model.createData()
        self.geometry = visual_model(robot)
        self.geometry_data = self.geometry.createData()
        self.vis = vis
        viz = MeshcatVisualizer(self.model, None, self.geometry)
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                viz.initViewer(viewer=vis)
                if rgba is None:
                    viz.loadViewerModel(rootNodeName=root)
                    self.nodes = [
                        viz.getViewerNodeName(obj, pin.GeometryType.VISUAL)
                        for obj in self.geometry.geometryObjects
                    ]
                    self.indices = list(range(len(self.nodes)))
                    self.scales = [
                        np.asarray(o.meshScale, dtype=float).reshape(3)
                        for o in self.geometry.geometryObjects
                    ]
                else:
                    self._load_ghost(viz, root, rgba)
        except (OSError, ValueError, RuntimeError) as error:  # unreadable mesh files
            raise ViewerError(f"cannot load the arm's visuals ({error})") from None

    def _load_ghost(self, viz: Any, root: str, rgba: Sequence[float]) -> None:
        import coal
        import meshcat.geometry as mg
        from pinocchio.visualize.meshcat_visualizer import loadMesh

        red, green, blue, alpha = (float(c) for c in rgba)
        material = mg.MeshPhongMaterial(
            color=(int(red * 255) << 16) + (int(green * 255) << 8) + int(blue * 255),
            opacity=alpha,
            transparent=True,
            depthWrite=False,
        )
        self.nodes, self.scales, self.indices = [], [], []
        for index, obj in enumerate(self.geometry.geometryObjects):
            node = f"{root}/visuals/{obj.name}"
            geometry = obj.geometry
            scale = np.asarray(obj.meshScale, dtype=float).reshape(3)
            if isinstance(geometry, (coal.BVHModelBase, coal.ConvexBase)):
                shape = loadMesh(geometry)
                if isinstance(shape, mg.TriangularMeshGeometry):
                    vertices, faces = _simplify(
                        np.asarray(shape.vertices, dtype=float), np.asarray(shape.faces)
                    )
                    shape = mg.TriangularMeshGeometry(vertices.astype(np.float32), faces)
                scale = np.ones(3)  # coal's vertices are already scaled
            else:
                shape = viz.loadPrimitive(obj)
            if shape is None:  # Pinocchio has warned
                continue
            if isinstance(shape, mg.Object):
                self.vis[node].set_object(shape)
            else:
                self.vis[node].set_object(shape, material)
            self.nodes.append(node)
            self.scales.append(scale)
            self.indices.append(index)

    def placements(self, q: FloatArray) -> list[pin.SE3]:
        """The world placement of each drawn visual at configuration ``q``."""
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateGeometryPlacements(self.model, self.data, self.geometry, self.geometry_data)
        return [pin.SE3(self.geometry_data.oMg[i]) for i in self.indices]

    def set_static(self, q: FloatArray) -> None:
        """Show the arm still at configuration ``q``."""
        for node, scale, placement in zip(self.nodes, self.scales, self.placements(q), strict=True):
            self.vis[node].set_transform(placement.homogeneous @ np.diag([*scale, 1.0]))

    def add_tracks(
        self, animation: Any, keys: list[float], configurations: Sequence[FloatArray], fps: float
    ) -> None:
        """Add to ``animation`` each visual's pose at ``configurations`` (frames ``keys``)."""
        from meshcat.animation import AnimationClip, AnimationTrack

        count = len(self.nodes)
        positions: list[list[list[float]]] = [[] for _ in range(count)]
        rotations: list[list[list[float]]] = [[] for _ in range(count)]
        for q in configurations:
            for i, placement in enumerate(self.placements(q)):
                positions[i].append(placement.translation.tolist())
                # three.js order (x, y, z, w), as Pinocchio's coeffs()
                rotations[i].append(pin.Quaternion(placement.rotation).coeffs().tolist())
        for i, node in enumerate(self.nodes):
            clip = AnimationClip(fps=fps)
            clip.tracks["position"] = AnimationTrack(
                "position", "vector3", list(keys), positions[i]
            )
            clip.tracks["quaternion"] = AnimationTrack(
                "quaternion", "quaternion", list(keys), rotations[i]
            )
            animation.clips[self.vis[node].path] = clip

    def extent_points(self, configurations: Sequence[FloatArray]) -> FloatArray:
        """Corners of every visual's bounding box over the configurations (world frame)."""
        corners = []
        for i in self.indices:
            geometry = self.geometry.geometryObjects[i].geometry
            geometry.computeLocalAABB()
            box = geometry.aabb_local
            low, high = np.asarray(box.min_), np.asarray(box.max_)
            if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
                low = high = np.zeros(3)
            corners.append(np.array(list(itertools.product(*zip(low, high, strict=True)))))
        points = [np.zeros((1, 3))]
        for q in configurations:
            for box, placement in zip(corners, self.placements(q), strict=True):
                points.append(box @ placement.rotation.T + placement.translation)
        return np.concatenate(points)


def _simplify(
    vertices: FloatArray, faces: np.ndarray, cells: int = _GHOST_GRID
) -> tuple[FloatArray, np.ndarray]:
    """Simplify a triangle mesh by vertex clustering: merge the vertices in each grid cell.

    The grid has ``cells`` cells along the mesh's longest side; small meshes are kept.
    """
    if len(faces) <= _GHOST_MAX_FACES or len(vertices) == 0:
        return vertices, faces
    low = vertices.min(axis=0)
    size = float(np.max(vertices.max(axis=0) - low))
    if size <= 0.0:
        return vertices, faces
    keys = np.floor((vertices - low) * (cells / size)).astype(np.int64)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    merged = (
        np.column_stack(
            [np.bincount(inverse, weights=vertices[:, k], minlength=counts.size) for k in range(3)]
        )
        / counts[:, None]
    )
    triangles = inverse[np.asarray(faces, dtype=np.int64)]
    a, b, c = triangles.T
    triangles = triangles[(a != b) & (b != c) & (a != c)]
    _, first = np.unique(np.sort(triangles, axis=1), axis=0, return_index=True)
    return merged, triangles[np.sort(first)]

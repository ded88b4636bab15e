"""Robots: a fixed-base Pinocchio model with names, standard parameters and the regressor."""

from __future__ import annotations

import contextlib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_vector
from ..exceptions import (
    DimensionError,
    UnknownLinkError,
    URDFError,
)
from .chain import end_of_chain
from .examples import EXAMPLES as EXAMPLES  # also importable from here, beside Robot.from_example
from .examples import example_robot_data_share as example_robot_data_share
from .examples import example_source
from .examples import robots_dir as robots_dir
from .joints import (
    body_name,
    check_body_inertia,
    check_joints,
    file_format,
    joint_kind,
    lock_joints,
    locked_positions,
)
from .payload import Payload
from .regressor import SlotineLiRegressor
from .urdf import check_inertial, check_structure, describe_urdf, link_inertials, read_urdf_text

#: Names of the 10 standard parameters of a body, in Pinocchio's order: mass, first moment
#: m·c [kg·m], inertia about the joint frame origin [kg·m²].
PARAMETER_SUFFIXES = ("m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")

#: Frames that are listed to users: links and operational frames (not joint frames).
_LISTED_FRAMES = (pin.FrameType.BODY, pin.FrameType.OP_FRAME)


@dataclass(frozen=True)
class StandardParameters:
    """Standard inertial parameters :math:`\\pi`, 10 per moving body.

    Attributes:
        values: The parameters, in Pinocchio's order (see ``PARAMETER_SUFFIXES``).
        names: ``"<link>.<suffix>"`` for each value.
    """

    values: FloatArray
    names: tuple[str, ...]

    def as_dict(self) -> dict[str, float]:
        """The parameters by name."""
        return dict(zip(self.names, self.values.tolist(), strict=True))


@dataclass(frozen=True)
class JointInfo:
    """One joint of the arm.

    Attributes:
        name: Joint name.
        kind: ``"revolute"``, ``"continuous"`` or ``"prismatic"``.
        lower: Lower position limit [rad or m] (``-inf`` where none).
        upper: Upper position limit [rad or m] (``inf`` where none).
        idx_q: Index in the configuration vector.
        idx_v: Index in the velocity vector.
    """

    name: str
    kind: str
    lower: float
    upper: float
    idx_q: int
    idx_v: int


class Robot:
    """A fixed-base arm: Pinocchio model, names, dynamics and the Slotine–Li regressor.

    The model is never modified; dynamics calls reuse one private Pinocchio ``Data``, so a
    ``Robot`` must not be shared between threads.

    Args:
        model: A Pinocchio model of a fixed-base arm with revolute, continuous or prismatic
            joints.
        name: A display name.
        urdf: The URDF text the model came from (kept for visualisation and editing).
        source: The URDF or MJCF file, if any.
        package_dirs: Folders that ``package://`` paths resolve against.
        mjcf: The MJCF text the model came from, if it came from one.
        locked_joints: The file's joints that were locked, with their positions (``None``:
            neutral), as :meth:`from_urdf` takes them (a MuJoCo plant of the same file locks
            them too).

    Raises:
        FloatingBaseError: The model has a floating or planar joint.
        UnsupportedJointError: A joint is neither revolute, continuous nor prismatic.
        InertiaError: A body's mass or inertia is not finite, or a mass is negative.
    """

    def __init__(
        self,
        model: pin.Model,
        *,
        name: str | None = None,
        urdf: str | None = None,
        source: Path | None = None,
        package_dirs: Sequence[Path] = (),
        mjcf: str | None = None,
        locked_joints: Mapping[str, float | None] | None = None,
    ) -> None:
        check_joints(model, source, "URDF" if mjcf is None else "MJCF")
        self._model = model
        self._data = model.createData()
        self.name = name or model.name or "robot"
        self.urdf = urdf
        self.mjcf = mjcf
        self.source = source
        self.package_dirs = tuple(Path(p) for p in package_dirs)
        self.locked_joints: Mapping[str, float | None] = dict(locked_joints or {})
        self._regressor = SlotineLiRegressor(model)
        self.body_names = tuple(body_name(model, j) for j in range(1, model.njoints))
        for body, inertia in zip(self.body_names, list(model.inertias)[1:], strict=True):
            check_body_inertia(body, inertia)

    # ----------------------------------------------------------------- construction
    @classmethod
    def from_urdf(
        cls,
        path: str | Path,
        *,
        package_dirs: Iterable[str | Path] | None = None,
        locked_joints: Iterable[str] | Mapping[str, float | None] = (),
        gravity: ArrayLike | None = None,
        name: str | None = None,
    ) -> Robot:
        """Load a fixed-base arm from a URDF file.

        The file is checked first (safe XML, a ``<robot>`` root, finite non-negative masses;
        a non-physical inertia tensor gives an :class:`~pinadapt.model.urdf.InertiaWarning`).

        Args:
            path: The URDF file.
            package_dirs: Folders that ``package://`` mesh paths resolve against (meshes matter
                only for visualisation). Default: the file's folder, its parents, and
                example-robot-data's share folder.
            locked_joints: Joints to remove, as names (locked at their neutral position) or a
                mapping from name to position [rad or m] (``None``: neutral), as
                ``pin.buildReducedModel``.
            gravity: Gravity vector in the world frame [m/s²]; default (0, 0, -9.81).
            name: Display name; default the URDF's robot name.

        Raises:
            URDFError: Missing, unsafe, malformed or unusable file.
            FloatingBaseError: The root joint is floating.
            InertiaError: Negative or non-finite masses or inertias.
            UnknownNameError: A locked joint that does not exist.
        """
        file = Path(path)
        text = read_urdf_text(file)
        description = describe_urdf(text, file)
        check_structure(description, file)
        for inertial in link_inertials(description):
            check_inertial(inertial)
        try:
            model = pin.buildModelFromXML(text)
        except (RuntimeError, ValueError) as error:
            raise URDFError(file, f"Pinocchio cannot build a model ({error})") from None
        dirs = [Path(p) for p in package_dirs] if package_dirs is not None else None
        if dirs is None:
            dirs = [file.resolve().parent, *file.resolve().parents]
            with contextlib.suppress(URDFError):
                dirs.append(example_robot_data_share())
        check_joints(model, file)
        locked = locked_positions(locked_joints)
        model = lock_joints(model, locked)
        if gravity is not None:
            model.gravity = pin.Motion(as_vector("gravity", gravity, 3), np.zeros(3))
        return cls(
            model, name=name, urdf=text, source=file, package_dirs=dirs, locked_joints=locked
        )

    @classmethod
    def from_mjcf(
        cls,
        path: str | Path,
        *,
        locked_joints: Iterable[str] | Mapping[str, float | None] = (),
        gravity: ArrayLike | None = None,
        name: str | None = None,
    ) -> Robot:
        """Load a fixed-base arm from an MJCF (MuJoCo XML) file (``pin.buildModelFromMJCF``).

        The joints' armature, damping and friction loss are read with the inertials
        (:attr:`armature`, :attr:`damping`, :attr:`friction_loss`). The file is checked
        first (see :mod:`pinadapt.model.mjcf`: safe XML, a ``<mujoco>`` root, one body in
        ``<worldbody>``), and a fixed root body keeps the pose the file gives it.

        Args:
            path: The MJCF file.
            locked_joints: Joints to remove, as names (locked at their neutral position) or a
                mapping from name to position [rad or m] (``None``: neutral).
            gravity: Gravity vector in the world frame [m/s²]; default (0, 0, -9.81) (the
                file's ``<option gravity>`` is not read).
            name: Display name; default the model's name.

        Raises:
            MJCFError: Missing, unsafe, malformed or unusable file.
            FloatingBaseError: A free or ball joint (named).
            UnsupportedJointError: Several joints in one body (named).
            InertiaError: Negative or non-finite masses or inertias.
            UnknownNameError: A locked joint that does not exist.
        """
        from .mjcf import build_mjcf_model, read_mjcf_text

        file = Path(path)
        text = read_mjcf_text(file)
        model = build_mjcf_model(file, text)
        check_joints(model, file, "MJCF")
        locked = locked_positions(locked_joints)
        model = lock_joints(model, locked)
        if gravity is not None:
            model.gravity = pin.Motion(as_vector("gravity", gravity, 3), np.zeros(3))
        return cls(
            model,
            name=name,
            mjcf=text,
            source=file,
            package_dirs=[file.resolve().parent],
            locked_joints=locked,
        )

    @classmethod
    def from_file(
        cls,
        path: str | Path,
        *,
        package_dirs: Iterable[str | Path] | None = None,
        locked_joints: Iterable[str] | Mapping[str, float | None] = (),
        gravity: ArrayLike | None = None,
        name: str | None = None,
    ) -> Robot:
        """Load a URDF (``.urdf``) or an MJCF (``.xml``, ``.mjcf``) arm by its format.

        A ``.xml`` file is read as a URDF when its root element is ``<robot>``, as an MJCF
        when it is ``<mujoco>``. ``package_dirs`` applies to URDFs only.

        Raises:
            URDFError: Not a URDF or MJCF file (an ``MJCFError`` for MJCF problems), or as
                :meth:`from_urdf` and :meth:`from_mjcf`.
        """
        file = Path(path)
        if file_format(file) == "mjcf":
            return cls.from_mjcf(file, locked_joints=locked_joints, gravity=gravity, name=name)
        return cls.from_urdf(
            file,
            package_dirs=package_dirs,
            locked_joints=locked_joints,
            gravity=gravity,
            name=name,
        )

    @classmethod
    def from_example(
        cls,
        name: str,
        *,
        gravity: ArrayLike | None = None,
        package_dirs: Iterable[str | Path] = (),
        locked_joints: Iterable[str] | Mapping[str, float | None] = (),
    ) -> Robot:
        """Load an arm by name: ``planar_2r`` (ours) or an arm of example-robot-data.

        Known names: see :data:`~pinadapt.model.examples.EXAMPLES` (``panda`` has its fingers
        locked, ``z1`` and ``so101`` their grippers).

        Args:
            name: The example's name.
            gravity: Gravity vector in the world frame [m/s²]; default (0, 0, -9.81).
            package_dirs: Extra folders for ``package://`` paths, tried before the example's.
            locked_joints: Joints to lock on top of the example's own, as names (at their
                neutral position) or a mapping from name to position [rad or m] (``None``:
                neutral).

        Raises:
            UnknownRobotError: The name is not known; the message lists the known ones.
        """
        path, dirs, own_locked = example_source(name)
        extra = dict(locked_joints) if isinstance(locked_joints, Mapping) else None
        locked: dict[str, float | None] = dict.fromkeys(own_locked)
        locked.update(extra if extra is not None else dict.fromkeys(locked_joints))
        return cls.from_urdf(
            path,
            package_dirs=[*(Path(d) for d in package_dirs), *dirs],
            locked_joints=locked,
            gravity=gravity,
            name=name,
        )

    # ----------------------------------------------------------------- description
    @property
    def model(self) -> pin.Model:
        """The Pinocchio model (treat it as read-only)."""
        return self._model

    @property
    def nq(self) -> int:
        """Size of the configuration vector."""
        return int(self._model.nq)

    @property
    def nv(self) -> int:
        """Number of degrees of freedom (size of velocities and torques)."""
        return int(self._model.nv)

    @property
    def n_bodies(self) -> int:
        """Number of moving bodies (one per joint)."""
        return int(self._model.njoints - 1)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the joints, in model order."""
        return tuple(self._model.names[1:])

    @property
    def joints(self) -> tuple[JointInfo, ...]:
        """Type and limits of each joint."""
        model = self._model
        result = []
        for j in range(1, model.njoints):
            joint = model.joints[j]
            kind = joint_kind(joint.shortname())
            lower, upper = -np.inf, np.inf
            if kind != "continuous":
                lower = float(model.lowerPositionLimit[joint.idx_q])
                upper = float(model.upperPositionLimit[joint.idx_q])
                if lower >= upper or abs(lower) > 1e10 or abs(upper) > 1e10:
                    lower, upper = -np.inf, np.inf
            result.append(JointInfo(model.names[j], kind, lower, upper, joint.idx_q, joint.idx_v))
        return tuple(result)

    @property
    def link_names(self) -> tuple[str, ...]:
        """Names of all links (Pinocchio body frames), base first."""
        return tuple(f.name for f in self._model.frames if f.type == pin.FrameType.BODY)

    @property
    def frame_names(self) -> tuple[str, ...]:
        """Names of all links and operational frames (no joint frames), base first."""
        return tuple(f.name for f in self._listed_frames())

    @property
    def payload_frames(self) -> tuple[str, ...]:
        """Links and frames a payload can be fixed to: those that move (not fixed to the base)."""
        return tuple(f.name for f in self._listed_frames() if int(f.parentJoint) != 0)

    @property
    def end_link(self) -> str:
        """The link at the end of the serial chain from the base: where a tool holds a payload.

        The joints are followed from the base while each has exactly one child joint; from
        the link of the last one, fixed joints are followed while exactly one joint hangs
        from the link and that joint is fixed (not moving, not locked). On the Panda, fingers
        locked or not, this is ``panda_hand`` (the fingers branch off it); on the UR5
        ``wrist_3_link`` (``ee_link`` and ``tool0`` branch off it); on the 2R arm ``tip``.
        """
        return end_of_chain(self._model, self.urdf)

    def _listed_frames(self) -> list[pin.Frame]:
        return [f for f in self._model.frames if f.type in _LISTED_FRAMES and f.name]

    @property
    def gravity(self) -> FloatArray:
        """Gravity in the world frame [m/s²]."""
        return np.array(self._model.gravity.linear)

    @property
    def armature(self) -> FloatArray:
        """Rotor inertia reflected at each joint [kg·m², kg] (``model.armature``).

        It adds to the diagonal of :math:`M(q)`: ``pin.crba``, ``pin.rnea``, ``pin.aba`` and
        the kinetic energy include it; the regressor :meth:`regressor` does not. Read from an
        MJCF's ``armature``; zero from a URDF.
        """
        return np.array(self._model.armature, dtype=float)

    @property
    def damping(self) -> FloatArray:
        """Viscous joint damping :math:`D` [N·m·s/rad, N·s/m] (``model.damping``).

        The torque :math:`-D \\dot q` MuJoCo applies at each joint; Pinocchio's algorithms do
        not apply it (a :class:`~pinadapt.PinocchioPlant` does). Read from an MJCF's
        ``damping`` or a URDF's ``<dynamics damping>``.
        """
        return np.array(self._model.damping, dtype=float)

    @property
    def friction_loss(self) -> FloatArray:
        """Dry joint friction [N·m, N] (``model.friction``): an MJCF's ``frictionloss``.

        A URDF's ``<dynamics friction>``. MuJoCo applies it as a friction constraint; no
        Pinocchio algorithm applies it.
        """
        return np.array(self._model.friction, dtype=float)

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Names of the standard parameters, ``"<link>.<suffix>"``."""
        return tuple(f"{b}.{s}" for b in self.body_names for s in PARAMETER_SUFFIXES)

    def standard_parameters(self) -> StandardParameters:
        """The standard parameters :math:`\\pi` of the model (10 per body, Pinocchio's order)."""
        values = np.concatenate(
            [np.asarray(i.toDynamicParameters()) for i in list(self._model.inertias)[1:]]
        )
        return StandardParameters(values=values, names=self.parameter_names)

    def total_mass(self) -> float:
        """Sum of the moving bodies' masses [kg]."""
        return float(sum(i.mass for i in list(self._model.inertias)[1:]))

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, nq={self.nq}, nv={self.nv})"

    # ----------------------------------------------------------------- configurations
    def neutral(self) -> FloatArray:
        """The neutral configuration (zero angles)."""
        return np.array(pin.neutral(self._model))

    def configuration(self, angles: ArrayLike) -> FloatArray:
        """The configuration (size ``nq``) of joint coordinates (size ``nv``) [rad, m].

        For revolute and prismatic joints it is the identity; a continuous joint's angle
        becomes its (cos, sin) pair.
        """
        return np.array(pin.integrate(self._model, pin.neutral(self._model), angles))

    def angles(self, q: ArrayLike) -> FloatArray:
        """Joint coordinates (size ``nv``) of a configuration: the inverse of ``configuration``."""
        return np.array(pin.difference(self._model, pin.neutral(self._model), q))

    def integrate(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """Configuration reached from ``q`` by the displacement ``dq`` (size ``nv``)."""
        return pin.integrate(self._model, q, dq)

    def difference(self, q0: FloatArray, q1: FloatArray) -> FloatArray:
        """The displacement from ``q0`` to ``q1`` (size ``nv``), e.g. ``q1 - q0`` for angles."""
        return pin.difference(self._model, q0, q1)

    def check_configuration(self, name: str, q: ArrayLike) -> FloatArray:
        """``q`` as a finite configuration vector of size ``nq``."""
        return as_vector(name, q, self.nq)

    def check_velocity(self, name: str, v: ArrayLike) -> FloatArray:
        """``v`` as a finite vector of size ``nv``."""
        return as_vector(name, v, self.nv)

    # ----------------------------------------------------------------- dynamics
    def regressor(self, q: ArrayLike, qdot: ArrayLike, v: ArrayLike, a: ArrayLike) -> FloatArray:
        """The Slotine–Li regressor :math:`Y(q, \\dot q, v, a)` (``nv`` x ``10·nbodies``).

        :math:`Y \\pi = M(q) a + C(q, \\dot q) v + g(q)` exactly, with the
        Christoffel-consistent :math:`C` of ``pin.computeCoriolisMatrix``.
        See :mod:`pinadapt.model.regressor`. Inputs may be any array-likes (lists too).
        """
        arrays = [np.asarray(x, dtype=float) for x in (q, qdot, v, a)]
        return self._regressor(*arrays)

    def mass_matrix(self, q: FloatArray) -> FloatArray:
        """Joint-space inertia matrix :math:`M(q)` (symmetric, a new array)."""
        self._check_q(q)
        M = pin.crba(self._model, self._data, q)
        return np.triu(M) + np.triu(M, 1).T

    def coriolis_matrix(self, q: FloatArray, qdot: FloatArray) -> FloatArray:
        """Christoffel-consistent Coriolis matrix :math:`C(q, \\dot q)`."""
        self._check_q(q, qdot)
        return np.array(pin.computeCoriolisMatrix(self._model, self._data, q, qdot))

    def gravity_torque(self, q: FloatArray) -> FloatArray:
        """Generalized gravity :math:`g(q)` [N·m, N]."""
        self._check_q(q)
        return np.array(pin.computeGeneralizedGravity(self._model, self._data, q))

    def inverse_dynamics(self, q: FloatArray, qdot: FloatArray, qddot: FloatArray) -> FloatArray:
        """:math:`\\tau = M \\ddot q + C \\dot q + g` (``pin.rnea``)."""
        self._check_q(q, qdot, qddot)
        return np.array(pin.rnea(self._model, self._data, q, qdot, qddot))

    def forward_dynamics(self, q: FloatArray, qdot: FloatArray, tau: FloatArray) -> FloatArray:
        """:math:`\\ddot q = M^{-1}(\\tau - C \\dot q - g)` (``pin.aba``)."""
        self._check_q(q, qdot, tau)
        return np.array(pin.aba(self._model, self._data, q, qdot, tau))

    def _check_q(self, q: ArrayLike, *vectors: ArrayLike) -> None:
        if np.shape(q) != (self.nq,):
            raise DimensionError("q", (self.nq,), np.shape(q))
        for vector in vectors:
            if np.shape(vector) != (self.nv,):
                raise DimensionError("velocity/acceleration/torque", (self.nv,), np.shape(vector))

    # ----------------------------------------------------------------- payloads
    def frame_placement(self, name: str) -> tuple[int, pin.SE3]:
        """The parent joint index and placement in it of a link or frame.

        Raises:
            UnknownLinkError: No such moving link or frame; the message lists them.
        """
        # Several frames may share a name (a link and the joint or fixed frame that carries it,
        # e.g. z1's gripperStator): prefer the body, then any non-joint frame.
        named = [f for f in self._model.frames if f.name == name and f.type != pin.FrameType.JOINT]
        named.sort(key=lambda f: f.type != pin.FrameType.BODY)
        frame = named[0] if named else None
        # Fixed-joint frames are accepted too (a payload there sits on the child link), but
        # only links and operational frames are listed.
        if frame is None or int(frame.parentJoint) == 0:
            raise UnknownLinkError(name, self.payload_frames)
        return int(frame.parentJoint), pin.SE3(frame.placement)

    def with_payload(self, payload: Payload) -> Robot:
        """A new robot whose link carries ``payload`` (the model is copied, not modified).

        The payload's inertia is added to the body of the joint that moves the link.

        Raises:
            UnknownLinkError: The payload's link does not exist.
        """
        joint, placement = self.frame_placement(payload.link)
        model = pin.Model(self._model)
        body = pin.Inertia(payload.mass, payload.com, payload.inertia)
        model.inertias[joint] = model.inertias[joint] + placement.act(body)
        return Robot(
            model,
            name=self.name,
            urdf=self.urdf,
            source=self.source,
            package_dirs=self.package_dirs,
            mjcf=self.mjcf,
            locked_joints=self.locked_joints,
        )

"""Arms written by nobody in this project, from published tables, pybullet_data, example-robot-data.

None of them is a pinadapt example.

- PUMA 560: standard DH table and the inertial parameters of Armstrong, Khatib & Burdick
  (1986), "The explicit dynamic model and inertial parameters of the PUMA 560 arm", IEEE ICRA,
  as tabulated in Corke's Robotics Toolbox (``mdl_puma560``). Link 1's zero mass is given 1 g
  (a URDF link needs mass) and Ixx = Izz = 0.175 (they cannot act: link 1 only turns about
  its y axis); the paper gives no speeds, so every joint gets a 2 rad/s velocity limit.
  Link 3's published inertia breaks the triangle inequality (pinadapt warns; kept as published).
- KUKA iiwa: ``kuka_iiwa/model.urdf`` of the ``pybullet`` wheel's pybullet_data.
- UFACTORY xArm6: ``xarm/xarm6_robot.urdf`` of pybullet_data. Its last joint moves 1e-4 kg·m²,
  the wrist pitch before it 8e-3 kg·m²; links 2 and 3 break the triangle inequality (pinadapt
  warns; kept as shipped).
- MPI-IS's FingerEdu (``finger_edu``, 3 joints, 0.34 kg) and the left arms of PAL's TIAGo Pro
  and TALOS (every other joint locked) from example-robot-data (a pinadapt dependency).

``tests/data/designs/`` holds the designed default trajectory of xArm6, FingerEdu and TIAGo
Pro's arm (see its README), so that tests run them with every default without designing for a
minute.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

PUMA_DH = [  # a [m], d [m], alpha [rad], q limits [deg]
    (0.0, 0.0, np.pi / 2, (-160, 160)),
    (0.4318, 0.0, 0.0, (-45, 225)),
    (0.0203, 0.15005, -np.pi / 2, (-225, 45)),
    (0.0, 0.4318, np.pi / 2, (-110, 170)),
    (0.0, 0.0, -np.pi / 2, (-100, 100)),
    (0.0, 0.0, 0.0, (-266, 266)),
]
PUMA_INERTIA = [  # mass [kg], COM in the DH link frame [m], (Ixx, Iyy, Izz) about the COM
    (1e-3, (0.0, 0.0, 0.0), (0.175, 0.35, 0.175)),
    (17.4, (-0.3638, 0.006, 0.2275), (0.13, 0.524, 0.539)),
    (4.8, (-0.0203, -0.0141, 0.070), (0.066, 0.086, 0.0125)),
    (0.82, (0.0, 0.019, 0.0), (1.8e-3, 1.3e-3, 1.8e-3)),
    (0.34, (0.0, 0.0, 0.0), (0.3e-3, 0.4e-3, 0.3e-3)),
    (0.09, (0.0, 0.0, 0.032), (0.15e-3, 0.15e-3, 0.04e-3)),
]


def puma560_urdf(path: Path) -> Path:
    """Write the PUMA 560 (standard DH) as a URDF.

    Joint i turns about z_{i-1}; a fixed joint then applies d, a, alpha to reach DH frame i,
    where link i's inertia is given.
    """
    parts = ['<robot name="puma560">', '<link name="base"/>']
    parent = "base"
    for i, ((a, d, alpha, (lo, hi)), (m, com, inertia)) in enumerate(
        zip(PUMA_DH, PUMA_INERTIA, strict=True), start=1
    ):
        ixx, iyy, izz = inertia
        parts += [
            f'<link name="turn{i}"/>',
            f'<joint name="joint{i}" type="revolute"><parent link="{parent}"/>'
            f'<child link="turn{i}"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>'
            f'<limit lower="{np.radians(lo)}" upper="{np.radians(hi)}" effort="100"'
            ' velocity="2"/></joint>',
            f'<link name="link{i}"><inertial><origin xyz="{com[0]} {com[1]} {com[2]}"'
            f' rpy="0 0 0"/><mass value="{m}"/><inertia ixx="{ixx}" iyy="{iyy}"'
            f' izz="{izz}" ixy="0" ixz="0" iyz="0"/></inertial></link>',
            f'<joint name="dh{i}" type="fixed"><parent link="turn{i}"/><child link="link{i}"/>'
            f'<origin xyz="{a} 0 {d}" rpy="{alpha} 0 0"/></joint>',
        ]
        parent = f"link{i}"
    parts.append("</robot>")
    path.write_text("\n".join(parts), encoding="utf-8")
    return path


def kuka_iiwa_urdf() -> Path | None:
    """pybullet_data's KUKA iiwa URDF, or None without pybullet."""
    return _pybullet_data("kuka_iiwa/model.urdf")


def xarm6_urdf() -> Path | None:
    """pybullet_data's UFACTORY xArm6 URDF, or None without pybullet."""
    return _pybullet_data("xarm/xarm6_robot.urdf")


def _pybullet_data(relative: str) -> Path | None:
    try:
        import pybullet_data  # type: ignore[import-not-found]
    except ImportError:
        return None
    path = Path(pybullet_data.getDataPath()) / relative
    return path if path.is_file() else None


#: example-robot-data URDFs (relative to its ``robots/`` folder) and the joints that move.
FINGER_EDU = ("finger_edu_description/robots/finger_edu.urdf", "finger_")
TIAGO_PRO_LEFT_ARM = ("tiago_pro_description/robots/tiago_pro.urdf", "arm_left_")
TALOS_LEFT_ARM = ("talos_data/robots/talos_left_arm.urdf", "arm_left_")


def example_robot_data_arm(relative: str, moving: str) -> tuple[Path, list[str]]:
    """An example-robot-data URDF and the joints to lock (those not named ``moving...``)."""
    import pinocchio as pin

    from pinadapt.model.examples import example_robot_data_share

    path = example_robot_data_share() / "example-robot-data" / "robots" / relative
    model = pin.buildModelFromUrdf(str(path))
    return path, [name for name in list(model.names)[1:] if not name.startswith(moving)]

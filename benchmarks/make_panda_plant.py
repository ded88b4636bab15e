"""Write robots/panda_plant.xml: a Panda whose inertials are not example-robot-data's.

The "true arm" of the MuJoCo-plant tests and benchmarks: the kinematics of example-robot-data's
``panda.urdf`` (the same joint frames, axes and ranges, so that its standard parameters are
parameters of the URDF model's bodies), with

- every link's mass scaled by a factor drawn uniformly in [0.7, 1.3], its inertia tensor about
  the centre of mass by another (which keeps it physical), and its centre of mass shifted by
  up to 2 cm along each axis (uniform in [-0.02, 0.02] m), from ``numpy.random.default_rng(24)``
  in the order link0, link1, ..., link7, hand, left finger, right finger (massless links are
  left as they are);
- armature 0.1 kg·m² and damping 1 N·m·s/rad on every joint (MuJoCo Menagerie's values);
- joints named ``joint1`` ... ``joint7`` (the URDF says ``panda_joint1``: matching by order);
- the fingers welded to the hand (the model locks them at 0), ``panda_link8`` merged into the
  hand (it is massless), the tool centre point as a site ``tcp``;
- position servos as actuators (as Menagerie's Panda), whose ``forcerange`` is the URDF's
  effort limit; no meshes.

Run from the repository root: ``python benchmarks/make_panda_plant.py`` (it checks the result
loads with ``Robot.from_mjcf`` and has the URDF model's bodies).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from lxml import etree

from pinadapt import Robot
from pinadapt.model.examples import example_source
from pinadapt.model.matching import same_bodies

SEED = 24
OUT = Path(__file__).resolve().parents[1] / "robots" / "panda_plant.xml"
BODIES = {  # URDF link -> MJCF body
    "panda_link0": "link0",
    **{f"panda_link{i}": f"link{i}" for i in range(1, 8)},
    "panda_hand": "hand",
    "panda_leftfinger": "left_finger",
    "panda_rightfinger": "right_finger",
}


def _f(x: float) -> str:
    return repr(float(x)) if x != 0.0 else "0"


def _v(values: object) -> str:
    return " ".join(_f(x) for x in np.asarray(values, dtype=float).ravel())


def _origin(element: etree._Element | None) -> pin.SE3:
    xyz = np.zeros(3) if element is None else np.array(element.get("xyz", "0 0 0").split(), float)
    rpy = np.zeros(3) if element is None else np.array(element.get("rpy", "0 0 0").split(), float)
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz)


def _quat(placement: pin.SE3) -> str:
    q = pin.Quaternion(placement.rotation)
    return _v([q.w, q.x, q.y, q.z])


def _inertial(link: etree._Element, rng: np.random.Generator) -> tuple[float, Any, Any]:
    """Mass, centre of mass and inertia about it in the link frame, perturbed."""
    inertial = link.find("inertial")
    origin = _origin(inertial.find("origin"))
    mass = float(inertial.find("mass").get("value"))
    tensor_element = inertial.find("inertia")
    i = {k: float(tensor_element.get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    tensor = np.array(
        [
            [i["ixx"], i["ixy"], i["ixz"]],
            [i["ixy"], i["iyy"], i["iyz"]],
            [i["ixz"], i["iyz"], i["izz"]],
        ]
    )
    tensor = origin.rotation @ tensor @ origin.rotation.T
    mass_factor, inertia_factor = rng.uniform(0.7, 1.3, size=2)
    shift = rng.uniform(-0.02, 0.02, size=3)
    if mass == 0.0:
        return 0.0, origin.translation, tensor
    return mass * mass_factor, origin.translation + shift, tensor * inertia_factor


def _inertial_xml(mass: float, com: np.ndarray, tensor: np.ndarray, indent: str) -> str:
    full = [tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2]]
    return f'{indent}<inertial pos="{_v(com)}" mass="{_f(mass)}" fullinertia="{_v(full)}"/>\n'


def write() -> Path:
    urdf, _, _ = example_source("panda")
    root = etree.parse(str(urdf)).getroot()
    links = {link.get("name"): link for link in root.iter("link")}
    joints = {joint.get("name"): joint for joint in root.iter("joint")}
    rng = np.random.default_rng(SEED)
    inertials = {name: _inertial(links[name], rng) for name in BODIES}
    lines = [
        '<mujoco model="panda_plant">\n',
        "  <!-- Written by benchmarks/make_panda_plant.py (see robots/README.md). -->\n",
        '  <compiler angle="radian" autolimits="true"/>\n',
        '  <default>\n    <default class="panda">\n',
        '      <joint armature="0.1" damping="1"/>\n',
        '      <general gaintype="fixed" biastype="affine"/>\n',
        "    </default>\n  </default>\n  <worldbody>\n",
        '    <body name="link0" childclass="panda">\n',
        _inertial_xml(*inertials["panda_link0"], "      "),
    ]
    indent, actuators = "      ", []
    for k in range(1, 8):
        joint = joints[f"panda_joint{k}"]
        origin = _origin(joint.find("origin"))
        limit = joint.find("limit")
        lower, upper, effort = (float(limit.get(a)) for a in ("lower", "upper", "effort"))
        lines.append(
            f'{indent}<body name="link{k}" pos="{_v(origin.translation)}" quat="{_quat(origin)}">\n'
        )
        indent += "  "
        axis = joint.find("axis").get("xyz")
        limits = f"{_f(lower)} {_f(upper)}"
        lines.append(f'{indent}<joint name="joint{k}" axis="{axis}" range="{limits}"/>\n')
        lines.append(_inertial_xml(*inertials[f"panda_link{k}"], indent))
        kp = 4500.0 if k <= 4 else 2000.0
        actuators.append(
            f'    <general name="actuator{k}" joint="joint{k}" class="panda" gainprm="{_f(kp)}" '
            f'biasprm="0 {_f(-kp)} {_f(-kp / 10)}" ctrlrange="{_f(lower)} {_f(upper)}" '
            f'forcerange="{_f(-effort)} {_f(effort)}"/>\n'
        )
    hand = _origin(joints["panda_joint8"].find("origin")) * _origin(
        joints["panda_hand_joint"].find("origin")
    )
    lines.append(f'{indent}<body name="hand" pos="{_v(hand.translation)}" quat="{_quat(hand)}">\n')
    inner = indent + "  "
    lines.append(_inertial_xml(*inertials["panda_hand"], inner))
    tcp = _origin(joints["panda_hand_tcp_joint"].find("origin"))
    lines.append(f'{inner}<site name="tcp" pos="{_v(tcp.translation)}"/>\n')
    for side, joint in (("left", "panda_finger_joint1"), ("right", "panda_finger_joint2")):
        finger = _origin(joints[joint].find("origin"))
        lines.append(f'{inner}<body name="{side}_finger" pos="{_v(finger.translation)}">\n')
        lines.append(_inertial_xml(*inertials[f"panda_{side}finger"], inner + "  "))
        lines.append(f"{inner}</body>\n")
    lines.append(f"{indent}</body>\n")
    for _ in range(8):
        indent = indent[:-2]
        lines.append(f"{indent}</body>\n")
    lines += ["  </worldbody>\n  <actuator>\n", *actuators, "  </actuator>\n</mujoco>\n"]
    OUT.write_text("".join(lines))
    return OUT


def check(path: Path) -> None:
    plant, model = Robot.from_mjcf(path), Robot.from_example("panda")
    assert same_bodies(model, plant), "the plant's bodies are not the URDF model's"
    assert plant.joint_names == tuple(f"joint{k}" for k in range(1, 8))
    np.testing.assert_allclose(plant.armature, 0.1)
    np.testing.assert_allclose(plant.damping, 1.0)
    ratio = plant.total_mass() / model.total_mass()
    change = np.abs(plant.standard_parameters().values - model.standard_parameters().values)
    print(
        f"{path}: moving mass {plant.total_mass():.4f} kg (URDF {model.total_mass():.4f} kg, "
        f"x{ratio:.3f}); largest change of a standard parameter {change.max():.4f}"
    )


if __name__ == "__main__":
    check(write())

"""Pairing a plant's joints with the model's (by name, else by order) and comparing their bodies."""

from __future__ import annotations

import pytest

from conftest import ARM3_MJCF, REPO
from pinadapt import InvalidValueError, Robot
from pinadapt.model.matching import JointOrderWarning, match_joints, same_bodies

PANDA_PLANT = REPO / "robots" / "panda_plant.xml"


@pytest.fixture(scope="module")
def panda_plant() -> Robot:
    """The Panda of robots/panda_plant.xml (joints joint1..joint7)."""
    return Robot.from_mjcf(PANDA_PLANT)


def test_by_name_in_the_models_order(arm3: Robot) -> None:
    """Every model joint named in the plant: the plant's index of each, in the model's order."""
    plant = Robot.from_mjcf(ARM3_MJCF, locked_joints=["j1"])
    model = Robot.from_mjcf(ARM3_MJCF, locked_joints=["j1"])
    assert match_joints(model, plant) == (0, 1)
    assert match_joints(arm3, arm3) == (0, 1, 2)


def test_by_order_when_no_name_matches(panda: Robot, panda_plant: Robot) -> None:
    """panda_joint1..7 against joint1..7: paired by order, the pairing on one line."""
    lines: list[str] = []
    assert match_joints(panda, panda_plant, notify=lines.append) == tuple(range(7))
    assert len(lines) == 1
    assert "\n" not in lines[0]
    assert lines[0].startswith("joints paired by order (no name in common): panda_joint1→joint1, ")
    assert lines[0].endswith("panda_joint7→joint7")
    with pytest.warns(JointOrderWarning, match="panda_joint3→joint3"):
        match_joints(panda, panda_plant)


def test_count_mismatch_lists_both_sides(arm3: Robot, panda: Robot) -> None:
    """Different numbers of joints: one message listing the plant's and the model's."""
    with pytest.raises(InvalidValueError, match=r"has 3 joints \(j1, j2, j3\); the model has 7 "
                       r"\(panda_joint1, .*panda_joint7\)"):  # fmt: skip
        match_joints(panda, arm3)


def test_names_matching_in_part_are_refused(arm3: Robot, tmp_path) -> None:
    """Some names in common but not all: refused, the unmatched ones of both sides named."""
    renamed = tmp_path / "arm3.xml"
    renamed.write_text(ARM3_MJCF.read_text().replace('name="j2"', 'name="elbow"'))
    with pytest.raises(InvalidValueError, match=r"the model's j2 have no plant joint .*"
                       r"the plant's elbow are unmatched.*all differently"):  # fmt: skip
        match_joints(arm3, Robot.from_mjcf(renamed))


def test_a_prismatic_joint_is_not_paired_with_a_revolute(mixed_chain: Robot, arm3: Robot) -> None:
    """Paired joints must move alike (rotation or translation); continuous pairs with revolute."""
    kinds = [j.kind for j in mixed_chain.joints]
    assert kinds == ["revolute", "continuous", "prismatic", "revolute", "continuous"]
    first, *_, last = mixed_chain.joint_names
    model = Robot.from_urdf(mixed_chain.source, locked_joints=[first, last])  # cont, pris, rev
    with pytest.raises(InvalidValueError, match=r"'j2' is revolute; the model's .* is prismatic"):
        match_joints(model, arm3, notify=lambda line: None)


def test_same_bodies(panda: Robot, panda_plant: Robot, arm3: Robot, ur5: Robot) -> None:
    """The plant Panda has the URDF's bodies (other inertias); other arms and trees do not."""
    assert same_bodies(panda, panda_plant)
    assert same_bodies(arm3, arm3.with_payload(_payload()))
    assert not same_bodies(panda, ur5)
    assert not same_bodies(arm3, Robot.from_mjcf(ARM3_MJCF, gravity=(0.0, 0.0, -1.0)))
    assert not same_bodies(panda, panda_plant, (1, 0, 2, 3, 4, 5, 6))


def _payload():
    from pinadapt import point_mass

    return point_mass(2.0, "tool", (0.0, 0.1, 0.0))

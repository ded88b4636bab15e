"""The serial chain of an arm: where it ends, for a default payload link."""

from __future__ import annotations

import pinocchio as pin


def end_of_chain(model: pin.Model, urdf: str | None = None) -> str:
    """The link at the end of the serial chain from the base (see ``Robot.end_link``).

    Args:
        model: A Pinocchio model (possibly reduced: locked joints become fixed frames).
        urdf: Its URDF text, which tells the parent link of locked joints' frames.
    """
    children: dict[int, list[int]] = {}
    for j in range(1, model.njoints):
        children.setdefault(int(model.parents[j]), []).append(j)
    joint = children[0][0]
    while len(children.get(joint, [])) == 1:
        joint = children[joint][0]
    frames = list(model.frames)
    index = {f.name: i for i, f in enumerate(frames) if f.type == pin.FrameType.BODY}
    urdf_parents = _urdf_joint_parents(urdf)
    below: dict[int, list[int]] = {}
    locked = set()
    kinds = (pin.FrameType.JOINT, pin.FrameType.FIXED_JOINT, pin.FrameType.BODY)
    for i, frame in enumerate(frames):
        if frame.type not in kinds:
            continue
        parent = int(frame.parentFrame)
        if parent == i:  # a locked joint's frame is its own parent in a reduced model
            parent = index.get(urdf_parents.get(frame.name, ""), -1)
            locked.add(i)
        below.setdefault(parent, []).append(i)
    current = next(
        i
        for i, f in enumerate(frames)
        if f.type == pin.FrameType.BODY and int(f.parentJoint) == joint
    )
    while True:
        hanging = [c for c in below.get(current, []) if frames[c].type != pin.FrameType.BODY]
        only = hanging[0] if len(hanging) == 1 else -1
        if only < 0 or only in locked or frames[only].type != pin.FrameType.FIXED_JOINT:
            return str(frames[current].name)  # branches, ends, or a (locked) joint moves on
        links = [c for c in below.get(hanging[0], []) if frames[c].type == pin.FrameType.BODY]
        if len(links) != 1:
            return str(frames[current].name)
        current = links[0]


def _urdf_joint_parents(text: str | None) -> dict[str, str]:
    """Each URDF joint's parent link (empty without URDF text)."""
    if text is None:
        return {}
    from lxml import etree

    try:
        root = etree.fromstring(text.encode("utf-8"), etree.XMLParser(resolve_entities=False))
    except etree.XMLSyntaxError:
        return {}
    parents = {}
    for joint in root.iter("joint"):
        parent = joint.find("parent")
        if parent is not None and joint.get("name"):
            parents[joint.get("name")] = parent.get("link", "")
    return parents

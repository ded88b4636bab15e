"""Reading, checking and editing URDFs: bad input gives clear errors, payload links load."""

from __future__ import annotations

import re
import tracemalloc
import warnings

import numpy as np
import pinocchio as pin
import pytest

from _chains import random_state, reference_dynamics, write_random_chain
from pinadapt import (
    FloatingBaseError,
    InertiaError,
    InertiaWarning,
    Payload,
    PinadaptError,
    Robot,
    UnknownLinkError,
    URDFError,
    point_mass,
)
from pinadapt.model.urdf import (
    LinkInertial,
    attach_payload_link,
    check_inertial,
    check_urdf_text,
    link_inertials,
    parse_urdf,
    read_urdf_text,
)

BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE lolz [
  <!ENTITY lol "lol">
  <!ENTITY lol1 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
  <!ENTITY lol2 "&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;">
  <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
  <!ENTITY lol4 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">
  <!ENTITY lol5 "&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;">
  <!ENTITY lol6 "&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;">
  <!ENTITY lol7 "&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;">
  <!ENTITY lol8 "&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;">
  <!ENTITY lol9 "&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;">
]>
<robot name="&lol9;"><link name="base"/></robot>
"""


def one_joint_urdf(
    *,
    joint_type: str = "revolute",
    mass: str = "1.0",
    inertia: tuple[str, str, str] = ("0.01", "0.01", "0.01"),
    name: str = "one",
) -> str:
    """A one-joint arm (base -> link1) with the given joint type, mass and principal moments."""
    ixx, iyy, izz = inertia
    limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
    return f"""<?xml version="1.0"?>
<robot name="{name}">
  <link name="base"/>
  <joint name="joint1" type="{joint_type}">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    {limit}
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="{mass}"/>
      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/>
    </inertial>
  </link>
</robot>
"""


def write(tmp_path, text: str | bytes, name: str = "robot.urdf"):
    """Write URDF content to ``tmp_path / name`` and return the path."""
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


# --------------------------------------------------------------------------- unreadable files
def test_missing_file(tmp_path):
    """A path that does not exist raises URDFError saying so."""
    with pytest.raises(URDFError, match="no such file") as info:
        Robot.from_urdf(tmp_path / "nope.urdf")
    assert info.value.path == tmp_path / "nope.urdf"


def test_directory_instead_of_file(tmp_path):
    """A directory raises URDFError saying it is a directory."""
    with pytest.raises(URDFError, match="is a directory"):
        Robot.from_urdf(tmp_path)


@pytest.mark.parametrize("content", ["", "   \n\t  \n"])
def test_empty_file(tmp_path, content):
    """An empty (or whitespace-only) file raises URDFError saying it is empty."""
    with pytest.raises(URDFError, match="empty"):
        Robot.from_urdf(write(tmp_path, content))


@pytest.mark.parametrize("content", ["this is not xml", "<robot name='x'><link name='a'></robot>"])
def test_not_xml(tmp_path, content):
    """Text that is not well-formed XML raises URDFError."""
    with pytest.raises(URDFError, match="not well-formed XML"):
        Robot.from_urdf(write(tmp_path, content))


def test_billion_laughs_refused_fast(tmp_path):
    """An entity-expansion bomb is refused (document type declaration) without expanding it."""
    path = write(tmp_path, BILLION_LAUGHS)
    tracemalloc.start()
    try:
        with pytest.raises(URDFError, match="document type declarations"):
            Robot.from_urdf(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 1e6  # expanding it would take 3 GB: memory, not a wall-clock budget


@pytest.mark.parametrize(
    "prefix",
    [
        '<!DOCTYPE robot SYSTEM "file:///etc/passwd">',
        '<!doctype robot [<!ENTITY x "y">]>',
        '<! ENTITY x SYSTEM "http://example.com/x">',
    ],
)
def test_any_doctype_or_entity_refused(prefix):
    """Any <!DOCTYPE> or <!ENTITY> declaration is refused, whatever its case or spacing."""
    text = f'<?xml version="1.0"?>\n{prefix}\n<robot name="r"><link name="a"/></robot>'
    with pytest.raises(URDFError, match="not allowed"):
        check_urdf_text(text)


def test_root_not_robot(tmp_path):
    """Well-formed XML whose root is not <robot> raises URDFError naming the root."""
    with pytest.raises(URDFError, match="<sdf>"):
        Robot.from_urdf(write(tmp_path, '<sdf version="1.6"><model name="m"/></sdf>'))


def test_not_utf8(tmp_path):
    """Latin-1 bytes declared as UTF-8 XML raise URDFError."""
    content = '<robot name="caf\xe9"><link name="a"/></robot>'.encode("latin-1")
    with pytest.raises(URDFError):
        Robot.from_urdf(write(tmp_path, content))


def test_too_large(tmp_path, monkeypatch):
    """A file larger than MAX_URDF_BYTES raises URDFError before being read."""
    import pinadapt.model.urdf

    monkeypatch.setattr(pinadapt.model.urdf, "MAX_URDF_BYTES", 100)
    with pytest.raises(URDFError, match="larger than 100"):
        read_urdf_text(write(tmp_path, one_joint_urdf()))


def test_invalid_urdf_content(tmp_path):
    """A joint whose child link does not exist raises URDFError, not a yourdfpy error."""
    text = one_joint_urdf().replace('<child link="link1"/>', '<child link="ghost"/>')
    with pytest.raises(URDFError):
        Robot.from_urdf(write(tmp_path, text))


def test_no_links():
    """A <robot> without links is refused by parse_urdf."""
    with pytest.raises(URDFError):
        parse_urdf('<robot name="empty"></robot>')


def test_no_moving_joint(tmp_path):
    """A URDF whose only joint is fixed raises URDFError (no moving joint)."""
    with pytest.raises(URDFError, match="no moving joint"):
        Robot.from_urdf(write(tmp_path, one_joint_urdf(joint_type="fixed")))


# --------------------------------------------------------------------------- unusable robots
@pytest.mark.parametrize("joint_type", ["floating", "planar"])
def test_floating_base(tmp_path, joint_type):
    """A floating or planar joint raises FloatingBaseError (a URDFError) naming the joint."""
    with pytest.raises(FloatingBaseError, match="joint1") as info:
        Robot.from_urdf(write(tmp_path, one_joint_urdf(joint_type=joint_type)))
    assert isinstance(info.value, URDFError)
    assert "fixed-base" in str(info.value)


@pytest.mark.parametrize(
    ("mass", "inertia", "match"),
    [
        ("-1.0", ("0.01", "0.01", "0.01"), "negative"),
        ("nan", ("0.01", "0.01", "0.01"), "mass is nan"),
        ("inf", ("0.01", "0.01", "0.01"), "mass is inf"),
        ("1.0", ("nan", "0.01", "0.01"), "not finite"),
        ("1.0", ("0.01", "inf", "0.01"), "not finite"),
        ("1.0", ("0.01", "0.01", "-inf"), "not finite"),
    ],
)
@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
def test_bad_mass_or_inertia(tmp_path, mass, inertia, match):
    """A negative or non-finite mass, or a non-finite inertia, raises InertiaError for the link."""
    path = write(tmp_path, one_joint_urdf(mass=mass, inertia=inertia))
    with pytest.raises(InertiaError, match=match) as info:
        Robot.from_urdf(path)
    assert info.value.body == "link1"
    assert "link1" in str(info.value)


def test_triangle_inequality_warns(tmp_path):
    """Principal moments breaking the triangle inequality load with an InertiaWarning."""
    path = write(tmp_path, one_joint_urdf(inertia=("0.01", "0.01", "0.05")))
    with pytest.warns(InertiaWarning, match="triangle inequality"):
        robot = Robot.from_urdf(path)
    assert robot.nv == 1


@pytest.mark.parametrize("inertia", [("0.01", "-0.01", "0.01"), ("-0.01", "0.01", "0.01")])
def test_negative_principal_moment_is_refused(tmp_path, inertia):
    """A tensor with a negative principal moment is refused with an InertiaError."""
    path = write(tmp_path, one_joint_urdf(inertia=inertia))
    with pytest.raises(InertiaError, match="not positive semidefinite"):
        Robot.from_urdf(path)


def test_physical_inertia_does_not_warn(tmp_path):
    """A physical tensor (and the shipped planar_2r.urdf) loads without any warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Robot.from_urdf(write(tmp_path, one_joint_urdf(inertia=("0.01", "0.02", "0.03"))))
        Robot.from_example("planar_2r")


def test_random_chains_load_without_warnings(chain_dir):
    """The generator's inertias (R diag(moments) Rᵀ, triangle inequalities) raise no warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for seed in range(20):
            path, _ = write_random_chain(chain_dir, 1000 + seed)
            Robot.from_urdf(path)


def test_check_inertial_direct():
    """check_inertial accepts a zero-mass body and refuses a non-finite centre of mass."""
    check_inertial(LinkInertial("a", 0.0, np.zeros(3), np.zeros((3, 3))))
    with pytest.raises(InertiaError, match="centre of mass"):
        check_inertial(LinkInertial("a", 1.0, np.array([0.0, np.nan, 0.0]), np.eye(3)))


def test_errors_are_pinadapt_errors(tmp_path):
    """All the loading errors above are caught by `except PinadaptError`."""
    for path in (tmp_path / "missing.urdf", write(tmp_path, "", "empty.urdf")):
        with pytest.raises(PinadaptError):
            Robot.from_urdf(path)


# --------------------------------------------------------------------------- reading
def test_check_urdf_text_accepts_str_and_bytes(planar_2r):
    """check_urdf_text returns the same text for str and bytes input."""
    text = planar_2r.urdf
    assert check_urdf_text(text) == text
    assert check_urdf_text(text.encode("utf-8")) == text


def test_link_inertials_match_pinocchio(chain_dir):
    """Inertias read from a random chain (rotated inertial frames) equal Pinocchio's bodies."""
    path, chain = write_random_chain(chain_dir, 77, kinds=("revolute", "prismatic"), tip=False)
    inertials = {i.link: i for i in link_inertials(parse_urdf(read_urdf_text(path)))}
    model = pin.buildModelFromUrdf(str(path))
    for j in (1, 2):
        inertial = inertials[f"link{j}"]
        body = model.inertias[j]
        assert inertial.mass == pytest.approx(body.mass, rel=1e-14)
        np.testing.assert_allclose(inertial.com, body.lever, atol=1e-14)
        np.testing.assert_allclose(inertial.inertia, body.inertia, atol=1e-12)
    assert len(chain.kinds) == 2


@pytest.mark.parametrize("example", ["planar_2r", "panda", "ur5", "kinova", "z1", "so101"])
def test_describe_urdf_reads_what_yourdfpy_reads(example, chain_dir):
    """The lxml reader gives yourdfpy's links, joints and inertials, on arms and a random chain."""
    from pinadapt.model.urdf import describe_urdf

    robot = Robot.from_example(example)
    path, _ = write_random_chain(chain_dir, 78, kinds=("revolute", "prismatic"), tip=False)
    for text in (robot.urdf, read_urdf_text(path)):
        light, full = describe_urdf(text), parse_urdf(text)
        assert [link.name for link in light.robot.links] == [link.name for link in full.robot.links]
        got = [(j.name, j.type, j.parent, j.child) for j in light.robot.joints]
        assert got == [(j.name, j.type, j.parent, j.child) for j in full.robot.joints]
        for a, b in zip(light.robot.joints, full.robot.joints, strict=True):
            if a.axis is not None:
                np.testing.assert_allclose(a.axis, b.axis, atol=1e-15)
        pairs = zip(link_inertials(light), link_inertials(full), strict=True)
        for a, b in pairs:
            assert (a.link, a.mass) == (b.link, b.mass)
            np.testing.assert_allclose(a.com, b.com, atol=1e-15)
            np.testing.assert_allclose(a.inertia, b.inertia, rtol=1e-12, atol=1e-15)


def test_describe_urdf_names_a_missing_attribute():
    """A joint without its child, or a mass that is not a number, is an invalid URDF."""
    from pinadapt.model.urdf import describe_urdf

    with pytest.raises(URDFError, match="without its <child>"):
        describe_urdf('<robot name="r"><link name="a"/><joint name="j" type="fixed">'
                      '<parent link="a"/></joint></robot>')  # fmt: skip
    with pytest.raises(URDFError, match="invalid URDF"):
        describe_urdf('<robot name="r"><link name="a"><inertial><mass value="heavy"/>'
                      "</inertial></link></robot>")  # fmt: skip


# --------------------------------------------------------------------------- payload links
def test_attach_payload_link_matches_with_payload(planar_2r, tmp_path, rng):
    """The URDF edited by attach_payload_link loads and has the dynamics of with_payload."""
    com = np.array([0.1, -0.05, 0.02])
    inertia = np.diag([2e-3, 3e-3, 4e-3])
    text = attach_payload_link(planar_2r.urdf, "tip", 0.5, com, inertia)
    edited = Robot.from_urdf(write(tmp_path, text, "edited.urdf"))
    loaded = planar_2r.with_payload(Payload(mass=0.5, link="tip", com=com, inertia=inertia))
    assert "payload" in edited.link_names
    np.testing.assert_allclose(
        edited.standard_parameters().values, loaded.standard_parameters().values, atol=1e-12
    )
    for _ in range(5):
        q, qdot, v, a = random_state(planar_2r, rng)
        for i, j in zip(
            reference_dynamics(edited.model, q, qdot),
            reference_dynamics(loaded.model, q, qdot),
            strict=True,
        ):
            np.testing.assert_allclose(i, j, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(
            edited.regressor(q, qdot, v, a), loaded.regressor(q, qdot, v, a), atol=1e-12
        )


def test_attach_payload_link_on_a_rotated_frame(chain_dir, tmp_path, rng):
    """On a random chain's rotated tip frame, the edited URDF equals with_payload too."""
    path, _ = write_random_chain(chain_dir, 31, kinds=("continuous", "prismatic", "revolute"))
    robot = Robot.from_urdf(path)
    com = rng.uniform(-0.2, 0.2, 3)
    inertia = np.array([[3e-3, 1e-4, 0.0], [1e-4, 2e-3, 2e-4], [0.0, 2e-4, 4e-3]])
    text = attach_payload_link(robot.urdf, "tip", 1.3, com, inertia, name="box")
    edited = Robot.from_urdf(write(tmp_path, text, "edited.urdf"))
    loaded = robot.with_payload(Payload(mass=1.3, link="tip", com=com, inertia=inertia))
    np.testing.assert_allclose(
        edited.standard_parameters().values, loaded.standard_parameters().values, atol=1e-10
    )
    q, qdot, _, _ = random_state(robot, rng)
    for i, j in zip(
        reference_dynamics(edited.model, q, qdot),
        reference_dynamics(loaded.model, q, qdot),
        strict=True,
    ):
        np.testing.assert_allclose(i, j, rtol=1e-10, atol=1e-10)


def test_attach_point_mass_on_a_link(planar_2r, tmp_path):
    """A point mass attached to link2 (not a frame) in the URDF equals with_payload(point_mass)."""
    com = np.array([1.5, 0.0, 0.0])
    text = attach_payload_link(planar_2r.urdf, "link2", 0.5, com, np.zeros((3, 3)))
    edited = Robot.from_urdf(write(tmp_path, text, "edited.urdf"))
    loaded = planar_2r.with_payload(point_mass(0.5, "link2", com))
    np.testing.assert_allclose(
        edited.standard_parameters().values, loaded.standard_parameters().values, atol=1e-12
    )


def test_attach_payload_link_unknown_parent(planar_2r):
    """An unknown parent link raises UnknownLinkError listing the links."""
    with pytest.raises(UnknownLinkError, match="link2") as info:
        attach_payload_link(planar_2r.urdf, "nowhere", 1.0, np.zeros(3), np.zeros((3, 3)))
    assert info.value.name == "nowhere"
    assert set(info.value.options) == {"base", "link1", "link2", "tip"}


def test_attach_payload_link_name_clash(planar_2r):
    """A payload link named like an existing link raises URDFError."""
    with pytest.raises(URDFError, match="exists already"):
        attach_payload_link(planar_2r.urdf, "tip", 1.0, np.zeros(3), np.zeros((3, 3)), name="link1")


def test_attach_payload_link_keeps_the_original(planar_2r, tmp_path):
    """Attaching twice with different names gives a URDF with both payload links."""
    once = attach_payload_link(planar_2r.urdf, "tip", 0.2, np.zeros(3), np.zeros((3, 3)))
    twice = attach_payload_link(once, "link1", 0.3, np.zeros(3), np.zeros((3, 3)), name="p2")
    robot = Robot.from_urdf(write(tmp_path, twice))
    assert {"payload", "p2"} <= set(robot.link_names)
    assert robot.total_mass() == pytest.approx(planar_2r.total_mass() + 0.5)


_LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'


@pytest.mark.parametrize(
    ("body", "message"),
    [
        (
            '<link name="base"/><joint name="j" type="revolute"><parent link="base"/>'
            f'<child link="nope"/><axis xyz="0 0 1"/>{_LIMIT}</joint>',
            "joint 'j' has child link 'nope'; links are: base",
        ),
        (
            '<link name="base"/><link name="a"/><joint name="j" type="revolute">'
            f'<parent link="ghost"/><child link="a"/><axis xyz="0 0 1"/>{_LIMIT}</joint>',
            "joint 'j' has parent link 'ghost'; links are: base, a",
        ),
        ('<link name="base"/><link name="base"/>', "links defined twice: base"),
        (
            '<link name="base"/><link name="a"/><link name="b"/>'
            f'<joint name="j" type="revolute"><parent link="base"/><child link="a"/>{_LIMIT}'
            '</joint><joint name="k" type="revolute"><parent link="b"/><child link="a"/>'
            f"{_LIMIT}</joint>",
            "link 'a' has two parent joints",
        ),
        ('<link name="base"/><link name="other"/>', "expected one root link, found 2"),
        (
            '<link name="base"/><link name="a"/><joint name="j" type="hinge">'
            '<parent link="base"/><child link="a"/></joint>',
            "joint 'j' has type 'hinge'",
        ),
    ],
)
def test_broken_structure_is_explained(tmp_path, body, message):
    """Missing links, duplicates, two parents, two roots, unknown joint types: clear errors."""
    path = write(tmp_path, f'<?xml version="1.0"?><robot name="broken">{body}</robot>')
    with pytest.raises(URDFError, match=re.escape(message)):
        Robot.from_urdf(path)


def test_write_urdf_with_payload_round_trips(planar_2r, tmp_path):
    """A URDF written with a payload link loads and equals Robot.with_payload's dynamics."""
    from pinadapt import point_mass
    from pinadapt.model.urdf import write_urdf_with_payload

    payload = point_mass(0.5, "link2", (1.5, 0.0, 0.0))
    path = write_urdf_with_payload(planar_2r.source, payload, tmp_path / "with_payload.urdf")
    edited = Robot.from_urdf(path)
    expected = planar_2r.with_payload(payload)
    np.testing.assert_allclose(
        edited.standard_parameters().values, expected.standard_parameters().values, atol=1e-12
    )
    assert "payload" in edited.link_names

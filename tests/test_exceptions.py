"""The error hierarchy: everything is a PinadaptError, messages are plain and informative."""

from __future__ import annotations

import inspect
from pathlib import Path

import pytest

import pinadapt
from pinadapt import exceptions
from pinadapt.exceptions import (
    ConfigError,
    DimensionError,
    DivergenceError,
    FloatingBaseError,
    InertiaError,
    InvalidValueError,
    MissingDependencyError,
    NotIdentifiableError,
    OutputError,
    PinadaptError,
    UnknownLinkError,
    UnknownNameError,
    UnknownRobotError,
    UnsupportedJointError,
    URDFError,
)

EXCEPTION_CLASSES = [
    cls
    for _, cls in inspect.getmembers(exceptions, inspect.isclass)
    if issubclass(cls, BaseException)
    and not issubclass(cls, Warning)
    and cls.__module__ == exceptions.__name__
]

#: One instance of each error and a fragment its message must contain.
SAMPLES = [
    (URDFError("arm.urdf", "no such file"), "no such file"),
    (URDFError(None, "file is empty"), "file is empty"),
    (FloatingBaseError("arm.urdf", "joint 'root' is freeflyer"), "freeflyer"),
    (UnsupportedJointError("arm.urdf", "joint 'j' has type JointModelTranslation"), "'j'"),
    (InertiaError("link1", "mass is negative (-1 kg)"), "link1"),
    (UnknownNameError("joint", "elbow", ["joint1", "joint2"]), "joint1, joint2"),
    (UnknownRobotError("nope", ["panda", "ur5"]), "panda, ur5"),
    (UnknownLinkError("gripper", ["base", "link1"]), "'gripper'"),
    (DimensionError("q", (2,), (3,)), "(3,)"),
    (InvalidValueError("payload mass", "must be >= 0, got -1.0"), "got -1.0"),
    (NotIdentifiableError(0.5), "not identifiable"),
    (DivergenceError(1.25, "tau", "is not finite"), "1.25"),
    (ConfigError("run.toml", "unknown key 'foo'"), "'foo'"),
    (OutputError("/root/out", "permission denied"), "/root/out"),
    (MissingDependencyError("meshcat", "viz", "the 3-D viewer"), "meshcat"),
]


def test_exception_classes_are_found():
    """The module defines the documented exception classes (the list is discovered, not fixed)."""
    names = {cls.__name__ for cls in EXCEPTION_CLASSES}
    assert {type(sample).__name__ for sample, _ in SAMPLES} <= names


def test_every_exception_is_a_documented_pinadapt_error():
    """Every exception class of pinadapt.exceptions derives from PinadaptError and has a doc."""
    assert len(EXCEPTION_CLASSES) >= len(SAMPLES)
    outside = [c.__name__ for c in EXCEPTION_CLASSES if not issubclass(c, PinadaptError)]
    undocumented = [c.__name__ for c in EXCEPTION_CLASSES if not c.__doc__]
    assert outside == []
    assert undocumented == []


def _importable() -> list[str]:
    """Every name that imports from ``pinadapt`` (its stub's, beyond the documented __all__)."""
    from pinadapt._lazy import stub_names

    return list(stub_names("pinadapt", pinadapt.__file__ or "")[0])


def test_exported_errors_and_warnings():
    """Every exception class imports from pinadapt as a PinadaptError; warnings are UserWarnings."""
    exported = {name: getattr(pinadapt, name) for name in _importable()}
    classes = {name: v for name, v in exported.items() if inspect.isclass(v)}
    errors = {
        n for n, v in classes.items() if issubclass(v, BaseException) and not issubclass(v, Warning)
    }
    warns = {n for n, v in classes.items() if issubclass(v, Warning)}
    assert {c.__name__ for c in EXCEPTION_CLASSES if not issubclass(c, Warning)} <= errors
    assert [n for n in errors if not issubclass(classes[n], PinadaptError)] == []
    assert warns  # e.g. PayloadWarning
    assert [n for n in warns if not issubclass(classes[n], UserWarning)] == []


@pytest.mark.parametrize(("error", "fragment"), SAMPLES, ids=lambda e: type(e).__name__)
def test_caught_as_pinadapt_error(error, fragment):
    """Each error is caught by `except PinadaptError` and its message names the problem."""
    with pytest.raises(PinadaptError) as info:
        raise error
    assert info.value is error
    assert fragment in str(error)


def test_unknown_name_error_message_is_not_quoted():
    """UnknownNameError's str is the plain message, not KeyError's quoted repr."""
    error = UnknownNameError("joint", "elbow", ["joint1", "joint2"])
    assert str(error) == "no joint 'elbow'; joints are: joint1, joint2"
    assert not str(error).startswith('"')
    assert isinstance(error, KeyError)
    assert (error.kind, error.name, error.options) == ("joint", "elbow", ("joint1", "joint2"))


@pytest.mark.parametrize("cls", [UnknownRobotError, UnknownLinkError])
def test_unknown_name_subclasses_are_plain_too(cls):
    """UnknownRobotError and UnknownLinkError also print plainly and list the options."""
    error = cls("x", ["a", "b"])
    assert str(error).startswith("no ")
    assert str(error).endswith("a, b")


def test_unknown_name_error_with_no_options():
    """With no valid names the message says '(none)'."""
    assert str(UnknownLinkError("x", [])).endswith("(none)")


def test_long_option_lists_are_elided():
    """A list of more than 40 options shows the first 39 and a count of the rest."""
    options = [f"link{i}" for i in range(100)]
    message = str(UnknownLinkError("x", options))
    assert "link38" in message
    assert "link39" not in message
    assert "(61 more)" in message


def test_value_error_subclasses():
    """Argument mistakes are ValueErrors too; file problems are not."""
    for cls in (InertiaError, DimensionError, InvalidValueError, NotIdentifiableError, ConfigError):
        assert issubclass(cls, ValueError)
    assert not issubclass(URDFError, ValueError)
    assert issubclass(MissingDependencyError, ImportError)
    assert issubclass(FloatingBaseError, URDFError)
    assert issubclass(UnsupportedJointError, URDFError)


def test_messages_and_attributes():
    """The messages include the offending values and the attributes keep them."""
    error = URDFError("arm.urdf", "no such file")
    assert str(error) == "URDF 'arm.urdf': no such file"
    assert error.path == Path("arm.urdf")
    assert error.reason == "no such file"
    assert URDFError(None, "file is empty").path is None
    assert str(URDFError(None, "file is empty")) == "URDF: file is empty"
    dimension = DimensionError("q", (2,), (3,))
    assert str(dimension) == "'q' must have shape (2,), got (3,)"
    assert (dimension.expected, dimension.actual) == ((2,), (3,))
    assert str(InertiaError("link1", "mass is nan")) == "inertia of 'link1': mass is nan"
    assert NotIdentifiableError(0.5).residual == 0.5
    divergence = DivergenceError(1.25, "tau", "is not finite", partial="log")
    assert "t = 1.25 s" in str(divergence)
    assert (divergence.time, divergence.quantity, divergence.partial) == (1.25, "tau", "log")
    assert "pinadapt[viz]" in str(MissingDependencyError("meshcat", "viz", "the viewer"))
    assert OutputError("/root/out", "permission denied").path == Path("/root/out")


def test_every_warning_is_a_pinadapt_warning() -> None:
    """Every warning class pinadapt exports derives from PinadaptWarning and UserWarning."""
    import pinadapt

    names = [n for n in _importable() if n.endswith("Warning")]
    assert len(names) >= 5
    for name in names:
        cls = getattr(pinadapt, name)
        assert issubclass(cls, exceptions.PinadaptWarning), name
        assert issubclass(cls, UserWarning), name

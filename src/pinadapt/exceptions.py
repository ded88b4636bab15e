"""Errors raised by pinadapt.

Every error derives from :class:`PinadaptError`, so ``except PinadaptError`` catches all of them;
every warning from :class:`PinadaptWarning`.
Subclasses carry the offending values as fields, and their messages list the valid options.
Errors that are also plain argument mistakes derive from :class:`ValueError` too.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path


def closest(name: str, options: Iterable[str]) -> str | None:
    """The option closest to ``name`` (a likely typo), or ``None`` when none is close."""
    import difflib

    items = [str(option) for option in options]
    matches = difflib.get_close_matches(name, items, n=1, cutoff=0.6)
    if not matches:  # also a different case, or a prefix of a long name
        folded = {item.lower(): item for item in items}
        matches = difflib.get_close_matches(name.lower(), list(folded), n=1, cutoff=0.6)
        matches = [folded[m] for m in matches]
    return matches[0] if matches else None


def did_you_mean(name: str, options: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` for the closest option, or an empty string."""
    match = closest(name, options)
    return f" (did you mean '{match}'?)" if match is not None and match != name else ""


def _listing(options: Iterable[str], limit: int = 40) -> str:
    """Join option names for a message, eliding the middle of very long lists."""
    items = list(options)
    if len(items) > limit:
        items = [*items[: limit - 1], f"... ({len(items) - limit + 1} more)"]
    return ", ".join(items) if items else "(none)"


class PinadaptError(Exception):
    """Base class of every error raised by pinadapt."""


class PinadaptWarning(UserWarning):
    """Base class of every warning pinadapt issues (a sweep row's message keeps only these)."""


class GainWarning(PinadaptWarning):
    """Gains leave the loop less stable than required.

    Gains given explicitly that miss the margin (:mod:`pinadapt.control.gains`), or a law's
    rate too fast for the control period (:meth:`pinadapt.Composite.check_period`).
    """


class URDFError(PinadaptError):
    """A robot file (URDF, or MJCF) is missing, unreadable, unsafe or describes an unusable robot.

    Attributes:
        path: The file, or ``None`` for a URDF given as a string.
        reason: What is wrong with it.
        kind: The file's format as the message names it: ``"URDF"`` or ``"MJCF"``.
    """

    def __init__(self, path: str | Path | None, reason: str, *, kind: str = "URDF") -> None:
        self.path = None if path is None else Path(path)
        self.reason = reason
        self.kind = kind
        where = f"{kind} '{path}'" if path is not None else kind
        super().__init__(f"{where}: {reason}")


class MJCFError(URDFError):
    """An MJCF (MuJoCo XML) file is missing, unreadable, unsafe or describes an unusable robot."""

    def __init__(self, path: str | Path | None, reason: str, *, kind: str = "MJCF") -> None:
        super().__init__(path, reason, kind=kind)


class FloatingBaseError(URDFError):
    """The robot has a floating (or planar) root joint; pinadapt supports fixed-base arms only."""


class UnsupportedJointError(URDFError):
    """A joint type pinadapt cannot handle (only revolute, continuous and prismatic are)."""


class InertiaError(PinadaptError, ValueError):
    """A body's mass or inertia is not finite, negative, or not physically realisable.

    Attributes:
        body: The link or body name.
        reason: What is wrong.
    """

    def __init__(self, body: str, reason: str) -> None:
        self.body = body
        self.reason = reason
        super().__init__(f"inertia of '{body}': {reason}")


class UnknownNameError(PinadaptError, KeyError):
    """A name (robot, link, frame, joint, ...) that does not exist.

    Attributes:
        kind: What kind of name it is, e.g. ``"link"``.
        name: The name that was asked for.
        options: The valid names.
        suggestion: The valid name closest to ``name`` (a likely typo), or ``None``.
    """

    def __init__(self, kind: str, name: str, options: Sequence[str]) -> None:
        self.kind = kind
        self.name = name
        self.options = tuple(options)
        self.suggestion = closest(name, self.options)
        hint = did_you_mean(name, self.options)
        super().__init__(f"no {kind} '{name}'{hint}; {kind}s are: {_listing(self.options)}")

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return str(self.args[0])


class UnknownRobotError(UnknownNameError):
    """An example robot name that pinadapt does not know."""

    def __init__(self, name: str, options: Sequence[str]) -> None:
        super().__init__("example robot", name, options)


class UnknownLinkError(UnknownNameError):
    """A link or frame name that the robot does not have."""

    def __init__(self, name: str, options: Sequence[str]) -> None:
        super().__init__("link", name, options)


class DimensionError(PinadaptError, ValueError):
    """An array has the wrong shape.

    Attributes:
        name: The argument's name.
        expected: The expected shape.
        actual: The shape that was given.
    """

    def __init__(self, name: str, expected: tuple[int, ...], actual: tuple[int, ...]) -> None:
        self.name = name
        self.expected = tuple(expected)
        self.actual = tuple(actual)
        super().__init__(f"'{name}' must have shape {self.expected}, got {self.actual}")


class InvalidValueError(PinadaptError, ValueError):
    """A number or matrix outside its valid domain (non-finite, not positive, not SPD, ...).

    Attributes:
        name: The argument's name.
        reason: What is wrong.
    """

    def __init__(self, name: str, reason: str) -> None:
        self.name = name
        self.reason = reason
        super().__init__(f"'{name}' {reason}")


class NotIdentifiableError(PinadaptError, ValueError):
    """A parameter combination that the base parameters do not determine.

    Attributes:
        residual: Relative residual of the best fit in base-parameter space.
    """

    def __init__(self, residual: float) -> None:
        self.residual = residual
        super().__init__(
            "the combination is not identifiable from the base parameters "
            f"(relative residual {residual:.3g})"
        )


class NotExcitingError(PinadaptError, ValueError):
    """A motion cannot excite every base parameter (e.g. too few harmonics).

    Attributes:
        reason: What is missing, and what to change.
    """

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(f"not exciting: {reason}")


class DivergenceError(PinadaptError):
    """The closed loop blew up: the state or torque became non-finite or exploded.

    Attributes:
        time: Simulated time [s] at which it was detected.
        quantity: What blew up (e.g. ``"tau"``).
        partial: The result logged up to that time (a ``SimulationResult``), or ``None``.
        output: The folder the partial results were written to (set by the command line),
            or ``None``.
    """

    def __init__(self, time: float, quantity: str, detail: str, partial: object = None) -> None:
        self.time = time
        self.quantity = quantity
        self.partial = partial
        self.output: Path | None = None
        super().__init__(
            f"simulation diverged at t = {time:.6g} s: {quantity} {detail} "
            "(hint: is dt too large for these gains, or are the gains too high?)"
        )


class ConfigError(PinadaptError, ValueError):
    """A configuration file or value is invalid (unknown key, wrong type, bad syntax).

    Attributes:
        source: The file or section the problem is in.
        reason: What is wrong.
    """

    def __init__(self, source: str, reason: str) -> None:
        self.source = source
        self.reason = reason
        super().__init__(f"{source}: {reason}")


class LogError(PinadaptError, ValueError):
    """A robot's log cannot be used: a missing column, a bad value, time going backwards, ...

    Attributes:
        source: The file (or a description of the log).
        reason: What is wrong, naming the column, row or joint.
    """

    def __init__(self, source: str | Path, reason: str) -> None:
        self.source = str(source)
        self.reason = reason
        super().__init__(f"log '{source}': {reason}")


class OutputError(PinadaptError):
    """An output file or folder cannot be written.

    Attributes:
        path: The path.
        reason: Why.
    """

    def __init__(self, path: str | Path, reason: str) -> None:
        self.path = Path(path)
        self.reason = reason
        super().__init__(f"cannot write '{path}': {reason}")


class MissingDependencyError(PinadaptError, ImportError):
    """An optional dependency is not installed.

    Attributes:
        package: The missing package.
        extra: The pinadapt extra that installs it.
    """

    def __init__(self, package: str, extra: str, purpose: str) -> None:
        self.package = package
        self.extra = extra
        super().__init__(
            f"{purpose} needs the '{package}' package; install it with "
            f"pip install 'pinadapt[{extra}]'"
        )


class BackendError(PinadaptError):
    """A simulation backend that cannot run here (``simulate(backend="compiled")``).

    Attributes:
        reason: Why (e.g. casadi missing, no C compiler, an option it does not cover).
    """

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(f"the compiled backend is not available: {reason}")


class ClusterError(PinadaptError):
    """A Dask cluster cannot be reached or has no workers.

    Attributes:
        address: The scheduler's address.
        reason: What went wrong.
    """

    def __init__(self, address: str, reason: str) -> None:
        self.address = address
        self.reason = reason
        super().__init__(f"Dask scheduler {address}: {reason}")


class SimulationInterrupted(PinadaptError):  # noqa: N818 - like KeyboardInterrupt
    """A simulation was interrupted (Ctrl-C); the result so far is kept.

    Attributes:
        partial: The result logged up to the interruption (a ``SimulationResult``).
        output: The folder the partial results were written to (set by the command line),
            or ``None``.
    """

    def __init__(self, time: float, partial: object = None) -> None:
        self.time = time
        self.partial = partial
        self.output: Path | None = None
        super().__init__(f"simulation interrupted at t = {time:.6g} s")


class ViewerError(PinadaptError):
    """The meshcat viewer could not be started, or could not draw the scene.

    Attributes:
        reason: What went wrong.
    """

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(f"meshcat viewer: {reason}")

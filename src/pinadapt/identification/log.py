r"""A robot's log: time, joint positions, optional velocities and torques, read and checked.

:func:`read_log` reads comma-, tab- or whitespace-separated text with a header line (also
gzip-compressed, ``.gz``) and NumPy ``.npz`` archives. Columns are found by name, for joint
:math:`i` (1-based) called ``N``:

=============  ======================================  ===========
quantity       columns tried, in order                 unit
=============  ======================================  ===========
time           ``t``, ``time``, ``timestamp``          s
positions      ``q<i>``, ``N.q``, ``N``                rad, m
velocities     ``qdot<i>``, ``N.qdot`` (optional)      rad/s, m/s
torques        ``tau<i>``, ``N.tau``                   N·m, N
=============  ======================================  ===========

so a ``results.csv`` written by ``pinadapt run`` is a valid log (its ``q``, ``qdot`` and
``tau`` columns; the desired motion and the estimates are ignored). In an ``.npz`` archive
a 2-D array ``q`` (samples x joints) stands for the columns ``q1``, ``q2``, .... Other names
are given by a column map (:class:`ColumnMap`, a TOML file). Rows are counted from 1 after
the header in messages.

Timestamps must not decrease. Rows with the same timestamp are averaged into one sample; a
step longer than ``gap`` (default :data:`GAP_STEPS` times the median step) splits the log
into *segments*, which are filtered and fitted separately (never interpolated across).
Non-uniform steps within a segment are handled later, by resampling onto a uniform grid
(:mod:`pinadapt.identification.signals`). Continuous joints' angles are unwrapped.
"""

from __future__ import annotations

import gzip
import itertools
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .._validation import FloatArray, as_positive_float
from ..exceptions import ConfigError, LogError, did_you_mean
from ..model.robot import Robot

#: A step longer than this many median steps splits the log into segments (default ``gap``).
GAP_STEPS = 20.0
#: Names tried for the time column.
TIME_NAMES = ("t", "time", "timestamp")
#: Seconds per unit of the time column (``time_unit`` of a column map).
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "ns": 1e-9}
#: Keys of a column map.
MAP_KEYS = ("time", "time_unit", "q", "qdot", "tau")
#: Fewest rows a log may have.
MIN_ROWS = 3
_QUANTITIES = {"q": "positions", "qdot": "velocities", "tau": "torques"}
_PATTERNS = {"q": ("q{i}", "{joint}.q", "{joint}"), "qdot": ("qdot{i}", "{joint}.qdot")}
_PATTERNS["tau"] = ("tau{i}", "{joint}.tau")


@dataclass(frozen=True)
class ColumnMap:
    """Which columns of a log hold what, for logs whose names are not pinadapt's.

    Each of ``q``, ``qdot`` and ``tau`` is either a list of column names, one per joint in the
    robot's order, or a pattern with ``{i}`` (joint number from 1), ``{i0}`` (from 0) or
    ``{joint}`` (the joint's name), e.g. ``"dq_{i0}"``. Unset entries use the default names.
    In TOML::

        time = "timestamp"
        time_unit = "ms"
        q = "q_{i0}"
        qdot = "dq_{i0}"
        tau = ["tau_J0", "tau_J1", "tau_J2", "tau_J3", "tau_J4", "tau_J5", "tau_J6"]

    Attributes:
        time: The time column.
        time_unit: Its unit: ``s`` (default), ``ms``, ``us`` or ``ns``.
        q: Position columns.
        qdot: Velocity columns.
        tau: Torque columns.
    """

    time: str | None = None
    time_unit: str = "s"
    q: str | tuple[str, ...] | None = None
    qdot: str | tuple[str, ...] | None = None
    tau: str | tuple[str, ...] | None = None

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], source: str = "column map") -> ColumnMap:
        """A column map from a table (a TOML file's content).

        Raises:
            ConfigError: An unknown key, a value of the wrong type or an unknown time unit.
        """
        values: dict[str, Any] = {}
        for key, value in data.items():
            if key not in MAP_KEYS:
                raise ConfigError(
                    source,
                    f"unknown key '{key}'{did_you_mean(key, MAP_KEYS)}; keys are: "
                    + ", ".join(MAP_KEYS),
                )
            if key in ("time", "time_unit"):
                if not isinstance(value, str):
                    raise ConfigError(source, f"'{key}' must be a string, got {value!r}")
                values[key] = value
            elif isinstance(value, str):
                values[key] = value
            elif isinstance(value, list) and all(isinstance(v, str) for v in value):
                values[key] = tuple(value)
            else:
                raise ConfigError(
                    source, f"'{key}' must be a pattern or a list of column names, got {value!r}"
                )
        unit = values.get("time_unit", "s")
        if unit not in TIME_UNITS:
            raise ConfigError(
                source,
                f"time_unit '{unit}'{did_you_mean(unit, TIME_UNITS)} is not one of "
                + ", ".join(TIME_UNITS),
            )
        return cls(**values)

    @classmethod
    def read(cls, path: str | Path) -> ColumnMap:
        """Read a column map from a TOML file (see the class docstring).

        Raises:
            ConfigError: Unreadable file, bad TOML or bad content.
        """
        from .._files import read_toml

        return cls.from_mapping(read_toml(path), str(path))

    def columns(self, kind: str, robot: Robot) -> tuple[str, ...] | None:
        """The column names of ``kind`` (``q``, ``qdot``, ``tau``) per joint, or ``None``."""
        value = getattr(self, kind)
        if value is None:
            return None
        if isinstance(value, tuple):
            return value
        return tuple(
            value.format(i=i + 1, i0=i, joint=name) for i, name in enumerate(robot.joint_names)
        )


@dataclass(frozen=True)
class Log:
    """Samples of an arm's motion and torques, in one or more segments.

    Attributes:
        t: Sample times [s], increasing within each segment (``samples``).
        q: Joint coordinates [rad, m] (``samples x nv``).
        tau: Joint torques [N·m, N] (``samples x nv``).
        qdot: Joint velocities [rad/s, m/s], or ``None`` when the log has none.
        joint_names: The joints, in the robot's order.
        segments: ``(start, stop)`` row ranges of the contiguous pieces.
        source: Where the samples come from (file names).
    """

    t: FloatArray
    q: FloatArray
    tau: FloatArray
    qdot: FloatArray | None
    joint_names: tuple[str, ...]
    segments: tuple[tuple[int, int], ...]
    source: str = field(default="log")

    @property
    def samples(self) -> int:
        """Number of samples."""
        return int(self.t.size)

    @property
    def nv(self) -> int:
        """Number of joints."""
        return int(self.q.shape[1])

    @property
    def duration(self) -> float:
        """Sum of the segments' lengths [s]."""
        return float(sum(self.t[stop - 1] - self.t[start] for start, stop in self.segments))

    @property
    def rate(self) -> float:
        """Median sampling rate [Hz]."""
        steps = np.concatenate([np.diff(self.t[a:b]) for a, b in self.segments])
        return float(1.0 / np.median(steps)) if steps.size else float("nan")

    def window(self, start: float, end: float) -> Log:
        """The samples with ``start <= t <= end`` [s] (in the log's own time).

        Raises:
            LogError: Fewer than :data:`MIN_ROWS` samples are left.
        """
        keep = (self.t >= start) & (self.t <= end)
        if np.count_nonzero(keep) < MIN_ROWS:
            raise LogError(
                self.source, f"fewer than {MIN_ROWS} samples between t = {start:g} and {end:g} s"
            )
        index = np.flatnonzero(keep)
        segments = []
        for a, b in self.segments:
            inside = index[(index >= a) & (index < b)]
            if inside.size:
                offset = int(np.searchsorted(index, inside[0]))
                segments.append((offset, offset + int(inside.size)))
        return replace(
            self,
            t=self.t[index],
            q=self.q[index],
            tau=self.tau[index],
            qdot=None if self.qdot is None else self.qdot[index],
            segments=tuple(segments),
            source=f"{self.source} [{start:g}, {end:g}] s",
        )

    def split(self, fraction: float = 0.5) -> tuple[Log, Log]:
        """The first ``fraction`` of the log's time span and the rest (e.g. fit, hold out)."""
        if not 0.0 < fraction < 1.0:
            raise LogError(self.source, f"split fraction must be in (0, 1), got {fraction}")
        t0, t1 = float(np.min(self.t)), float(np.max(self.t))
        cut = t0 + fraction * (t1 - t0)
        later = float(np.min(self.t[self.t > cut]))
        return self.window(t0, cut), self.window(later, t1)

    def summary(self) -> dict[str, Any]:
        """The log's size, for reports and ``identified.toml``."""
        return {
            "source": self.source,
            "samples": self.samples,
            "duration_s": self.duration,
            "segments": len(self.segments),
            "rate_hz": self.rate,
            "velocities": self.qdot is not None,
        }


def combine(logs: Sequence[Log]) -> Log:
    """One log holding every segment of ``logs`` (same joints; velocities if all have them).

    Raises:
        LogError: No logs, or logs of different joints.
    """
    if not logs:
        raise LogError("(none)", "no log given")
    first = logs[0]
    for log in logs[1:]:
        if log.joint_names != first.joint_names:
            raise LogError(log.source, f"its joints differ from those of '{first.source}'")
    if len(logs) == 1:
        return first
    offsets = np.cumsum([0] + [log.samples for log in logs[:-1]])
    segments = tuple(
        (int(a + offset), int(b + offset))
        for log, offset in zip(logs, offsets, strict=True)
        for a, b in log.segments
    )
    qdots = [log.qdot for log in logs]
    return Log(
        t=np.concatenate([log.t for log in logs]),
        q=np.vstack([log.q for log in logs]),
        tau=np.vstack([log.tau for log in logs]),
        qdot=None if any(v is None for v in qdots) else np.vstack(qdots),  # type: ignore[arg-type]
        joint_names=first.joint_names,
        segments=segments,
        source=" + ".join(log.source for log in logs),
    )


def read_log(
    path: str | Path,
    robot: Robot,
    *,
    columns: ColumnMap | Mapping[str, Any] | str | Path | None = None,
    gap: float | None = None,
) -> Log:
    """Read and check a log of ``robot`` (see the module docstring for the formats).

    Args:
        path: A ``.csv``, ``.tsv``, ``.txt`` (also ``.gz``) or ``.npz`` file.
        robot: The arm the log was recorded on.
        columns: A column map (a :class:`ColumnMap`, its table, or its TOML file).
        gap: Steps longer than this [s] split the log into segments; default
            :data:`GAP_STEPS` times the median step.

    Raises:
        LogError: The file cannot be read; a column is missing (the closest name is
            suggested); a value is not finite; time goes backwards; the number of joints
            differs from the robot's; fewer than :data:`MIN_ROWS` rows.
        ConfigError: The column map is invalid.
    """
    file = Path(path)
    mapping = _column_map(columns)
    names, data = _read_table(file)
    if data.shape[0] < MIN_ROWS:
        raise LogError(file, f"has {data.shape[0]} rows; at least {MIN_ROWS} are needed")
    index = _locate(file, names, robot, mapping)
    t = data[:, _time_index(index)] * TIME_UNITS[mapping.time_unit]
    arrays = {kind: None if cols is None else data[:, cols] for kind, cols in index.items()}
    _check_finite(file, names, data, index, t)
    _check_time(file, t)
    return _assemble(file, robot, t, arrays, gap)


# --------------------------------------------------------------------------- reading
def _time_index(index: dict[str, list[int] | None]) -> int:
    columns = index["time"]
    assert columns is not None
    return int(columns[0])


def _column_map(columns: ColumnMap | Mapping[str, Any] | str | Path | None) -> ColumnMap:
    if columns is None:
        return ColumnMap()
    if isinstance(columns, ColumnMap):
        return columns
    if isinstance(columns, Mapping):
        return ColumnMap.from_mapping(columns)
    return ColumnMap.read(columns)


def _read_table(file: Path) -> tuple[list[str], FloatArray]:
    """Column names and the ``rows x columns`` values of a text file or an ``.npz`` archive."""
    if not file.is_file():
        raise LogError(file, "is a directory, not a file" if file.exists() else "no such file")
    if file.suffix.lower() == ".npz":
        return _read_npz(file)
    try:
        if file.suffix.lower() == ".gz":
            with gzip.open(file, "rt", encoding="utf-8") as handle:
                text = handle.read()
        else:
            text = file.read_text(encoding="utf-8")
    except (OSError, EOFError) as error:
        reason = getattr(error, "strerror", None) or error
        raise LogError(file, f"cannot read it ({reason})") from None
    except UnicodeDecodeError:
        raise LogError(file, "is not UTF-8 text (give a .csv, .tsv, .txt, .gz or .npz)") from None
    return _parse_text(file, text)


def _parse_text(file: Path, text: str) -> tuple[list[str], FloatArray]:
    lines = [line for line in text.splitlines() if line.strip() and line.lstrip()[:1] != "#"]
    if not lines:
        raise LogError(file, "is empty")
    header = lines[0]
    delimiter = "," if "," in header else "\t" if "\t" in header else None
    names = [name.strip() for name in header.split(delimiter)]
    if all(_is_number(name) for name in names):
        raise LogError(file, "has no header: its first line must name the columns (t, q1, ...)")
    for name in names:
        if names.count(name) > 1:
            raise LogError(file, f"column '{name}' appears more than once in the header")
    body = lines[1:]
    try:
        data = np.loadtxt(body, delimiter=delimiter, ndmin=2, dtype=float)
    except ValueError:
        raise LogError(file, _bad_row(body, names, delimiter)) from None
    if data.size == 0:
        data = np.zeros((0, len(names)))
    if data.shape[1] != len(names):
        raise LogError(file, _bad_row(body, names, delimiter))
    return names, data


def _bad_row(body: list[str], names: list[str], delimiter: str | None) -> str:
    for row, line in enumerate(body, start=1):
        fields = line.split(delimiter)
        if len(fields) != len(names):
            return f"row {row} has {len(fields)} fields; the header names {len(names)} columns"
        for name, value in zip(names, fields, strict=True):
            if not _is_number(value):
                return f"row {row}, column '{name}': '{value.strip()}' is not a number"
    return "its rows cannot be read as numbers"


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _read_npz(file: Path) -> tuple[list[str], FloatArray]:
    try:
        with np.load(file, allow_pickle=False) as archive:
            arrays = {key: np.asarray(archive[key]) for key in archive.files}
    except (OSError, ValueError, EOFError) as error:
        raise LogError(file, f"is not a readable .npz archive ({error})") from None
    names: list[str] = []
    columns: list[FloatArray] = []
    for key, array in arrays.items():
        if array.ndim == 1:
            names.append(key)
            columns.append(array)
        elif array.ndim == 2:
            names.extend(f"{key}{i + 1}" for i in range(array.shape[1]))
            columns.extend(array.T)
        else:
            raise LogError(file, f"array '{key}' has {array.ndim} dimensions; 1 or 2 expected")
    lengths = {name: column.shape[0] for name, column in zip(names, columns, strict=True)}
    if len(set(lengths.values())) > 1:
        detail = ", ".join(f"'{k}' {v}" for k, v in lengths.items())
        raise LogError(file, f"its arrays have different numbers of rows ({detail})")
    try:
        data = np.column_stack(columns).astype(float) if columns else np.zeros((0, 0))
    except (TypeError, ValueError):
        raise LogError(file, "holds arrays that are not numbers") from None
    return names, data


# --------------------------------------------------------------------------- columns
def _locate(
    file: Path, names: list[str], robot: Robot, mapping: ColumnMap
) -> dict[str, list[int] | None]:
    """The column index of the time and of each joint's position, velocity and torque."""
    where = {name: k for k, name in enumerate(names)}
    index: dict[str, list[int] | None] = {"time": [_time_column(file, names, where, mapping)]}
    for kind in ("q", "qdot", "tau"):
        given = mapping.columns(kind, robot)
        if given is not None:
            index[kind] = _mapped(file, names, where, robot, kind, given)
        else:
            index[kind] = _default(file, names, where, robot, kind)
    return index


def _time_column(file: Path, names: list[str], where: dict[str, int], mapping: ColumnMap) -> int:
    if mapping.time is not None:
        if mapping.time not in where:
            raise LogError(file, _missing(mapping.time, names, "the time"))
        return where[mapping.time]
    for name in TIME_NAMES:
        if name in where:
            return where[name]
    guess = next((did_you_mean(n, names) for n in TIME_NAMES if did_you_mean(n, names)), "")
    raise LogError(
        file,
        f"has no time column: expected one named {', '.join(repr(n) for n in TIME_NAMES)}{guess}"
        ' (or name it in a column map: time = "...")',
    )


def _missing(name: str, names: list[str], what: str) -> str:
    shown = ", ".join(names[:12]) + (f", ... ({len(names) - 12} more)" if len(names) > 12 else "")
    return f"no column '{name}' for {what}{did_you_mean(name, names)}; columns are: {shown}"


def _mapped(
    file: Path,
    names: list[str],
    where: dict[str, int],
    robot: Robot,
    kind: str,
    given: tuple[str, ...],
) -> list[int]:
    if len(given) != robot.nv:
        raise LogError(
            file,
            f"the column map names {len(given)} {_QUANTITIES[kind]} columns; "
            f"'{robot.name}' has {robot.nv} joints",
        )
    out = []
    for joint, name in zip(robot.joint_names, given, strict=True):
        if name not in where:
            what = f"the {_QUANTITIES[kind]} of joint '{joint}'"
            raise LogError(file, _missing(name, names, what))
        out.append(where[name])
    return out


def _default(
    file: Path, names: list[str], where: dict[str, int], robot: Robot, kind: str
) -> list[int] | None:
    found: list[int | None] = []
    for i, joint in enumerate(robot.joint_names):
        candidates = [p.format(i=i + 1, joint=joint) for p in _PATTERNS[kind]]
        found.append(next((where[c] for c in candidates if c in where), None))
    missing = [j for j, k in zip(robot.joint_names, found, strict=True) if k is None]
    numbers = sorted(
        int(m.group(1)) for m in (re.fullmatch(rf"{kind}(\d+)", n) for n in names) if m
    )
    if not missing:
        if numbers and numbers[-1] > robot.nv:
            _wrong_count(file, robot, kind, numbers)
        return [int(k) for k in found if k is not None]
    if kind == "qdot" and len(missing) == robot.nv:
        return None  # velocities are optional
    if kind == "qdot":
        raise LogError(
            file,
            f"has velocities for some joints but not for {', '.join(missing)}: give all or none",
        )
    i = robot.joint_names.index(missing[0])
    candidates = [p.format(i=i + 1, joint=missing[0]) for p in _PATTERNS[kind]]
    hint = next((did_you_mean(c, names) for c in candidates if did_you_mean(c, names)), "")
    if numbers and not hint:
        _wrong_count(file, robot, kind, numbers)
    raise LogError(
        file,
        f"has no {_QUANTITIES[kind]} for joint '{missing[0]}': expected a column "
        + " or ".join(repr(c) for c in candidates)
        + f"{hint} (or name them in a column map)",
    )


def _wrong_count(file: Path, robot: Robot, kind: str, numbers: list[int]) -> None:
    """Numbered columns (``q1..qm``) that do not number the robot's joints."""
    listed = f"{kind}{numbers[0]}..{kind}{numbers[-1]}" if len(numbers) > 1 else f"{kind}1"
    raise LogError(
        file,
        f"has {_QUANTITIES[kind]} of {len(numbers)} joints ({listed}); '{robot.name}' has "
        f"{robot.nv} joints ({', '.join(robot.joint_names)})",
    )


# --------------------------------------------------------------------------- checks
def _check_finite(
    file: Path,
    names: list[str],
    data: FloatArray,
    index: dict[str, list[int] | None],
    t: FloatArray,
) -> None:
    used = [k for cols in index.values() if cols is not None for k in cols]
    bad = ~np.isfinite(data[:, used])
    if not np.any(bad):
        return
    row, column = np.argwhere(bad)[0]
    when = f" (t = {t[row]:g} s)" if np.isfinite(t[row]) else ""
    value = data[row, used[column]]
    raise LogError(
        file, f"column '{names[used[column]]}' is {value} at row {row + 1}{when}: not finite"
    )


def _check_time(file: Path, t: FloatArray) -> None:
    steps = np.diff(t)
    if np.any(steps < 0.0):
        row = int(np.flatnonzero(steps < 0.0)[0]) + 1
        raise LogError(
            file,
            f"time goes backwards at row {row + 1} (t = {t[row]:g} s after {t[row - 1]:g} s)",
        )
    if t[-1] <= t[0]:
        raise LogError(file, "all its rows have the same time")


def _assemble(
    file: Path,
    robot: Robot,
    t: FloatArray,
    arrays: dict[str, FloatArray | None],
    gap: float | None,
) -> Log:
    """Average rows of equal time, unwrap continuous joints, split at gaps."""
    times, start = np.unique(t, return_index=True)
    counts = np.diff(np.append(start, t.size))[:, None]

    def merged(values: FloatArray | None) -> FloatArray | None:
        if values is None:
            return None
        return np.asarray(np.add.reduceat(values, start, axis=0) / counts, dtype=float)

    q, qdot, tau = (merged(arrays[k]) for k in ("q", "qdot", "tau"))
    assert q is not None
    assert tau is not None
    for j, joint in enumerate(robot.joints):
        if joint.kind == "continuous":
            q[:, j] = np.unwrap(q[:, j])
    steps = np.diff(times)
    limit = GAP_STEPS * float(np.median(steps)) if gap is None else as_positive_float("gap", gap)
    cuts = np.flatnonzero(steps > limit) + 1
    bounds = np.concatenate(([0], cuts, [times.size]))
    segments = tuple((int(a), int(b)) for a, b in itertools.pairwise(bounds))
    return Log(
        t=times,
        q=q,
        tau=tau,
        qdot=qdot,
        joint_names=robot.joint_names,
        segments=segments,
        source=str(file),
    )

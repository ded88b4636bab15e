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
are given by a column map (:class:`~.columns.ColumnMap`, a TOML file). Rows are counted from
1 after the header in messages.

Timestamps must not decrease. Rows with the same timestamp are averaged into one sample; a
step longer than ``gap`` (default :data:`GAP_STEPS` times the median step) splits the log
into *segments*, which are filtered and fitted separately (never interpolated across).
Non-uniform steps within a segment are handled later, by resampling onto a uniform grid
(:mod:`pinadapt.identification.signals`). Continuous joints' angles are unwrapped.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .._validation import FloatArray, as_positive_float
from ..exceptions import LogError
from ..model.robot import Robot
from .columns import TIME_UNITS, ColumnMap, column_map, locate
from .tables import read_table

#: A step longer than this many median steps splits the log into segments (default ``gap``).
GAP_STEPS = 20.0
#: Fewest rows a log may have.
MIN_ROWS = 3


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
    mapping = column_map(columns)
    names, data = read_table(file)
    if data.shape[0] < MIN_ROWS:
        raise LogError(file, f"has {data.shape[0]} rows; at least {MIN_ROWS} are needed")
    index = locate(file, names, robot, mapping)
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

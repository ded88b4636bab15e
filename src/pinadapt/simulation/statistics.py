"""Statistics of a finished run over time windows, from its log.

The run's :class:`~pinadapt.simulation.loop.Summary` keeps statistics over every RK4 step
(before and after the payload). A user often wants others: how well the arm tracks over
the last second, or between two events. They are computed here from the logged rows, so
they use the logging rate (every step unless the run was logged sparser).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .._validation import FloatArray, as_finite_float
from ..exceptions import InvalidValueError

if TYPE_CHECKING:  # the loop imports Pinocchio; these statistics need only the arrays
    from .loop import SimulationResult

#: Length of the default window, the end of the run [s].
DEFAULT_WINDOW = 1.0


@dataclass(frozen=True)
class WindowStatistics:
    """Tracking error over a time window ``[start, end]`` (both ends included).

    Attributes:
        start: Start of the window [s].
        end: End of the window [s].
        rms: RMS of each joint's error :math:`e_i` over the logged samples [rad, m]
            (NaN when no sample falls in the window).
        max_abs: Largest :math:`|e_i|` per joint [rad, m] (NaN when no sample).
        samples: Number of logged samples in the window.
    """

    start: float
    end: float
    rms: FloatArray
    max_abs: FloatArray
    samples: int

    def as_dict(self) -> dict[str, object]:
        """JSON-ready dictionary."""
        return {
            "start": self.start,
            "end": self.end,
            "rms": self.rms.tolist(),
            "max_abs": self.max_abs.tolist(),
            "samples": self.samples,
        }


def check_windows(windows: Iterable[Sequence[float]]) -> list[tuple[float, float]]:
    """The windows as ``(start, end)`` pairs of finite times with ``start < end``.

    Raises:
        InvalidValueError: A window is not two finite times in increasing order.
    """
    checked = []
    for window in windows:
        if len(window) != 2:
            raise InvalidValueError("window", f"must be two times START END [s], got {window!r}")
        start = as_finite_float("window start", window[0])
        end = as_finite_float("window end", window[1])
        if not start < end:
            raise InvalidValueError("window", f"must have START < END, got [{start:g}, {end:g}]")
        checked.append((start, end))
    return checked


def default_window(t_final: float) -> tuple[float, float]:
    """The last :data:`DEFAULT_WINDOW` seconds of a run lasting ``t_final`` [s] (or all of it)."""
    start = round(max(0.0, t_final - DEFAULT_WINDOW), 9)
    return (start, t_final)


def window_statistics(
    result: SimulationResult, windows: Iterable[Sequence[float]] | None = None
) -> list[WindowStatistics]:
    """RMS and largest :math:`|e|` per joint over each window, from the logged rows.

    Args:
        result: A run (partial runs too).
        windows: ``(start, end)`` pairs [s]; default the last second of the run.

    Raises:
        InvalidValueError: A window is not two finite times in increasing order.
    """
    t, e = result.t, result.e
    t_final = float(t[-1]) if t.size else 0.0
    pairs = check_windows(windows) if windows is not None else [default_window(t_final)]
    out = []
    # A little slack, so that a window edge on a logged time counts despite round-off in k·dt.
    slack = 1e-9 * max(1.0, abs(t_final))
    for start, end in pairs:
        inside = (t >= start - slack) & (t <= end + slack)
        rows = e[inside]
        if rows.shape[0]:
            rms = np.sqrt(np.mean(rows * rows, axis=0))
            peak = np.max(np.abs(rows), axis=0)
        else:
            rms = peak = np.full(e.shape[1], math.nan)
        out.append(WindowStatistics(start, end, rms, peak, int(rows.shape[0])))
    return out

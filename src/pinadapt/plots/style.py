"""The style every plot shares: figures, colours, log axes that start where the data are, saving.

A log axis starts at :func:`log_floor`, not at the round-off of :math:`e(0) = 0`; no axis
label is cut at the left edge (:func:`save` widens the margin where tick labels need it).
matplotlib is imported on use.
"""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Any

import numpy as np

from .._files import atomic_open

#: Most points per curve in the plots: more than a PNG can show.
PLOT_POINTS = 2000
#: Percentile of the positive values a log axis starts below (see :func:`log_floor`).
LOG_FLOOR_PERCENTILE = 1.0


def log_floor(t: np.ndarray, values: np.ndarray, *, settle: float = 1.0) -> float | None:
    """Where a log axis of ``values`` (rows at times ``t``) should start, ``None`` if nowhere.

    A run starts on its reference, :math:`e(0) = 0`, and the first steps' errors (like a
    signal's zero crossings) reach down to round-off: autoscaled, a log axis spans 1e-16 to
    1e-2 and squashes the curves into its top decades. The floor is half the
    :data:`LOG_FLOOR_PERCENTILE`-th percentile of the positive values after the first
    ``settle`` seconds (at most a tenth of the run), so the curves fill the axes and only the
    deepest dips leave them.
    """
    times = np.asarray(t, dtype=float)
    rows = np.asarray(values, dtype=float).reshape(times.size, -1)
    if times.size == 0:
        return None
    start = times[0] + min(settle, 0.1 * (times[-1] - times[0]))
    for chosen in (rows[times >= start], rows):
        positive = chosen[np.isfinite(chosen) & (chosen > 0)]
        if positive.size:
            return 0.5 * float(np.percentile(positive, LOG_FLOOR_PERCENTILE))
    return None


def floor_log_axis(ax: Any, t: np.ndarray, values: np.ndarray) -> None:
    """``ax``'s log y axis from :func:`log_floor` to the largest value (5 % margin above)."""
    floor = log_floor(t, values)
    finite = np.asarray(values, dtype=float)
    finite = finite[np.isfinite(finite)]
    if floor is None or not finite.size:
        return
    top = max(float(np.max(finite)), floor)
    upper = top * (top / floor) ** 0.05 if top > floor else 10.0 * floor
    if floor > 0.0 and np.isfinite(upper):  # a floor that underflowed leaves the autoscale
        ax.set_ylim(floor, upper)


def fit_left(figure: Any, pad_px: float = 4.0) -> None:
    """Widen the figure's left margin until no axes' tick or axis label is cut off."""
    axes = figure.get_axes()
    if not axes:
        return
    renderer = figure.canvas.get_renderer()
    x0 = min(ax.get_tightbbox(renderer).x0 for ax in axes)
    if x0 < pad_px:
        width = figure.get_figwidth() * figure.dpi
        figure.subplots_adjust(left=figure.subplotpars.left + (pad_px - x0) / width)


def palette(n: int) -> list[Any]:
    """``n`` distinct colours (tab10, then a continuous map beyond ten)."""
    from matplotlib import colormaps

    if n <= 10:
        return [f"C{i}" for i in range(n)]
    cmap = colormaps["tab20"]
    return [cmap(i % 20) for i in range(n)]


def new_figure(width: float, height: float) -> Any:
    """A matplotlib figure of ``width`` x ``height`` inches (no pyplot state)."""
    from matplotlib.figure import Figure  # lazy: matplotlib is slow to import

    return Figure(figsize=(width, height), dpi=100)


def save(figure: Any, path: str | Path) -> Path:
    """Write ``figure`` as a PNG atomically, its left margin widened so no label is cut."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(figure)
    fit_left(figure)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", pil_kwargs={"compress_level": 1})  # fast, ~10% larger
    with atomic_open(path, "wb") as file:
        file.write(buffer.getvalue())
    return Path(path)


def thin(size: int) -> np.ndarray:
    """Indices of at most :data:`PLOT_POINTS` of ``size`` rows, the last one kept."""
    step = max(1, math.ceil(size / PLOT_POINTS))
    index = np.arange(0, size, step)
    if size and index[-1] != size - 1:
        index = np.append(index, size - 1)
    return index

"""``sweep.png``: the figures of a sweep against its swept settings.

- one swept setting: the figures against it (lines), failed scenarios marked;
- two grid settings: heat maps of the tracking error and the parameter error (means over
  the ``ok`` scenarios of a cell), failed cells crossed;
- otherwise: the tracking error against each swept setting (points).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..scenario import FIGURES, KEYS, NUMBER
from .spec import SweepSpec

#: Figures of the line plots, in panel order.
_PANELS = ("final_error", "peak_tau", "parameter_error")


def plot_sweep(path: Path, columns: Mapping[str, Any], spec: SweepSpec) -> Path:
    """Draw ``columns`` (typed sweep columns) of ``spec`` into ``path``."""
    from matplotlib.figure import Figure

    from ..plots.style import save as _save

    swept = spec.swept
    main = "rms_after" if np.isfinite(columns["rms_after"]).any() else "rms_before"
    figure = Figure(figsize=(11.0, 4.8), dpi=100, layout="constrained")
    if len(swept) == 1:
        _lines(figure, columns, swept[0], (main, *_PANELS))
    elif len(swept) == 2 and not spec.random:
        _heat_maps(figure, columns, spec, (main, "parameter_error"))
    else:
        _points(figure, columns, swept, main)
    figure.suptitle(f"Sweep of {spec.source}: {len(columns['id'])} scenarios")
    return _save(figure, path)


def axis_label(key: str) -> str:
    """``label [unit]`` of a setting or a figure."""
    if key in FIGURES:
        label, unit = FIGURES[key]
    else:
        label, unit = KEYS[key].label, KEYS[key].unit
    return f"{label} [{unit}]" if unit else label


def _positions(values: Any, key: str) -> tuple[np.ndarray, list[str] | None]:
    """X positions of ``values``: themselves for numbers, category indices otherwise."""
    if KEYS[key].kind == NUMBER:
        return np.asarray(values, dtype=float), None
    names = list(dict.fromkeys(str(v) for v in values))
    return np.array([names.index(str(v)) for v in values], dtype=float), names


def _log_scale(values: np.ndarray) -> bool:
    finite = values[np.isfinite(values)]
    return bool(finite.size and finite.min() > 0 and finite.max() > 20 * finite.min())


def _mark_failures(axes: Any, x: np.ndarray, status: np.ndarray) -> None:
    for name, color in (("diverged", "tab:red"), ("error", "black")):
        bad = status == name
        if bad.any():
            axes.plot(
                x[bad],
                np.zeros(int(bad.sum())),
                "x",
                color=color,
                markersize=9,
                transform=axes.get_xaxis_transform(),
                clip_on=False,
                label=name,
                linestyle="none",
            )


def _dress(
    axes: Any, key: str, name: str, x: Any, shown: Any, categories: Sequence[str] | None
) -> None:
    """Labels, category ticks or log scales (where the values span decades), grid, legend."""
    axes.set_xlabel(axis_label(key))
    axes.set_ylabel(axis_label(name))
    if categories is not None:
        axes.set_xticks(range(len(categories)), categories, rotation=30)
    elif _log_scale(x):
        axes.set_xscale("log")
    if _log_scale(shown):
        axes.set_yscale("log")
    axes.grid(True, alpha=0.4)
    axes.legend(fontsize="small")


def _lines(figure: Any, columns: Mapping[str, Any], key: str, names: Sequence[str]) -> None:
    x, categories = _positions(columns[key], key)
    order = np.argsort(x, kind="stable")
    status = columns["status"]
    ok = status[order] == "ok"
    for index, name in enumerate(names):
        axes = figure.add_subplot(1, len(names), index + 1)
        y = columns[name][order]
        axes.plot(x[order][ok], y[ok], "o-", markersize=4, label=f"ok ({int(ok.sum())})")
        _mark_failures(axes, x[order], status[order])
        _dress(axes, key, name, x, y[ok], categories)


def _cell_values(spec: SweepSpec, key: str) -> list[Any]:
    """Grid values of ``key`` as they appear in the typed columns."""
    if KEYS[key].kind is list:
        return [json.dumps(v) for v in spec.grid[key]]
    return list(spec.grid[key])


def _heat_maps(
    figure: Any, columns: Mapping[str, Any], spec: SweepSpec, names: Sequence[str]
) -> None:
    from matplotlib.colors import LogNorm

    x_key, y_key = spec.swept
    xs, ys = _cell_values(spec, x_key), _cell_values(spec, y_key)
    status = columns["status"]
    for index, name in enumerate(names):
        axes = figure.add_subplot(1, len(names), index + 1)
        grid = np.full((len(ys), len(xs)), math.nan)
        failed = np.zeros(grid.shape, dtype=bool)
        for i, y in enumerate(ys):
            for j, x in enumerate(xs):
                cell = (columns[x_key] == x) & (columns[y_key] == y)
                values = columns[name][cell & (status == "ok")]
                values = values[np.isfinite(values)]
                if values.size:
                    grid[i, j] = float(values.mean())
                failed[i, j] = bool((cell & (status != "ok")).any())
        norm = LogNorm() if _log_scale(grid.ravel()) else None
        image = axes.imshow(grid, origin="lower", aspect="auto", cmap="viridis", norm=norm)
        figure.colorbar(image, ax=axes, label=axis_label(name))
        rows, cols = np.nonzero(failed)
        if rows.size:
            axes.plot(cols, rows, "x", color="tab:red", markersize=12, label="diverged or error")
            axes.legend(fontsize="small", loc="upper right")
        if grid.size <= 144:
            for (i, j), value in np.ndenumerate(grid):
                if np.isfinite(value):
                    dark = float(image.norm(value)) < 0.6  # viridis is dark at the low end
                    color = "white" if dark else "black"
                    axes.text(j, i, f"{value:.3g}", ha="center", va="center", fontsize=7,
                              color=color)  # fmt: skip
        axes.set_xticks(range(len(xs)), [_tick(v) for v in xs], rotation=30)
        axes.set_yticks(range(len(ys)), [_tick(v) for v in ys])
        axes.set_xlabel(axis_label(x_key))
        axes.set_ylabel(axis_label(y_key))
        axes.set_title(FIGURES[name][0])


def _points(figure: Any, columns: Mapping[str, Any], swept: Sequence[str], main: str) -> None:
    status = columns["status"]
    ok = status == "ok"
    shown = list(swept[:4])
    for index, key in enumerate(shown):
        axes = figure.add_subplot(1, len(shown), index + 1)
        x, categories = _positions(columns[key], key)
        y = columns[main]
        axes.plot(x[ok], y[ok], "o", markersize=3, alpha=0.7, label=f"ok ({int(ok.sum())})")
        _mark_failures(axes, x, status)
        _dress(axes, key, main, x, y[ok], categories)


def _tick(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)

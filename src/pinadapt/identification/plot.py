"""The plots of an identification, drawn for the practitioner who checks it.

- ``torques.png``: per joint (rows) and log (columns), the filtered measured torque and the
  model's filtered prediction, each panel titled with its RMS error [N·m] and relative error.
- ``residuals.png``: per joint, the filtered measured minus predicted torque on each log, with
  the fit's residual deviation :math:`\\pm\\hat\\sigma_i` marked.
- ``parameters.png``: each parameter's standard deviation relative to its size (log scale),
  poorly identified ones in red.
- ``online.png``: the composite law's estimate along the log, each parameter's distance to the
  batch estimate relative to its size, converging (``--online composite``).

matplotlib is imported on use (figures, no pyplot state); files are written atomically.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._files import atomic_open
from ..model.base_parameters import short_name
from .log import Log
from .result import Identification

#: Most points per curve.
PLOT_POINTS = 3000
_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink")


def plot_torques(
    path: str | Path, identification: Identification, logs: Sequence[tuple[str, Log]]
) -> Path:
    """Filtered measured vs predicted torque per joint and log (``torques.png``)."""
    n = identification.model.nv
    figure = _figure(4.2 * len(logs) + 1.0, 1.7 * n + 1.0)
    axes = figure.subplots(n, len(logs), sharex="col", squeeze=False)
    for c, (label, log) in enumerate(logs):
        t, measured, predicted = identification.comparison(log)
        rms = np.sqrt(np.mean((measured - predicted) ** 2, axis=0))
        relative = rms / np.maximum(np.sqrt(np.mean(measured**2, axis=0)), 1e-300)
        index = _thin(t.size)
        for i in range(n):
            ax = axes[i, c]
            ax.plot(t[index], measured[index, i], color="0.3", linewidth=1.0, label="measured")
            ax.plot(
                t[index],
                predicted[index, i],
                color="tab:red",
                linewidth=0.9,
                linestyle="--",
                label="predicted",
            )
            ax.set_title(
                f"{identification.model.joint_names[i]} ({label}): RMS "
                f"{rms[i]:.3g} N·m, {100 * relative[i]:.1f} %",
                fontsize=8,
            )
            ax.tick_params(labelsize=7)
            if c == 0:
                ax.set_ylabel("τ [N·m]", fontsize=8)
        axes[-1, c].set_xlabel("t [s]", fontsize=8)
    axes[0, -1].legend(loc="upper right", fontsize=7)
    figure.suptitle(
        f"{identification.model.robot.name}: torques after the "
        f"{identification.cutoff:g} Hz zero-phase filter"
    )
    return _save(figure, path)


def plot_residuals(
    path: str | Path, identification: Identification, logs: Sequence[tuple[str, Log]]
) -> Path:
    """Filtered measured minus predicted torque per joint, all logs (``residuals.png``)."""
    n = identification.model.nv
    figure = _figure(10.0, 1.5 * n + 1.0)
    axes = figure.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    for c, (label, log) in enumerate(logs):
        t, measured, predicted = identification.comparison(log)
        index = _thin(t.size)
        for i in range(n):
            axes[i].plot(
                t[index],
                (measured - predicted)[index, i],
                linewidth=0.8,
                color=_COLOURS[c % len(_COLOURS)],
                label=label,
            )
    for i in range(n):
        sigma = float(identification.noise[i])
        axes[i].axhspan(-sigma, sigma, color="0.85", zorder=0)
        axes[i].set_ylabel(f"{identification.model.joint_names[i]}\n[N·m]", fontsize=7)
        axes[i].tick_params(labelsize=7)
    axes[0].legend(loc="upper right", fontsize=7, title="grey: ±σ of the fit", title_fontsize=7)
    axes[-1].set_xlabel("t [s]")
    figure.suptitle("residuals: filtered measured − predicted torque")
    return _save(figure, path)


def plot_parameters(path: str | Path, identification: Identification) -> Path:
    """Each parameter's standard deviation relative to its size (``parameters.png``)."""
    names = identification.names
    sigma = np.sqrt(np.maximum(np.diag(identification.covariance), 0.0))
    relative = 100.0 * sigma / identification.assessment.scales
    poor = set(identification.poorly_identified)
    figure = _figure(max(8.0, 0.2 * len(names) + 2.0), 5.0)
    ax = figure.subplots()
    colours = ["tab:red" if name in poor else "tab:blue" for name in names]
    ax.bar(np.arange(len(names)), np.maximum(relative, 1e-4), color=colours)
    ax.set_yscale("log")
    ax.axhline(10.0, color="k", linestyle="--", linewidth=0.8, label="10 % of the size")
    ax.set_xticks(np.arange(len(names)))
    ax.set_xticklabels([short_name(name) for name in names], rotation=90, fontsize=6)
    ax.set_ylabel("σ / size [%]")
    ax.set_title(
        f"{len(poor)} of {len(names)} parameters poorly identified (red: unexcited, or σ over "
        f"10 % of the size); condition number {identification.condition_number:.3g}",
        fontsize=9,
    )
    ax.legend(fontsize=8)
    return _save(figure, path)


def plot_online(path: str | Path, identification: Identification, estimate: Any) -> Path:
    """The online estimate's distance to the batch one, per parameter (``online.png``)."""
    sizes = identification.assessment.scales
    distance = (estimate.theta - identification.theta[None, :]) / sizes[None, :]
    excited = np.array(
        [
            identification.excited_error(theta)
            for theta in estimate.theta[:: max(1, len(estimate.t) // 400)]
        ]
    )
    figure = _figure(10.0, 6.5)
    top, bottom = figure.subplots(2, 1, sharex=True)
    index = _thin(estimate.t.size)
    top.plot(estimate.t[index], distance[index], linewidth=0.6)
    top.set_ylim(-1.0, 1.0)
    top.set_ylabel("(θ̂(t) − θ_batch) / size")
    top.set_title("composite law along the log: every parameter")
    sampled = estimate.t[:: max(1, len(estimate.t) // 400)]
    bottom.semilogy(sampled, np.maximum(excited, 1e-6), color="tab:red")
    bottom.axhline(0.05, color="k", linestyle="--", linewidth=0.8, label="5 %")
    bottom.set_ylabel("largest error along an\nexcited direction")
    bottom.set_xlabel("t [s]")
    bottom.legend(fontsize=8)
    return _save(figure, path)


def _figure(width: float, height: float) -> Any:
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def _save(figure: Any, path: str | Path) -> Path:
    target = Path(path)
    with atomic_open(target, "wb") as file:
        figure.savefig(file, format="png", dpi=100)
    return target


def _thin(size: int) -> slice:
    return slice(None, None, max(1, size // PLOT_POINTS))

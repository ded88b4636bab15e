"""``excitation.png``: the spectrum of the normalised information matrix, and its windows."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .._files import atomic_open
from ..model.base_parameters import short_name
from .diagnostics import Excitation


def plot_excitation(excitation: Excitation, path: str | Path, *, title: str = "") -> Path:
    """Draw ``excitation`` to ``path`` (PNG): eigenvalues (log scale) and sliding windows.

    Left: every eigen-direction of :math:`\\bar W`, weakest first, labelled with the parameter
    that dominates it; red below the threshold. Right: the smallest eigenvalue in each
    sliding window over time (persistent excitation holds where it stays above the line).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure  # no pyplot: no global state, a lighter import
    from matplotlib.patches import Patch

    ex = excitation
    n = len(ex.directions)
    fig = Figure(figsize=(max(9.0, 4.0 + 0.22 * n), 4.8))
    FigureCanvasAgg(fig)
    left, right = fig.subplots(1, 2, gridspec_kw={"width_ratios": [2.2, 1]})
    positive = ex.eigenvalues[ex.eigenvalues > 0]
    floor = max(ex.threshold * 1e-4, float(np.min(positive, initial=1.0)) / 10)
    values = np.maximum(ex.eigenvalues, floor)
    colours = ["tab:blue" if d.excited else "tab:red" for d in ex.directions]
    base = floor / 10
    left.bar(np.arange(n), values - base, color=colours, bottom=base)
    left.set_yscale("log")
    left.axhline(
        ex.threshold,
        color="k",
        linestyle="--",
        label=(
            f"threshold {ex.threshold:g}: a 100 % parameter error along the direction\n"
            f"changes the torques by {np.sqrt(ex.threshold):.0%} of their RMS (below: unexcited)"
        ),
    )
    handles, _ = left.get_legend_handles_labels()
    handles += [Patch(color="tab:blue", label="excited"), Patch(color="tab:red", label="unexcited")]
    left.set_xticks(np.arange(n))
    left.set_xticklabels([short_name(d.names[0]) for d in ex.directions], rotation=90, fontsize=7)
    left.set_ylabel("normalised eigenvalue of W (relative torque energy)")
    left.set_xlabel("eigen-direction, weakest first (labelled by its dominant parameter)")
    left.set_title(
        f"condition number {ex.condition_number:.3g}; "
        f"{len(ex.unexcited)} of {len(ex.names)} base parameters unexcited"
    )
    left.legend(handles=handles, loc="upper left", fontsize=8)
    windows = ex.window_eigenvalues
    window_floor = max(float(np.min(windows[windows > 0], initial=ex.threshold)) / 2, 1e-300)
    right.semilogy(
        ex.window_starts + 0.5 * ex.window_s,
        np.maximum(windows, window_floor),
        marker="o",
        label=f"smallest eigenvalue in a {ex.window_s:g} s window",
    )
    right.axhline(ex.threshold, color="k", linestyle="--", label="threshold")
    right.set_xlabel("window centre [s]")
    right.set_title("persistent excitation over time")
    right.legend(loc="best", fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    target = Path(path)
    with atomic_open(target, "wb") as file:  # zlib level 1: fast, about 10 % larger
        fig.savefig(file, format="png", dpi=110, pil_kwargs={"compress_level": 1})
    return target

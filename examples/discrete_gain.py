"""The lesson's Problem 6: adaptation gain Γ against control period h in a digital loop.

The continuous-time proof gives V̇ = -sᵀK_D s ≤ 0 for any Γ, but a digital controller updates
θ̂_{k+1} = θ̂_k - hΓY_kᵀs_k (the lesson's Euler form): the effective step is hΓ, and past some
Γ for a given h the update overshoots and the loop loses tracking or diverges. This script
runs the lesson's experiment (θ-space plant, its gains with Γ scaled, its payload step) with
the deployable controller sampled at period h, over a grid of Γ scales and periods, and draws
the after-payload RMS tracking error (a cross where the run diverged): the stability boundary
the lesson describes in words.

    python examples/discrete_gain.py [--out DIR] [--t-final T] [--quick]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path

import numpy as np

from pinadapt import lesson_experiment
from pinadapt.control.controller import SlotineLi
from pinadapt.control.digital import Sampling
from pinadapt.exceptions import DivergenceError

#: Γ = scale x the lesson's Γ.
SCALES = (1.0, 1e2, 1e3, 1e4, 1e5, 1e6)
#: Control periods h [s] (whole numbers of the 1 ms plant step).
PERIODS = (0.001, 0.005, 0.01, 0.02, 0.04)


def after_rms(scale: float, period: float, t_final: float) -> float:
    """Norm of the after-payload RMS tracking error [rad], ``inf`` if the run diverged."""
    base = lesson_experiment(t_final=t_final)
    c = base.controller
    controller = SlotineLi(
        c.parameterization,
        Lambda=c.Lambda,
        K_D=c.K_D,
        Gamma=scale * c.Gamma,
        lower=c.lower,
        upper=c.upper,
    )
    experiment = dataclasses.replace(base, controller=controller, sampling=Sampling(1.0 / period))
    try:
        summary = experiment.run(lyapunov=False).summary
    except DivergenceError:
        return math.inf
    rms = summary.rms_after if summary.rms_after is not None else summary.rms_before
    return float(np.linalg.norm(rms))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("pinadapt-runs/example-discrete-gain"))
    parser.add_argument("--t-final", type=float, default=8.0)
    parser.add_argument("--quick", action="store_true", help="a 2 x 2 grid")
    args = parser.parse_args(argv)
    scales = SCALES[::5] if args.quick else SCALES
    periods = PERIODS[::4] if args.quick else PERIODS
    grid = np.array([[after_rms(g, h, args.t_final) for g in scales] for h in periods])
    print("after-payload RMS error [rad] (inf: diverged); rows h [s], columns Γ scale")
    print("h \\ Γ x " + " ".join(f"{g:>10g}" for g in scales))
    for h, row in zip(periods, grid, strict=True):
        print(f"{h:<8g} " + " ".join(f"{x:>10.4g}" for x in row))
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    plot(out / "discrete_gain.png", grid, scales, periods)
    print(f"Wrote {out / 'discrete_gain.png'}")


def plot(
    path: Path, grid: np.ndarray, scales: tuple[float, ...], periods: tuple[float, ...]
) -> None:
    """After-payload RMS against Γ scale, one curve per period; crosses where it diverged."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(7, 4.5))
    ceiling = np.nanmax(np.where(np.isfinite(grid), grid, np.nan)) * 3.0
    for h, row in zip(periods, grid, strict=True):
        finite = np.isfinite(row)
        line = axes.loglog(np.array(scales)[finite], row[finite], "o-", label=f"h = {h * 1e3:g} ms")
        diverged = np.array(scales)[~finite]
        if diverged.size:
            color = line[0].get_color()
            axes.loglog(diverged, np.full(diverged.size, ceiling), "x", color=color, ms=10)
    axes.set_xlabel("Γ / Γ_lesson")
    axes.set_ylabel("RMS tracking error after payload [rad]")
    axes.set_title("Problem 6: discrete adaptation, Γ against h (x: diverged)")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend()
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


if __name__ == "__main__":
    main()

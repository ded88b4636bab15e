"""The lesson's payload experiment through the Python API.

Replays Chapter 25 Lesson 1 exactly (θ-space closed-form plant and regressor, the lesson's
gains, bounds, initial estimate and payload step at t = 3 s), checks the lesson's Problem 4
(the torque at t = 0), and writes the two plots.

    python examples/lesson_replay.py [--out DIR] [--t-final T]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pinadapt import lesson_experiment
from pinadapt.plots import plot_parameters, plot_tracking


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("pinadapt-runs/example-lesson"))
    parser.add_argument("--t-final", type=float, default=8.0)
    args = parser.parse_args(argv)

    experiment = lesson_experiment(t_final=args.t_final)
    result = experiment.run()
    summary = result.summary

    print("tau(0) =", result.tau[0], "(the lesson's Problem 4: [29.575, 42.5375])")
    assert np.allclose(result.tau[0], [29.575, 42.5375])
    print("RMS error before the payload:", summary.rms_before)
    print("RMS error after the payload: ", summary.rms_after)
    print("final estimate:", summary.theta_hat_final)
    print("true parameters at the end:", summary.theta_true_final)
    print("largest rise of V between steps (no payload jump):", summary.lyapunov_max_rise)

    out = args.out

    out.mkdir(parents=True, exist_ok=True)
    plot_tracking(out / "tracking.png", result)
    plot_parameters(out / "parameters.png", result)
    print(f"plots in {out}/")


if __name__ == "__main__":
    main()

"""``pinadapt replay``: the lesson's experiment, exactly or on the physical 2R."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from ..control.adaptation.options import LawOptions
from ..exceptions import InvalidValueError
from ..scenario import experiment_options
from ..settings import SETTINGS
from ..simulation.hardware import with_loop
from ..simulation.options import LoopOptions
from ..simulation.statistics import check_windows
from .common import (
    add_output_flags,
    check_html_target,
    check_viewer,
    finish_run,
    load_robot,
    output_folder,
    pad,
    print_files,
    print_setup,
    print_summary,
    run_simulation,
    summary_dict,
    visualize,
)
from .flags import add_setting_flags, given
from .laws import add_law_option, parse_options

#: The settings ``replay`` takes as flags (those of ``replay --physical``: law and loop).
REPLAY_SETTINGS = tuple(name for name, row in SETTINGS.items() if "replay" in row.commands)


def add_parser(commands: Any) -> argparse.ArgumentParser:
    """Register ``replay``: the lesson's experiment, ``--physical`` and the output options."""
    replay: argparse.ArgumentParser = commands.add_parser(
        "replay",
        help="replay the lesson's 2R payload experiment",
        description="Replay the lesson's two-link payload experiment exactly (θ-space closed "
        "form), or with --physical on robots/planar_2r.urdf through Pinocchio with a physical "
        "0.5 kg payload at the tip.",
    )
    replay.add_argument(
        "--out",
        type=Path,
        help="output folder, replacing an earlier run's files in it (default a new folder "
        "pinadapt-runs/replay/<date-time>, pointed at by pinadapt-runs/replay/latest)",
    )
    replay.add_argument(
        "--physical", action="store_true", help="run on the URDF arm with a physical payload"
    )
    replay.add_argument("--no-payload", action="store_true", help="never change the true arm")
    replay.add_argument("--t-final", type=float, default=8.0, help="duration [s] (default 8)")
    replay.add_argument("--dt", type=float, default=1e-3, help="RK4 step [s] (default 0.001)")
    add_setting_flags(replay, "replay")
    add_law_option(replay)
    add_output_flags(replay)
    return replay


def execute(args: argparse.Namespace) -> int:
    """Run ``pinadapt replay``: the lesson's experiment, its files and plots; the exit code."""
    from .output import plot_worker

    with plot_worker() as plotter:
        return _replay_with(args, plotter)


def _replay_with(args: argparse.Namespace, plotter: Any) -> int:
    from ..lesson import experiment as ex

    payload = not args.no_payload
    chosen = given(args, {}, REPLAY_SETTINGS)
    law_options = parse_options(args.law_option)
    if args.physical:
        options = experiment_options({**chosen, "law_options": law_options})
        law = options.get("law", LawOptions())
        setup = ex.physical_lesson_experiment(
            payload=payload,
            t_final=args.t_final,
            dt=args.dt,
            law=law.law,
            law_options=dict(law.options),
            adapt=law.adapt,
            leakage=law.leakage,
            dead_zone=law.dead_zone,
        )
        setup = with_loop(setup, options.get("loop", LoopOptions()))
    else:
        flags = [SETTINGS[name].option for name in chosen if name != "backend"]
        flags += ["--law-option"] if law_options else []
        if flags:
            verb = "applies" if len(flags) == 1 else "apply"
            raise InvalidValueError(
                "', '".join(flags),
                f"{verb} only to 'replay --physical' (the lesson replays its own law)",
            )
        setup = ex.lesson_experiment(payload=payload, t_final=args.t_final, dt=args.dt)
    name = "replay-physical" if args.physical else "replay"
    windows = check_windows(args.window or ())
    check_html_target(args.html)
    if args.html or args.view:
        check_viewer(args, setup.robot if setup.robot is not None else load_robot("planar_2r"))
    out = output_folder(args.out, name)
    print_setup(setup, out, quiet=args.quiet)

    def summarize(result: Any) -> dict[str, Any]:
        summary = summary_dict(setup, result, robot="planar_2r", windows=windows)
        if args.physical and result.t.size and setup.lesson_map is not None:
            # Every lesson θ_i is an identifiable combination: θ_L = T θ_b.
            T = setup.lesson_map
            first, last = result.theta_true[0], result.theta_true[-1]
            summary["theta_true_initial_lesson"] = T @ first
            summary["theta_true_final_lesson"] = T @ last
            summary["theta_hat_final_lesson"] = T @ result.theta_hat[-1]
            summary["delta_theta_lesson"] = T @ (last - first)
        return summary

    result = run_simulation(
        setup,
        out,
        quiet=args.quiet,
        lesson_columns=True,
        summarize=summarize,
        backend=chosen.get("backend"),
    )
    summary = summarize(result)
    finish_run(
        out, setup, result, summary, lesson_columns=True, plotter=plotter, log_error=args.log_error
    )
    print_summary(result, quiet=args.quiet, summary=summary)
    if args.physical and not args.quiet:
        exact = ex.lesson_experiment(payload=payload, t_final=args.t_final, dt=args.dt).run(
            lyapunov=False, backend=chosen.get("backend")
        )
        _print_side_by_side(exact, result, summary, payload=setup.payload is not None)
    print_files(out, args.quiet)
    visualize(args, setup, result, "planar_2r")
    return 0


def _print_side_by_side(
    exact: Any, physical: Any, summary: dict[str, Any], *, payload: bool
) -> None:
    e, p = exact.summary, physical.summary
    rows = [
        ("RMS error before payload", e.rms_before, p.rms_before),
        ("RMS error after payload", e.rms_after, p.rms_after),
        ("final error norm", [e.final_error_norm], [p.final_error_norm]),
        ("true θ after (lesson coords)", e.theta_true_final, summary["theta_true_final_lesson"]),
        ("final θ̂ (lesson coords)", e.theta_hat_final, summary["theta_hat_final_lesson"]),
    ]
    print()
    right_title = "physical (URDF + 0.5 kg at tip)" if payload else "physical (URDF, no payload)"
    print(f"{'':30s} {'lesson (exact, θ-space)':44s} {right_title}")
    for label, a, b in rows:
        left = "n/a" if a is None else " ".join(f"{x:.5g}" for x in np.atleast_1d(a))
        right = "n/a" if b is None else " ".join(f"{x:.5g}" for x in np.atleast_1d(b))
        print(f"{pad(label, 30)} {left:44s} {right}")
    if payload:
        print(
            "They differ because the lesson's payload step Δθ = [0.8, 0.2, 0.3, 0, 2] fits no "
            "physical body on one arm, while the physical run adds a real 0.5 kg mass at the "
            "tip (Δθ = [2.35682, 1.17720, 1.12500, 7.69889, 7.35750])."
        )
    else:
        print(
            "Without payload both runs model the same arm; they differ only because the "
            "physical run adapts the 6 base parameters from its own initial estimate and gains."
        )

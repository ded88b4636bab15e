"""``pinadapt identify``: a model of the arm from its logs, validated, written for ``run``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .flags import add_setting_flags
from .robots import load_robot, robot_options

#: The files ``identify`` writes in its folder (``identified.urdf`` only with ``--physical``,
#: ``online.png`` only with ``--online``); an earlier identification's are removed first.
IDENTIFY_FILES = (
    "identified.toml",
    "identified.urdf",
    "torques.png",
    "residuals.png",
    "parameters.png",
    "online.png",
)


def add_parser(commands: Any) -> argparse.ArgumentParser:
    """The ``identify`` sub-command's parser."""
    from ..identification.model import FRICTION
    from ..identification.rows import FORMULATIONS

    parser = commands.add_parser(
        "identify",
        help="identify an arm's base parameters (and friction, offset, armature) from its logs",
        description="Fit the base parameters of ROBOT to logged positions and torques by "
        "weighted least squares (or physically consistent with --physical), report the "
        "per-joint torque error on the fitted and the validation logs, and write "
        "identified.toml (the prior of 'pinadapt run ROBOT --prior identified.toml'), a URDF "
        "(--physical) and plots.",
    )
    parser.add_argument("robot", help="URDF path or example name (see 'pinadapt info --list')")
    parser.add_argument("logs", nargs="+", type=Path, metavar="LOG", help="logs to fit")
    parser.add_argument(
        "--validate", nargs="+", type=Path, default=[], metavar="LOG", help="held-out logs"
    )
    parser.add_argument(
        "--friction", choices=FRICTION, default="none", help="friction per joint (default none)"
    )
    parser.add_argument("--offset", action="store_true", help="fit a torque offset per joint")
    parser.add_argument("--armature", action="store_true", help="fit a rotor inertia per joint")
    parser.add_argument(
        "--physical", action="store_true", help="physically consistent estimate (needs cvxpy)"
    )
    parser.add_argument("--cutoff", type=float, metavar="HZ", help="low-pass cut-off (default 5)")
    parser.add_argument(
        "--formulation",
        choices=FORMULATIONS,
        default="momentum",
        help="filtered momentum equations (no acceleration; default) or accelerations",
    )
    parser.add_argument(
        "--smoothing", type=float, help="v_s of the Coulomb term tanh(qdot/v_s) [rad/s]"
    )
    parser.add_argument(
        "--online",
        choices=("composite",),
        help="also run the composite law's estimator along the fitted logs (online.png)",
    )
    parser.add_argument("--columns", type=Path, metavar="MAP.toml", help="column map of the logs")
    parser.add_argument(
        "--out",
        type=Path,
        help="output folder, replacing an earlier identification's files in it (default a new "
        "folder pinadapt-runs/<robot>-identify/<date-time>)",
    )
    parser.add_argument("--no-plots", action="store_true", help="write no PNG files")
    parser.add_argument("--quiet", action="store_true", help="less output")
    add_setting_flags(parser, "identify")
    return parser


def execute(args: argparse.Namespace) -> int:
    """Run ``pinadapt identify``: base (and physical) parameters from logs; the exit code."""
    from ..control.friction import DEFAULT_SMOOTHING
    from ..identification import ColumnMap, combine, identify, read_log

    options = robot_options(args)
    robot = load_robot(args.robot, **options)
    columns = ColumnMap.read(args.columns) if args.columns is not None else None
    fitted = [read_log(path, robot, columns=columns) for path in args.logs]
    held_out = [read_log(path, robot, columns=columns) for path in args.validate]
    identification = identify(
        robot,
        fitted,
        friction=args.friction,
        offset=args.offset,
        armature=args.armature,
        physical=args.physical,
        cutoff=args.cutoff,
        formulation=args.formulation,
        smoothing=DEFAULT_SMOOTHING if args.smoothing is None else args.smoothing,
    )
    fit_log = combine(fitted)
    validations = [("fit", identification.validate(fit_log))]
    validations += [
        (str(p), identification.validate(log))
        for p, log in zip(args.validate, held_out, strict=True)
    ]
    estimate = _online(identification, fitted) if args.online else None
    _print_result(identification, validations, estimate, quiet=args.quiet)
    return _write(args, robot, identification, validations, estimate, fit_log, held_out)


def _online(identification: Any, logs: list[Any]) -> Any:
    from ..identification import online

    return online(identification, logs)


def _print_result(
    identification: Any, validations: list[tuple[str, Any]], estimate: Any, *, quiet: bool
) -> None:
    data, model = identification.data, identification.model
    print(
        f"Identified {model.robot.name} from {data['samples']} samples ({data['duration_s']:.4g}"
        f" s, {data['segments_used']} segment(s), {data['rate_hz']:.4g} Hz); cut-off "
        f"{identification.cutoff:g} Hz, {identification.formulation} formulation"
    )
    poor = identification.poorly_identified
    print(
        f"{model.n_base} base parameters + {len(model.terms)} terms; condition number "
        f"{identification.condition_number:.4g}; {len(poor)} poorly identified"
    )
    print(
        f"Physically consistent: {_yes_no(identification.physical)}"
        + _unconstrained(identification)
    )
    if model.absorbed and not quiet:
        print(f"Absorbed into the base parameters: {', '.join(model.absorbed)}")
    for label, validation in validations:
        what = "fitted logs" if label == "fit" else f"validation log {label}"
        print(f"Torque error after the {identification.cutoff:g} Hz filter, {what}:")
        print(validation.report())
    if estimate is not None:
        batch = identification.unconstrained or identification  # the law is unconstrained too
        error = batch.excited_error(estimate.final)
        print(
            "Online composite estimate: largest error along an excited direction relative to "
            f"the batch least-squares estimate {100 * error:.2f} %"
        )


def _yes_no(value: bool | None) -> str:
    return "unknown (install pinadapt[identify])" if value is None else "yes" if value else "no"


def _unconstrained(identification: Any) -> str:
    if identification.unconstrained is None:
        return ""
    return f" (least squares alone: {_yes_no(identification.unconstrained.physical)})"


def _write(
    args: argparse.Namespace,
    robot: Any,
    identification: Any,
    validations: list[tuple[str, Any]],
    estimate: Any,
    fit_log: Any,
    held_out: list[Any],
) -> int:
    from ..identification import write_identified, write_urdf
    from .folders import output_folder

    out = output_folder(args.out, f"{robot.name}-identify", IDENTIFY_FILES)
    extra = None
    if estimate is not None:
        final = dict(zip(estimate.names, estimate.final.tolist(), strict=True))
        extra = {"online": {**estimate.settings, "final": final}}
    write_identified(out / "identified.toml", identification, validations=validations, extra=extra)
    written = ["identified.toml"]
    if identification.standard is not None and robot.urdf is not None:
        write_urdf(out / "identified.urdf", identification)
        written.append("identified.urdf")
    if not args.no_plots:
        written += _plots(out, identification, estimate, fit_log, validations, held_out)
    print(f"Wrote {', '.join(written)} in {out}/")
    return 0


def _plots(
    out: Path,
    identification: Any,
    estimate: Any,
    fit_log: Any,
    validations: list[tuple[str, Any]],
    held_out: list[Any],
) -> list[str]:
    from ..identification import plot

    logs = [("fit", fit_log)] + [
        (Path(label).name, log) for (label, _), log in zip(validations[1:], held_out, strict=True)
    ]
    plot.plot_torques(out / "torques.png", identification, logs)
    plot.plot_residuals(out / "residuals.png", identification, logs)
    plot.plot_parameters(out / "parameters.png", identification)
    written = ["torques.png", "residuals.png", "parameters.png"]
    if estimate is not None:
        batch = identification.unconstrained or identification
        plot.plot_online(out / "online.png", batch, estimate)
        written.append("online.png")
    return written

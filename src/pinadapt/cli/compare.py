"""``pinadapt compare``: one scenario under several adaptation laws, one table and one plot.

Each entry of ``--laws`` is ``NAME[:KEY=VALUE[:KEY=VALUE...]]``: a law and its options (or
``adaptation_rate``, the experiment's scaling of :math:`\\Gamma`), so that a retuned gradient
law can stand beside the composite one: ``--laws gradient,gradient:Gamma=1,composite``.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import InvalidValueError
from ..settings import SETTINGS
from .common import compile_note, pad, slug
from .flags import add_setting_flags, given
from .laws import LAW_NAMES, parse_options

#: Options of an entry that belong to the experiment, not to the law.
_EXPERIMENT_KEYS = ("adaptation_rate",)


@dataclass(frozen=True)
class LawSpec:
    """One entry of ``--laws``: a label, the law's name, its options, experiment settings."""

    label: str
    law: str
    options: dict[str, Any]
    experiment: dict[str, Any]


@dataclass(frozen=True)
class Row:
    """One law's figures in the comparison table."""

    label: str
    rms_before: float
    rms_after: float | None
    final_error: float
    parameter_error: float | None
    relative_parameter_error: float | None
    consistent_fraction: float | None
    wall_time_s: float


def parse_laws(text: str) -> list[LawSpec]:
    """``"gradient,composite:kappa=2"`` as law specifications.

    Raises:
        InvalidValueError: An empty list, or an unknown law (the laws are listed).
    """
    specs = []
    for entry in (part.strip() for part in text.split(",")):
        if not entry:
            continue
        name, *items = entry.split(":")
        if name not in LAW_NAMES:
            from ..exceptions import UnknownNameError

            raise UnknownNameError("adaptation law", name, LAW_NAMES)
        options = parse_options(items)
        experiment = {k: options.pop(k) for k in _EXPERIMENT_KEYS if k in options}
        specs.append(LawSpec(entry, name, options, experiment))
    if not specs:
        raise InvalidValueError("--laws", "needs at least one law, e.g. gradient,composite")
    return specs


def add_parser(commands: Any) -> argparse.ArgumentParser:
    """Register ``compare``."""
    parser: argparse.ArgumentParser = commands.add_parser(
        "compare",
        help="run one scenario under several adaptation laws and tabulate them",
        description="Run the same scenario (an arm from 'pinadapt run', or --replay for the "
        "lesson's physical replay) under each law of --laws; print one table and write "
        "comparison.png, comparison.csv and comparison.json. Each comparison gets its own "
        "folder pinadapt-runs/compare-<robot>/<date-time> (compare-replay-physical with "
        "--replay), pointed at by pinadapt-runs/compare-<robot>/latest; --out DIR writes into "
        "DIR instead.",
    )
    parser.add_argument("robot", nargs="?", help="URDF path or example name (or use --replay)")
    parser.add_argument(
        "--replay", action="store_true", help="the scenario of 'pinadapt replay --physical'"
    )
    parser.add_argument(
        "--laws",
        default="gradient,composite",
        help="comma-separated NAME[:KEY=VALUE...] entries (default gradient,composite)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        help="output folder, replacing an earlier comparison's files in it (default a new "
        "folder pinadapt-runs/compare-<robot>/<date-time>, pointed at by "
        "pinadapt-runs/compare-<robot>/latest)",
    )
    parser.add_argument("--quiet", action="store_true", help="print the table only")
    add_setting_flags(parser, "compare")
    return parser


#: The settings ``compare`` takes as flags (a scenario's, but the law: that is ``--laws``).
COMPARE_SETTINGS = tuple(name for name, row in SETTINGS.items() if "compare" in row.commands)
#: The lesson's replay takes only the adaptation and loop settings.
_REPLAY_GROUPS = ("law", "loop", "run")


def execute(args: argparse.Namespace) -> int:
    """Run ``pinadapt compare``: each law on the same arm, a table and plots; the exit code."""
    from .folders import COMPARE_FILES, output_folder

    if args.replay == (args.robot is not None):
        raise InvalidValueError("compare", "give a robot or --replay (not both)")
    specs = parse_laws(args.laws)
    name = "replay-physical" if args.replay else slug(Path(args.robot).stem)
    out = output_folder(args.out, f"compare-{name}", COMPARE_FILES)
    if not args.quiet:
        print(f"Writing to {out}/")
    rows, results = [], []
    for spec in specs:
        setup = _experiment(args, spec)
        result = setup.run(lyapunov=False, backend=getattr(args, "backend", None))
        rows.append(_row(spec.label, setup, result))
        results.append(result)
        if not args.quiet:
            seconds = result.summary.wall_time_s
            print(
                f"  ran {spec.label}: {seconds:.1f} s{compile_note(result.summary.compile_time_s)}"
            )
    _print_table(rows)
    _write(out, rows, results)
    print(f"Wrote comparison.csv, comparison.json, comparison.png in {out}/")
    return 0


def _experiment(args: argparse.Namespace, spec: LawSpec) -> Any:
    """The scenario of one ``--laws`` entry: the flags' settings with its law (a Scenario)."""
    settings = given(args, {}, COMPARE_SETTINGS)
    settings.update(law=spec.law, law_options=spec.options, **spec.experiment)
    if args.replay:
        return _replay_experiment(settings, spec)
    from ..scenario import Scenario

    return Scenario.prepare({"robot": args.robot, **settings}, source="compare").experiment


def _replay_experiment(settings: dict[str, Any], spec: LawSpec) -> Any:
    from ..lesson.experiment import physical_lesson_experiment
    from ..scenario import experiment_options
    from ..simulation.hardware import with_loop
    from ..simulation.options import LoopOptions

    if spec.experiment:
        raise InvalidValueError(
            spec.label, "adaptation_rate applies to arms; give the law's Gamma=... instead"
        )
    others = [SETTINGS[k].option for k in settings if SETTINGS[k].group not in _REPLAY_GROUPS]
    others = [o for o in others if o not in ("--t-final", "--dt")]
    if others:
        verb = "applies" if len(others) == 1 else "apply"
        raise InvalidValueError("', '".join(others), f"{verb} to arms, not to --replay")
    options = experiment_options(settings)
    law = options["law"]
    ex = physical_lesson_experiment(
        t_final=settings.get("t_final", 8.0), dt=settings.get("dt", 1e-3), law=law.law,
        law_options=dict(law.options), adapt=law.adapt, leakage=law.leakage,
        dead_zone=law.dead_zone,
    )  # fmt: skip
    return with_loop(ex, options.get("loop", LoopOptions()))


def _row(label: str, setup: Any, result: Any) -> Row:
    s = result.summary
    truth = result.theta_true[-1]
    known = bool(np.all(np.isfinite(truth)))
    error = float(np.linalg.norm(result.theta_hat[-1] - truth)) if known else None
    norm = float(np.linalg.norm(truth)) if known else math.nan
    return Row(
        label=label,
        rms_before=float(np.max(s.rms_before)),
        rms_after=None if s.rms_after is None else float(np.max(s.rms_after)),
        final_error=s.final_error_norm,
        parameter_error=error,
        relative_parameter_error=None if error is None or norm == 0 else error / norm,
        consistent_fraction=_consistent_fraction(setup, result),
        wall_time_s=s.wall_time_s,
    )


def _consistent_fraction(setup: Any, result: Any) -> float | None:
    """Share of logged rows whose adapted bodies are physical (``None``: no bodies adapted)."""
    bodies = getattr(setup.controller.parameterization, "bodies", None)
    if not bodies:
        return None
    from ..model.pseudo_inertia import consistent_fraction  # type: ignore[import-not-found]

    fraction: float = consistent_fraction(result.theta_hat, bodies)
    return fraction


def _format(value: float | None, digits: int = 4) -> str:
    return "n/a" if value is None else f"{value:.{digits}g}"


def _print_table(rows: list[Row]) -> None:
    header = (
        f"{'law':28s} {'RMS before':>11s} {'RMS after':>11s} {'final |e|':>11s}"
        f" {pad('|θ̂-θ|', 9, '>')} {'rel.':>7s} {'physical':>9s} {'wall [s]':>9s}"
    )
    print("RMS: largest joint RMS tracking error [rad, m]; |θ̂-θ|: final parameter error")
    print(header)
    for r in rows:
        print(
            f"{r.label:28s} {_format(r.rms_before):>11s} {_format(r.rms_after):>11s}"
            f" {_format(r.final_error):>11s} {_format(r.parameter_error):>9s}"
            f" {_format(r.relative_parameter_error, 2):>7s} {_format(r.consistent_fraction, 3):>9s}"
            f" {r.wall_time_s:9.1f}"
        )


def _write(out: Path, rows: list[Row], results: list[Any]) -> None:
    from dataclasses import asdict

    from .._files import atomic_open, write_json

    with atomic_open(out / "comparison.csv") as file:
        names = list(asdict(rows[0]))
        file.write(",".join(names) + "\n")
        for r in rows:
            file.write(",".join("" if v is None else str(v) for v in asdict(r).values()) + "\n")
    write_json(out / "comparison.json", {"rows": [asdict(r) for r in rows]})
    _plot(out / "comparison.png", rows, results)


def _plot(path: Path, rows: list[Row], results: list[Any]) -> None:
    from matplotlib.figure import Figure

    from ..plots.style import floor_log_axis as _floor_log_axis

    figure = Figure(figsize=(10, 6.5), dpi=110)
    error_axes, parameter_axes = figure.subplots(2, 1, sharex=True)
    errors, relatives = [], []
    for row, result in zip(rows, results, strict=True):
        error = np.linalg.norm(result.e, axis=1)
        error_axes.semilogy(result.t, np.where(error > 0, error, np.nan), label=row.label)
        errors.append((result.t, error))
        truth = result.theta_true
        if np.all(np.isfinite(truth)):
            relative = np.linalg.norm(result.theta_hat - truth, axis=1) / np.maximum(
                np.linalg.norm(truth, axis=1), 1e-12
            )
            parameter_axes.semilogy(
                result.t, np.where(relative > 0, relative, np.nan), label=row.label
            )
            relatives.append((result.t, relative))
    for axes, series in ((error_axes, errors), (parameter_axes, relatives)):
        if series:  # one floor for the laws together
            _floor_log_axis(axes, *(np.concatenate(parts) for parts in zip(*series, strict=True)))
    for axes in (error_axes, parameter_axes):
        for event in results[0].event_times:
            axes.axvline(event, color="0.4", linestyle="--", linewidth=1)
        axes.grid(True, which="both", alpha=0.3)
    if results[0].event_times:
        error_axes.plot([], [], color="0.4", linestyle="--", label="payload attached")
    error_axes.set_ylabel("tracking error ‖e‖ [rad]")
    parameter_axes.set_ylabel("parameter error ‖θ̂ − θ‖ / ‖θ‖")
    parameter_axes.set_xlabel("time [s]")
    error_axes.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    error_axes.set_title("Adaptation laws on the same scenario")
    figure.subplots_adjust(right=0.74, left=0.09, top=0.93, bottom=0.08)
    from ..plots.style import save as _save

    _save(figure, path)

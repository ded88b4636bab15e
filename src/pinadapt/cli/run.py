"""``pinadapt run``: adaptive tracking on any arm, from flags and a TOML config.

The flags and the config's keys are the settings of :mod:`pinadapt.settings` (flags win); the
run is a :class:`~pinadapt.scenario.Scenario`, the same one ``compare`` and ``sweep`` build.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .._files import read_toml
from ..exceptions import InvalidValueError
from ..scenario import Scenario
from ..settings import SETTINGS, check_value
from ..simulation.statistics import check_windows
from .common import (
    add_output_flags,
    check_html_target,
    check_viewer,
    finish_run,
    output_folder,
    print_files,
    print_setup,
    print_summary,
    run_simulation,
    visualize,
)
from .flags import add_setting_flags, given
from .laws import add_law_option, parse_options

#: The settings ``run`` takes: every row of the table (the ``output`` ones from TOML only).
RUN_SETTINGS = tuple(SETTINGS)
#: The keys a ``run`` TOML config may hold (kept as a name for the tests of the contract).
RUN_KEYS = {name: row for name, row in SETTINGS.items() if name != "robot"}


def add_parser(commands: Any) -> argparse.ArgumentParser:
    """Register ``run``: the robot, ``--config``, the table's flags and the output options."""
    run: argparse.ArgumentParser = commands.add_parser(
        "run",
        help="adaptive tracking on any arm (URDF path or example name)",
        description="Adaptive tracking of an exciting trajectory on any arm, learning a "
        "payload when --payload-mass is given.",
    )
    run.add_argument("robot", help="URDF path or example name (see 'pinadapt info --list')")
    run.add_argument(
        "--out",
        type=Path,
        help="output folder, replacing an earlier run's files in it (default a new folder "
        "pinadapt-runs/<robot>/<date-time>, pointed at by pinadapt-runs/<robot>/latest)",
    )
    run.add_argument("--config", type=Path, help="TOML file with any of these settings")
    add_setting_flags(run, "run")
    add_law_option(run)
    add_output_flags(run)
    return run


def load_config(path: Path) -> dict[str, Any]:
    """Read a ``run`` TOML config: the table's settings (``robot`` comes from the command).

    Raises:
        ConfigError: Unreadable file, bad TOML, unknown key, wrong type or a bad value.
    """
    data = read_toml(path)
    return {key: check_value(str(path), key, value, RUN_KEYS) for key, value in data.items()}


def run_settings(args: argparse.Namespace, config: dict[str, Any]) -> dict[str, Any]:
    """The scenario's settings from the flags and the config (flags win), with the robot.

    A relative trajectory path in the config is relative to the config's folder.
    """
    settings = {"robot": args.robot}
    names = [name for name in RUN_SETTINGS if SETTINGS[name].group != "output"]
    settings.update(given(args, config, [n for n in names if n != "robot"]))
    options = dict(config.get("law_options") or {})
    options.update(parse_options(getattr(args, "law_option", None)))
    if options:
        settings["law_options"] = options
    for name, words in (
        ("trajectory", ("sines",)),
        ("plant", ()),
        ("prior", ("perturbed", "true")),
    ):
        value = config.get(name)  # a relative path in the TOML file is relative to that file
        from_file = args.config is not None and getattr(args, name, None) is None
        if from_file and isinstance(value, str) and value not in words:
            settings[name] = str(Path(args.config).parent / value)
    payload = [k for k in ("payload_link", "payload_com", "payload_time") if k in settings]
    if payload and not settings.get("payload_mass"):
        names_given = ", ".join("--" + k.replace("_", "-") for k in payload)
        raise InvalidValueError("payload mass", f"is needed with {names_given} (--payload-mass M)")
    return settings


def execute(args: argparse.Namespace) -> int:
    """Run ``pinadapt run``: one scenario, its files and plots; the exit code."""
    from .output import plot_worker

    with plot_worker() as plotter:
        return _run_with(args, plotter)


def _run_with(args: argparse.Namespace, plotter: Any) -> int:
    config = load_config(args.config) if args.config else {}
    args.quiet = args.quiet or config.get("quiet", False)
    args.view = args.view or config.get("view", False)
    windows = check_windows(args.window or ())
    scenario = Scenario.prepare(run_settings(args, config), source=str(args.config or "run"))
    setup = scenario.experiment
    robot = setup.robot
    assert robot is not None  # an arm experiment always has its arm
    # Settings are checked; the output folder and the viewer are checked before simulating.
    html = args.html or config.get("html")
    args.html = Path(html) if html else None
    check_html_target(args.html)
    check_viewer(args, robot)
    out_given = args.out or config.get("out")
    out = output_folder(Path(out_given) if out_given else None, robot.name)
    print_setup(setup, out, quiet=args.quiet)
    excitation: list[Any] = []

    def summarize(result: Any) -> dict[str, Any]:
        summary = scenario.summary(result, windows)
        measured = _measure_excitation(setup, result)
        if measured is not None:
            excitation[:] = [measured]
            summary["excitation"] = measured.as_dict()
        return summary

    result = run_simulation(
        setup,
        out,
        quiet=args.quiet,
        lesson_columns=False,
        summarize=summarize,
        log_every=scenario.run_options["log_every"],
        backend=scenario.run_options.get("backend"),
    )
    summary = summarize(result)
    finish_run(
        out, setup, result, summary, lesson_columns=False, plotter=plotter,
        log_error=args.log_error, extra_plots=_excitation_plot(excitation, robot, out),
    )  # fmt: skip
    print_summary(result, quiet=args.quiet, summary=summary)
    print_files(out, args.quiet)
    _warn_unexcited(excitation)
    visualize(args, setup, result, args.robot)
    return 0


def _excitation_plot(excitation: list[Any], robot: Any, out: Path) -> list[Any]:
    """``excitation.png``'s drawing, for the plot worker (none without a measured motion)."""
    if not excitation:
        return []
    import functools

    from ..excitation.plot import plot_excitation

    title = f"{robot.name}: actual motion"
    return [functools.partial(plot_excitation, excitation[0], out / "excitation.png", title=title)]


def _warn_unexcited(excitation: list[Any]) -> None:
    if excitation and excitation[0].warning():
        import warnings

        from ..excitation.design import ExcitationWarning

        warnings.warn(excitation[0].warning(), ExcitationWarning, stacklevel=1)


def _measure_excitation(setup: Any, result: Any) -> Any:
    """The excitation of the run's actual motion, or ``None`` (too short, or no arm)."""
    from ..excitation.diagnostics import result_excitation

    if setup.robot is None or len(result.t) < 3 or result.t[-1] - result.t[0] <= 0:
        return None
    parameterization = setup.controller.parameterization
    return result_excitation(setup.robot, result, parameterization=parameterization)

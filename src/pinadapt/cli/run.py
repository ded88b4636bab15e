"""``pinadapt run``: adaptive tracking on any arm, with its TOML configuration."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from .._files import read_toml
from ..exceptions import ConfigError, InvalidValueError, did_you_mean
from ..scenario import figures
from ..scenario.settings import KIND_NAMES
from ..simulation.statistics import check_windows
from . import loop as loop_cli
from .common import (
    LOG_RATE,
    MAX_ROWS,
    _check_html_target,
    _finish,
    _print_files,
    _print_summary,
    _robot_spec,
    _simulate,
    _summary_dict,
    _visualize,
    check_viewer,
    load_robot,
    output_folder,
    print_setup,
    robot_options,
    robot_summary,
)
from .laws import TOML_KEYS, check_toml, law_settings, summary_keys

_RUN_KEYS: dict[str, type | tuple[type, ...]] = {
    "out": str,
    "t_final": (int, float),
    "dt": (int, float),
    "payload_mass": (int, float),
    "payload_link": str,
    "payload_com": list,
    "payload_time": (int, float),
    "html": str,
    "amplitude": (int, float),
    "base_frequency": (int, float),
    "harmonics": int,
    "bandwidth": (int, float),
    "damping_rate": (int, float),
    "adaptation_rate": (int, float),
    "initial_scale": (int, float),
    "seed": int,
    "prior": str,
    "trajectory": str,
    "log_every": int,
    "quiet": bool,
    "view": bool,
    "backend": str,
    **TOML_KEYS,
    **loop_cli.TOML_KEYS,
}


def load_config(path: Path) -> dict[str, Any]:
    """Read a ``run`` TOML config; unknown keys and wrong types are errors.

    Keys are the flags' names with underscores (``t_final``, ``payload_mass``, ...) plus the
    tuning knobs of :func:`pinadapt.experiment.arm_experiment`.

    Raises:
        ConfigError: Unreadable file, bad TOML, unknown key or wrong type.
    """
    data = read_toml(path)
    for key, value in data.items():
        if key not in _RUN_KEYS:
            raise ConfigError(
                str(path),
                f"unknown key '{key}'{did_you_mean(key, _RUN_KEYS)}; keys are: "
                + ", ".join(sorted(_RUN_KEYS)),
            )
        expected = _RUN_KEYS[key]
        wrong_bool = isinstance(value, bool) != (expected is bool)
        if wrong_bool or not isinstance(value, expected):
            kind = KIND_NAMES.get(expected, "a number")
            raise ConfigError(str(path), f"'{key}' must be {kind}, got {value!r}")
    if "log_every" in data and data["log_every"] < 1:
        raise ConfigError(str(path), f"'log_every' must be >= 1, got {data['log_every']}")
    check_toml(str(path), data)
    loop_cli.check_toml(str(path), data)
    com = data.get("payload_com")
    if com is not None and (
        len(com) != 3
        or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in com)
    ):
        raise ConfigError(str(path), "'payload_com' must be a list of 3 numbers")
    return data


def _run(args: argparse.Namespace) -> int:
    from .output import PlotWorker

    with PlotWorker() as plotter:
        return _run_with(args, plotter)


def _run_with(args: argparse.Namespace, plotter: Any) -> int:
    from ..simulation.experiment import arm_experiment
    from ..simulation.hardware import with_loop

    config = load_config(args.config) if args.config else {}

    def pick(name: str, default: Any = None) -> Any:
        value = getattr(args, name, None)
        return value if value is not None else config.get(name, default)

    args.quiet = args.quiet or config.get("quiet", False)
    args.view = args.view or config.get("view", False)
    given = [k for k in ("payload_link", "payload_com", "payload_time") if pick(k) is not None]
    if given and not pick("payload_mass"):
        names = ", ".join("--" + k.replace("_", "-") for k in given)
        raise InvalidValueError("payload mass", f"is needed with {names} (--payload-mass M)")
    windows = check_windows(args.window or ())
    options = robot_options(args)
    robot = load_robot(args.robot, **options)
    tuning: dict[str, Any] = {
        key: pick(key)
        for key in (
            "amplitude",
            "base_frequency",
            "harmonics",
            "bandwidth",
            "damping_rate",
            "adaptation_rate",
            "initial_scale",
            "seed",
        )
        if pick(key) is not None
    }
    for key in ("prior", "trajectory"):
        if pick(key) is not None:
            tuning[key] = pick(key)
    from_file = args.config and "trajectory" in config and getattr(args, "trajectory", None) is None
    if from_file and tuning["trajectory"] != "sines":
        # a relative path in the TOML file is relative to that file
        tuning["trajectory"] = str(Path(args.config).parent / tuning["trajectory"])
    loop_options = loop_cli.loop_options(args, config)
    dt = pick("dt", 1e-3)
    setup = arm_experiment(
        robot,
        t_final=pick("t_final", 10.0),
        dt=dt,
        payload_mass=pick("payload_mass"),
        payload_link=pick("payload_link"),
        payload_com=pick("payload_com", (0.0, 0.0, 0.0)),
        payload_time=pick("payload_time"),
        quiet=args.quiet,
        **tuning,
        **law_settings(args, config),
        # gains that keep their margin in the sampled loop (see pinadapt.control.gains)
        sampling=loop_options.sampling(),
    )
    setup = with_loop(setup, loop_options)
    # Settings are checked above; the output folder and the viewer are checked before
    # simulating.
    html = pick("html")
    args.html = Path(html) if html else None
    _check_html_target(args.html)
    check_viewer(args, robot)
    out = output_folder(Path(pick("out")) if pick("out") else None, robot.name)
    print_setup(setup, out, quiet=args.quiet)
    # Log at about LOG_RATE (the plots cannot show more), never more than MAX_ROWS rows; the
    # summary statistics use every step regardless.
    log_every = (
        config["log_every"]
        if "log_every" in config
        else max(1, round(1.0 / (LOG_RATE * setup.dt)), math.ceil(setup.steps / MAX_ROWS))
    )
    spec = _robot_spec(args.robot)

    excitation: list[Any] = []

    def summarize(result: Any) -> dict[str, Any]:
        summary = _summary_dict(setup, result, robot=spec, windows=windows)
        summary.update(summary_keys(setup))
        summary["figures"] = figures(result)
        summary.update(loop_cli.summary_keys(setup, result))
        if setup.gains is not None:
            summary["gains"] = setup.gains.settings()
        summary["base_parameter_names"] = list(result.parameter_names)
        summary.update(robot_summary(options))
        measured = _measure_excitation(setup, result)
        if measured is not None:
            excitation[:] = [measured]
            summary["excitation"] = measured.as_dict()
        return summary

    result = _simulate(
        setup,
        out,
        quiet=args.quiet,
        lesson_columns=False,
        summarize=summarize,
        log_every=log_every,
        backend=pick("backend"),
    )
    summary = summarize(result)
    _finish(
        out, setup, result, summary, lesson_columns=False, plotter=plotter, log_error=args.log_error
    )
    if excitation:
        from ..excitation.plot import plot_excitation

        plot_excitation(excitation[0], out / "excitation.png", title=f"{robot.name}: actual motion")
    _print_summary(result, quiet=args.quiet, summary=summary)
    _print_files(out, args.quiet)
    if excitation and excitation[0].warning():
        import warnings

        from ..excitation.design import ExcitationWarning

        warnings.warn(excitation[0].warning(), ExcitationWarning, stacklevel=1)
    _visualize(args, setup, result, args.robot)
    return 0


def _measure_excitation(setup: Any, result: Any) -> Any:
    """The excitation of the run's actual motion, or ``None`` (too short, or no arm)."""
    from ..excitation.diagnostics import result_excitation

    if setup.robot is None or len(result.t) < 3 or result.t[-1] - result.t[0] <= 0:
        return None
    parameterization = setup.controller.parameterization
    return result_excitation(setup.robot, result, parameterization=parameterization)

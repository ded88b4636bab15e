"""``pinadapt run``: adaptive tracking on any arm, with its TOML configuration."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from ..exceptions import ConfigError, InvalidValueError
from . import loop as loop_cli
from .common import (
    DEFAULT_OUT,
    LOG_RATE,
    MAX_ROWS,
    _check_html_target,
    _finish,
    _print_files,
    _print_summary,
    _robot_spec,
    _simulate,
    _slug,
    _summary_dict,
    _visualize,
    load_robot,
)
from .laws import TOML_KEYS, check_toml, law_settings, summary_keys

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]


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
    "log_every": int,
    "quiet": bool,
    "view": bool,
    "backend": str,
    **TOML_KEYS,
    **loop_cli.TOML_KEYS,
}


_KIND_NAMES: dict[type | tuple[type, ...], str] = {
    str: "a string",
    int: "a whole number",
    bool: "true or false",
    list: "a list",
    dict: "a table",
}


def load_config(path: Path) -> dict[str, Any]:
    """Read a ``run`` TOML config; unknown keys and wrong types are errors.

    Keys are the flags' names with underscores (``t_final``, ``payload_mass``, ...) plus the
    tuning knobs of :func:`pinadapt.experiment.arm_experiment`.

    Raises:
        ConfigError: Unreadable file, bad TOML, unknown key or wrong type.
    """
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise ConfigError(str(path), f"cannot read it ({error.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
        raise ConfigError(str(path), f"invalid TOML ({error})") from None
    for key, value in data.items():
        if key not in _RUN_KEYS:
            raise ConfigError(
                str(path), f"unknown key '{key}'; keys are: {', '.join(sorted(_RUN_KEYS))}"
            )
        expected = _RUN_KEYS[key]
        wrong_bool = isinstance(value, bool) != (expected is bool)
        if wrong_bool or not isinstance(value, expected):
            kind = _KIND_NAMES.get(expected, "a number")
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
    from .output import prepare_directory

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
    robot = load_robot(args.robot)
    tuning = {
        key: config[key]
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
        if key in config
    }
    options = loop_cli.loop_options(args, config)
    dt = pick("dt", 1e-3)
    limit = options.rate_limit(dt)
    setup = arm_experiment(
        robot,
        t_final=pick("t_final", 10.0),
        dt=dt,
        payload_mass=pick("payload_mass"),
        payload_link=pick("payload_link"),
        payload_com=pick("payload_com", (0.0, 0.0, 0.0)),
        payload_time=pick("payload_time"),
        **tuning,
        **law_settings(args, config),
        # gains the sampled loop and its velocity filter can carry (see LoopOptions.rate_limit)
        rate_limit=limit if limit < 0.5 / dt else None,
    )
    setup = with_loop(setup, options)
    # Settings are checked above; the output folder is checked before simulating.
    out = prepare_directory(Path(pick("out") or DEFAULT_OUT / _slug(robot.name)))
    html = pick("html")
    args.html = Path(html) if html else None
    _check_html_target(args.html)
    # Log at about LOG_RATE (the plots cannot show more), never more than MAX_ROWS rows; the
    # summary statistics use every step regardless.
    log_every = (
        config["log_every"]
        if "log_every" in config
        else max(1, round(1.0 / (LOG_RATE * setup.dt)), math.ceil(setup.steps / MAX_ROWS))
    )
    spec = _robot_spec(args.robot)

    def summarize(result: Any) -> dict[str, Any]:
        summary = _summary_dict(setup, result, robot=spec)
        summary.update(summary_keys(setup))
        summary.update(loop_cli.summary_keys(setup, result))
        summary["base_parameter_names"] = list(result.parameter_names)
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
    _finish(out, setup, result, summary, lesson_columns=False, plotter=plotter)
    _print_summary(result, quiet=args.quiet)
    _print_files(out, args.quiet)
    _visualize(args, setup, result, args.robot)
    return 0

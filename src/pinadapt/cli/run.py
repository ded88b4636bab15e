"""``pinadapt run``: adaptive tracking on any arm, with its TOML configuration."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..exceptions import ConfigError, InvalidValueError
from ..scenario import KEYS, Scenario, check_value, unknown_key
from .common import (
    DEFAULT_OUT,
    _check_html_target,
    _finish,
    _print_files,
    _print_summary,
    _simulate,
    _slug,
    _visualize,
)

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]


#: Settings of ``run`` only (output and display); the scenario settings are
#: :data:`pinadapt.scenario.KEYS`.
_CLI_KEYS: dict[str, type | tuple[type, ...]] = {
    "out": str,
    "html": str,
    "quiet": bool,
    "view": bool,
}
#: Every key of a ``run`` config: the scenario settings but ``robot`` (an argument), then
#: the command's own.
_RUN_KEYS: dict[str, type | tuple[type, ...]] = {
    **{name: key.kind for name, key in KEYS.items() if name != "robot"},
    **_CLI_KEYS,
}


def load_config(path: Path) -> dict[str, Any]:
    """Read a ``run`` TOML config; unknown keys and wrong types are errors.

    Keys are the flags' names with underscores (``t_final``, ``payload_mass``, ...) plus the
    other scenario settings of :data:`pinadapt.scenario.KEYS` (but ``robot``).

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
            raise unknown_key(str(path), key, _RUN_KEYS)
        if key in _CLI_KEYS:
            expected = _CLI_KEYS[key]
            if isinstance(value, bool) != (expected is bool) or not isinstance(value, expected):
                kind = "true or false" if expected is bool else "a string"
                raise ConfigError(str(path), f"'{key}' must be {kind}, got {value!r}")
        else:
            data[key] = check_value(str(path), key, value)
    return data


def _run(args: argparse.Namespace) -> int:
    from .output import PlotWorker

    with PlotWorker() as plotter:
        return _run_with(args, plotter)


def _run_with(args: argparse.Namespace, plotter: Any) -> int:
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
    settings = {"robot": args.robot}
    for key in KEYS:
        if key != "robot" and pick(key) is not None:
            settings[key] = pick(key)
    scenario = Scenario.prepare(settings, source="run")
    setup = scenario.experiment
    # Settings are checked above; the output folder is checked before simulating.
    out = prepare_directory(Path(pick("out") or DEFAULT_OUT / _slug(setup.name)))
    html = pick("html")
    args.html = Path(html) if html else None
    _check_html_target(args.html)
    result = _simulate(
        setup,
        out,
        quiet=args.quiet,
        lesson_columns=False,
        summarize=scenario.summary,
        **scenario.run_options,
    )
    summary = scenario.summary(result)
    _finish(out, setup, result, summary, lesson_columns=False, plotter=plotter)
    _print_summary(result, quiet=args.quiet)
    _print_files(out, args.quiet)
    _visualize(args, setup, result, args.robot)
    return 0

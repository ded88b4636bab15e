"""The command line's loop options: sampled control, sensors, actuators, friction.

Shared by ``run`` and ``replay --physical``: flag definitions, the matching TOML keys, and
the :class:`~pinadapt.simulation.hardware.LoopOptions` they make. In TOML,
``torque_limits`` is ``"urdf"``, ``"none"``, a number or a table ``{joint = limit}``, and
``friction`` is ``[viscous, coulomb]`` (every joint) or a table ``{joint = [viscous,
coulomb]}``; joint names the arm does not have are refused.
"""

from __future__ import annotations

import argparse
from typing import Any

from ..exceptions import ConfigError

#: TOML keys of the loop options, with their types.
TOML_KEYS: dict[str, type | tuple[type, ...]] = {
    "control_rate": (int, float),
    "discrete_update": str,
    "delay": bool,
    "position_noise": (int, float),
    "encoder_counts": int,
    "noise_seed": int,
    "velocity_filter": (int, float),
    "velocity_filter_order": int,
    "torque_limits": (str, int, float, dict),
    "saturation_aware": bool,
    "friction": (list, dict),
    "friction_smoothing": (int, float),
    "adapt_friction": bool,
}

#: Flags that only mean something in sampled or physical runs (for error messages).
FLAGS = tuple(key for key in TOML_KEYS if key not in {"velocity_filter_order", "noise_seed"})


def add_loop_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the loop flags (``--control-rate`` ... ``--adapt-friction``)."""
    group = parser.add_argument_group("loop (a controller like the robot's; default: ideal)")
    group.add_argument(
        "--control-rate", type=float, metavar="HZ", help="sampled control at this rate [Hz]"
    )
    group.add_argument(
        "--discrete-update",
        choices=("euler", "rk4"),
        help="discrete estimate update over a period (default euler, the lesson's Problem 6)",
    )
    group.add_argument(
        "--delay", action="store_true", default=None, help="apply each torque one period late"
    )
    group.add_argument(
        "--position-noise", type=float, metavar="RAD", help="σ of Gaussian noise on q [rad]"
    )
    group.add_argument("--encoder-counts", type=int, metavar="N", help="counts per revolution")
    group.add_argument("--noise-seed", type=int, help="seed of the position noise (default 0)")
    group.add_argument(
        "--velocity-filter",
        type=float,
        metavar="HZ",
        help="velocity from a filtered differentiator of measured q, cut-off [Hz]",
    )
    group.add_argument(
        "--velocity-filter-order", type=int, choices=(1, 2), help="its order (default 2)"
    )
    group.add_argument(
        "--torque-limits", choices=("urdf", "none"), help="saturate τ at the URDF's effort limits"
    )
    group.add_argument(
        "--saturation-aware",
        action="store_true",
        default=None,
        help="freeze adaptation on saturated joints' rows of s",
    )
    group.add_argument(
        "--friction",
        type=float,
        nargs=2,
        metavar=("VISCOUS", "COULOMB"),
        help="friction at every joint of the plant [N·m·s/rad, N·m]",
    )
    group.add_argument(
        "--adapt-friction",
        action="store_true",
        default=None,
        help="adapt the friction parameters too (needs --friction)",
    )


def check_toml(path: str, data: dict[str, Any]) -> None:
    """Check the shapes of the loop keys of a TOML config.

    Raises:
        ConfigError: ``friction`` not a pair or a table of pairs, ``torque_limits`` a bad word.
    """
    limits = data.get("torque_limits")
    if isinstance(limits, str) and limits not in ("urdf", "none"):
        raise ConfigError(
            path, f"'torque_limits' must be 'urdf', 'none', a number or a table, got {limits!r}"
        )
    friction = data.get("friction")
    pairs = friction.values() if isinstance(friction, dict) else [friction] if friction else []
    for pair in pairs:
        if not (
            isinstance(pair, list)
            and len(pair) == 2
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in pair)
        ):
            raise ConfigError(path, f"'friction' needs [viscous, coulomb] pairs, got {pair!r}")


def loop_options(args: argparse.Namespace, config: dict[str, Any]) -> Any:
    """The :class:`~pinadapt.simulation.hardware.LoopOptions` of flags and config (flags win)."""
    from ..simulation.hardware import LoopOptions

    values: dict[str, Any] = {}
    for key in TOML_KEYS:
        value = getattr(args, key, None)
        if value is None:
            value = config.get(key)
        if value is not None:
            values[key] = value
    if isinstance(values.get("friction"), list):
        values["friction"] = tuple(values["friction"])
    return LoopOptions(**values)


def chosen_flags(args: argparse.Namespace) -> list[str]:
    """The loop flags given on the command line (as ``--flag``)."""
    return [f"--{k.replace('_', '-')}" for k in TOML_KEYS if getattr(args, k, None) is not None]


def summary_keys(setup: Any, result: Any) -> dict[str, Any]:
    """``loop`` (every loop setting), ``saturated_fraction`` and ``torque_noise_rms``."""
    from ..simulation.hardware import LoopOptions

    options = setup.loop if setup.loop is not None else LoopOptions()
    s = result.summary
    return {
        "loop": options.settings(),
        "saturated_fraction": s.saturated_fraction,
        "torque_noise_rms": s.torque_noise_rms,
    }

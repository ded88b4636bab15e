"""``pinadapt export``: the deployable controller of a run as self-contained C99.

The controller is the one ``pinadapt run`` would simulate with the same flags or TOML config
(gains, law, loop: the control rate, its update, delay, velocity filter, torque limits), its
desired motion and initial estimate included (:func:`~pinadapt.control.export.export_controller`);
without ``--control-rate`` it runs at 1 kHz. Settings of the simulated plant (noise, encoder
counts, friction in the plant) are not exported themselves, but noise and encoder counts choose
defaults the controller carries: the composite law's forgetting (off with them) and the
acceleration in the law's regressor (``desired`` with them; give
``--adaptation-acceleration`` to choose it for a real arm's noisy measurements).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..exceptions import BackendError
from .flags import add_setting_flags
from .laws import add_law_option

#: The control rate [Hz] of an export without ``--control-rate``.
DEFAULT_RATE = 1000.0


def add_parser(commands: Any) -> argparse.ArgumentParser:
    """Register ``export``: the robot, ``--out``, ``--config`` and ``run``'s flags."""
    parser: argparse.ArgumentParser = commands.add_parser(
        "export",
        help="write the deployable controller as C99 (a header, a source, an example main)",
        description="Write the controller `pinadapt run ROBOT ...` would simulate as "
        "self-contained C99 for a real-time loop: pinadapt_init, pinadapt_step(t, q, tau), "
        "pinadapt_reset and the estimate's accessors, no allocation, no CasADi.",
    )
    parser.add_argument("robot", help="URDF path or example name (see 'pinadapt info --list')")
    parser.add_argument("--out", type=Path, help="output folder (default pinadapt-export/<robot>)")
    parser.add_argument("--config", type=Path, help="TOML file with any of run's settings")
    add_setting_flags(parser, "run")
    add_law_option(parser)
    return parser


def execute(args: argparse.Namespace) -> int:
    """Write the controller's C files; print them and how to build them (exit code 0)."""
    from ..control.export import export_controller
    from ..scenario import Scenario
    from .run import load_config, run_settings

    config = load_config(args.config) if args.config else {}
    settings = run_settings(args, config)
    if settings.get("control_rate") is None:
        settings["control_rate"] = DEFAULT_RATE
    scenario = Scenario.prepare(settings, source=str(args.config or "export"))
    setup = scenario.experiment
    robot = setup.robot
    out = args.out or Path("pinadapt-export") / (robot.name if robot is not None else "arm")
    about = {k: v for k, v in settings.items() if k not in ("robot", "package_dir")}
    try:
        files = export_controller(
            setup.controller, setup.trajectory, setup.sampling, setup.theta_hat0, out,
            about={"robot": settings["robot"], **about},
        )  # fmt: skip
    except NotImplementedError as error:
        raise BackendError(f"cannot export this controller: {error}") from None
    print(f"Wrote {', '.join(f.name for f in files)} in {out}/")
    sources = f"{out}/example_main.c {out}/pinadapt_controller.c"
    print(f"  build: cc -std=c99 -O2 -o controller {sources} -lm")
    return 0

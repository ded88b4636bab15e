"""``pinadapt view``: a finished run in meshcat, live or as offline HTML."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np

from .._interrupts import sigterm_exits
from ..exceptions import ConfigError
from .common import load_robot, run_folder, wait_forever


def add_parser(commands: Any) -> argparse.ArgumentParser:
    """Register ``view``: a run's folder, live or ``--html FILE``."""
    view: argparse.ArgumentParser = commands.add_parser(
        "view", help="replay a finished run in meshcat"
    )
    view.add_argument("run_dir", type=Path, help="a folder written by 'replay' or 'run'")
    view.add_argument("--html", type=Path, help="write an offline HTML file instead of serving")
    return view


def execute(args: argparse.Namespace) -> int:
    """Run ``pinadapt view``: a finished run in meshcat or as HTML; the exit code."""
    import json

    from .output import read_result_csv

    folder = run_folder(args.run_dir)
    try:
        summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError) as error:
        raise ConfigError(str(folder / "summary.json"), f"not a run folder ({error})") from None
    columns = read_result_csv(folder / "results.csv")
    result = result_from_columns(columns, summary)
    robot = load_robot(
        str(summary.get("robot", "planar_2r")),
        package_dirs=summary.get("package_dirs") or (),
        locked_joints=summary.get("locked_joints") or {},
    )
    from .. import visualization

    if args.html:
        path = visualization.export_html(robot, result, args.html)
        print(f"Wrote {path}")
        return 0
    with sigterm_exits():  # the server stops on SIGTERM as on Ctrl-C
        url = visualization.view_result(robot, result)
        print(f"meshcat viewer at {url} (Ctrl-C to stop)", flush=True)
        wait_forever()
    return 0


def result_from_columns(columns: dict[str, np.ndarray], summary: dict[str, Any]) -> Any:
    """Rebuild a :class:`SimulationResult` from a results CSV (for ``view``)."""
    from ..simulation.result import SimulationResult, Summary

    def block(prefix: str) -> np.ndarray:
        keys = sorted(
            (k for k in columns if k.startswith(prefix) and k[len(prefix) :].isdigit()),
            key=lambda k: int(k[len(prefix) :]),
        )
        return (
            np.column_stack([columns[k] for k in keys])
            if keys
            else np.zeros((len(columns["t"]), 0))
        )

    t = columns["t"]
    q = block("q")
    payload_time = summary.get("payload_time")
    s = Summary(
        rms_before=np.asarray(summary.get("rms_before") or [], dtype=float),
        rms_after=None,
        final_error_norm=float(summary.get("final_error_norm") or math.nan),
        theta_hat_final=np.asarray(summary.get("theta_hat_final") or [], dtype=float),
        theta_true_final=None,
        peak_tau=np.asarray(summary.get("peak_tau") or [], dtype=float),
        lyapunov_max_rise=None,
        payload_time=payload_time,
        t_final=float(t[-1]),
        dt=float(summary.get("dt") or 0.0),
        steps=int(summary.get("steps") or 0),
    )
    return SimulationResult(
        t=t,
        q=q,
        q_d=block("qd"),
        e=block("e"),
        qdot=block("qdot"),
        theta_hat=block("thetaHat"),
        theta_true=block("thetaTrue"),
        tau=block("tau"),
        lyapunov=columns.get("V", np.full(t.shape, math.nan)),
        parameter_names=tuple(summary.get("parameter_names") or ()),
        event_times=(payload_time,) if payload_time is not None else (),
        summary=s,
    )

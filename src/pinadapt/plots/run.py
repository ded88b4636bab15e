"""The plots of a run, drawn for control engineers.

- ``tracking.png``: per joint, the position and its reference, and the tracking error
  :math:`e = q - q_d` (or :math:`|e|` on a log scale), in [rad] or [m] by joint type, joints
  named as in the URDF, the payload event marked and labelled.
- ``parameters.png``: up to :data:`SMALL_MULTIPLES` parameters, one panel each (estimate,
  true value dotted, unit); beyond, the relative error
  :math:`\\|\\hat\\theta - \\theta\\| / \\|\\theta\\|` and the :data:`LARGEST` components that
  contribute most to it.
- ``payload.png``: when the run estimates a payload mass, the estimate over time [kg].

Legends sit outside the axes, so they never cover a curve; no axis label is cut at the left
edge (:func:`save` widens the margin where tick labels need it). A log axis starts at
:func:`log_floor`, not at the round-off of :math:`e(0) = 0`. matplotlib is imported on use.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .style import (
    LOG_FLOOR_PERCENTILE,
    PLOT_POINTS,
    floor_log_axis,
    log_floor,
    new_figure,
    palette,
    save,
    thin,
)

if TYPE_CHECKING:  # not at run time: plots must import without Pinocchio (see PlotWorker)
    from ..simulation.loop import SimulationResult

#: Parameters drawn one panel each; more are summarised.
SMALL_MULTIPLES = 8
#: Components drawn beside the relative error of a large parameter vector.
LARGEST = 6
#: Units of the standard parameters' suffixes (see ``PARAMETER_SUFFIXES``).
_SUFFIX_UNITS = {"m": "kg", "mx": "kg·m", "my": "kg·m", "mz": "kg·m"}


@dataclass(frozen=True)
class PlotInfo:
    """What the plots need to know beyond the result (kept small: it is sent to a process).

    Attributes:
        joint_names: One name per joint (default ``joint 1``, ...).
        joint_units: ``"rad"`` or ``"m"`` per joint (default ``"rad"``).
        parameter_units: One unit per parameter, ``""`` where unknown (default: read from
            standard-parameter names such as ``link2.Izz + 0.5·link3.m``).
        payload: How to label the payload event, e.g. ``"0.5 kg at 'tip'"``.
        log_error: Plot :math:`|e|` on a log scale instead of :math:`e`.
    """

    joint_names: tuple[str, ...] | None = None
    joint_units: tuple[str, ...] | None = None
    parameter_units: tuple[str, ...] | None = None
    payload: str | None = None
    log_error: bool = False

    @classmethod
    def of(cls, setup: Any, *, log_error: bool = False) -> PlotInfo:
        """The plot information of an :class:`~pinadapt.simulation.experiment.Experiment`."""
        robot = getattr(setup, "robot", None)
        names = units = None
        if robot is not None:
            names = tuple(j.name for j in robot.joints)
            units = tuple("m" if j.kind == "prismatic" else "rad" for j in robot.joints)
        parameterization = getattr(getattr(setup, "controller", None), "parameterization", None)
        parameter_units = getattr(parameterization, "units", None)
        event = getattr(setup, "payload", None)
        label = None
        if event is not None:
            label = f"{event.payload.mass:g} kg at '{event.payload.link}'"
        return cls(
            joint_names=names,
            joint_units=units,
            parameter_units=None if parameter_units is None else tuple(parameter_units),
            payload=label,
            log_error=log_error,
        )


@dataclass(frozen=True)
class RunLog:
    """The part of a run its plots draw: what a plot worker receives.

    Its arrays and tuples unpickle without importing Pinocchio or the simulation, so a worker
    started before those imports can draw it (see :class:`~pinadapt.cli.output.PlotWorker`).
    The plot functions take a :class:`~pinadapt.simulation.loop.SimulationResult` or this.

    Attributes:
        t: Logged times [s].
        q: Joint coordinates [rad or m], one row per time.
        q_d: Desired joint coordinates [rad or m].
        e: Tracking error :math:`q - q_d` [rad or m].
        theta_hat: Parameter estimates, one row per time.
        theta_true: True parameters (NaN where unknown).
        parameter_names: One name per parameter (empty: unnamed).
        event_times: Payload event times [s].
        q_measured: Measured joint coordinates [rad or m], ``None`` for exact sensors.
        payload_estimate: Estimated payload mass [kg] per time, ``None`` if not estimated.
    """

    t: np.ndarray
    q: np.ndarray
    q_d: np.ndarray
    e: np.ndarray
    theta_hat: np.ndarray
    theta_true: np.ndarray
    parameter_names: tuple[str, ...] = ()
    event_times: tuple[float, ...] = ()
    q_measured: np.ndarray | None = None
    payload_estimate: np.ndarray | None = None

    @property
    def nv(self) -> int:
        """Number of joints."""
        return int(self.q.shape[1])

    @classmethod
    def of(cls, result: SimulationResult | RunLog) -> RunLog:
        """The plotted part of ``result`` (the arrays are shared, not copied)."""
        if isinstance(result, RunLog):
            return result
        series = payload_mass_series(result)
        return cls(
            t=result.t,
            q=result.q,
            q_d=result.q_d,
            e=result.e,
            theta_hat=result.theta_hat,
            theta_true=result.theta_true,
            parameter_names=tuple(result.parameter_names or ()),
            event_times=tuple(float(t) for t in result.event_times),
            q_measured=getattr(result, "q_measured", None),
            payload_estimate=None if series is None else series[1],
        )


def parameter_unit(name: str) -> str:
    """The unit of a standard or base parameter from its name (``""`` when unknown).

    ``link2.m`` is in kg, ``link2.mx`` in kg·m, ``link2.Izz`` in kg·m²; a base parameter has
    the unit of its leading term.
    """
    head = name.strip().split(" ")[0].lstrip("-")
    suffix = head.rsplit(".", 1)[-1] if "." in head else ""
    if suffix in _SUFFIX_UNITS:
        return _SUFFIX_UNITS[suffix]
    if suffix.startswith("I") and len(suffix) == 3:
        return "kg·m²"
    return ""


def plot_tracking(
    path: str | Path,
    result: SimulationResult | RunLog,
    *,
    title: str | None = None,
    info: PlotInfo | None = None,
) -> Path:
    """Positions and references per joint (top), tracking error (bottom), per unit."""
    info = info or PlotInfo()
    n = result.nv
    names = info.joint_names or tuple(f"joint {i + 1}" for i in range(n))
    units = info.joint_units or ("rad",) * n
    groups = [(unit, [i for i in range(n) if units[i] == unit]) for unit in dict.fromkeys(units)]
    figure = new_figure(10.0, 3.0 + 2.4 * len(groups))
    axes = figure.subplots(2 * len(groups), 1, sharex=True, squeeze=False)[:, 0]
    index = thin(result.t.size)
    t = result.t[index]
    colors = palette(n)
    for g, (unit, joints) in enumerate(groups):
        top, bottom = axes[2 * g], axes[2 * g + 1]
        for i in joints:
            top.plot(t, result.q[index, i], color=colors[i], linewidth=1.2, label=names[i])
            top.plot(t, result.q_d[index, i], "--", color=colors[i], linewidth=1.0)
            error = result.e[index, i]
            if info.log_error:
                magnitude = np.abs(error)
                bottom.semilogy(t, np.where(magnitude > 0, magnitude, np.nan), color=colors[i])
            else:
                bottom.plot(t, error, color=colors[i], linewidth=1.0)
        if info.log_error:
            floor_log_axis(bottom, t, np.abs(result.e[index][:, joints]))
        top.set_ylabel(f"position [{unit}]")
        kind = "|e|" if info.log_error else "e = q − q_d"
        bottom.set_ylabel(f"{kind} [{unit}]")
        if not info.log_error:
            bottom.axhline(0.0, color="0.6", linewidth=0.6)
    for ax in axes:
        _mark_events(ax, result)
        ax.grid(True, which="both" if info.log_error else "major", alpha=0.4)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(title or "Joint tracking")
    handles = [
        axes[2 * g].get_lines()[2 * k]
        for g, (_, joints) in enumerate(groups)
        for k in range(len(joints))
    ]
    handles += _style_handles(("-", "actual q"), ("--", "desired q_d"))
    measured = getattr(result, "q_measured", None)  # sampled runs with inexact sensors
    if measured is not None:
        for g, (_, joints) in enumerate(groups):
            for i in joints:
                axes[2 * g].plot(t, measured[index, i], ":", color="0.3", linewidth=0.8)
        handles += _style_handles((":", "measured q"))
    handles += _event_handles(result, info)
    figure.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.79, 0.93), fontsize="small")
    bottom = 0.5 / figure.get_figheight()
    figure.subplots_adjust(left=0.09, right=0.78, bottom=bottom, top=0.93, hspace=0.12)
    return save(figure, path)


def plot_parameters(
    path: str | Path,
    result: SimulationResult | RunLog,
    *,
    title: str | None = None,
    info: PlotInfo | None = None,
) -> Path:
    """Each estimate with its true value (few parameters), or their relative error (many)."""
    info = info or PlotInfo()
    p = result.theta_hat.shape[1]
    names = result.parameter_names or tuple(f"theta{j + 1}" for j in range(p))
    units = info.parameter_units or tuple(parameter_unit(name) for name in names)
    index = thin(result.t.size)
    t = result.t[index]
    hat, truth = result.theta_hat[index], result.theta_true[index]
    known = bool(truth.size) and bool(np.all(np.isfinite(truth)))
    if p <= SMALL_MULTIPLES:
        chosen = list(range(p))
        columns = 2 if p <= 4 else 3
        rows = max(1, math.ceil(p / columns))
        figure = new_figure(10.0, 1.6 + 2.4 * rows)
        grid = figure.add_gridspec(rows, columns, hspace=0.75, wspace=0.3)
        panels = [figure.add_subplot(grid[k // columns, k % columns]) for k in chosen]
        summary_axes = None
        heading = title or "Parameter estimates"
    else:
        # Which components carry the error at the end (or changed most, without the truth).
        gap = np.abs(hat[-1] - truth[-1]) if known else np.abs(hat[-1] - hat[0])
        chosen = sorted(np.argsort(-gap)[:LARGEST].tolist())
        figure = new_figure(10.0, 9.0)
        grid = figure.add_gridspec(3, 3, height_ratios=(1.3, 1, 1), hspace=0.75, wspace=0.3)
        summary_axes = figure.add_subplot(grid[0, :])
        panels = [figure.add_subplot(grid[1 + k // 3, k % 3]) for k in range(len(chosen))]
        heading = title or "Parameter estimates"
        _relative_error(summary_axes, t, hat, truth, known, p, result)
    for ax, j in zip(panels, chosen, strict=True):
        ax.plot(t, hat[:, j], color="C0", linewidth=1.2)
        if known:
            ax.plot(t, truth[:, j], ":", color="k", linewidth=1.2)
        _mark_events(ax, result)
        unit = f" [{units[j]}]" if units[j] else ""
        label = f"θ{j + 1}{unit}"
        if names[j] != f"theta{j + 1}":
            label += f"\n{_short(names[j])}"
        ax.set_title(label, fontsize="small", loc="left")
        ax.tick_params(labelsize="small")
        ax.grid(True, alpha=0.4)
    for ax in panels[-min(len(panels), 3) :]:
        ax.set_xlabel("time [s]", fontsize="small")
    handles = _style_handles(("-", "estimate θ̂"), *([(":", "true value θ")] if known else []))
    handles[0].set_color("C0")
    if known:
        handles[1].set_color("k")
    handles += _event_handles(result, info)
    height = figure.get_figheight()
    figure.suptitle(heading, y=1.0 - 0.12 / height, va="top")
    figure.legend(
        handles=handles,
        loc="upper center",
        ncol=len(handles),
        fontsize="small",
        bbox_to_anchor=(0.5, 1.0 - 0.45 / height),
        frameon=False,
    )
    figure.subplots_adjust(left=0.08, right=0.98, bottom=0.55 / height, top=1.0 - 1.45 / height)
    return save(figure, path)


def payload_mass_series(result: Any) -> tuple[np.ndarray, np.ndarray] | None:
    """``(t, mass)`` of an estimated payload, if the run has one, else ``None``.

    Looks for ``payload_estimate`` on the result (one row per logged step, the mass [kg]
    first), then on its summary (same form).
    """
    for owner in (result, getattr(result, "summary", None)):
        estimate = getattr(owner, "payload_estimate", None)
        if estimate is None:
            continue
        values = np.asarray(estimate, dtype=float)
        if values.ndim == 2:
            values = values[:, 0]
        if values.ndim == 1 and values.shape[0] == result.t.shape[0]:
            return result.t, values
    return None


def plot_payload(
    path: str | Path,
    t: np.ndarray,
    mass: np.ndarray,
    *,
    true_mass: float | None = None,
    event_time: float | None = None,
    title: str | None = None,
) -> Path:
    """The estimated payload mass over time [kg], with the true mass (dotted) when known."""
    figure = new_figure(8.0, 3.6)
    ax = figure.add_subplot()
    index = thin(t.size)
    ax.plot(t[index], mass[index], color="C0", label="estimated mass m̂")
    if true_mass is not None:
        start = event_time if event_time is not None else float(t[0])
        truth = np.where(t[index] >= start, true_mass, 0.0)
        ax.plot(t[index], truth, ":", color="k", label="true mass")
    if event_time is not None:
        ax.axvline(event_time, linestyle=":", color="0.4", label=f"attached (t = {event_time:g} s)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("payload mass [kg]")
    ax.set_title(title or "Payload mass estimate")
    ax.grid(True, alpha=0.4)
    figure.legend(loc="upper left", bbox_to_anchor=(0.78, 0.9), fontsize="small")
    figure.subplots_adjust(left=0.1, right=0.76, bottom=0.14, top=0.9)
    return save(figure, path)


def run_plots(
    directory: Path, result: SimulationResult | RunLog, name: str, info: PlotInfo
) -> list[Callable[[], Path]]:
    """The plots of a run in ``directory``, one function per file, each drawing it when called.

    ``tracking.png`` and ``parameters.png``, and ``payload.png`` when the run estimates a
    payload mass. They share no state, so a caller may draw them in separate processes.
    """
    plots: list[Callable[[], Path]] = [
        functools.partial(
            plot_tracking,
            directory / "tracking.png",
            result,
            title=f"Joint tracking ({name})",
            info=info,
        ),
        functools.partial(
            plot_parameters,
            directory / "parameters.png",
            result,
            title=f"Parameter estimates ({name})",
            info=info,
        ),
    ]
    series = payload_mass_series(result)
    if series is not None:
        plots.append(
            functools.partial(
                plot_payload,
                directory / "payload.png",
                *series,
                true_mass=_mass_of(info.payload),
                event_time=result.event_times[0] if result.event_times else None,
                title=f"Payload mass estimate ({name})",
            )
        )
    return plots


def plot_run(directory: Path, result: SimulationResult | RunLog, name: str, info: PlotInfo) -> None:
    """All the plots of a run in ``directory`` (see :func:`run_plots`)."""
    for draw in run_plots(directory, result, name, info):
        draw()


# --------------------------------------------------------------------------- helpers
def _relative_error(
    ax: Any, t: np.ndarray, hat: np.ndarray, truth: np.ndarray, known: bool, p: int, result: Any
) -> None:
    if known:
        norm = np.maximum(np.linalg.norm(truth, axis=1), 1e-300)
        relative = np.linalg.norm(hat - truth, axis=1) / norm
        ax.semilogy(t, np.where(relative > 0, relative, np.nan), color="C3")
        floor_log_axis(ax, t, relative)
        ax.set_ylabel("‖θ̂ − θ‖ / ‖θ‖")
        ax.set_title(
            f"Relative error of all {p} parameters; below, the {min(LARGEST, p)} with the "
            "largest final |θ̂ⱼ − θⱼ|",
            fontsize="small",
        )
    else:
        norm = max(float(np.linalg.norm(hat[0])), 1e-300)
        ax.plot(t, np.linalg.norm(hat - hat[0], axis=1) / norm, color="C3")
        ax.set_ylabel("‖θ̂ − θ̂(0)‖ / ‖θ̂(0)‖")
        ax.set_title(
            f"Relative change of all {p} parameters (true values unknown); below, the "
            f"{min(LARGEST, p)} that changed most",
            fontsize="small",
        )
    _mark_events(ax, result)
    ax.grid(True, which="both", alpha=0.4)
    ax.set_xlabel("time [s]", fontsize="small")


def _mass_of(label: str | None) -> float | None:
    if not label:
        return None
    try:
        return float(label.split(" kg", 1)[0])
    except ValueError:
        return None


def _short(name: str, limit: int = 40) -> str:
    return name if len(name) <= limit else name[: limit - 1] + "…"


def _style_handles(*styles: tuple[str, str]) -> list[Any]:
    from matplotlib.lines import Line2D

    return [Line2D([], [], linestyle=s, color="0.3", label=label) for s, label in styles]  # type: ignore[arg-type]


def _event_handles(result: Any, info: PlotInfo) -> list[Any]:
    from matplotlib.lines import Line2D

    if not result.event_times:
        return []
    when = ", ".join(f"{e:g}" for e in result.event_times)
    what = f"payload {info.payload.replace(' at ', chr(10) + 'at ')}" if info.payload else "payload"
    label = (
        f"{what}\nattached at t = {when} s" if info.payload else f"payload change\nat t = {when} s"
    )
    return [Line2D([], [], **_EVENT_STYLE, label=label)]


#: How the payload event is drawn (true values are black dotted lines).
_EVENT_STYLE: dict[str, Any] = {"linestyle": "-", "color": "0.55", "linewidth": 1.5, "alpha": 0.7}


def _mark_events(axes: Any, result: Any) -> None:
    for event in result.event_times:
        axes.axvline(event, **_EVENT_STYLE)


__all__: Sequence[str] = (
    "LARGEST",
    "LOG_FLOOR_PERCENTILE",
    "PLOT_POINTS",
    "SMALL_MULTIPLES",
    "PlotInfo",
    "RunLog",
    "log_floor",
    "parameter_unit",
    "payload_mass_series",
    "plot_parameters",
    "plot_payload",
    "plot_run",
    "plot_tracking",
    "run_plots",
)

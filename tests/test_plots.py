"""The plots of a run (pinadapt.plots): units by joint type, names, legends, many parameters."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from pinadapt.lesson.experiment import lesson_experiment
from pinadapt.plots import run as plots
from pinadapt.simulation.loop import SimulationResult

pytestmark = pytest.mark.slow  # draws every plot

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def short_run() -> SimulationResult:
    """Four seconds of the lesson's run (payload change at 3 s)."""
    return lesson_experiment(t_final=4.0).run()


def _figure_of(monkeypatch: pytest.MonkeyPatch) -> list[object]:
    """Capture the figures the plot functions save."""
    saved: list[object] = []
    real = plots.save

    def keep(figure: object, path: object) -> Path:
        saved.append(figure)
        return real(figure, path)

    monkeypatch.setattr(plots, "save", keep)
    return saved


def test_parameter_units_from_names() -> None:
    """Units come from the leading term of a (base) parameter name."""
    assert plots.parameter_unit("link2.m") == "kg"
    assert plots.parameter_unit("link1.mx + 1.5696·link2.m") == "kg·m"
    assert plots.parameter_unit("link1.Izz + 2.46364·link2.m") == "kg·m²"
    assert plots.parameter_unit("-link3.Ixy") == "kg·m²"
    assert plots.parameter_unit("a1") == ""


def test_tracking_plot_units_names_and_legend(
    tmp_path: Path, short_run: SimulationResult, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A prismatic joint gets [m] panels, joints carry their URDF names, the legend is outside."""
    saved = _figure_of(monkeypatch)
    info = plots.PlotInfo(
        joint_names=("shoulder", "slider"), joint_units=("rad", "m"), payload="0.5 kg at 'tip'"
    )
    path = plots.plot_tracking(tmp_path / "t.png", short_run, info=info)
    assert path.read_bytes()[:8] == PNG
    figure = saved[0]
    labels = [ax.get_ylabel() for ax in figure.axes]
    assert labels == ["position [rad]", "e = q − q_d [rad]", "position [m]", "e = q − q_d [m]"]
    legend = figure.legends[0]
    texts = [t.get_text() for t in legend.get_texts()]
    assert texts[:2] == ["shoulder", "slider"]
    assert any("payload 0.5 kg" in t and "t = 3 s" in t for t in texts)
    figure.canvas.draw()
    box = legend.get_window_extent()
    for ax in figure.axes:  # the legend covers no curve
        assert not box.overlaps(ax.get_window_extent())


def test_log_error_plots_the_magnitude(
    tmp_path: Path, short_run: SimulationResult, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With log_error the error panel is |e| on a log axis."""
    saved = _figure_of(monkeypatch)
    plots.plot_tracking(tmp_path / "t.png", short_run, info=plots.PlotInfo(log_error=True))
    error_axes = saved[0].axes[1]
    assert error_axes.get_yscale() == "log"
    assert error_axes.get_ylabel() == "|e| [rad]"


def test_many_parameters_show_the_relative_error(
    tmp_path: Path, short_run: SimulationResult, monkeypatch: pytest.MonkeyPatch
) -> None:
    """At 43 parameters: one relative-error panel and the LARGEST components with most error."""
    rng = np.random.default_rng(0)
    p = 43
    rows = short_run.t.size
    truth = np.tile(rng.uniform(0.5, 2.0, p), (rows, 1))
    hat = truth.copy()
    hat[:, 7] += 1.0  # the component with the largest error
    big = dataclasses.replace(
        short_run,
        theta_hat=hat,
        theta_true=truth,
        parameter_names=tuple(f"link{j}.Izz" for j in range(p)),
    )
    saved = _figure_of(monkeypatch)
    plots.plot_parameters(tmp_path / "p.png", big)
    axes = saved[0].axes
    assert len(axes) == 1 + plots.LARGEST
    assert axes[0].get_ylabel() == "‖θ̂ − θ‖ / ‖θ‖"
    assert any(ax.get_title(loc="left").startswith("θ8 [kg·m²]") for ax in axes[1:])
    texts = [t.get_text() for t in saved[0].legends[0].get_texts()]
    assert "true value θ" in texts


def test_few_parameters_one_panel_each(
    tmp_path: Path, short_run: SimulationResult, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The lesson's 5 parameters get a panel each, with units, and the dotted truth explained."""
    saved = _figure_of(monkeypatch)
    units = ("kg·m²", "kg·m²", "kg·m²", "N·m", "N·m")
    plots.plot_parameters(tmp_path / "p.png", short_run, info=plots.PlotInfo(parameter_units=units))
    axes = saved[0].axes
    assert len(axes) == 5
    assert axes[3].get_title(loc="left") == "θ4 [N·m]"
    texts = [t.get_text() for t in saved[0].legends[0].get_texts()]
    assert texts[:2] == ["estimate θ̂", "true value θ"]


def test_payload_mass_is_plotted_when_estimated(
    tmp_path: Path, short_run: SimulationResult
) -> None:
    """A result carrying payload_estimate gets payload.png; one without gets none."""
    plots.plot_run(tmp_path, short_run, "lesson", plots.PlotInfo())
    assert not (tmp_path / "payload.png").exists()

    class WithPayload:
        def __init__(self, result: SimulationResult) -> None:
            self._result = result
            self.payload_estimate = np.minimum(result.t / 4.0, 0.5)

        def __getattr__(self, name: str) -> object:
            return getattr(self._result, name)

    plots.plot_run(
        tmp_path, WithPayload(short_run), "lesson", plots.PlotInfo(payload="0.5 kg at 'tip'")
    )  # type: ignore[arg-type]
    assert (tmp_path / "payload.png").read_bytes()[:8] == PNG


@pytest.fixture(scope="module")
def arm_run(planar_2r: object) -> SimulationResult:
    """Two seconds of the 2R arm from its reference (e(0) = 0), logged at 200 Hz."""
    from pinadapt import arm_experiment

    return arm_experiment(planar_2r, t_final=2.0).run(log_every=5)  # type: ignore[arg-type]


def _fills(bottom: float, values: np.ndarray) -> bool:
    """Whether a log axis from ``bottom`` lets ``values`` fill it (within 3 decades, not cut)."""
    positive = values[np.isfinite(values) & (values > 0)]
    return 1e-3 * float(np.median(positive)) <= bottom <= float(np.percentile(positive, 5))


def test_log_error_axis_starts_where_the_errors_are(
    tmp_path: Path, arm_run: SimulationResult, monkeypatch: pytest.MonkeyPatch
) -> None:
    """|e| on a log axis starts near the errors, not at e(0)'s round-off (1e-16 on the Panda)."""
    e = arm_run.e.copy()
    e[0] = 1.1e-16  # the round-off of q(0) − q_d(0) a run on the Panda logs
    run = dataclasses.replace(arm_run, e=e)
    saved = _figure_of(monkeypatch)
    plots.plot_tracking(tmp_path / "t.png", run, info=plots.PlotInfo(log_error=True))
    bottom, top = saved[0].axes[1].get_ylim()
    assert _fills(bottom, np.abs(e))
    assert np.max(np.abs(e)) <= top <= 2 * np.max(np.abs(e))


def test_relative_error_axis_from_the_true_prior(
    tmp_path: Path, arm_run: SimulationResult, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Starting from the truth (error 0 at t = 0) the relative-error axis still fits the data."""
    p = 43
    rows = arm_run.t.size
    truth = np.ones((rows, p))
    hat = truth + 1e-3 * np.sin(np.linspace(0.0, 3.0, rows))[:, None] * np.arange(1, p + 1)
    run = dataclasses.replace(arm_run, theta_hat=hat, theta_true=truth, parameter_names=())
    saved = _figure_of(monkeypatch)
    plots.plot_parameters(tmp_path / "p.png", run)
    relative = np.linalg.norm(hat - truth, axis=1) / np.linalg.norm(truth, axis=1)
    assert _fills(saved[0].axes[0].get_ylim()[0], relative)


def test_no_axis_label_is_cut_at_the_left(
    tmp_path: Path, short_run: SimulationResult, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A relative error within one decade (×10⁻² tick labels, as on the Panda) keeps its label."""
    p = 43
    rows = short_run.t.size
    truth = np.ones((rows, p))
    hat = truth * (1.0 + np.linspace(0.003, 0.015, rows))[:, None]  # 2e-2 ... 1e-1 relative
    run = dataclasses.replace(short_run, theta_hat=hat, theta_true=truth, parameter_names=())
    saved = _figure_of(monkeypatch)
    plots.plot_parameters(tmp_path / "p.png", run)
    figure = saved[0]
    renderer = figure.canvas.get_renderer()
    for ax in figure.axes:
        assert ax.get_tightbbox(renderer).x0 >= 0, ax.get_ylabel()

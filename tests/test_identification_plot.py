"""The plots of an identification are drawn (PNG files) from real results."""

from __future__ import annotations

from pathlib import Path

import pytest

from _identification import clean_log
from pinadapt import Robot, identify
from pinadapt.identification import online, plot


@pytest.mark.slow  # draws four figures with matplotlib: 5-10 s on a shared machine
def test_every_plot_is_written(planar_2r: Robot, tmp_path: Path) -> None:
    """Torques, residuals, parameters and the online estimate are written as PNG files."""
    log = clean_log(planar_2r, 6.0, viscous=0.3, torque_noise=0.02)
    fit, held = log.split(0.5)
    ident = identify(planar_2r, fit, friction="viscous")
    logs = [("fit", fit), ("held out", held)]
    paths = [
        plot.plot_torques(tmp_path / "torques.png", ident, logs),
        plot.plot_residuals(tmp_path / "residuals.png", ident, logs),
        plot.plot_parameters(tmp_path / "parameters.png", ident),
        plot.plot_online(tmp_path / "online.png", ident, online(ident, fit)),
    ]
    for path in paths:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

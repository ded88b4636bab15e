"""The lesson's physical replay under each law, run once per test session.

Several test files check these runs (the composite law's convergence, the README's table);
running each once keeps the suite short. Runs are cached by their arguments: a test must not
modify a result it gets.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from pinadapt.control.adaptation import Composite
from pinadapt.lesson.experiment import physical_lesson_experiment
from pinadapt.simulation.experiment import Experiment
from pinadapt.simulation.result import SimulationResult


def run_watching_restarts(experiment: Experiment) -> tuple[SimulationResult, list[float]]:
    """Run ``experiment`` (its law a Composite) and give when its law restarted [s]."""
    law = experiment.controller.law
    assert isinstance(law, Composite)
    constrain, times, steps = law.constrain, [], [0]

    def watched(theta: np.ndarray, state: np.ndarray) -> np.ndarray:
        steps[0] += 1  # called after each step
        before = law._split(state)[4][2]
        out = constrain(theta, state)
        if law._split(out)[4][2] == 1.0 and before != 1.0:
            times.append(steps[0] * experiment.dt)
        return out

    law.constrain = watched  # type: ignore[method-assign]
    return experiment.run(), times


def physical_replay(
    law: str = "gradient", gamma: float | None = None
) -> tuple[SimulationResult, tuple[float, ...]]:
    """``pinadapt replay --physical`` under ``law`` (Γ = ``gamma``·I if given).

    Also when a composite law restarted [s] (empty for the other laws).
    """
    return _physical_replay(law, gamma)  # one cache key however the arguments are passed


@cache
def _physical_replay(law: str, gamma: float | None) -> tuple[SimulationResult, tuple[float, ...]]:
    options = None if gamma is None else {"Gamma": gamma}
    experiment = physical_lesson_experiment(law=law, law_options=options)
    if law == "composite":
        result, restarts = run_watching_restarts(experiment)
        return result, tuple(restarts)
    return experiment.run(lyapunov=False), ()


def physical_replay_run(law: str = "gradient", gamma: float | None = None) -> SimulationResult:
    """The run of ``pinadapt replay --physical`` under ``law``, as the command runs it.

    On the default backend (``auto``: the compiled loop where a compiler exists, which equals
    the Python loop to 1e-10, see test_compiled.py), not the tests' Python default; the
    restarts of the composite law are :func:`physical_replay`'s (Python's) to watch.
    """
    return _default_run(law, gamma)


@cache
def _default_run(law: str, gamma: float | None) -> SimulationResult:
    options = None if gamma is None else {"Gamma": gamma}
    experiment = physical_lesson_experiment(law=law, law_options=options)
    return experiment.run(lyapunov=False, backend="auto")

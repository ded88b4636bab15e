"""One scenario: settings → experiment → run → summary figures, shared by ``run`` and sweeps.

A scenario is a flat mapping of settings: the rows of :mod:`pinadapt.settings` (the keys of
``pinadapt run``'s TOML config) plus ``robot``; :data:`KEYS` are those a scenario takes.
``pinadapt run``, ``compare`` and ``sweep`` all build their experiments from it
(:func:`experiment_options` maps the settings to the option objects of
:func:`~pinadapt.simulation.experiment.arm_experiment`), so a row added to the table is a
``run`` setting and sweepable at once.

:func:`run_scenario` runs one scenario to a :class:`ScenarioResult` whose ``status`` is
``ok``, ``diverged``, ``error`` or ``interrupted``, with scalar summary :data:`FIGURES`.
"""

from ..settings import LOG_RATE
from .options import experiment_options
from .run import (
    FIGURES,
    MAX_ROWS,
    STATUSES,
    Scenario,
    ScenarioResult,
    Status,
    figures,
    is_example,
    load_robot,
    robot_spec,
    run_scenario,
    summary_dict,
)
from .settings import (
    KEYS,
    NUMBER,
    Key,
    check_settings,
    check_value,
    closest,
    scenario_id,
    unknown_key,
)

__all__ = [
    "FIGURES",
    "KEYS",
    "LOG_RATE",
    "MAX_ROWS",
    "NUMBER",
    "STATUSES",
    "Key",
    "Scenario",
    "ScenarioResult",
    "Status",
    "check_settings",
    "check_value",
    "closest",
    "experiment_options",
    "figures",
    "is_example",
    "load_robot",
    "robot_spec",
    "run_scenario",
    "scenario_id",
    "summary_dict",
    "unknown_key",
]

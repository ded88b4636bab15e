"""One scenario: settings → experiment → run → summary figures, shared by ``run`` and sweeps.

A scenario is a flat mapping of settings (the keys of ``pinadapt run``'s TOML config plus
``robot``). :data:`KEYS` is the one table of those settings: what type each takes, where it
goes (:func:`~pinadapt.simulation.experiment.arm_experiment` or
:meth:`~pinadapt.simulation.experiment.Experiment.run`), its unit and label. ``pinadapt run``
and ``pinadapt sweep`` both read it, so a key added to :data:`KEYS` in :mod:`.settings`
(one line, plus its parameter in ``arm_experiment`` or ``Experiment.run``) is a ``run``
setting and sweepable at once.

:func:`run_scenario` runs one scenario to a :class:`ScenarioResult` whose ``status`` is
``ok``, ``diverged``, ``error`` or ``interrupted``, with scalar summary :data:`FIGURES`.
"""

from .run import (
    FIGURES,
    LOG_RATE,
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
    "figures",
    "is_example",
    "load_robot",
    "robot_spec",
    "run_scenario",
    "scenario_id",
    "summary_dict",
    "unknown_key",
]

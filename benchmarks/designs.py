"""Write the designed exciting trajectories that ship with pinadapt, for every example arm.

``arm_experiment`` (and so ``pinadapt run ROBOT``) uses, by default, a trajectory designed for
the arm (:func:`pinadapt.excite`, ``DESIGN_PERIOD`` seconds), which takes seconds to a minute
to compute. For the example arms these designs are shipped in
``src/pinadapt/excitation/designs/`` under the cache's file names, so their first run starts
at once. Run this after a change of the design, of the example arms or of pinadapt's version
(the file names hash them; ``tests/test_design.py`` says when they are stale). It is
a maintenance tool, not part of the benchmark suite: it writes into ``src/``::

    python benchmarks/designs.py            # every example arm (several minutes)
    python benchmarks/designs.py panda ur5  # some of them
"""

from __future__ import annotations

import sys
import time
import warnings

from pinadapt import EXAMPLES, BaseParameterization, Robot, excite
from pinadapt.excitation.cache import SHIPPED, design_file_name
from pinadapt.simulation.experiment import DESIGN_PERIOD


def main(names: list[str]) -> int:
    SHIPPED.mkdir(exist_ok=True)
    for name in names or sorted(EXAMPLES):
        robot = Robot.from_example(name)
        settings = {"duration": DESIGN_PERIOD}
        target = SHIPPED / design_file_name(robot, settings)
        for old in SHIPPED.glob(f"{target.name.rsplit('-', 1)[0]}-*.toml"):
            old.unlink()
        start = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            trajectory = excite(robot, parameterization=BaseParameterization(robot), **settings)
        trajectory.write(target)
        notes = "; ".join(str(w.message) for w in caught)
        print(f"{name}: {target.name} in {time.perf_counter() - start:.0f} s {notes}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""Shared fixtures: example robots loaded once per session, random chains, random generators.

Robots are shared between tests, so tests must not modify them (``Robot`` methods never do;
``with_payload`` returns a new robot).
"""

# ruff: noqa: E402 (the BLAS threads are set before NumPy is imported)
from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from pathlib import Path

# One BLAS thread per process (set before NumPy loads OpenBLAS; pytest-xdist's workers and the
# tests' subprocesses inherit it). pinadapt's matrices are small: extra BLAS threads only spin
# between calls, and with two workers on two cores each one's spinning threads take the other
# worker's core (measured: 10-20 % of a test's CPU time). Dask's workers do the same by default.
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import numpy as np
import pytest

from _chains import CHAIN_SEEDS, load_example, write_random_chain
from pinadapt import EXAMPLES, Robot

REPO = Path(__file__).resolve().parents[1]
PLANAR_2R_URDF = REPO / "robots" / "planar_2r.urdf"
ARM3_MJCF = Path(__file__).resolve().parent / "data" / "arm3.xml"


@pytest.fixture(scope="session", autouse=True)
def compiled_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """One cache of compiled loops for the session; the Python loop unless a test asks.

    Tests of other modules run the Python backend (``PINADAPT_BACKEND=python``, also for
    the CLI's subprocesses) so that they compile nothing; the compiled backend's tests pass
    ``backend=`` explicitly and share the compiled artefacts through this folder. Loops an
    earlier session of the same process loaded are forgotten, so that a mutation run's forked
    sessions compile the mutated code instead of reusing the original's library.
    ``PINADAPT_TEST_CACHE_DIR`` names a folder kept across sessions instead: the mutation runs
    of modules that no compiled form contains (``benchmarks/mutation.py``) set it, so that
    their mutants do not each compile the same loops again.
    """
    kept = os.environ.get("PINADAPT_TEST_CACHE_DIR")
    folder = Path(kept) if kept else tmp_path_factory.mktemp("pinadapt-cache")
    folder.mkdir(parents=True, exist_ok=True)
    loaded = sys.modules.get("pinadapt.codegen.cache")
    if loaded is not None:  # a session forked from one that loaded loops (mutmut): compile anew
        loaded._LOADED.clear()
    saved = {k: os.environ.get(k) for k in ("PINADAPT_CACHE_DIR", "PINADAPT_BACKEND")}
    os.environ["PINADAPT_CACHE_DIR"] = str(folder)
    os.environ["PINADAPT_BACKEND"] = "python"
    yield folder
    for key, value in saved.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value


@pytest.fixture(scope="session")
def planar_2r() -> Robot:
    """The lesson's planar 2R arm (default gravity)."""
    return load_example("planar_2r")


@pytest.fixture(scope="session")
def panda() -> Robot:
    """Franka Panda, fingers locked."""
    return load_example("panda")


@pytest.fixture(scope="session")
def ur5() -> Robot:
    """Universal Robots UR5."""
    return load_example("ur5")


@pytest.fixture(scope="session")
def kinova() -> Robot:
    """Kinova Jaco2 (three continuous joints)."""
    return load_example("kinova")


@pytest.fixture(scope="session")
def arm3() -> Robot:
    """The 3-joint MJCF test arm (tests/data/arm3.xml): armature, damping, friction loss."""
    return Robot.from_mjcf(ARM3_MJCF)


@pytest.fixture(scope="session", params=sorted(EXAMPLES))
def example_robot(request: pytest.FixtureRequest) -> Robot:
    """Each example robot of ``pinadapt.EXAMPLES`` in turn."""
    return load_example(request.param)


@pytest.fixture(scope="session")
def chain_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A session folder for generated URDFs."""
    return tmp_path_factory.mktemp("chains")


@pytest.fixture(scope="session", params=CHAIN_SEEDS, ids=lambda seed: f"chain{seed}")
def random_chain(request: pytest.FixtureRequest, chain_dir: Path) -> Robot:
    """A random serial chain (revolute, prismatic and continuous joints), one per seed."""
    path, _ = write_random_chain(chain_dir, request.param)
    return Robot.from_urdf(path)


@pytest.fixture(scope="session")
def mixed_chain(chain_dir: Path) -> Robot:
    """A random 5-joint chain that has every supported joint kind."""
    kinds = ("revolute", "continuous", "prismatic", "revolute", "continuous")
    path, _ = write_random_chain(chain_dir, 1234, kinds=kinds)
    return Robot.from_urdf(path)


@pytest.fixture
def rng() -> np.random.Generator:
    """A fresh, seeded random generator."""
    return np.random.default_rng(20240611)

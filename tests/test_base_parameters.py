"""Base parameters: Y_b K π = Y π, published ranks, readable names, express()."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from _chains import (
    JOINT_KINDS,
    assert_relative_close,
    load_example,
    random_state,
    write_random_chain,
)
from pinadapt import (
    BaseParameters,
    DimensionError,
    InvalidValueError,
    NotIdentifiableError,
    PinadaptError,
    Robot,
    lesson,
)

ZERO_GRAVITY = (0.0, 0.0, 0.0)


@pytest.fixture(scope="module")
def planar_base(planar_2r) -> BaseParameters:
    """Base parameters of the planar 2R arm."""
    return BaseParameters.from_robot(planar_2r)


def _check_reconstruction(robot, base: BaseParameters, rng: np.random.Generator) -> None:
    pi = robot.standard_parameters().values
    theta_b = base.from_standard(pi)
    assert theta_b.shape == (base.rank,)
    for _ in range(5):
        state = random_state(robot, rng)
        Y = robot.regressor(*state)
        Y_b = base.reduce(Y)
        assert Y_b.shape == (robot.nv, base.rank)
        assert_relative_close(Y_b @ base.K @ pi, Y @ pi, 1e-9)
        assert_relative_close(Y_b @ theta_b, Y @ pi, 1e-9)
        # Y = Y_b K column by column: the identity holds for every π, not only this one.
        assert_relative_close(Y_b @ base.K, Y, 1e-9)


@pytest.mark.parametrize("robot_fixture", ["planar_2r", "panda", "ur5", "kinova", "mixed_chain"])
def test_base_regressor_reproduces_torques(robot_fixture, request):
    """Y_b K π equals Y π at fresh random states (not those the base was computed from)."""
    robot = request.getfixturevalue(robot_fixture)
    base = BaseParameters.from_robot(robot, seed=0)
    _check_reconstruction(robot, base, np.random.default_rng(987))


def test_base_regressor_reproduces_torques_on_random_chains(random_chain):
    """Y_b K π equals Y π at fresh random states on random chains."""
    base = BaseParameters.from_robot(random_chain)
    _check_reconstruction(random_chain, base, np.random.default_rng(55))


def test_base_regressor_reproduces_torques_every_example(example_robot):
    """Y_b K π equals Y π at fresh random states on every example arm."""
    base = BaseParameters.from_robot(example_robot)
    _check_reconstruction(example_robot, base, np.random.default_rng(3))


@pytest.mark.parametrize(
    ("name", "gravity", "rank"),
    [
        ("planar_2r", None, 6),
        ("planar_2r", ZERO_GRAVITY, 4),
        # Gaz et al. 2019 (RA-L 4(4)): 43 base inertial parameters; Khalil's rule 70 − 21 − 6.
        ("panda", None, 43),
        ("panda", ZERO_GRAVITY, 39),
        # Khalil's rule for the UR5: 60 − 18 − 6.
        ("ur5", None, 36),
        ("ur5", ZERO_GRAVITY, 34),
    ],
)
def test_known_ranks(name, gravity, rank):
    """The number of base parameters matches the published / classical counts."""
    base = BaseParameters.from_robot(load_example(name, gravity))
    assert base.rank == rank
    assert base.K.shape == (rank, 10 * load_example(name).n_bodies)
    assert len(base.names) == len(base.independent) == rank


@pytest.mark.parametrize("name", ["planar_2r", "panda", "ur5"])
def test_rank_is_stable_across_seeds_and_samples(name):
    """The rank is the same for several seeds and sample counts."""
    robot = load_example(name)
    ranks = {
        BaseParameters.from_robot(robot, seed=seed, samples=samples).rank
        for seed in (0, 1, 7)
        for samples in (None, 60, 150)
    }
    assert len(ranks) == 1


def test_rank_gap_is_clear(example_robot):
    """On every example arm the kept pivots are >= 1e-7 and the dropped ones <= 1e-11.

    The tolerance (1e-8) sits inside that gap with room on both sides: so101's smallest kept
    pivot is about 1.3e-6, kinova's largest dropped one about 1.2e-13.
    """
    base = BaseParameters.from_robot(example_robot)
    assert base.pivots[base.rank - 1] >= 1e-7
    if base.rank < base.n_standard:
        assert base.pivots[base.rank] <= 1e-11
    assert np.all(base.pivots[: base.rank] >= base.pivots[base.rank - 1])


def test_rank_is_the_singular_value_gap(example_robot):
    """The rank equals the position of the largest gap in W's singular values (own samples)."""
    base = BaseParameters.from_robot(example_robot)
    rng = np.random.default_rng(2024)
    W = np.vstack(
        [example_robot.regressor(*random_state(example_robot, rng)) for _ in range(base.rank)]
    )
    sv = np.linalg.svd(W, compute_uv=False)
    sv = np.maximum(sv / sv[0], 1e-18)  # round-off sits near 1e-16; exact zeros are floored
    gaps = -np.diff(np.log10(sv))
    if sv[-1] > 1e-11:  # full column rank
        assert base.rank == base.n_standard
    else:
        assert base.rank == int(np.argmax(gaps)) + 1


def test_selection_structure(planar_base):
    """K has the identity on the independent columns and the pivots are normalised."""
    K = planar_base.K
    np.testing.assert_array_equal(K[:, list(planar_base.independent)], np.eye(planar_base.rank))
    assert list(planar_base.independent) == sorted(planar_base.independent)
    assert planar_base.pivots[0] == pytest.approx(1.0)
    assert planar_base.n_standard == 20
    assert planar_base.tolerance == pytest.approx(1e-8)


def test_planar_2r_names(planar_base, planar_2r):
    """The 2R arm's base parameters have the classical regrouped names."""
    names = planar_base.names
    assert "link1.Izz + 2.46364·link2.m" in names
    assert "link1.mx + 1.5696·link2.m" in names
    assert set(names) >= {"link1.my", "link2.mx", "link2.my", "link2.Izz"}
    assert planar_base.standard_names == planar_2r.parameter_names


def test_planar_2r_zero_gravity_names():
    """Without gravity the 2R arm keeps 4 combinations and loses link1's first moments."""
    base = BaseParameters.from_robot(load_example("planar_2r", ZERO_GRAVITY))
    assert base.rank == 4
    assert "link1.Izz + 2.46364·link2.m" in base.names
    assert not any(name.startswith("link1.mx") for name in base.names)


def test_deterministic_for_a_seed(panda):
    """Two computations with the same seed give the same K, names and pivots."""
    first = BaseParameters.from_robot(panda, seed=11)
    second = BaseParameters.from_robot(panda, seed=11)
    np.testing.assert_array_equal(first.K, second.K)
    np.testing.assert_array_equal(first.pivots, second.pivots)
    assert first.names == second.names
    assert first.independent == second.independent


def test_express_lesson_parameters(planar_base, planar_2r):
    """The lesson's θ = L π is expressed in base parameters: T K = L and T θ_b = θ."""
    L = lesson.parameter_map(planar_2r)
    T = planar_base.express(L)
    assert T.shape == (5, planar_base.rank)
    np.testing.assert_allclose(T @ planar_base.K, L, rtol=0, atol=1e-10)
    theta_b = planar_base.from_standard(planar_2r.standard_parameters())
    np.testing.assert_allclose(T @ theta_b, lesson.THETA_NOMINAL, rtol=0, atol=1e-10)


def test_express_refuses_non_identifiable_row(planar_base, planar_2r):
    """The row selecting link2.m alone is not identifiable and raises NotIdentifiableError."""
    row = np.zeros(planar_base.n_standard)
    row[planar_2r.parameter_names.index("link2.m")] = 1.0
    with pytest.raises(NotIdentifiableError, match="not identifiable") as info:
        planar_base.express(row)
    assert info.value.residual > 1e-3
    assert isinstance(info.value, PinadaptError)


def test_express_a_single_identifiable_row(planar_base, planar_2r):
    """A single row (1-D L) for link2.Izz is expressed as a 1 x r matrix."""
    row = np.zeros(planar_base.n_standard)
    row[planar_2r.parameter_names.index("link2.Izz")] = 1.0
    T = planar_base.express(row)
    assert T.shape == (1, planar_base.rank)
    np.testing.assert_allclose(T @ planar_base.K, row[None, :], rtol=0, atol=1e-10)


def test_express_is_scale_invariant(planar_base, planar_2r):
    """Identifiability does not depend on the row's scale: 1e6·Izz is, 1e-9·m is not."""
    names = planar_2r.parameter_names
    izz, mass = np.zeros(planar_base.n_standard), np.zeros(planar_base.n_standard)
    izz[names.index("link2.Izz")] = 1e6
    mass[names.index("link2.m")] = 1e-9
    T = planar_base.express(izz)
    np.testing.assert_allclose(T @ planar_base.K, izz[None, :], rtol=0, atol=1e-4)
    with pytest.raises(NotIdentifiableError):
        planar_base.express(mass)


def test_express_wrong_width(planar_base):
    """An L with the wrong number of columns raises DimensionError with the shapes."""
    with pytest.raises(DimensionError, match="'L'") as info:
        planar_base.express(np.zeros((2, 7)))
    assert (info.value.expected, info.value.actual) == ((-1, 20), (2, 7))


def test_reduce_wrong_shape(planar_base):
    """A regressor with the wrong number of columns raises DimensionError with the shapes."""
    with pytest.raises(DimensionError, match="'Y'") as info:
        planar_base.reduce(np.zeros((2, 19)))
    assert (info.value.expected, info.value.actual) == ((-1, 20), (2, 19))


def test_from_standard_wrong_size(planar_base):
    """Standard parameters of the wrong size raise DimensionError."""
    with pytest.raises(DimensionError, match="'pi'"):
        planar_base.from_standard(np.zeros(19))


@pytest.mark.parametrize("tolerance", [0.0, 1.0, -1e-3, 2.0])
def test_invalid_tolerance(planar_2r, tolerance):
    """A tolerance outside (0, 1) raises InvalidValueError."""
    with pytest.raises(InvalidValueError, match=r"^'tolerance' must be in \(0, 1\), got "):
        BaseParameters.from_robot(planar_2r, tolerance=tolerance)


def test_invalid_samples(planar_2r):
    """Zero samples raise InvalidValueError; one sample (two torque rows) is accepted."""
    with pytest.raises(InvalidValueError, match=r"^'samples' must be >= 1, got 0$"):
        BaseParameters.from_robot(planar_2r, samples=0)
    assert BaseParameters.from_robot(planar_2r, samples=1).rank <= planar_2r.nv


def test_tolerance_reaches_the_rank_decision(panda):
    """from_robot's tolerance is the one the QR's rank test uses (a coarse one keeps fewer)."""
    fine = BaseParameters.from_robot(panda)
    coarse = BaseParameters.from_robot(panda, tolerance=0.5)
    assert coarse.tolerance == 0.5
    assert coarse.rank < fine.rank
    assert np.all(coarse.pivots[: coarse.rank] > 0.5)
    assert np.all(coarse.pivots[coarse.rank :] <= 0.5)


def _parse_combination(name: str, names: tuple[str, ...]) -> np.ndarray:
    """The coefficient row a base parameter's readable name stands for."""
    row = np.zeros(len(names))
    for i, token in enumerate(name.replace("- ", "-").replace("+ ", "+").split(" ")):
        sign = -1.0 if token.startswith("-") else 1.0
        token = token.lstrip("+-")
        factor, _, standard = token.rpartition("·")
        row[names.index(standard)] += sign * (float(factor) if factor else 1.0)
        assert i > 0 or sign > 0, "a base parameter's leading term has coefficient +1"
    return row


def test_names_read_back_as_the_rows_of_k(example_robot):
    """Each readable name parses back into its row of K (signs, 6 digits, the lead term first)."""
    base = BaseParameters.from_robot(example_robot)
    for name, row, lead in zip(base.names, base.K, base.independent, strict=True):
        parsed = _parse_combination(name, base.standard_names)
        np.testing.assert_allclose(parsed, row, rtol=1e-5, atol=1e-12)
        assert name.split(" ")[0] == base.standard_names[lead]


def test_from_regressor_needs_a_matrix():
    """from_regressor refuses a 1-D array with DimensionError."""
    with pytest.raises(DimensionError, match="'W'"):
        BaseParameters.from_regressor(np.zeros(5))


def test_from_regressor_synthetic():
    """A synthetic W with a duplicated and a zero column gives rank 2 and the expected K."""
    rng = np.random.default_rng(0)
    a, b = rng.standard_normal((2, 50))
    W = np.column_stack([a, b, 2.0 * a - b, np.zeros(50)])
    base = BaseParameters.from_regressor(W)
    assert base.rank == 2
    assert base.independent == (0, 1)
    np.testing.assert_allclose(base.K, [[1, 0, 2, 0], [0, 1, -1, 0]], atol=1e-12)
    assert base.names == ("pi0 + 2·pi2", "pi1 - pi2")


# --------------------------------------------------------------------------- property-based
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**31 - 1),
    kinds=st.lists(st.sampled_from(JOINT_KINDS), min_size=1, max_size=5).map(tuple),
)
def test_property_base_reconstruction_on_generated_chains(tmp_path_factory, seed, kinds):
    """For any generated chain, Y_b K π = Y π at fresh states, and K has full row rank."""
    folder = tmp_path_factory.mktemp("chains", numbered=True)
    path, _ = write_random_chain(folder, seed, kinds=kinds)
    robot = Robot.from_urdf(path)
    base = BaseParameters.from_robot(robot, seed=seed % 1000)
    assert 1 <= base.rank <= 10 * robot.n_bodies
    assert np.linalg.matrix_rank(base.K) == base.rank
    pi = robot.standard_parameters().values
    rng = np.random.default_rng(seed + 1)
    for _ in range(3):
        Y = robot.regressor(*random_state(robot, rng))
        assert_relative_close(base.reduce(Y) @ base.from_standard(pi), Y @ pi, rtol=1e-9)


@pytest.mark.parametrize("scale", [1e-9, 1.0, 1e9])
def test_from_regressor_is_scale_invariant(scale):
    """Rank, columns and K of c·W are those of W for any c (the pivots are relative)."""
    rng = np.random.default_rng(8)
    A = rng.normal(size=(12, 3))
    W = np.column_stack([A[:, 0], A[:, 1], A[:, 0] + 2.0 * A[:, 1], A[:, 2], -A[:, 2]])
    base = BaseParameters.from_regressor(scale * W)
    assert base.rank == 3
    assert base.independent == (0, 1, 3)
    np.testing.assert_allclose(base.K[:, [2, 4]], [[1.0, 0.0], [2.0, 0.0], [0.0, -1.0]], atol=1e-9)
    single = BaseParameters.from_regressor(scale * np.outer(A[:, 0], [1.0, 2.0]))  # rank 1
    assert single.rank == 1
    assert single.pivots[0] == 1.0
    zero_column = BaseParameters.from_regressor(scale * np.outer(A[:, 0], [1.0, 0.0]))
    assert zero_column.rank == 1  # a second pivot of exactly 0 does not unscale the first
    assert zero_column.independent == (0,)


def test_from_regressor_of_zeros_has_rank_zero():
    """A zero regressor identifies nothing: rank 0, pivots 0 (not NaN), K empty."""
    base = BaseParameters.from_regressor(np.zeros((4, 3)))
    assert base.rank == 0
    np.testing.assert_array_equal(base.pivots, np.zeros(3))
    assert base.K.shape == (0, 3)


def test_pivoted_choice_when_the_unpivoted_qr_disagrees():
    """Columns that each add a direction but together span one: the pivoted QR's column is kept.

    Column 0 is (δ, 0) and column 1 is (1, δ): the unpivoted QR sees two new directions of size
    δ = 5e-5 each (above the 1e-8 tolerance), but the pivoted one a second pivot δ² below it.
    """
    delta = 5e-5
    base = BaseParameters.from_regressor(np.array([[delta, 1.0], [0.0, delta]]), ("a", "b"))
    assert base.rank == 1
    assert base.independent == (1,)
    assert base.standard_names == ("a", "b")
    assert base.names == ("b + 5e-05·a",)
    np.testing.assert_allclose(base.K, [[delta / (1.0 + delta**2), 1.0]], rtol=1e-12)
    wide = np.array([[delta, 0.0, 1.0], [0.0, 1.0, 0.0], [0.0, 0.0, delta]])
    assert BaseParameters.from_regressor(wide).independent == (1, 2)


def test_from_regressor_wrong_dimension_message():
    """A 1-D W names the expected 2-D shape exactly."""
    with pytest.raises(DimensionError, match=r"^'W' must have shape \(-1, -1\), got \(5,\)$"):
        BaseParameters.from_regressor(np.zeros(5))

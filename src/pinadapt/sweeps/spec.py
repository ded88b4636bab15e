"""A sweep file: a base scenario, a ``[grid]`` of lists and/or ``[random]`` distributions.

.. code-block:: toml

    robot = "planar_2r"          # the base scenario: any setting of pinadapt.scenario.KEYS
    t_final = 2.0

    [grid]                       # the Cartesian product of these lists, in file order
    payload_mass = [0.0, 0.5, 1.0]

    [random]                     # count draws with this seed, combined with every grid point
    seed = 1
    count = 20
    adaptation_rate = { log_uniform = [0.1, 10.0] }
    initial_scale = { normal = [1.0, 0.1] }        # mean, standard deviation
    bandwidth = { uniform = [3.0, 8.0] }
    harmonics = { choice = [2, 3, 4] }

In ``[random]``, plain whole numbers ``seed`` and ``count`` set the sampler; a table is a
distribution of that setting (so ``seed = { choice = [0, 1] }`` draws trajectory seeds).
Draws come from ``numpy.random.default_rng(seed)``, one setting after another in sorted
order, so they do not depend on the order of the file.

Settings that only vary together (a loop is a control rate *and* a filter, a law may need
its parameterisation) are ``[variants]``: named groups of settings in dimensions, one group
of each dimension per scenario, combined with every grid point and draw:

.. code-block:: toml

    [variants.law]               # a dimension: name = { its settings }
    gradient = { law = "gradient" }
    bregman = { law = "bregman", adapt = "standard" }

    [variants.loop]
    ideal = {}                   # the base scenario's (the defaults)
    sampled = { control_rate = 1000.0, velocity_filter = 50.0 }

A setting belongs to one dimension (its variants may leave it out: the base's value, or the
default) and is not in the base scenario, ``[grid]`` or ``[random]``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._files import read_toml
from ..exceptions import ConfigError
from ..scenario import KEYS, NUMBER, check_settings, check_value, closest, scenario_id

#: Distributions of ``[random]``: name → what its two-element list means.
DISTRIBUTIONS: dict[str, str] = {
    "uniform": "[low, high]",
    "normal": "[mean, standard deviation]",
    "log_uniform": "[low, high], 0 < low",
    "choice": "[value, value, ...]",
}


@dataclass(frozen=True)
class Distribution:
    """A distribution of one setting.

    Attributes:
        kind: One of :data:`DISTRIBUTIONS`.
        args: Its parameters (the values, for ``choice``).
    """

    kind: str
    args: tuple[Any, ...]

    def draw(self, rng: np.random.Generator, count: int) -> list[Any]:
        """``count`` values (Python numbers, or the chosen values)."""
        if self.kind == "choice":
            return [self.args[i] for i in rng.integers(0, len(self.args), size=count)]
        a, b = (float(x) for x in self.args)
        if self.kind == "uniform":
            values = rng.uniform(a, b, size=count)
        elif self.kind == "normal":
            values = rng.normal(a, b, size=count)
        else:
            values = np.exp(rng.uniform(math.log(a), math.log(b), size=count))
        return [float(v) for v in values]


@dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep: base settings, grid lists, distributions and the sampler.

    Attributes:
        base: The settings every scenario shares.
        grid: Swept lists, in file order.
        random: Distributions, by setting.
        seed: Seed of the draws.
        count: Draws per grid point (0 without ``[random]``).
        source: Where it came from, for messages.
        variants: Dimension → variant name → its settings, in file order.
    """

    base: Mapping[str, Any]
    grid: Mapping[str, tuple[Any, ...]] = field(default_factory=dict)
    random: Mapping[str, Distribution] = field(default_factory=dict)
    seed: int = 0
    count: int = 0
    source: str = "sweep"
    variants: Mapping[str, Mapping[str, Mapping[str, Any]]] = field(default_factory=dict)

    @classmethod
    def from_file(cls, path: str | Path) -> SweepSpec:
        """Read and check a sweep TOML file.

        Raises:
            ConfigError: Unreadable file, bad TOML or any problem :meth:`from_mapping` finds.
        """
        return cls.from_mapping(read_toml(path), source=str(path))

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], *, source: str = "sweep") -> SweepSpec:
        """Check a sweep given as a mapping (the structure of the TOML file).

        Raises:
            ConfigError: Unknown keys (with the valid ones), an empty or non-list grid entry, a
                setting both fixed and swept (or in two variant dimensions), an empty
                dimension, a bad distribution or bounds, no ``count``, no robot, or any
                swept value of the wrong type.
        """
        data = dict(data)
        grid_table = _table(data.pop("grid", {}), f"{source} [grid]")
        random_table = _table(data.pop("random", {}), f"{source} [random]")
        variant_table = _table(data.pop("variants", {}), f"{source} [variants]")
        base = check_settings(data, source)
        grid: dict[str, tuple[Any, ...]] = {}
        for key, values in grid_table.items():
            where = f"{source} [grid]"
            _swept_key(where, key, base)
            if not isinstance(values, list):
                raise ConfigError(where, f"'{key}' must be a list of values, got {values!r}")
            if not values:
                raise ConfigError(where, f"'{key}' is empty: give at least one value")
            grid[key] = tuple(check_value(where, key, value) for value in values)
        variants = _variants(variant_table, base, grid, source)
        where = f"{source} [random]"
        seed, count, random = 0, None, {}
        for key, value in random_table.items():
            if key in ("seed", "count") and not isinstance(value, dict):
                if isinstance(value, bool) or not isinstance(value, int):
                    raise ConfigError(where, f"'{key}' must be a whole number, got {value!r}")
                if key == "seed":
                    seed = value
                else:
                    count = value
                continue
            _swept_key(where, key, base)
            if key in grid or key in _varied(variants):
                other = "[grid]" if key in grid else "[variants]"
                raise ConfigError(where, f"'{key}' is in {other} too: sweep it in one of them")
            random[key] = _distribution(where, key, value)
        if random and count is None:
            raise ConfigError(where, "needs count = the number of draws")
        if count is not None and count < 1:
            raise ConfigError(where, f"'count' must be >= 1, got {count}")
        if count is not None and not random:
            raise ConfigError(where, "has a count but no distribution to draw from")
        every = (all("robot" in v for v in named.values()) for named in variants.values())
        if "robot" not in base and "robot" not in grid and not any(every):
            raise ConfigError(source, "no robot: give robot = an example name or a URDF path")
        return cls(base, grid, random, seed, count or 0, source, variants)

    @property
    def swept(self) -> tuple[str, ...]:
        """The swept settings: grid ones in file order, the variants', then random ones sorted."""
        return (*self.grid, *_varied(self.variants), *sorted(self.random))

    def __len__(self) -> int:
        points = math.prod(len(values) for values in self.grid.values())
        combinations = math.prod(len(named) for named in self.variants.values())
        return points * combinations * max(self.count, 1)

    def labelled(self) -> list[tuple[dict[str, str], dict[str, Any]]]:
        """Every scenario as (the variant it takes of each dimension, its settings).

        The settings are the base's, the grid point's, the variants' and the draw's; the
        grid point varies slowest, then the variants (the last dimension fastest), then
        the draw.
        """
        rng = np.random.default_rng(self.seed)
        columns = {key: self.random[key].draw(rng, self.count) for key in sorted(self.random)}
        draws = [
            {key: check_value(self.source, key, values[i]) for key, values in columns.items()}
            for i in range(self.count)
        ] or [{}]
        combinations = list(itertools.product(*(named.items() for named in self.variants.values())))
        out = []
        for point in itertools.product(*self.grid.values()):
            fixed = {**self.base, **dict(zip(self.grid, point, strict=True))}
            for combination in combinations:
                names = {
                    dim: name for dim, (name, _) in zip(self.variants, combination, strict=True)
                }
                chosen = {key: v for _, settings in combination for key, v in settings.items()}
                out += [(names, {**fixed, **chosen, **draw}) for draw in draws]
        return out

    def scenarios(self) -> list[dict[str, Any]]:
        """Every scenario's settings (see :meth:`labelled`)."""
        return [settings for _, settings in self.labelled()]

    def ids(self) -> list[str]:
        """:func:`~pinadapt.scenario.scenario_id` of each scenario, in order."""
        return [scenario_id(settings) for settings in self.scenarios()]


def _table(value: Any, where: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise ConfigError(where, f"must be a table of settings, got {value!r}")
    return value


def _varied(variants: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> tuple[str, ...]:
    """The settings the variants set, in the order they first appear."""
    keys = (key for named in variants.values() for v in named.values() for key in v)
    return tuple(dict.fromkeys(keys))


def _variants(
    table: Mapping[str, Any], base: Mapping[str, Any], grid: Mapping[str, Any], source: str
) -> dict[str, dict[str, dict[str, Any]]]:
    """``[variants]`` checked: dimensions of named settings, each setting in one dimension."""
    out: dict[str, dict[str, dict[str, Any]]] = {}
    owner: dict[str, str] = {}
    for dimension, named in table.items():
        where = f"{source} [variants.{dimension}]"
        named = _table(named, where)
        if not named:
            raise ConfigError(where, "is empty: give variants such as name = { law = 'none' }")
        out[dimension] = {}
        for name, settings in named.items():
            for key in _table(settings, f"{where} {name}"):
                _swept_key(where, key, base)
                if key in grid:
                    raise ConfigError(where, f"'{key}' is in [grid] too: vary it in one of them")
                if owner.setdefault(key, dimension) != dimension:
                    raise ConfigError(
                        where, f"'{key}' is in [variants.{owner[key]}] too: vary it in one of them"
                    )
            out[dimension][name] = check_settings(settings, f"{where} {name}")
    return out


def _swept_key(where: str, key: str, base: Mapping[str, Any]) -> None:
    if key not in KEYS:
        from ..scenario import unknown_key

        raise unknown_key(where, key, KEYS)
    if key in base:
        raise ConfigError(where, f"'{key}' is fixed in the base scenario too: remove one of them")


def _distribution(where: str, key: str, value: Any) -> Distribution:
    if not isinstance(value, dict) or len(value) != 1:
        raise ConfigError(
            where,
            f"'{key}' must be one distribution such as {{ uniform = [0.0, 1.0] }}, got {value!r};"
            f" distributions are: {', '.join(DISTRIBUTIONS)}",
        )
    ((name, args),) = value.items()
    kind = name.replace("-", "_")
    if kind not in DISTRIBUTIONS:
        raise ConfigError(
            where,
            f"'{key}': unknown distribution '{name}'{closest(kind, DISTRIBUTIONS)}; "
            f"distributions are: {', '.join(DISTRIBUTIONS)}",
        )
    if not isinstance(args, list):
        raise ConfigError(where, f"'{key}': {kind} takes a list {DISTRIBUTIONS[kind]}")
    if kind == "choice":
        if not args:
            raise ConfigError(where, f"'{key}': choice needs at least one value")
        return Distribution(kind, tuple(check_value(where, key, arg) for arg in args))
    if KEYS[key].kind != NUMBER:
        raise ConfigError(where, f"'{key}' is not a real number: use choice to draw it")
    numbers = [a for a in args if isinstance(a, (int, float)) and not isinstance(a, bool)]
    if len(args) != 2 or len(numbers) != 2 or not all(math.isfinite(a) for a in numbers):
        raise ConfigError(
            where, f"'{key}': {kind} takes two finite numbers {DISTRIBUTIONS[kind]}, got {args}"
        )
    a, b = (float(x) for x in numbers)
    if kind == "normal" and not b > 0:
        raise ConfigError(where, f"'{key}': normal needs a standard deviation > 0, got {b}")
    if kind in ("uniform", "log_uniform") and not a < b:
        raise ConfigError(where, f"'{key}': {kind} needs low < high, got [{a}, {b}]")
    if kind == "log_uniform" and not a > 0:
        raise ConfigError(where, f"'{key}': log_uniform needs 0 < low, got [{a}, {b}]")
    return Distribution(kind, (a, b))

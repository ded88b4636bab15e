r"""One RK4 step of the closed loop as a CasADi function, from the components' compiled forms.

Every component of a run offers ``symbolic() -> (key, values, build)`` (see
:mod:`pinadapt.simulation.compiled`). The step assembled here is the loop of
:func:`~pinadapt.simulation.loop.simulate` term by term: stage 1 is the controller and plant at
:math:`(t_k, x_k)` (also what is logged), stages 2–4 at :math:`t_k + h/2` and
:math:`t_k + h`, configurations advanced with the plant's ``integrate``, and
:math:`\hat\theta` clipped to its box after the step.

The stage is one CasADi ``SX`` function called four times from an ``MX`` step, so the
generated C holds it once (4x less C to compile than an inlined step); the trajectory is
evaluated once per distinct time (stages 2 and 3 share theirs), as the Python loop does.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..._validation import FloatArray

#: Bumped whenever the generated code changes for the same key (the sources of the
#: components and of the generator are also part of the key, see :func:`gather`).
CODE_VERSION = 3


@dataclass(frozen=True)
class Layout:
    """Sizes of the compiled step's vectors.

    A logged row is ``angles(q) (nv), qdot (nv), theta_hat (p), q_d (nv), e (nv), tau (nv)``
    then :math:`V = \\tfrac12 s^T M s + V_\\theta` when the Lyapunov function is logged.
    ``P`` ends with the true parameters of each of the plant's ``segments`` (the payload
    events' times, then one :math:`\\theta` per segment) when they are known (``segments``
    is then at least 1), which :math:`V` needs.
    """

    nq: int
    nv: int
    p: int
    n_values: int
    lyapunov: bool
    segments: int = 0

    @property
    def nx(self) -> int:
        """State size ``nq + nv + p``."""
        return self.nq + self.nv + self.p

    @property
    def nrow(self) -> int:
        """Row size."""
        return 5 * self.nv + self.p + (1 if self.lyapunov else 0)

    @property
    def n_truth(self) -> int:
        """Size of the true-parameter block at the end of ``P``."""
        return (self.segments - 1) + self.segments * self.p if self.segments else 0

    def column(self, name: str) -> slice:
        """Where ``name`` sits in a row."""
        n, p = self.nv, self.p
        starts = {"angles": (0, n), "qdot": (n, n), "theta": (2 * n, p), "q_d": (2 * n + p, n)}
        starts |= {"e": (3 * n + p, n), "tau": (4 * n + p, n), "V": (5 * n + p, 1)}
        start, size = starts[name]
        return slice(start, start + size)


@dataclass(frozen=True)
class Parts:
    """The components' compiled forms: keys, runtime values and builders, in ``P`` order."""

    keys: tuple[object, ...]
    values: FloatArray
    sizes: tuple[int, ...]
    builders: tuple[Any, ...]
    sources: str = ""

    def digest(self, layout: Layout, flags: tuple[str, ...]) -> str:
        """Cache key: components' structure and code, layout and compiler flags."""
        text = repr((CODE_VERSION, self.keys, self.sizes, layout, flags, self.sources))
        return hashlib.sha256(text.encode()).hexdigest()[:24]


def gather(plant: Any, controller: Any, trajectory: Any, dt: float) -> Parts:
    """Collect the compiled forms; ``P = [dt, trajectory, regressor, plant, controller]``.

    Raises:
        NotImplementedError: A component has no compiled form (its message says which).
    """
    keys, values, sizes, builders = [], [np.array([dt])], [1], []
    components = (
        ("trajectory", trajectory),
        ("parameterization", controller.parameterization),
        ("plant", plant),
        ("controller", controller),
    )
    law = getattr(controller, "law", None)
    classes: tuple[type, ...] = tuple(type(c) for _, c in (*components, ("law", law)))
    sources = _sources_digest(_source_files(classes))
    for role, component in components:
        key, vals, build = component.symbolic()
        vals = np.asarray(vals, dtype=float).ravel()
        keys.append((role, key))
        values.append(vals)
        sizes.append(vals.size)
        builders.append(build)
    return Parts(tuple(keys), np.concatenate(values), tuple(sizes), tuple(builders), sources)


@functools.lru_cache(maxsize=64)
def _source_files(classes: tuple[type, ...]) -> tuple[Path, ...]:
    """The pinadapt source files the compiled code of these components depends on."""
    here = Path(__file__)
    files = {here, here.with_name("cache.py"), here.parents[2] / "model" / "symbolic.py"}
    for cls in classes:
        for klass in cls.__mro__:
            source = inspect.getsourcefile(klass) if klass.__module__ != "builtins" else None
            if source and "pinadapt" in source:
                files.add(Path(source))
    return tuple(sorted(files))


_DIGESTS: dict[tuple[tuple[str, int, int], ...], str] = {}


def _sources_digest(files: tuple[Path, ...]) -> str:
    """SHA-256 of the files' contents, remembered per (path, mtime, size) in this process."""
    stamps = []
    for file in files:
        info = file.stat()
        stamps.append((str(file), info.st_mtime_ns, info.st_size))
    key = tuple(stamps)
    if key not in _DIGESTS:
        digest = hashlib.sha256()
        for file in files:
            digest.update(file.read_bytes())
        _DIGESTS[key] = digest.hexdigest()
    return _DIGESTS[key]


def step_function(parts: Parts, layout: Layout) -> Any:
    """The CasADi function ``step(x, k, P) -> (x_next, row)``."""
    import casadi as ca

    SX, MX = ca.SX, ca.MX
    nq, n, p = layout.nq, layout.nv, layout.p
    P = SX.sym("P", layout.n_values)
    offsets = np.cumsum((0, *parts.sizes))
    pieces = [P[int(offsets[i]) : int(offsets[i + 1])] for i in range(len(parts.sizes))]
    desired_of = parts.builders[0](pieces[1])
    regressor = parts.builders[1](pieces[2])
    plant = parts.builders[2](pieces[3])
    controller = parts.builders[3](pieces[4])

    t = SX.sym("t")
    trajectory = ca.Function("desired", [t, P], list(desired_of(t)), {"cse": True})

    x = SX.sym("x", layout.nx)
    desired = (SX.sym("q_d", n), SX.sym("qdot_d", n), SX.sym("qddot_d", n))
    q, qdot, theta = x[:nq], x[nq : nq + n], x[nq + n :]
    tau, update, e, s = controller.control(q, qdot, desired, theta, regressor)
    accel = plant.acceleration(t, q, qdot, tau)
    stage = ca.Function(
        "stage", [t, x, P, *desired], [ca.vertcat(qdot, accel, update), tau, e, s], {"cse": True}
    )

    h, kvec = SX.sym("h"), SX.sym("k", n + n + p)
    moved = ca.vertcat(plant.integrate(q, h * kvec[:n]), x[nq:] + h * kvec[n:])
    advance = ca.Function("advance", [x, h, kvec], [moved], {"cse": True})

    row_parts = [plant.angles(q), qdot, theta]
    sv = SX.sym("s", n)
    if layout.lyapunov:
        term = _law_term(controller, theta, t, P, layout)
        row_parts.append(plant.kinetic_energy(t, q, sv) + term)
    log_row = ca.Function("log_row", [t, x, P, sv], [ca.vertcat(*row_parts)], {"cse": True})
    clipped = ca.vertcat(x[: nq + n], controller.clip(theta))
    clip = ca.Function("clip", [x, P], [clipped])

    xm, km, Pm = MX.sym("x", layout.nx), MX.sym("k"), MX.sym("P", layout.n_values)
    dt = Pm[0]
    tm = km * dt
    h2, h6 = 0.5 * dt, dt / 6.0
    now, middle, end = (trajectory(time, Pm) for time in (tm, tm + h2, tm + dt))
    k1, tau1, e1, s1 = stage(tm, xm, Pm, *now)
    k2 = stage(tm + h2, advance(xm, h2, k1), Pm, *middle)[0]  # stages 2 and 3 share t
    k3 = stage(tm + h2, advance(xm, h2, k2), Pm, *middle)[0]
    k4 = stage(tm + dt, advance(xm, dt, k3), Pm, *end)[0]
    x_next = advance(xm, h6, k1 + 2.0 * k2 + 2.0 * k3 + k4)
    x_next = clip(x_next, Pm)
    base = log_row(tm, xm, Pm, s1)
    row = ca.vertcat(base[: 2 * n + p], now[0], e1, tau1, base[2 * n + p :])
    return ca.Function("pinadapt_step", [xm, km, Pm], [x_next, row])


def _law_term(controller: Any, theta: Any, t: Any, P: Any, layout: Layout) -> Any:
    """:math:`V_\\theta(\\hat\\theta, \\theta(t))`, the truth of ``t``'s segment from ``P``."""
    import casadi as ca

    if not layout.segments:
        return ca.SX(float("nan"))
    p, start = layout.p, layout.n_values - layout.n_truth
    events = P[start : start + layout.segments - 1]
    truths = P[start + layout.segments - 1 : layout.n_values]
    truth = truths[:p]
    for j in range(1, layout.segments):  # the last event with t >= its time, as the plant
        truth = ca.if_else(t >= events[j - 1], truths[j * p : (j + 1) * p], truth)
    term = controller.lyapunov(theta, truth)
    return ca.SX(float("nan")) if term is None else term

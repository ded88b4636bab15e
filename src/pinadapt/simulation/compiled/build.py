r"""One RK4 step of the closed loop as a CasADi function, from the components' compiled forms.

Every component of a run offers ``symbolic() -> (key, values, build)`` (see
:mod:`pinadapt.simulation.compiled`). The step assembled here is the loop of
:func:`~pinadapt.simulation.simulate` term by term: stage 1 is the controller and plant at
:math:`(t_k, x_k)` (also what is logged), stages 2–4 at :math:`t_k + h/2` and
:math:`t_k + h`, configurations advanced with the plant's ``integrate``, and
:math:`\hat\theta` clipped to its box after the step.

The stage is one CasADi ``SX`` function called four times from an ``MX`` step, so the
generated C holds it once (4x less C to compile than an inlined step).
"""

from __future__ import annotations

import hashlib
import inspect
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..._validation import FloatArray

#: Bumped whenever the generated code changes for the same key (the sources of the
#: components and of the generator are also part of the key, see :func:`gather`).
CODE_VERSION = 2


@dataclass(frozen=True)
class Layout:
    """Sizes of the compiled step's vectors.

    A logged row is ``angles(q) (nv), qdot (nv), theta_hat (p), q_d (nv), e (nv), tau (nv)``
    then ``0.5 s^T M s`` when the Lyapunov function is logged.
    """

    nq: int
    nv: int
    p: int
    n_values: int
    lyapunov: bool

    @property
    def nx(self) -> int:
        """State size ``nq + nv + p``."""
        return self.nq + self.nv + self.p

    @property
    def nrow(self) -> int:
        """Row size."""
        return 5 * self.nv + self.p + (1 if self.lyapunov else 0)

    def column(self, name: str) -> slice:
        """Where ``name`` sits in a row."""
        n, p = self.nv, self.p
        starts = {"angles": (0, n), "qdot": (n, n), "theta": (2 * n, p), "q_d": (2 * n + p, n)}
        starts |= {"e": (3 * n + p, n), "tau": (4 * n + p, n), "ke": (5 * n + p, 1)}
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
    files = {Path(__file__), Path(__file__).parents[2] / "model" / "symbolic.py"}
    for _, component in (*components, ("law", getattr(controller, "law", None))):
        for klass in type(component).__mro__:
            source = inspect.getsourcefile(klass) if klass.__module__ != "builtins" else None
            if source and "pinadapt" in source:
                files.add(Path(source))
    digest = hashlib.sha256()
    for file in sorted(files):
        digest.update(file.read_bytes())
    for role, component in components:
        key, vals, build = component.symbolic()
        vals = np.asarray(vals, dtype=float).ravel()
        keys.append((role, key))
        values.append(vals)
        sizes.append(vals.size)
        builders.append(build)
    return Parts(
        tuple(keys), np.concatenate(values), tuple(sizes), tuple(builders), digest.hexdigest()
    )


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
    control = controller.control

    t, x = SX.sym("t"), SX.sym("x", layout.nx)
    q, qdot, theta = x[:nq], x[nq : nq + n], x[nq + n :]
    desired = desired_of(t)
    tau, update, e, s = control(q, qdot, desired, theta, regressor)
    accel = plant.acceleration(t, q, qdot, tau)
    stage_outputs = [ca.vertcat(qdot, accel, update), tau, e, desired[0], s]
    stage = ca.Function("stage", [t, x, P], stage_outputs, {"cse": True})

    h, kvec = SX.sym("h"), SX.sym("k", n + n + p)
    moved = ca.vertcat(plant.integrate(q, h * kvec[:n]), x[nq:] + h * kvec[n:])
    advance = ca.Function("advance", [x, h, kvec], [moved], {"cse": True})

    row_parts = [plant.angles(q), qdot, theta]
    sv = SX.sym("s", n)
    if layout.lyapunov:
        row_parts.append(plant.kinetic_energy(t, q, sv))
    log_row = ca.Function("log_row", [t, x, P, sv], [ca.vertcat(*row_parts)], {"cse": True})
    clipped = ca.vertcat(x[: nq + n], controller.clip(theta))
    clip = ca.Function("clip", [x, P], [clipped])

    xm, km, Pm = MX.sym("x", layout.nx), MX.sym("k"), MX.sym("P", layout.n_values)
    dt = Pm[0]
    tm = km * dt
    h2, h6 = 0.5 * dt, dt / 6.0
    k1, tau1, e1, qd1, s1 = stage(tm, xm, Pm)
    k2 = stage(tm + h2, advance(xm, h2, k1), Pm)[0]
    k3 = stage(tm + h2, advance(xm, h2, k2), Pm)[0]
    k4 = stage(tm + dt, advance(xm, dt, k3), Pm)[0]
    x_next = advance(xm, h6, k1 + 2.0 * k2 + 2.0 * k3 + k4)
    x_next = clip(x_next, Pm)
    base = log_row(tm, xm, Pm, s1)
    row = ca.vertcat(base[: 2 * n + p], qd1, e1, tau1, base[2 * n + p :])
    return ca.Function("pinadapt_step", [xm, km, Pm], [x_next, row])

r"""A finite Fourier series per joint, periodic, with exact derivatives and a TOML form.

.. math:: q_{d,i}(t) = o_i + \sum_{k=1}^{K} \left(a_{ik} \sin k\omega_f t
   + b_{ik} \cos k\omega_f t\right)

(Swevers, Ganseman, Tükel, De Schutter & Van Brussel 1997, "Optimal robot excitation and
identification", IEEE Trans. Robotics and Automation 13(5), 730–740). The motion repeats with
period :math:`2\pi/\omega_f`; it starts at rest (and so ends each period at rest) when
:math:`\sum_k k\,a_{ik} = 0` and :math:`\sum_k k^2 b_{ik} = 0` for every joint
(:attr:`FourierTrajectory.at_rest`).

The TOML form (:meth:`FourierTrajectory.to_toml`, :meth:`FourierTrajectory.read`)::

    [trajectory]
    kind = "fourier"
    base_frequency = 0.628   # rad/s
    offset = [...]           # rad, m; one per joint
    sin = [[...], ...]       # a, one row of K per joint
    cos = [[...], ...]       # b
    [design]                 # optional: how it was made (free-form, kept as read)
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._files import atomic_open
from .._validation import FloatArray, as_positive_float, as_vector
from ..exceptions import ConfigError, DimensionError, InvalidValueError
from .trajectory import TrajectoryPoint

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]


class FourierTrajectory:
    """A periodic finite Fourier series per joint (equation in the module docstring).

    Args:
        offset: :math:`o` [rad, m], size ``nv``.
        sin: :math:`a`, ``nv`` x ``K`` [rad, m].
        cos: :math:`b`, ``nv`` x ``K`` [rad, m].
        base_frequency: :math:`\\omega_f` [rad/s].
        design: Free-form notes on how it was made (written to and read from TOML).
    """

    def __init__(
        self,
        offset: ArrayLike,
        sin: ArrayLike,
        cos: ArrayLike,
        base_frequency: float,
        *,
        design: dict[str, Any] | None = None,
    ) -> None:
        self.offset = as_vector("offset", offset)
        self.nv = self.offset.shape[0]
        a = np.atleast_2d(np.asarray(sin, dtype=float))
        b = np.atleast_2d(np.asarray(cos, dtype=float))
        if a.ndim != 2 or a.shape[0] != self.nv:
            raise DimensionError("sin", (self.nv, -1), a.shape)
        if b.shape != a.shape:
            raise DimensionError("cos", a.shape, b.shape)
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
            raise InvalidValueError("coefficients", "must be finite")
        self.sin, self.cos = a, b
        self.base_frequency = as_positive_float("base_frequency", base_frequency)
        self.design: dict[str, Any] = dict(design or {})
        k = np.arange(1, a.shape[1] + 1, dtype=float)
        self._w = self.base_frequency * k
        # q = o + a s + b c;  q' = (a w) c - (b w) s;  q'' = -(a w²) s - (b w²) c
        self._rows_sin = np.vstack([a, -b * self._w, -a * self._w**2])
        self._rows_cos = np.vstack([b, a * self._w, -b * self._w**2])

    @property
    def harmonics(self) -> int:
        """:math:`K`."""
        return int(self.sin.shape[1])

    @property
    def period(self) -> float:
        """:math:`2\\pi/\\omega_f` [s]."""
        return 2.0 * np.pi / self.base_frequency

    @property
    def at_rest(self) -> bool:
        """Whether velocity and acceleration vanish at t = 0 (and every period)."""
        k = np.arange(1, self.harmonics + 1, dtype=float)
        scale = 1.0 + float(np.max(np.abs(self.sin)) + np.max(np.abs(self.cos)))
        return bool(
            np.all(np.abs(self.sin @ k) <= 1e-9 * scale * k.sum())
            and np.all(np.abs(self.cos @ k**2) <= 1e-9 * scale * (k**2).sum())
        )

    def __call__(self, t: float) -> TrajectoryPoint:
        """Desired position, velocity and acceleration at ``t``."""
        arg = self._w * t
        values = self._rows_sin @ np.sin(arg) + self._rows_cos @ np.cos(arg)
        n = self.nv
        return TrajectoryPoint(self.offset + values[:n], values[n : 2 * n], values[2 * n :])

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Callable[[Any], Any]]:
        """The compiled form (see :mod:`pinadapt.simulation.compiled`).

        The offset, the harmonics' frequencies and the stacked coefficient rows are runtime
        values; the expressions are :meth:`__call__`'s, term by term, except that
        :math:`\\sin k\\omega t` and :math:`\\cos k\\omega t` come from one sine and cosine of
        :math:`\\omega t` by the angle-addition recurrence (one ``sincos`` per evaluation instead of
        :math:`K`; equal to :meth:`__call__` to rounding, which grows with the argument:
        about :math:`10^{-16} K \\omega t` relative).
        """
        n, K = self.nv, self.harmonics
        values = np.concatenate(
            [self.offset, self._w, self._rows_sin.ravel(), self._rows_cos.ravel()]
        )

        def build(P: Any) -> Callable[[Any], Any]:
            import casadi as ca

            w = P[n : n + K]
            start = n + K
            size = 3 * n * K
            rows_sin = [P[start + r * K : start + (r + 1) * K] for r in range(3 * n)]
            rows_cos = [P[start + size + r * K : start + size + (r + 1) * K] for r in range(3 * n)]

            def desired(t: Any) -> Any:
                sines: list[Any] = []
                cosines: list[Any] = []
                if K:  # the harmonics are k w_1 (the constructor's frequencies)
                    sines, cosines = [ca.sin(w[0] * t)], [ca.cos(w[0] * t)]
                for _ in range(1, K):
                    s, c = sines[-1], cosines[-1]
                    sines.append(s * cosines[0] + c * sines[0])
                    cosines.append(c * cosines[0] - s * sines[0])
                sin, cos = ca.vertcat(*sines), ca.vertcat(*cosines)
                out = [ca.dot(rows_sin[r], sin) + ca.dot(rows_cos[r], cos) for r in range(3 * n)]
                q = ca.vertcat(*[P[i] + out[i] for i in range(n)])
                return q, ca.vertcat(*out[n : 2 * n]), ca.vertcat(*out[2 * n :])

            return desired

        return ("fourier", n, K), values, build

    def sample(self, times: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Position, velocity and acceleration at many times, each ``len(times) x nv``."""
        arg = np.outer(np.asarray(times, dtype=float), self._w)
        values = np.sin(arg) @ self._rows_sin.T + np.cos(arg) @ self._rows_cos.T
        n = self.nv
        return self.offset + values[:, :n], values[:, n : 2 * n], values[:, 2 * n :]

    def to_toml(self) -> str:
        """The TOML text (format in the module docstring)."""
        lines = [
            "# pinadapt trajectory: a finite Fourier series per joint (Swevers et al. 1997)",
            "# q_i(t) = offset_i + sum_k sin_ik sin(k w t) + cos_ik cos(k w t), w = base_frequency",
            "[trajectory]",
            'kind = "fourier"',
            f"base_frequency = {_number(self.base_frequency)}  # rad/s",
            f"offset = {_row(self.offset)}",
            "sin = [",
            *(f"    {_row(row)}," for row in self.sin),
            "]",
            "cos = [",
            *(f"    {_row(row)}," for row in self.cos),
            "]",
        ]
        if self.design:
            lines += ["", "[design]", *(f"{k} = {_value(v)}" for k, v in self.design.items())]
        return "\n".join(lines) + "\n"

    def write(self, path: str | Path) -> Path:
        """Write the TOML form to ``path`` atomically; return the path."""
        target = Path(path)
        with atomic_open(target) as file:
            file.write(self.to_toml())
        return target

    @classmethod
    def from_toml(cls, text: str, *, source: str = "<trajectory>") -> FourierTrajectory:
        """Parse the TOML form.

        Raises:
            ConfigError: Bad TOML, a missing or unknown key, or wrong values.
        """
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as error:
            raise ConfigError(source, f"invalid TOML ({error})") from None
        table = data.get("trajectory")
        if not isinstance(table, dict):
            raise ConfigError(source, "needs a [trajectory] table (write one with pinadapt excite)")
        if table.get("kind", "fourier") != "fourier":
            raise ConfigError(
                source, f"unknown trajectory kind {table.get('kind')!r}; known: fourier"
            )
        known = {"kind", "base_frequency", "offset", "sin", "cos"}
        unknown = set(table) - known
        if unknown:
            raise ConfigError(source, f"unknown key(s) {sorted(unknown)}; keys are {sorted(known)}")
        missing = [k for k in ("base_frequency", "offset", "sin", "cos") if k not in table]
        if missing:
            raise ConfigError(source, f"missing key(s) {missing} in [trajectory]")
        design = data.get("design", {})
        try:
            return cls(
                table["offset"],
                table["sin"],
                table["cos"],
                table["base_frequency"],
                design=design if isinstance(design, dict) else {},
            )
        except (ValueError, TypeError) as error:
            raise ConfigError(source, str(error)) from None

    @classmethod
    def read(cls, path: str | Path) -> FourierTrajectory:
        """Read the TOML form from ``path``.

        Raises:
            ConfigError: Unreadable file or invalid content.
        """
        try:
            text = Path(path).read_text(encoding="utf-8")
        except OSError as error:
            raise ConfigError(str(path), f"cannot read it ({error.strerror})") from None
        return cls.from_toml(text, source=str(path))


def _number(x: float) -> str:
    return repr(float(x))


def _row(values: ArrayLike) -> str:
    return "[" + ", ".join(_number(v) for v in np.asarray(values, dtype=float)) + "]"


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return _number(float(v)) if np.isfinite(v) else ("inf" if v > 0 else "-inf")
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    text = str(v).replace("\\", "\\\\").replace('"', '\\"').replace("\n", " ")
    return f'"{text}"'

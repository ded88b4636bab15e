r"""Signals without raw differentiation: resampling, zero-phase low-pass filtering, derivatives.

Each segment of a log is first **resampled** onto a uniform grid whose step is the segment's
median step, by linear interpolation of every column (positions, velocities, torques) at the
grid times; repeated timestamps were already averaged by :func:`~.log.read_log`, and no
segment spans a gap. Linear interpolation moves a position by at most
:math:`|\ddot q|\,h^2/8` for a step :math:`h` (2·10⁻⁶ rad at 10 rad/s² and 1.3 ms), far below
encoder noise.

Every signal is then **low-pass filtered without phase lag**: a Butterworth filter of order
:data:`FILTER_ORDER` run forwards and backwards (``scipy.signal.sosfiltfilt``), whose gain
is :math:`1/(1 + (f/f_c)^{8})`, flat to 3·10⁻⁶ below :math:`f_c/5`. The cut-off
:math:`f_c` defaults to :data:`DEFAULT_CUTOFF` (at most a fifth of the sampling rate): ten
times the highest harmonic of a typical exciting trajectory (0.5 Hz; raise it for faster
motions), and low enough that position noise, once differentiated, stays small (white noise
of :math:`\sigma_q` at :math:`f_s` gives an acceleration noise of
:math:`\sigma_q (2\pi)^2 \sqrt{2 f_c^5 / (5 f_s)}`: 0.004 rad/s² for 10⁻⁴ rad at 1 kHz and
5 Hz, 0.025 rad/s² at 10 Hz). The first and last :data:`EDGE_PERIODS` periods :math:`1/f_c` of every
segment, where the filter's start-up transient lives, are not used for fitting or validation
(each end is first extended by its point reflection over :data:`PAD_PERIODS` periods, which
keeps that transient below 10⁻⁵ of the signal inside).

Velocities are the log's own (filtered), or the derivative of the filtered positions when the
log has none; accelerations, where needed, are the derivative of the filtered velocities
(central differences on the grid). The identification's default formulation needs no
acceleration at all (:mod:`pinadapt.identification.model`).
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass

import numpy as np

from .._validation import FloatArray, as_positive_float
from ..exceptions import LogError, PinadaptWarning
from .log import Log

#: Default cut-off frequency of the zero-phase low-pass filter [Hz].
DEFAULT_CUTOFF = 5.0
#: Largest cut-off relative to the sampling rate.
MAX_CUTOFF_RATIO = 0.2
#: Order of the Butterworth filter (run twice: forwards and backwards).
FILTER_ORDER = 4
#: Periods of the cut-off trimmed at each end of a segment (the filter's transient).
EDGE_PERIODS = 2.0
#: A segment must last at least this many periods of the cut-off to be used.
MIN_PERIODS = 3.0 * EDGE_PERIODS
#: Samples kept per period of the cut-off after filtering (decimation for the fit). White
#: noise through the forward-backward filter has the power spectrum :math:`|H|^4`, whose
#: autocorrelation vanishes at lags of :math:`1/(1.8 f_c)` (correlations below 0.005): kept
#: samples are uncorrelated, and no information about the motion's band is lost.
KEEP_PER_PERIOD = 1.8
#: Periods of the cut-off of the signal's odd extension at each end before filtering.
PAD_PERIODS = 4.0


class SegmentWarning(PinadaptWarning):
    """A segment of a log is too short for the filter and is not used."""


@dataclass(frozen=True)
class Segment:
    """One segment of a log on a uniform grid, filtered.

    Attributes:
        t: Grid times [s].
        step: Grid step [s].
        q: Filtered joint coordinates [rad, m] (``samples x nv``).
        qdot: Filtered velocities [rad/s, m/s].
        qddot: Derivative of the filtered velocities [rad/s², m/s²].
        tau: Filtered torques [N·m, N].
        tau_raw: Resampled, unfiltered torques.
        inner: The samples away from the filter's transients.
        rows: ``(start, stop)``: the log's rows this segment came from.
        decimation: One inner sample in this many is kept for fitting
            (:data:`KEEP_PER_PERIOD` per period of the cut-off).
    """

    t: FloatArray
    step: float
    q: FloatArray
    qdot: FloatArray
    qddot: FloatArray
    tau: FloatArray
    tau_raw: FloatArray
    inner: slice
    rows: tuple[int, int]
    decimation: int

    @property
    def kept(self) -> slice:
        """The inner samples kept for fitting."""
        return slice(self.inner.start, self.inner.stop, self.decimation)


def check_cutoff(cutoff: float | None, log: Log) -> float:
    """The cut-off [Hz] to use on ``log``: ``cutoff``, or the default for its rate.

    Raises:
        InvalidValueError: ``cutoff`` is not a positive number.
        LogError: ``cutoff`` is above the log's Nyquist frequency.
    """
    rate = log.rate
    if cutoff is None:
        return min(DEFAULT_CUTOFF, MAX_CUTOFF_RATIO * rate)
    value = as_positive_float("cutoff", cutoff)
    if value >= 0.5 * rate:
        raise LogError(
            log.source,
            f"the cut-off {value:g} Hz is above its Nyquist frequency ({0.5 * rate:g} Hz); "
            f"use at most {MAX_CUTOFF_RATIO * rate:g} Hz",
        )
    return value


def lowpass(x: FloatArray, cutoff: float, step: float) -> FloatArray:
    """``x`` (samples along axis 0) through the zero-phase Butterworth low-pass filter."""
    from scipy.signal import sosfiltfilt

    sos = _butterworth(cutoff, step)
    pad = min(x.shape[0] - 1, math.ceil(PAD_PERIODS / (cutoff * step)))
    return np.asarray(sosfiltfilt(sos, x, axis=0, padtype="odd", padlen=pad))


@functools.lru_cache(maxsize=16)
def _butterworth(cutoff: float, step: float) -> FloatArray:
    from scipy.signal import butter

    return np.asarray(butter(FILTER_ORDER, cutoff, fs=1.0 / step, output="sos"))


def derivative(x: FloatArray, step: float) -> FloatArray:
    """Time derivative of a smooth sampled signal (second-order central differences)."""
    return np.asarray(np.gradient(x, step, axis=0, edge_order=2))


def segments(log: Log, cutoff: float) -> list[Segment]:
    """The segments of ``log`` long enough for the filter, resampled and filtered.

    Shorter segments are left out with a :class:`SegmentWarning`.

    Raises:
        LogError: No segment is long enough.
    """
    out, short = [], []
    for start, stop in log.segments:
        span = float(log.t[stop - 1] - log.t[start])
        if stop - start < 3 or span < MIN_PERIODS / cutoff:
            short.append(span)
            continue
        out.append(_segment(log, start, stop, cutoff))
    if not out:
        longest = max(short)
        raise LogError(
            log.source,
            f"too short for the filter: its longest segment lasts {longest:g} s; a "
            f"{cutoff:g} Hz cut-off needs segments of at least {MIN_PERIODS / cutoff:g} s "
            "(give a longer log or a higher cut-off)",
        )
    if short:
        warnings.warn(
            f"log '{log.source}': {len(short)} segment(s) shorter than "
            f"{MIN_PERIODS / cutoff:g} s are not used",
            SegmentWarning,
            stacklevel=2,
        )
    return out


def _segment(log: Log, start: int, stop: int, cutoff: float) -> Segment:
    t = log.t[start:stop]
    step = float(np.median(np.diff(t)))
    count = math.floor((t[-1] - t[0]) / step + 1e-9) + 1
    grid = t[0] + step * np.arange(count)

    def resample(values: FloatArray) -> FloatArray:
        return np.column_stack([np.interp(grid, t, values[start:stop, j]) for j in range(log.nv)])

    q = lowpass(resample(log.q), cutoff, step)
    if log.qdot is not None:
        qdot = lowpass(resample(log.qdot), cutoff, step)
    else:
        qdot = derivative(q, step)
    tau_raw = resample(log.tau)
    edge = math.ceil(EDGE_PERIODS / (cutoff * step) - 1e-9)
    return Segment(
        t=grid,
        step=step,
        q=q,
        qdot=qdot,
        qddot=derivative(qdot, step),
        tau=lowpass(tau_raw, cutoff, step),
        tau_raw=tau_raw,
        inner=slice(edge, count - edge),
        rows=(start, stop),
        decimation=max(1, math.floor(1.0 / (KEEP_PER_PERIOD * cutoff * step) + 1e-9)),
    )


def at_samples(segment: Segment, values: FloatArray, log: Log) -> FloatArray:
    """Grid ``values`` (``samples x nv``) interpolated back to the log's own sample times."""
    start, stop = segment.rows
    times = log.t[start:stop]
    return np.column_stack(
        [np.interp(times, segment.t, values[:, j]) for j in range(values.shape[1])]
    )

"""Signals: resampling, the zero-phase filter, derivatives, edges, decimation and short logs."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from pinadapt import InvalidValueError, LogError
from pinadapt.identification import Log
from pinadapt.identification.signals import (
    DEFAULT_CUTOFF,
    SegmentWarning,
    check_cutoff,
    segments,
)


def _sine_log(duration: float, *, rate: float = 1000.0, jitter: float = 0.3, seed: int = 0) -> Log:
    """Two joints moving as slow sines, sampled at jittered times (no velocities)."""
    rng = np.random.default_rng(seed)
    steps = (1 + rng.uniform(-jitter, jitter, int(duration * rate * 1.5))) / rate
    t = np.concatenate(([0.0], np.cumsum(steps)))
    t = t[t <= duration]
    q = np.column_stack([np.sin(2 * np.pi * 0.5 * t), np.cos(2 * np.pi * 0.3 * t)])
    return Log(t, q, q.copy(), None, ("a", "b"), ((0, t.size),), "sines")


def test_slow_motion_passes_the_filter_unchanged() -> None:
    """A 0.5 Hz motion keeps its positions, and its derivatives come out right, inside edges."""
    (segment,) = segments(_sine_log(6.0), DEFAULT_CUTOFF)
    inner, t = segment.inner, segment.t[segment.inner]
    w = 2 * np.pi * 0.5
    np.testing.assert_allclose(segment.q[inner, 0], np.sin(w * t), atol=2e-5)
    np.testing.assert_allclose(segment.qdot[inner, 0], w * np.cos(w * t), atol=2e-4)
    np.testing.assert_allclose(segment.qddot[inner, 0], -(w**2) * np.sin(w * t), atol=2e-3)
    assert segment.step == pytest.approx(1e-3, rel=0.02)  # the median step


def test_kept_samples_are_uncorrelated() -> None:
    """Filtered white noise kept at 1.8 times the cut-off is uncorrelated sample to sample."""
    log = _sine_log(40.0, jitter=0.0)
    noise = np.random.default_rng(1).standard_normal(log.q.shape)
    noisy = Log(log.t, noise, noise, None, log.joint_names, log.segments, "noise")
    (segment,) = segments(noisy, 5.0)
    assert segment.decimation == 111  # 1 kHz / (1.8 x 5 Hz)
    kept = segment.q[segment.kept, 0]
    correlation = np.corrcoef(kept[:-1], kept[1:])[0, 1]
    assert abs(correlation) < 0.1


def test_edges_are_two_periods_of_the_cutoff() -> None:
    """The inner part leaves out two periods of the cut-off at each end."""
    (segment,) = segments(_sine_log(3.0, jitter=0.0), 5.0)
    assert segment.inner.start == 400
    assert segment.t.size - segment.inner.stop == 400


def test_a_log_too_short_for_the_filter() -> None:
    """A log shorter than six periods of the cut-off is refused, with what would do."""
    with pytest.raises(LogError) as caught:
        segments(_sine_log(1.0), 5.0)
    lasts = float(_sine_log(1.0).t[-1])
    assert str(caught.value) == (
        f"log 'sines': too short for the filter: its longest segment lasts {lasts:g} s; a 5 Hz "
        "cut-off needs segments of at least 1.2 s (give a longer log or a higher cut-off)"
    )


def test_short_segments_are_left_out_with_a_warning() -> None:
    """A segment too short for the filter is dropped; the others are used."""
    log = _sine_log(3.0)
    cut = int(np.searchsorted(log.t, 2.5))
    split = Log(log.t, log.q, log.tau, None, log.joint_names, ((0, cut), (cut, log.samples)), "x")
    with pytest.warns(SegmentWarning, match="1 segment\\(s\\) shorter than 1.2 s are not used"):
        pieces = segments(split, 5.0)
    assert [p.rows for p in pieces] == [(0, cut)]


def test_cutoff_checks() -> None:
    """The default cut-off is 5 Hz at most a fifth of the rate; above Nyquist is refused."""
    log = _sine_log(6.0)
    assert check_cutoff(None, log) == DEFAULT_CUTOFF == 5.0
    slow = _sine_log(20.0, rate=20.0, jitter=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert check_cutoff(None, slow) == pytest.approx(4.0)
    with pytest.raises(LogError) as caught:
        check_cutoff(600.0, log)
    assert "the cut-off 600 Hz is above its Nyquist frequency" in str(caught.value)
    with pytest.raises(InvalidValueError, match="'cutoff' must be > 0"):
        check_cutoff(-1.0, log)

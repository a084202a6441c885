"""The pace of a task trial: its cycle period estimated from the data, and how periodic the trial is.

A recording paced at 1.97 s cut with a configured 2.0 s period drifts by a third of a cycle over ten
cycles, and a sustained contraction cut every 2 s gives ten "cycles" of nothing. So segmentation 'motion'
and 'envelope' first look at the signal they cut (the motion channel's angle proxy, or the flexor
envelope):

- ``estimate_period``: the normalised autocorrelation (Pearson correlation of the signal with itself
  shifted by a lag) of the low-passed signal, searched for its highest peak within
  ``emg.period.search_fraction`` of ``emg.cycle_period_s`` and refined with a parabola;
- the periodicity score: (r(P) - min over 0 < lag <= P of r) / 2, in [0, 1]. A clean periodic signal
  scores near 1 (its correlation swings from about -1 at half a cycle to about +1 at one); a sustained
  contraction, a drift or noise scores near 0, and a peak on the edge of the search window is no peak
  (score 0). Below ``emg.period.min_periodicity`` the trial is refused: it shows no repeating pattern.

``envelope_starts`` then lets each cycle of the envelope grid move on its own (per-cycle pace jitter): it
aligns each cycle with the mean cycle by cross-correlation. docs/emg.md gives the measured accuracy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from elbowsim.emg.cycles import (
    SMOOTHING_HARMONICS,
    SegmentationError,
    angle_proxy,
    boundaries_from_envelope,
    boundaries_from_flexion_signal,
)
from elbowsim.emg.settings import EmgSettings

# The autocorrelation runs on the low-passed signal decimated to about this rate (its content is below
# SMOOTHING_HARMONICS cycle frequencies, a few Hz).
ANALYSIS_RATE_HZ = 50.0
# How far each cycle of the envelope grid may move to meet the mean cycle (fraction of the period).
MAX_CYCLE_SHIFT = 0.3
ALIGNMENT_PASSES = 2


@dataclass(frozen=True)
class PeriodEstimate:
    """The period segmentation uses, where it came from, and the autocorrelation's estimate and score."""

    period_s: float
    source: str  # 'estimated' (from the data) | 'configured' (emg.cycle_period_s) | 'events'
    estimated_s: float = float("nan")
    score: float = float("nan")


def _low_passed(x: np.ndarray, fs: float, shortest_period_s: float) -> tuple[np.ndarray, float]:
    """The signal low-passed below SMOOTHING_HARMONICS cycle frequencies and decimated: (values, rate)."""
    step = max(1, int(fs // ANALYSIS_RATE_HZ))
    cutoff = min(SMOOTHING_HARMONICS / shortest_period_s, 0.45 * fs / step)
    from scipy import signal  # imported when used: jobs that only import this module save about 1 s

    sos = signal.butter(2, cutoff, btype="lowpass", fs=fs, output="sos")
    return signal.sosfiltfilt(sos, np.asarray(x, dtype=float))[::step], fs / step


def autocorrelation(y: np.ndarray, max_lag: int) -> np.ndarray:
    """Pearson correlation of ``y`` with itself shifted by 0..max_lag samples (NaN where undefined)."""
    r = np.full(max_lag + 1, np.nan)
    for lag in range(max_lag + 1):
        a, b = y[:len(y) - lag], y[lag:]
        if len(a) > 2 and np.std(a) > 0 and np.std(b) > 0:
            r[lag] = np.corrcoef(a, b)[0, 1]
    return r


def _active_part(y: np.ndarray, period: int, shortest: int) -> np.ndarray:
    """The longest stretch where the signal's mean over one period is above halfway between its lowest
    and highest: the repetitions without the rests around them, whose step would otherwise dominate the
    correlation. The whole signal when that stretch is shorter than ``shortest`` samples."""
    mean = np.convolve(y, np.ones(period) / period, mode="same")
    active = mean > mean.min() + 0.5 * (mean.max() - mean.min())
    edges = np.flatnonzero(np.diff(np.concatenate([[0], active.astype(int), [0]])))
    starts, ends = edges[::2], edges[1::2]
    if not len(starts):
        return y
    k = int(np.argmax(ends - starts))
    return y[starts[k]:ends[k]] if ends[k] - starts[k] >= shortest else y


def _parabola(y: np.ndarray, i: int) -> tuple[float, float]:
    """Sub-sample position and height of the peak at i from a parabola through i-1, i, i+1."""
    a, b, c = y[i - 1], y[i], y[i + 1]
    denominator = a - 2 * b + c
    if denominator >= 0:
        return float(i), float(b)
    shift = 0.5 * (a - c) / denominator
    return i + shift, float(b - 0.25 * (a - c) * shift)


def periodicity(x: np.ndarray, fs: float, nominal_s: float, search_fraction: float) -> tuple[float, float]:
    """(period in s, periodicity score in [0, 1]) of a signal expected to repeat about every ``nominal_s``."""
    x = np.asarray(x, dtype=float)
    lo_s, hi_s = (1 - search_fraction) * nominal_s, (1 + search_fraction) * nominal_s
    y, rate = _low_passed(x, fs, lo_s)
    hi = int(np.ceil(hi_s * rate)) + 1
    if len(y) < 2 * hi:
        raise SegmentationError(f"the trial lasts {len(x) / fs:.3g} s, too short to find a pace near "
                                f"{nominal_s:g} s (at least two cycles are needed)")
    r = autocorrelation(_active_part(y, int(round(nominal_s * rate)), 2 * hi), hi)
    window = np.arange(max(2, int(np.floor(lo_s * rate))), hi)
    if not np.isfinite(r[window]).any():
        return nominal_s, 0.0
    best = int(window[np.nanargmax(r[window])])
    if best in (window[0], window[-1]) or not (r[best] >= r[best - 1] and r[best] >= r[best + 1]):
        return nominal_s, 0.0  # the highest correlation sits on the edge of the window: no peak
    lag, height = _parabola(r, best)
    score = (min(height, 1.0) - np.nanmin(r[1:best + 1])) / 2
    return lag / rate, float(np.clip(score, 0.0, 1.0))


def estimate_period(x: np.ndarray, fs: float, nominal_s: float, *, estimate: bool, search_fraction: float,
                    min_periodicity: float, what: str) -> PeriodEstimate:
    """The period to cut ``x`` with (the estimate, or ``nominal_s`` when ``estimate`` is False) and the
    score; raises SegmentationError naming ``what`` when the signal shows no repeating pattern."""
    period_s, score = periodicity(x, fs, nominal_s, search_fraction)
    if score < min_periodicity:
        raise SegmentationError(
            f"{what}: no repeating pattern (periodicity score {score:.2f}, below emg.period.min_periodicity "
            f"{min_periodicity:g}; no pace within {100 * search_fraction:g} % of emg.cycle_period_s "
            f"{nominal_s:g} s): this does not look like paced repetitions (a sustained contraction, or another "
            "task?); check the task trial, or give its cycle starts in an events file (segmentation 'events')")
    if not estimate:
        return PeriodEstimate(nominal_s, "configured", period_s, score)
    return PeriodEstimate(period_s, "estimated", period_s, score)


def _cycle_shape(y: np.ndarray, starts: np.ndarray, ends: np.ndarray, length: int) -> np.ndarray:
    """The mean of the cycles [start, end) of ``y``, each time-normalised onto ``length`` points."""
    grid = np.arange(len(y))
    curves = [np.interp(s + (e - s) * np.arange(length) / length, grid, y) for s, e in zip(starts, ends, strict=True)]
    return np.mean(curves, axis=0)


def envelope_starts(envelope: np.ndarray, fs: float, boundaries_s: np.ndarray, period_s: float) -> np.ndarray:
    """The boundaries of an evenly spaced envelope grid with each cycle start moved to where that cycle
    best matches the mean cycle (cross-correlation, within MAX_CYCLE_SHIFT periods); the last cycle ends
    one median cycle duration after its start. Keeps the grid where the match would reorder cycles."""
    y, rate = _low_passed(envelope, fs, period_s)
    length = max(4, int(round(period_s * rate)))
    reach = int(round(MAX_CYCLE_SHIFT * period_s * rate))
    grid = np.asarray(boundaries_s, dtype=float) * rate
    b = grid
    for _ in range(ALIGNMENT_PASSES):
        template = _cycle_shape(y, b[:-1], b[1:], length)
        template = (template - template.mean()) / (np.std(template) or 1.0)
        starts = []
        for start in b[:-1]:
            shifts = np.arange(-reach, reach + 1)
            scores = np.full(len(shifts), -np.inf)
            for j, shift in enumerate(shifts):
                first = int(round(start)) + shift
                if first >= 0 and first + length <= len(y):
                    piece = y[first:first + length]
                    scores[j] = float(np.dot(piece - piece.mean(), template))
            j = int(np.argmax(scores))
            moved = float(round(start) + shifts[j]) if np.isfinite(scores[j]) else float(start)
            if 0 < j < len(shifts) - 1 and np.all(np.isfinite(scores[j - 1:j + 2])):
                moved += _parabola(scores, j)[0] - j
            starts.append(moved)
        starts_arr = np.array(starts)
        steps = np.diff(starts_arr)
        if len(steps) and np.any(steps <= 0.5 * period_s * rate):
            break  # the match would fold cycles over each other: keep the last consistent grid
        # The block of most activity fixed where the cycles are; the alignment only spaces them.
        starts_arr = starts_arr - np.mean(starts_arr - grid[:-1])
        end = max(grid[-1] + starts_arr[-1] - grid[-2], starts_arr[-1] + 0.5 * period_s * rate)
        b = np.concatenate([starts_arr, [end]])
    return b / rate


def _finite(values: np.ndarray, what: str) -> np.ndarray:
    """NaN edges (rms_edge: nan) as the nearest value."""
    e = np.asarray(values, dtype=float)
    finite = np.isfinite(e)
    if not finite.any():
        raise SegmentationError(f"{what} is all NaN")
    idx = np.arange(len(e))
    return np.interp(idx, idx[finite], e[finite])


def segment_motion(x: np.ndarray, fs: float, kind: str, n_cycles: int, settings: EmgSettings,
                   ) -> tuple[np.ndarray, PeriodEstimate]:
    """Boundaries (s) from a motion channel, cut with the estimated (or configured) period, and the period."""
    nominal = settings.cycle_period_s
    q = angle_proxy(x, fs, kind, nominal)
    found = estimate_period(q, fs, nominal, estimate=settings.estimate_period,
                            search_fraction=settings.period_search_fraction,
                            min_periodicity=settings.min_periodicity, what=f"{kind} channel")
    if found.source == "estimated":
        q = angle_proxy(x, fs, kind, found.period_s)
    return boundaries_from_flexion_signal(q, fs, n_cycles, found.period_s, f"{kind} channel"), found


def segment_envelope(envelope_mV: np.ndarray, fs: float, n_cycles: int, settings: EmgSettings,
                     ) -> tuple[np.ndarray, PeriodEstimate]:
    """Boundaries (s) from the flexor envelope: the paced block with the estimated (or configured) period,
    each cycle then aligned with the mean cycle (``envelope_starts``); and the period."""
    e = _finite(envelope_mV, "flexor envelope")
    if np.ptp(e) <= 0:
        raise SegmentationError("flexor envelope is flat; cannot find the repetitions in it")
    found = estimate_period(e, fs, settings.cycle_period_s, estimate=settings.estimate_period,
                            search_fraction=settings.period_search_fraction,
                            min_periodicity=settings.min_periodicity, what="flexor envelope")
    grid = boundaries_from_envelope(e, fs, n_cycles, found.period_s)
    return envelope_starts(e, fs, grid, found.period_s), found

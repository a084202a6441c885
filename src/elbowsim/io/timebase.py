"""Sampling rate and dropped packets from Shimmer timestamps.

Shimmer3 clocks its sampling from a 32768 Hz crystal, so every rate is 32768/N Hz (256 Hz is a
3.90625 ms step, not 4 ms). The functions here take timestamps in milliseconds and return the
grid rate that explains them best, and the gaps (runs of dropped samples) between rows.

``quantum_ms`` is the resolution of the stamps: 0 for Unix-ms stamps written at full precision,
1 for ``Timestamp_FormattedUnix_CAL`` text, whose millisecond digits repeat or skip at high rates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from elbowsim.io.device import SHIMMER_CLOCK_HZ
from elbowsim.io.recording import DataError, Gap

# A step longer than this many grid periods (plus the stamp resolution) is a gap: the brief's
# 1.5 keeps single dropped samples (2 periods) detectable while jitter (<0.5 period) is not.
GAP_FACTOR = 1.5
# The estimated mean step may differ from the chosen 32768/N period by this much (plus what the
# stamp resolution allows on a short file) before the file is refused as not on the Shimmer grid:
# PC-streamed stamps drift by ~0.008 % (the real 92E8 export); 1 kHz exactly is 0.7 % off-grid.
MAX_GRID_DEVIATION = 1e-3


@dataclass(frozen=True)
class Timebase:
    """What the timestamps say about the sampling."""

    sampling_rate_hz: float  # on the 32768/N grid
    divisor: int  # N
    sample_index: np.ndarray  # grid index of every row (gaps included), starting at 0
    gaps: tuple[Gap, ...]
    residual_range_ms: float  # max - min of stamp - index * period: how well the grid fits
    mean_step_ms: float  # mean step over rows not separated by a gap (before snapping)


class TimebaseError(DataError):
    """Timestamps that do not describe a Shimmer sampling grid; the message says why."""


def period_ms(divisor: int) -> float:
    """Sample period in ms of the Shimmer rate 32768/``divisor`` Hz."""
    return 1000.0 * divisor / SHIMMER_CLOCK_HZ


def snap_to_shimmer_rate(rate_hz: float) -> float:
    """The 32768/N rate nearest (in period) to ``rate_hz``."""
    if not np.isfinite(rate_hz) or rate_hz <= 0:
        raise ValueError(f"sampling rate must be a positive number, got {rate_hz}")
    divisor = max(1, round(SHIMMER_CLOCK_HZ / rate_hz))
    return SHIMMER_CLOCK_HZ / divisor


def _sample_index(steps_ms: np.ndarray, period: float, quantum_ms: float) -> tuple[np.ndarray, np.ndarray]:
    """Grid index of every row and the mask of steps that are gaps, for a candidate period."""
    is_gap = steps_ms > GAP_FACTOR * period + quantum_ms
    increments = np.ones(len(steps_ms), dtype=np.int64)
    increments[is_gap] = np.maximum(1, np.rint(steps_ms[is_gap] / period).astype(np.int64))
    index = np.empty(len(steps_ms) + 1, dtype=np.int64)
    index[0] = 0
    np.cumsum(increments, out=index[1:])
    return index, is_gap


def _best_grid(t: np.ndarray, steps: np.ndarray, mean_step: float, quantum_ms: float,
               prefer_rate_hz: float | None) -> tuple[float, int, np.ndarray, np.ndarray]:
    """(residual range, divisor, sample index, gap mask) of the 32768/N grid that fits the stamps best.

    Grids that explain every stamp to within its resolution are all possible; of those, the preferred
    rate, else the one nearest the mean step. Otherwise (jitter, precise stamps) the narrowest residual range.
    """
    centre = max(1, round(mean_step * SHIMMER_CLOCK_HZ / 1000.0))
    fits = []
    for divisor in range(max(1, centre - 1), centre + 2):
        period = period_ms(divisor)
        index, is_gap = _sample_index(steps, period, quantum_ms)
        residual = t - index * period
        fits.append((float(residual.max() - residual.min()), divisor, index, is_gap))
    feasible = [f for f in fits if quantum_ms > 0 and f[0] <= quantum_ms]
    preferred = None if prefer_rate_hz is None else round(SHIMMER_CLOCK_HZ / prefer_rate_hz)
    if feasible and any(f[1] == preferred for f in feasible):
        return next(f for f in feasible if f[1] == preferred)
    if feasible:
        return min(feasible, key=lambda f: abs(period_ms(f[1]) - mean_step))
    return min(fits, key=lambda f: f[0])


def estimate_timebase(
    timestamps_ms: np.ndarray, *, quantum_ms: float = 0.0, prefer_rate_hz: float | None = None
) -> Timebase:
    """Fit the 32768/N grid to monotonic timestamps (ms) and find the gaps.

    First the mean step over rows not separated by a gap gives a provisional rate (the median
    step alone fails on millisecond-resolution stamps, where every step reads 0, 1 or 2 ms).
    Then the grid periods near it are fitted: the residuals ``stamp - index * period`` of a right
    period span less than the stamp resolution. Among the periods that fit, the one nearest the
    mean step wins; when none fits (jitter; or precise stamps, resolution 0) the narrowest
    residual range wins. On a 32-row, 1 ms-resolution file this separates 1024 Hz (a repeated
    millisecond every ~43 rows) from 993 Hz (never a repeat), which the mean step alone cannot.
    """
    t = np.asarray(timestamps_ms, dtype=float)
    if t.ndim != 1 or len(t) < 3:
        raise TimebaseError(f"need at least 3 timestamps to estimate the sampling rate, got {t.size}")
    steps = np.diff(t)
    median_step = float(np.median(steps))
    provisional = max(median_step, quantum_ms)
    if provisional <= 0:
        raise TimebaseError("timestamps do not advance (median step is 0 ms)")
    regular = steps <= GAP_FACTOR * provisional + quantum_ms
    mean_step = float(steps[regular].mean())
    if mean_step <= 0:
        raise TimebaseError("timestamps do not advance between regular rows")

    spread, divisor, index, is_gap = _best_grid(t, steps, mean_step, quantum_ms, prefer_rate_hz)
    period = period_ms(divisor)

    # Short quantised files cannot pin the mean step better than ~2 quanta over the span.
    regular_steps = int(regular.sum())
    allowance = MAX_GRID_DEVIATION + (2.0 * quantum_ms / (regular_steps * period) if regular_steps else 0.0)
    deviation = abs(mean_step - period) / period
    if deviation > allowance:
        raise TimebaseError(
            f"the timestamps step {mean_step:.6g} ms ({1000.0 / mean_step:.6g} Hz), which is "
            f"{100 * deviation:.2g} % away from the nearest Shimmer rate 32768/{divisor} = "
            f"{SHIMMER_CLOCK_HZ / divisor:.6g} Hz ({period:.6g} ms); the file was not sampled by a "
            "Shimmer3 clock or its timestamps were altered"
        )

    gap_rows = np.flatnonzero(is_gap)
    gaps = tuple(
        Gap(
            after_sample=int(i),
            time_s=float((t[i] - t[0]) / 1000.0),
            missing_samples=int(index[i + 1] - index[i] - 1),
        )
        for i in gap_rows
    )
    return Timebase(
        sampling_rate_hz=SHIMMER_CLOCK_HZ / divisor,
        divisor=divisor,
        sample_index=index,
        gaps=gaps,
        residual_range_ms=spread,
        mean_step_ms=mean_step,
    )


def grid_times_ms(timestamps_ms: np.ndarray, timebase: Timebase) -> np.ndarray:
    """Times on the fitted grid, offset to the centre of the stamps' residual range.

    Used for coarse stamps (formatted text): time comes from the sample rate, the stamps only
    place the grid; the centre is within half the residual range of every stamp whether the
    writer rounded or truncated the milliseconds.
    """
    period = period_ms(timebase.divisor)
    grid = timebase.sample_index * period
    residual = np.asarray(timestamps_ms, dtype=float) - grid
    offset = 0.5 * (residual.max() + residual.min())
    return grid + offset

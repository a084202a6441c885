"""Cycles: cut a task trial into its flexion-extension repetitions and put each on the model's time grid.

A cycle runs from full extension to the next full extension (the model's t = 0 and t = 2 s). Its
boundaries (n + 1 instants for n cycles, in seconds on the trial's time base) come from one of:

- an events file (``read_events``, ``boundaries_from_events``),
- a motion channel (``boundaries_from_motion``): accelerometer along the forearm (gravity projection
  g cos(theta)) or gyroscope (angular rate, integrated to an angle),
- the flexor envelope with the expected period (``boundaries_from_envelope``): the paced block of
  n x period seconds with the most flexor activity.

Each cycle is then time-normalised onto the model's frame times (``resample_cycles``), optionally
shifted by the electromechanical delay, and averaged over cycles (``cycle_mean_sd``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from elbowsim.io.recording import DataError

EVENT_COLUMNS = ("participant", "trial", "cycle", "start_s")

# Motion and envelope signals are smoothed with a zero-phase low-pass at this many times the cycle
# frequency: enough harmonics to keep the waveform, little EMG or sensor noise.
SMOOTHING_HARMONICS = 5.0
# Rest at the start and end of a trial used as the extension reference (s, at most 5 % of the trial).
REST_S = 0.5


class SegmentationError(DataError):
    """The repetitions could not be found; the message says in which signal and why."""


# ---- events file -------------------------------------------------------------------------------------

def read_events(path: Path) -> pd.DataFrame:
    """An events CSV: columns participant, trial, cycle (1..n, optionally n+1 as end marker), start_s."""
    path = Path(path)
    if not path.exists():
        raise SegmentationError(f"{path}: events file not found; check the cohort's events_file")
    table = pd.read_csv(path, dtype=str, keep_default_na=False)
    missing = [c for c in EVENT_COLUMNS if c not in table.columns]
    if missing:
        raise SegmentationError(f"{path}: missing columns {missing}; an events file needs {list(EVENT_COLUMNS)}")
    for column, kind in (("cycle", "integer"), ("start_s", "number")):
        values = pd.to_numeric(table[column], errors="coerce")
        bad = values.isna() | ((values % 1 != 0) if kind == "integer" else ~np.isfinite(values))
        if bad.any():
            line = int(np.argmax(bad.to_numpy())) + 2
            raise SegmentationError(f"{path}, line {line}: {column} {table[column].iloc[line - 2]!r} is not "
                                    f"{'an' if kind == 'integer' else 'a'} {kind}")
        table[column] = values.astype(int) if kind == "integer" else values.astype(float)
    table.attrs["source"] = str(path)
    return table


def event_rows_problems(events: pd.DataFrame, participant: str, trial: str, n_cycles: int, *,
                        duration_s: float | None, files: list[str] | None = None) -> list[str]:
    """Every problem of one trial's rows in an events table (as read by ``read_events``), each naming the
    file and line: a cycle number twice, starts that do not increase with the cycle number, cycles missing
    or unexpected (1..n_cycles, and n_cycles + 1 as end marker), and times outside the recording
    (``duration_s``: how long the trial's units overlap; None: not checked). The pre-flight's check;
    ``boundaries_from_events`` refuses the same in the job."""
    source = events.attrs.get("source", "events table")
    mine = (events["participant"].astype(str) == str(participant)) & (events["trial"].astype(str) == str(trial))
    rows = events[mine]
    if rows.empty:
        return []  # the pre-flight reports a trial without events
    who = f"participant {participant}, trial {trial}"
    line = {int(i): int(i) + 2 for i in rows.index}  # the header is line 1
    problems = []
    first: dict[int, int] = {}
    for i, cycle in rows["cycle"].items():
        if int(cycle) in first:
            problems.append(f"{source}: line {line[int(i)]}: {who}, cycle {int(cycle)} repeats line "
                            f"{first[int(cycle)]}; give each cycle's start once")
        first.setdefault(int(cycle), line[int(i)])
    present = set(first)
    absent = [k for k in range(1, n_cycles + 1) if k not in present]
    if absent:
        problems.append(f"{source}: {who}: cycles {absent} missing; n_cycles is {n_cycles}, give start_s of "
                        f"cycles 1..{n_cycles} (or set this participant's n_cycles in the participants sheet)")
    extra = sorted(k for k in present if not 1 <= k <= n_cycles + 1)
    if extra:
        problems.append(f"{source}: {who}: unexpected cycles {extra} (allowed 1..{n_cycles + 1}, the last one as "
                        "end marker)")
    ordered = rows.assign(line=[line[int(i)] for i in rows.index]).drop_duplicates("cycle").sort_values("cycle")
    for previous, current in zip(ordered.iloc[:-1].itertuples(), ordered.iloc[1:].itertuples(), strict=True):
        if current.start_s <= previous.start_s:
            problems.append(f"{source}: line {current.line}: {who}, cycle {current.cycle} starts at "
                            f"{current.start_s:g} s, not after cycle {previous.cycle} (line {previous.line}, "
                            f"{previous.start_s:g} s); start_s must increase with the cycle number (rows sorted or "
                            "typed wrongly?)")
    for r in ordered.itertuples():
        if r.start_s < 0:
            problems.append(f"{source}: line {r.line}: {who}, cycle {r.cycle} starts at {r.start_s:g} s, before the "
                            "recording (start_s counts from the trial's first common sample)")
        elif duration_s is not None and r.start_s > duration_s:
            what = "the end marker is" if r.cycle == n_cycles + 1 else f"cycle {r.cycle} starts"
            where = f" ({', '.join(files)})" if files else ""
            problems.append(f"{source}: line {r.line}: {who}: {what} at {r.start_s:g} s, after the end of the "
                            f"recording, which lasts {duration_s:.4g} s{where}; start_s counts from the trial's "
                            "first common sample: are the times shifted, in another unit, or of another trial?")
    return problems


def boundaries_from_events(events: pd.DataFrame, participant: str, trial: str, n_cycles: int,
                           period_s: float, duration_s: float) -> np.ndarray:
    """n + 1 boundaries from the events rows of one trial.

    Cycle k spans start_k to start_(k+1); the last cycle ends at a row with cycle n + 1 if present,
    else one expected period after its start. Cycles running past the end of the recording (a
    truncated file) are dropped, so fewer than n may come back; one starting before it is an error.
    """
    source = events.attrs.get("source", "events table")
    rows = events[(events["participant"].astype(str) == str(participant)) & (events["trial"].astype(str) == str(trial))]
    if rows.empty:
        raise SegmentationError(f"{source}: no events for participant {participant}, trial {trial}")
    cycles = rows["cycle"].to_numpy(dtype=int)
    if len(set(cycles)) != len(cycles):
        raise SegmentationError(f"{source}: participant {participant}, trial {trial}: a cycle number appears twice")
    by_cycle = dict(zip(cycles, rows["start_s"].to_numpy(dtype=float), strict=True))
    needed = list(range(1, n_cycles + 1))
    absent = [int(k) for k in needed if k not in by_cycle]
    if absent:
        raise SegmentationError(f"{source}: participant {participant}, trial {trial}: cycles {absent} missing; "
                                f"emg.n_cycles is {n_cycles}, give start_s of cycles 1..{n_cycles}")
    extra = sorted(int(k) for k in by_cycle if k not in needed and k != n_cycles + 1)
    if extra:
        raise SegmentationError(f"{source}: participant {participant}, trial {trial}: unexpected cycles {extra} "
                                f"(allowed 1..{n_cycles + 1}, the last one as end marker)")
    starts = [by_cycle[k] for k in needed]
    end = by_cycle.get(n_cycles + 1, starts[-1] + period_s)
    boundaries = np.array([*starts, end], dtype=float)
    if np.any(np.diff(boundaries) <= 0):
        raise SegmentationError(f"{source}: participant {participant}, trial {trial}: start_s must increase with "
                                f"the cycle number, got {boundaries.tolist()}")
    inside = boundaries[(boundaries >= 0) & (boundaries <= duration_s)]
    if len(inside) < 2 or boundaries[0] < 0:
        raise SegmentationError(f"{source}: participant {participant}, trial {trial}: cycles span "
                                f"{boundaries[0]:g}-{boundaries[-1]:g} s but the trial lasts 0-{duration_s:g} s "
                                "(start_s counts from the trial's first common sample)")
    # A recording cut short keeps its complete cycles; the caller reports how many.
    return inside


# ---- signal-based segmentation -----------------------------------------------------------------------

def _smooth(x: np.ndarray, fs: float, period_s: float) -> np.ndarray:
    cutoff = min(SMOOTHING_HARMONICS / period_s, 0.45 * fs)
    from scipy import signal  # here: the cohort jobs import this module but filter nothing (about 1 s)

    sos = signal.butter(2, cutoff, btype="lowpass", fs=fs, output="sos")
    return signal.sosfiltfilt(sos, x)


def _refine_peak(y: np.ndarray, i: int) -> float:
    """Sub-sample position of the maximum at i from a parabola through i-1, i, i+1."""
    if i <= 0 or i >= len(y) - 1:
        return float(i)
    a, b, c = y[i - 1], y[i], y[i + 1]
    denominator = a - 2 * b + c
    return float(i) if denominator >= 0 else i + 0.5 * (a - c) / denominator


def _rest_level(x: np.ndarray, fs: float) -> float:
    k = max(1, min(int(REST_S * fs), len(x) // 20))
    return float(np.median(np.concatenate([x[:k], x[-k:]])))


def _check_regular(features: np.ndarray, period_samples: float, what: str) -> None:
    steps = np.diff(features)
    if len(steps) and (np.any(steps < 0.6 * period_samples) or np.any(steps > 1.4 * period_samples)):
        raise SegmentationError(f"{what}: repetitions are {np.round(steps / period_samples, 2).tolist()} expected "
                                "periods apart, not about 1; check emg.cycle_period_s and emg.n_cycles")


def _line(features: np.ndarray, positions: np.ndarray) -> tuple[float, float]:
    """Least-squares intercept and slope of feature instants against their position in the pattern."""
    slope, intercept = np.polyfit(positions, features, 1)
    return float(intercept), float(slope)


# The first and last extension come from the line through this many flexions at that end: enough to
# average the noise of one peak, few enough to follow a pace that drifts or jitters from cycle to cycle.
END_FLEXIONS = 3


def _boundaries_around(flexion: np.ndarray, period_samples: float) -> np.ndarray:
    """Extensions between flexion instants (midpoints); the first and last from the line through the
    END_FLEXIONS flexions at that end (flexion k at b_0 + (k + 1/2) P locally)."""
    if len(flexion) == 1:
        return np.array([flexion[0] - period_samples / 2, flexion[0] + period_samples / 2])
    n = len(flexion)
    m = min(n, END_FLEXIONS)
    first, _ = _line(flexion[:m], np.arange(m) + 0.5)
    tail, slope = _line(flexion[n - m:], np.arange(m) + 0.5)
    mid = (flexion[:-1] + flexion[1:]) / 2
    return np.concatenate([[first], mid, [tail + m * slope]])


def complete_cycles(boundaries_samples: np.ndarray, n_samples: int) -> np.ndarray:
    """The boundaries of the cycles that lie wholly inside the recording (a truncated file loses its last)."""
    b = np.asarray(boundaries_samples, dtype=float)
    inside = (b >= -0.5) & (b <= n_samples - 0.5)
    if inside.sum() < 2:
        return b[:0]
    first = int(np.argmax(inside))
    last = len(b) - 1 - int(np.argmax(inside[::-1]))
    return b[first:last + 1]


def boundaries_from_flexion_signal(q: np.ndarray, fs: float, n_cycles: int, period_s: float,
                                    what: str) -> np.ndarray:
    period = period_s * fs
    spread = np.percentile(q, 99) - np.percentile(q, 1)
    # Every flexion stands out by more than half the movement's range; noise and the extension dwell do not.
    from scipy import signal

    peaks, _ = signal.find_peaks(q, distance=max(1, int(0.6 * period)), prominence=0.5 * spread)
    if len(peaks) == 0:
        raise SegmentationError(f"{what}: no flexion found")
    flexion = np.array([_refine_peak(q, int(i)) for i in peaks])
    _check_regular(flexion, period, what)
    boundaries = complete_cycles(_boundaries_around(flexion, period), len(q))
    found = len(boundaries) - 1
    if found > n_cycles:
        raise SegmentationError(f"{what}: {found} repetitions found, emg.n_cycles expects {n_cycles}; set "
                                "emg.n_cycles (or the participant's n_cycles) or cut the trial with an events file")
    if found < 1:
        raise SegmentationError(f"{what}: no complete repetition inside the recording")
    return boundaries / fs


def angle_proxy(x: np.ndarray, fs: float, kind: str, period_s: float) -> np.ndarray:
    """A signal that is 0 at full extension (the rest pose) and largest at full flexion.

    Accelerometer: the smoothed gravity projection relative to its rest value, signed so flexion is
    positive. Gyroscope: the smoothed angular rate integrated to an angle, with the drift between the
    start and end rests (both at extension) removed, signed the same way.
    """
    x = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(x)):
        raise SegmentationError(f"{kind} channel holds NaN or infinite samples")
    smooth = _smooth(x, fs, period_s)
    if kind == "gyroscope":
        angle = np.concatenate([[0.0], np.cumsum((smooth[1:] + smooth[:-1]) / 2) / fs])
        k = max(1, min(int(REST_S * fs), len(x) // 20))
        t = np.arange(len(x))
        t0, t1 = (k - 1) / 2, len(x) - 1 - (k - 1) / 2
        a0, a1 = np.median(angle[:k]), np.median(angle[-k:])
        q = angle - (a0 + (a1 - a0) * (t - t0) / (t1 - t0))
    elif kind == "accelerometer":
        q = smooth - _rest_level(smooth, fs)
    else:
        raise SegmentationError(f"motion channel kind must be 'accelerometer' or 'gyroscope', got {kind!r}")
    spread = np.percentile(q, 99) - np.percentile(q, 1)
    if spread <= 1e-9 * max(1.0, float(np.max(np.abs(x)))):
        raise SegmentationError(f"{kind} channel does not move; cannot find the repetitions in it")
    # Flexion takes the signal away from its rest value: the larger excursion side is flexion.
    sign = 1.0 if abs(np.percentile(q, 99)) >= abs(np.percentile(q, 1)) else -1.0
    return sign * q


def boundaries_from_motion(x: np.ndarray, fs: float, kind: str, n_cycles: int, period_s: float) -> np.ndarray:
    """Full-extension instants (s from the first sample) from an accelerometer or gyroscope axis.

    Full flexion is found as the peak of the angle proxy in each repetition (a sharp, quadratic
    extremum, unlike the flat dwell at extension; peaks must stand out by half the movement range and
    lie at least 0.6 periods apart); extensions are the midpoints between consecutive flexions, the
    first and last from the line through all flexions. Returns k + 1 boundaries for the k complete
    repetitions, k <= n_cycles (fewer when the recording is cut short; more is an error).
    """
    q = angle_proxy(x, fs, kind, period_s)
    return boundaries_from_flexion_signal(q, fs, n_cycles, period_s, f"{kind} channel")


def boundaries_from_envelope(envelope_mV: np.ndarray, fs: float, n_cycles: int, period_s: float) -> np.ndarray:
    """n + 1 full-extension instants from the flexor's envelope with the expected period.

    The repetitions are taken as paced (each exactly ``period_s``): the block of n x period_s seconds
    holding the most flexor activity is found (the flexor works throughout the repetitions and rests
    before and after), refined to a fraction of a sample with a parabola, and cut every period. The
    activity inside a cycle is not used to place the extensions: where in the cycle the flexor is
    quietest depends on the inertia and on eccentric braking, so no shape is assumed. Because the EMG
    leads the motion, these boundaries tend to come a few tens of ms early; use 'motion' or 'events'
    when the pacing varies or that matters.
    """
    e = np.asarray(envelope_mV, dtype=float)
    finite = np.isfinite(e)
    if not finite.any():
        raise SegmentationError("flexor envelope is all NaN")
    # NaN edges (rms_edge: nan) count as the nearest value.
    idx = np.arange(len(e))
    e = np.interp(idx, idx[finite], e[finite])
    what = "flexor envelope"
    if np.ptp(e) <= 0:
        raise SegmentationError(f"{what} is flat; cannot find the repetitions in it")
    length = int(round(n_cycles * period_s * fs))
    if length > len(e):
        raise SegmentationError(f"{what}: the trial lasts {len(e) / fs:.3g} s, shorter than the "
                                f"{length / fs:.3g} s of the expected repetitions (emg.n_cycles x emg.cycle_period_s)")
    if length == len(e):
        start = 0.0
    else:
        sums = np.convolve(e, np.ones(length), mode="valid")
        # The window of samples i .. i + length - 1 stands for the interval from i - 1/2 to i + length - 1/2.
        start = _refine_peak(sums, int(np.argmax(sums))) - 0.5
    return (start + np.arange(n_cycles + 1) * period_s * fs) / fs


# ---- time normalisation and averaging ----------------------------------------------------------------

def resample_cycles(time_s: np.ndarray, values: np.ndarray, boundaries_s: np.ndarray, model_time_s: np.ndarray,
                    delay_s: float = 0.0) -> np.ndarray:
    """Each cycle [b_k, b_(k+1)] mapped linearly onto the model's frame times: array (cycles, frames).

    ``delay_s`` is the electromechanical delay: EMG leads force, so the EMG is shifted LATER by
    ``delay_s`` before it is compared with the model, i.e. frame time tau of cycle k takes the EMG at
    b_k + tau * (b_(k+1) - b_k) / T - delay_s. Frames whose EMG time falls outside the trial are NaN.
    """
    b = np.asarray(boundaries_s, dtype=float)
    if len(b) < 2 or np.any(np.diff(b) <= 0):
        raise ValueError(f"cycle boundaries must be at least two increasing times, got {b.tolist()}")
    return resample_windows(time_s, values, b[:-1], b[1:], model_time_s, delay_s)


def resample_windows(time_s: np.ndarray, values: np.ndarray, starts_s: np.ndarray, ends_s: np.ndarray,
                     model_time_s: np.ndarray, delay_s: float = 0.0) -> np.ndarray:
    """Each cycle [starts_k, ends_k] mapped linearly onto the model's frame times: array (cycles, frames).

    ``resample_cycles`` for cycles that need not touch (segmentation 'onset': each cycle an onset plus one
    model cycle, with rests between them); ``delay_s`` as there.
    """
    time_s = np.asarray(time_s, dtype=float)
    values = np.asarray(values, dtype=float)
    starts, ends = np.asarray(starts_s, dtype=float), np.asarray(ends_s, dtype=float)
    tau = np.asarray(model_time_s, dtype=float)
    if len(starts) != len(ends) or np.any(ends <= starts):
        raise ValueError(f"each cycle must end after it starts, got starts {starts.tolist()}, ends {ends.tolist()}")
    if len(tau) < 2 or np.any(np.diff(tau) <= 0):
        raise ValueError("model_time_s must be increasing frame times")
    fraction = (tau - tau[0]) / (tau[-1] - tau[0])
    out = np.empty((len(starts), len(tau)))
    for k, (start, end) in enumerate(zip(starts, ends, strict=True)):
        t = start + fraction * (end - start) - delay_s
        out[k] = np.interp(t, time_s, values, left=np.nan, right=np.nan)
    return out


def cycle_mean_sd(cycles: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per frame: mean, sample SD (ddof = 1; NaN with one cycle) and the number of cycles with a value."""
    c = np.asarray(cycles, dtype=float)
    count = np.sum(np.isfinite(c), axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        total = np.nansum(c, axis=0)
        mean = np.where(count > 0, total / np.maximum(count, 1), np.nan)
        squares = np.nansum((c - mean) ** 2, axis=0)
        sd = np.where(count > 1, np.sqrt(squares / np.maximum(count - 1, 1)), np.nan)
    return mean, sd, count


def delay_shift_curve(time_s: np.ndarray, values: np.ndarray, delay_s: float, period_s: float) -> np.ndarray:
    """A periodic cycle curve shifted later by ``delay_s`` (values at t - delay_s, wrapped over the period).

    For curves already averaged over cycles; ``resample_cycles(delay_s=...)`` is exact and preferred
    when the trial is at hand.
    """
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(values, dtype=float)
    if np.isclose(t[-1] - t[0], period_s):
        t_period, v_period = t[:-1], v[:-1]  # the last frame repeats the first
    else:
        t_period, v_period = t, v
    return np.interp(t - delay_s, t_period, v_period, period=period_s)

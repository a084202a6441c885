"""The surface-EMG chain: DC removal, band-pass, optional notch, rectification, moving RMS, MVC normalisation.

Every step is a pure function of arrays with an explicit sampling rate ``fs`` (Hz), in SciPy style; filters
work along the last axis. ``EmgSettings`` holds every parameter, read and validated from the ``emg`` section
and one cohort's block of ``config/config.yaml``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from elbowsim.emg.settings import MVC_METHODS, RMS_EDGES, EmgSettings, rms_window_samples
from elbowsim.io.recording import DataError

# SciPy's signal module is imported where a filter is designed or run (0.4 s): Snakemake imports this
# module to validate the configuration on every run, including a no-op rerun.


class SignalError(DataError):
    """A signal the chain cannot process (empty, NaN, too short, no usable MVC); parameter errors stay ValueError."""


# ---- chain steps -------------------------------------------------------------------------------------

def remove_dc(x: np.ndarray) -> np.ndarray:
    """Subtract the mean along the last axis (real Shimmer exports carry several mV of offset)."""
    x = _finite(x, "remove_dc")
    return x - x.mean(axis=-1, keepdims=True)


def bandpass_sos(fs: float, low_hz: float, high_hz: float, order_per_pass: int) -> np.ndarray:
    """Second-order sections of a Butterworth band-pass of ``order_per_pass`` (one pass)."""
    _check_band(fs, low_hz, high_hz)
    return _bandpass_sos_design(fs, low_hz, high_hz, order_per_pass).copy()


def _check_band(fs: float, low_hz: float, high_hz: float) -> None:
    if not 0 < low_hz < high_hz < fs / 2:
        raise ValueError(f"band-pass {low_hz:g}-{high_hz:g} Hz must satisfy 0 < low < high < Nyquist "
                         f"({fs / 2:g} Hz at fs = {fs:g} Hz)")


@functools.lru_cache(maxsize=64)
def _bandpass_sos_design(fs: float, low_hz: float, high_hz: float, order_per_pass: int) -> np.ndarray:
    """The Butterworth design, computed once per parameter set (the chain runs once per channel).

    Shared between calls: only ``bandpass`` uses it directly (SciPy does not write to it); everyone
    else gets a copy from ``bandpass_sos``. (Not flagged read-only: SciPy's Cython filter refuses that.)
    """
    from scipy import signal

    return signal.butter(order_per_pass, [low_hz, high_hz], btype="bandpass", fs=fs, output="sos")


def bandpass(x: np.ndarray, fs: float, low_hz: float, high_hz: float, order_per_pass: int) -> np.ndarray:
    """Zero-phase Butterworth band-pass: order ``order_per_pass`` run forward and backward (sosfiltfilt).

    Forward-backward doubles the attenuation: -6 dB at the cut-offs, not -3 dB. Edges use SciPy's
    default odd extension (``sosfiltfilt``'s default ``padtype="odd"`` and ``padlen``).
    """
    x = _finite(x, "bandpass")
    _check_band(fs, low_hz, high_hz)
    return _sosfiltfilt(_bandpass_sos_design(fs, low_hz, high_hz, order_per_pass), x, "band-pass")


def notch_frequencies(fs: float, mains_hz: float, harmonics: bool) -> list[float]:
    """The mains frequency and, if asked, its harmonics strictly below Nyquist."""
    if mains_hz <= 0:
        raise ValueError(f"mains frequency must be > 0, got {mains_hz}")
    if not harmonics:
        return [mains_hz] if mains_hz < fs / 2 else []
    return [k * mains_hz for k in range(1, int(math.ceil(fs / 2 / mains_hz)) + 1) if k * mains_hz < fs / 2]


def notch(x: np.ndarray, fs: float, mains_hz: float, quality_factor: float, harmonics: bool) -> np.ndarray:
    """Zero-phase IIR notch (scipy.signal.iirnotch) at the mains frequency and its harmonics below Nyquist."""
    x = _finite(x, "notch")
    freqs = notch_frequencies(fs, mains_hz, harmonics)
    if not freqs:
        raise ValueError(f"no mains frequency below Nyquist ({fs / 2:g} Hz) for mains {mains_hz:g} Hz")
    from scipy import signal

    out = x
    for f in freqs:
        b, a = signal.iirnotch(f, quality_factor, fs=fs)
        out = _sosfiltfilt(signal.tf2sos(b, a), out, f"{f:g} Hz notch")
    return out


def rectify(x: np.ndarray) -> np.ndarray:
    """Full-wave rectification (|x|); before an RMS it changes nothing, it is kept for the tidy table."""
    return np.abs(np.asarray(x, dtype=float))


def moving_rms(x: np.ndarray, fs: float, window_s: float, edge: str) -> np.ndarray:
    """Centred moving RMS over W = rms_window_samples(window_s, fs) samples, along the last axis.

    Edge policy for the (W-1)/2 samples at each end whose window sticks out of the signal:
    ``shortened`` averages the squares inside the signal only, ``nan`` returns NaN there,
    ``reflect`` mirrors the signal about its end samples (d c b | a b c d, end sample not repeated).

    Each window's sum of squares comes from a blocked cumulative sum (see ``_window_sums``): only
    additions of non-negative numbers, never a running sum minus what leaves the window, so the result
    is as accurate as summing every window directly, whatever the signal's length or dynamic range,
    and exactly 0 where the window holds only zeros.
    """
    x = np.asarray(x, dtype=float)
    if edge not in RMS_EDGES:
        raise ValueError(f"RMS edge policy must be one of {list(RMS_EDGES)}, got {edge!r}")
    w = rms_window_samples(window_s, fs)
    n = x.shape[-1]
    if w > n:
        raise SignalError(f"RMS window of {w} samples ({window_s:g} s at {fs:g} Hz) is longer than the signal "
                         f"({n} samples)")
    half = w // 2
    # The squares, padded by `half` samples at each end: zeros (shortened, nan) or the mirror image.
    padded = np.empty(x.shape[:-1] + (n + 2 * half,))
    squares = padded[..., half:half + n]
    np.multiply(x, x, out=squares)
    if edge == "reflect":
        padded[..., :half] = squares[..., 1:half + 1][..., ::-1]
        padded[..., half + n:] = squares[..., n - 1 - half:n - 1][..., ::-1]
    else:
        padded[..., :half] = 0.0
        padded[..., half + n:] = 0.0
    mean_square = _window_sums(padded, w)  # n sums, one per sample, each of W squares
    if edge == "shortened":
        # Inside the signal there are W squares; at the ends, half + 1 ... 2 * half of them.
        mean_square[..., :half] /= np.arange(half + 1, 2 * half + 1, dtype=float)
        mean_square[..., half:n - half] /= w
        mean_square[..., n - half:] /= np.arange(2 * half, half, -1, dtype=float)
    else:
        mean_square /= w
        if edge == "nan":
            mean_square[..., :half] = np.nan
            mean_square[..., n - half:] = np.nan
    return np.sqrt(mean_square, out=mean_square)


def filtered(x: np.ndarray, fs: float, settings: EmgSettings) -> np.ndarray:
    """The chain up to the rectifier: DC removal (if on), band-pass, notch (if on), in mV."""
    out = remove_dc(x) if settings.remove_dc else _finite(x, "filtered")
    out = bandpass(out, fs, settings.bandpass_low_hz, settings.bandpass_high_hz, settings.bandpass_order_per_pass)
    if settings.notch_enabled:
        out = notch(out, fs, settings.notch_mains_hz, settings.notch_quality_factor, settings.notch_harmonics)
    return out


def envelope_from_filtered(filtered_mV: np.ndarray, fs: float, settings: EmgSettings) -> np.ndarray:
    """Rectify and take the centred moving RMS of an already filtered signal."""
    return moving_rms(rectify(filtered_mV), fs, settings.rms_window_s, settings.rms_edge)


def envelope(x: np.ndarray, fs: float, settings: EmgSettings) -> np.ndarray:
    """The whole chain: raw mV in, RMS envelope in mV out (same length)."""
    return envelope_from_filtered(filtered(x, fs, settings), fs, settings)


# ---- MVC normalisation -------------------------------------------------------------------------------

@dataclass(frozen=True)
class MvcReference:
    value_mV: float
    method: str
    start_s: float  # where the peak or the best plateau starts, from the trial start
    duration_s: float  # 0 for the peak


def best_plateau(envelope_mV: np.ndarray, fs: float, plateau_s: float) -> tuple[int, float]:
    """Start index and mean of the contiguous window of round(plateau_s * fs) samples with the highest mean.

    Windows touching NaN (edge policy 'nan') are skipped.
    """
    e = np.asarray(envelope_mV, dtype=float)
    if e.ndim != 1:
        raise ValueError("best_plateau takes one envelope (1-D)")
    w = int(round(plateau_s * fs))
    if w < 1:
        raise ValueError(f"MVC plateau of {plateau_s:g} s is shorter than one sample at {fs:g} Hz")
    if w > len(e):
        raise SignalError(f"MVC plateau of {plateau_s:g} s ({w} samples) is longer than the MVC trial "
                         f"({len(e) / fs:.3g} s); shorten mvc_plateau_s or record a longer MVC")
    means = np.lib.stride_tricks.sliding_window_view(e, w).mean(axis=1)
    if np.all(np.isnan(means)):
        raise SignalError("MVC envelope has no plateau window free of NaN")
    start = int(np.nanargmax(means))
    return start, float(means[start])


def mvc_reference_detail(envelope_mV: np.ndarray, fs: float, method: str, plateau_s: float) -> MvcReference:
    """The MVC reference of one muscle with where it was found."""
    e = np.asarray(envelope_mV, dtype=float)
    if method == "peak":
        if np.all(np.isnan(e)):
            raise SignalError("MVC envelope is all NaN")
        i = int(np.nanargmax(e))
        return MvcReference(float(e[i]), "peak", i / fs, 0.0)
    if method == "plateau":
        start, value = best_plateau(e, fs, plateau_s)
        return MvcReference(value, "plateau", start / fs, int(round(plateau_s * fs)) / fs)
    raise ValueError(f"MVC method must be one of {list(MVC_METHODS)}, got {method!r}")


def mvc_reference(envelope_mV: np.ndarray, fs: float, method: str, plateau_s: float) -> float:
    """Peak of the envelope ('peak') or mean of its best plateau of ``plateau_s`` seconds ('plateau'), mV."""
    return mvc_reference_detail(envelope_mV, fs, method, plateau_s).value_mV


def normalise(envelope_mV: np.ndarray, reference_mV: float) -> tuple[np.ndarray, np.ndarray]:
    """Envelope / MVC reference, values above 1 kept; returns (normalised, above_mvc flags).

    A zero or non-finite reference (a flat or disconnected MVC channel) gives NaN values, never a
    number: the QC table says why.
    """
    e = np.asarray(envelope_mV, dtype=float)
    if not np.isfinite(reference_mV) or reference_mV <= 0:
        values = np.full_like(e, np.nan)
        return values, np.zeros(e.shape, dtype=bool)
    values = e / reference_mV
    return values, values > 1.0


# ---- helpers -----------------------------------------------------------------------------------------

def _finite(x: np.ndarray, step: str) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        raise SignalError(f"{step}: empty signal")
    if not np.all(np.isfinite(x)):
        raise SignalError(f"{step}: signal holds {int(np.sum(~np.isfinite(x)))} NaN or infinite samples; "
                         "gaps must be filled (trial assembly does) before filtering")
    return x


def _window_sums(a: np.ndarray, w: int) -> np.ndarray:
    """Sums of every ``w`` consecutive values along the last axis (length m - w + 1), for values >= 0.

    A blocked cumulative sum: cut the values into blocks of ``w``; a window starting at offset r of
    block k is the sum of block k from r to its end (a cumulative sum run backwards) plus the first r
    values of block k + 1 (a cumulative sum run forwards). A plain cumulative sum over the whole
    signal would subtract two large running totals, losing up to 1e-2 relative in a quiet stretch
    after a loud one; here every result adds at most ``w`` non-negative terms (relative error
    <= w x 1.1e-16), and a window of zeros sums to exactly 0.
    """
    m = a.shape[-1]
    length = m - w + 1
    n_blocks = -(-(m + 1) // w)  # one spare slot: a window's forward part may reach index m
    blocks = np.zeros(a.shape[:-1] + (n_blocks * w,))
    blocks[..., :m] = a
    blocks = blocks.reshape(a.shape[:-1] + (n_blocks, w))
    to_end = np.cumsum(blocks[..., ::-1], axis=-1)[..., ::-1]  # to_end[k, r] = block k from r to its end
    before = np.zeros_like(blocks)  # before[k, r] = first r values of block k
    np.cumsum(blocks[..., :-1], axis=-1, out=before[..., 1:])
    to_end = to_end.reshape(a.shape[:-1] + (n_blocks * w,))
    before = before.reshape(a.shape[:-1] + (n_blocks * w,))
    return to_end[..., :length] + before[..., w:w + length]


def _sosfiltfilt(sos: np.ndarray, x: np.ndarray, what: str) -> np.ndarray:
    from scipy import signal

    try:
        return signal.sosfiltfilt(sos, x, axis=-1)
    except ValueError as error:
        raise SignalError(f"{what}: signal of {x.shape[-1]} samples is too short for the zero-phase filter "
                         f"({error})") from error

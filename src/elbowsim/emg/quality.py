"""Quality control of one EMG channel in one trial: flags with numbers, nothing excluded silently.

Checks: clipping (at the ADC rails or flat-topped below them), flat or disconnected channels, mains interference (power ratio),
an SNR estimate, dropped packets, and whether the task went above the MVC reference.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from elbowsim.emg.policy import QualityPolicy, clipped_samples, runs_of_equal
from elbowsim.io.device import EXG_VREF_MV

# Shimmer3 ExG (ADS1292R) full scale: +/- Vref / gain with Vref = 2420 mV, for 24- and 16-bit channels.


@dataclass(frozen=True)
class QcThresholds:
    """Where a number becomes a flag (defaults; see docs/emg.md)."""

    rail_fraction: float = 0.999  # a sample within 0.1 % of full scale counts as at the rail
    # or: a run of this many equal samples at the channel's own maximum or minimum (emg.quality.clip_run_samples)
    stuck_run: int = QualityPolicy.clip_run_samples
    clipping_fraction: float = 0.001  # flag clipping above 0.1 % of samples
    flat_rms_mV: float = 0.001  # flag flat when the filtered signal's RMS is below 1 microvolt
    flat_repeat_fraction: float = 0.5  # or when over half the consecutive samples repeat exactly
    mains_power_ratio: float = 0.2  # flag mains when this share of band power sits at mains +/- 1 Hz
    mains_half_band_hz: float = 1.0
    snr_db: float = 6.0  # flag low SNR below this
    stuck_s: float = 0.05  # a run of identical samples this long marks a stuck or disconnected input
    unusable_margin_s: float = 0.1  # unusable samples spoil this much around them (band-pass ringing)


DEFAULT_THRESHOLDS = QcThresholds()


def exg_rail_mV(gain: float | None) -> float | None:
    """Full-scale input of a Shimmer3 ExG channel in mV (2420 mV / gain), or None without a gain."""
    return None if gain is None else EXG_VREF_MV / float(gain)


def clipping_fraction(raw_mV: np.ndarray, rail_mV: float | None, thresholds: QcThresholds = DEFAULT_THRESHOLDS) -> float:
    """Share of clipped samples (``elbowsim.emg.policy.clipped_samples``): at the ADC full scale when the
    rail is known, or in runs of ``stuck_run`` equal values at the channel's own maximum or minimum."""
    return float(np.mean(clipped_samples(raw_mV, rail_mV, min_run=thresholds.stuck_run,
                                         rail_fraction=thresholds.rail_fraction)))


def unusable_samples(raw_mV: np.ndarray, fs: float, rail_mV: float | None,
                     thresholds: QcThresholds = DEFAULT_THRESHOLDS) -> np.ndarray:
    """Samples that carry no EMG: clipped (see ``clipping_fraction``), or in runs of identical values
    lasting ``stuck_s`` anywhere (a stuck or disconnected input).

    A cycle touching one of these (within ``unusable_margin_s``) is left out of the averages.
    """
    x = np.asarray(raw_mV, dtype=float)
    bad = clipped_samples(x, rail_mV, min_run=thresholds.stuck_run, rail_fraction=thresholds.rail_fraction)
    for start, stop in runs_of_equal(x, max(2, int(round(thresholds.stuck_s * fs)))):
        bad[start:stop] = True
    return bad


def spread_mask(mask: np.ndarray, fs: float, margin_s: float) -> np.ndarray:
    """``mask`` widened by ``margin_s`` on each side."""
    half = int(np.ceil(margin_s * fs))
    if half == 0 or not mask.any():
        return mask.copy()
    return np.convolve(mask.astype(float), np.ones(2 * half + 1), mode="same") > 0.5


def repeat_fraction(raw_mV: np.ndarray) -> float:
    """Share of consecutive samples that are exactly equal (a stuck or disconnected input)."""
    x = np.asarray(raw_mV, dtype=float)
    return float(np.mean(np.diff(x) == 0)) if len(x) > 1 else 1.0


def mains_power_ratio(raw_mV: np.ndarray, fs: float, mains_hz: float, band_hz: tuple[float, float],
                      half_band_hz: float = 1.0) -> float:
    """Share of the power in ``band_hz`` that lies within +/- ``half_band_hz`` of mains and its harmonics.

    From a Welch PSD (Hann, 2-s segments, 0.5 Hz bins at any rate) of the DC-removed raw signal,
    i.e. before any notch, so it measures the interference the notch would face.
    """
    x = np.asarray(raw_mV, dtype=float)
    x = x - x.mean()
    nperseg = min(len(x), int(round(2.0 * fs)))
    from scipy import signal  # imported when used: jobs that only import this module save about 1 s

    freqs, psd = signal.welch(x, fs=fs, nperseg=nperseg)
    in_band = (freqs >= band_hz[0]) & (freqs <= band_hz[1])
    total = float(np.sum(psd[in_band]))
    if total <= 0:
        return float("nan")
    mains = np.zeros_like(in_band)
    k = 1
    while k * mains_hz < fs / 2:
        mains |= np.abs(freqs - k * mains_hz) <= half_band_hz
        k += 1
    return float(np.sum(psd[in_band & mains]) / total)


def snr_db(envelope_mV: np.ndarray) -> float:
    """20 log10 of the envelope's 95th over its 5th percentile: activity against the quietest baseline.

    Meaningful for trials with rest (the task trial); for an MVC without rest it is a lower bound.
    """
    e = np.asarray(envelope_mV, dtype=float)
    e = e[np.isfinite(e)]
    if len(e) == 0:
        return float("nan")
    high, low = np.percentile(e, [95, 5])
    if low <= 0:
        return float("inf") if high > 0 else float("nan")
    return float(20.0 * np.log10(high / low))


@dataclass(frozen=True)
class ChannelQc:
    """QC numbers and flags of one muscle in one trial."""

    clipping_fraction: float
    clipping: bool
    filtered_rms_mV: float
    repeat_fraction: float
    flat_or_disconnected: bool
    mains_power_ratio: float
    mains: bool
    snr_db: float
    low_snr: bool
    unusable_fraction: float  # share of samples at the rails or stuck (see unusable_samples)
    filled_samples: int
    peak_normalised: float  # task envelope peak / MVC reference (NaN for MVC trials)
    mvc_below_task_peak: bool
    problems: str

    def as_row(self) -> dict[str, object]:
        return asdict(self)


def check_channel(raw_mV: np.ndarray, filtered_mV: np.ndarray, envelope_mV: np.ndarray, fs: float, *,
                  rail_mV: float | None, mains_hz: float, band_hz: tuple[float, float],
                  mvc_reference_mV: float | None = None, filled_samples: int = 0,
                  notes: tuple[str, ...] = (), thresholds: QcThresholds = DEFAULT_THRESHOLDS) -> ChannelQc:
    """All QC checks of one channel; ``mvc_reference_mV`` given for task trials only."""
    problems: list[str] = []
    clip = clipping_fraction(raw_mV, rail_mV, thresholds)
    clipping = clip > thresholds.clipping_fraction
    if clipping:
        problems.append(f"clipping: {100 * clip:.2g} % of samples at the rails")
    rms = float(np.sqrt(np.mean(np.square(filtered_mV))))
    repeats = repeat_fraction(raw_mV)
    flat = rms < thresholds.flat_rms_mV or repeats > thresholds.flat_repeat_fraction
    if flat:
        problems.append(f"flat or disconnected: filtered RMS {1000 * rms:.3g} uV, "
                        f"{100 * repeats:.3g} % repeated samples; check the electrodes and lead")
    ratio = mains_power_ratio(raw_mV, fs, mains_hz, band_hz, thresholds.mains_half_band_hz)
    mains = bool(np.isfinite(ratio) and ratio > thresholds.mains_power_ratio)
    if mains:
        problems.append(f"mains interference: {100 * ratio:.3g} % of band power at {mains_hz:g} Hz and harmonics; "
                        "consider emg.notch.enabled")
    unusable = float(np.mean(unusable_samples(raw_mV, fs, rail_mV, thresholds)))
    snr = snr_db(envelope_mV)
    low_snr = bool(not flat and np.isfinite(snr) and snr < thresholds.snr_db)
    if low_snr:
        problems.append(f"low SNR: {snr:.3g} dB")
    if filled_samples:
        problems.append(f"{filled_samples} dropped samples filled by interpolation")
    peak = float("nan")
    above = False
    if mvc_reference_mV is not None:
        if np.isfinite(mvc_reference_mV) and mvc_reference_mV > 0:
            peak = float(np.nanmax(envelope_mV) / mvc_reference_mV)
            above = peak > 1.0
            if above:
                problems.append(f"MVC below task peak: task envelope reaches {100 * peak:.3g} % MVC "
                                "(values kept, flagged in envelopes.above_mvc)")
        else:
            problems.append("MVC reference is zero or missing (flat MVC channel?): normalised values are NaN")
    problems += list(notes)
    return ChannelQc(clipping_fraction=clip, clipping=bool(clipping), filtered_rms_mV=rms, repeat_fraction=repeats,
                     flat_or_disconnected=bool(flat), mains_power_ratio=ratio, mains=mains, snr_db=snr,
                     low_snr=low_snr, unusable_fraction=unusable, filled_samples=int(filled_samples), peak_normalised=peak,
                     mvc_below_task_peak=bool(above), problems="; ".join(problems))

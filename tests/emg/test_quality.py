"""QC flags on synthetic signals with known faults (and no flags on a clean signal)."""

from __future__ import annotations

import numpy as np
import pytest

from elbowsim.emg import quality
from elbowsim.emg.chain import envelope, filtered
from elbowsim.emg.settings import EmgSettings

FS = 256.0
SETTINGS = EmgSettings(sampling_rate_hz=FS, channel_map={})
RAIL = quality.exg_rail_mV(12)  # 201.7 mV at gain 12


def clean_emg(seconds: float = 20.0, seed: int = 0) -> np.ndarray:
    """Band-limited noise bursts on a quiet baseline, with a DC offset: what a good channel looks like."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(seconds * FS)) / FS
    amplitude = 0.01 + 0.3 * (np.sin(np.pi * t / 2) ** 2) * (t > 3) * (t < 17)
    return 5.0 + amplitude * filtered(rng.standard_normal(len(t)), FS, SETTINGS)


def check(raw: np.ndarray, **kwargs: object) -> quality.ChannelQc:
    f = filtered(raw, FS, SETTINGS)
    return quality.check_channel(raw, f, envelope(raw, FS, SETTINGS), FS, rail_mV=kwargs.pop("rail_mV", RAIL),
                                 mains_hz=50.0, band_hz=(20.0, 120.0), **kwargs)


def test_exg_rail_is_vref_over_gain() -> None:
    assert quality.exg_rail_mV(12) == pytest.approx(2420 / 12)
    assert quality.exg_rail_mV(None) is None


def test_clean_signal_raises_no_flag() -> None:
    qc = check(clean_emg())
    assert not (qc.clipping or qc.flat_or_disconnected or qc.mains or qc.low_snr or qc.mvc_below_task_peak)
    assert qc.problems == ""
    assert qc.clipping_fraction == 0.0 and qc.filled_samples == 0


def test_clipping_at_the_rails_and_at_an_unknown_rail() -> None:
    raw = clean_emg() * 400.0  # bursts now exceed full scale
    clipped = np.clip(raw, -RAIL, RAIL)
    expected = np.mean(np.abs(raw) >= RAIL)
    assert expected > 0.01
    qc = check(clipped)
    assert qc.clipping and qc.clipping_fraction == pytest.approx(expected, abs=1e-9)
    assert "clipping" in qc.problems
    # Without a configured gain the flat tops at the channel's own extremes are still found.
    own = np.clip(clean_emg(), -np.inf, 5.2)
    qc = check(own, rail_mV=None)
    assert qc.clipping and qc.clipping_fraction == pytest.approx(np.mean(own == 5.2), abs=1e-9)


def test_flat_and_disconnected_channels() -> None:
    for raw in (np.full(int(20 * FS), 3.1), 3.1 + 1e-5 * np.random.default_rng(1).standard_normal(int(20 * FS))):
        qc = check(raw)
        assert qc.flat_or_disconnected and "flat or disconnected" in qc.problems
        assert not qc.clipping  # a constant channel is flat, not clipped
    stuck = np.repeat(clean_emg()[::4], 4)  # a stuck converter repeats samples
    qc = check(stuck)
    assert qc.flat_or_disconnected and qc.repeat_fraction == pytest.approx(0.75, abs=0.01)


def test_mains_power_ratio_against_a_closed_form() -> None:
    rng = np.random.default_rng(2)
    t = np.arange(int(120 * FS)) / FS
    noise = rng.standard_normal(len(t))  # white: flat PSD, 1 mV^2 over 0-128 Hz
    # Share of a flat spectrum inside +/- 1 Hz of 50 and 100 Hz within 20-120 Hz: (2 x 2 Hz) / 100 Hz,
    # counted on the 0.5-Hz Welch bins (5 bins of 201 per band).
    ratio = quality.mains_power_ratio(noise, FS, 50.0, (20.0, 120.0))
    assert ratio == pytest.approx(10 / 201, rel=0.1)
    hum = noise + 3.0 * np.sin(2 * np.pi * 50.0 * t)  # sine power 4.5 vs noise band power 100/128
    ratio = quality.mains_power_ratio(hum, FS, 50.0, (20.0, 120.0))
    band_noise = 100 / 128
    assert ratio == pytest.approx((4.5 + band_noise * 10 / 201) / (4.5 + band_noise), rel=0.05)
    qc = check(clean_emg() + 0.5 * np.sin(2 * np.pi * 50.0 * np.arange(int(20 * FS)) / FS))
    assert qc.mains and "mains interference" in qc.problems


def test_snr_is_the_envelope_percentile_ratio() -> None:
    e = np.r_[np.full(100, 0.01), np.full(100, 1.0)]
    assert quality.snr_db(e) == pytest.approx(40.0)
    low = check(np.random.default_rng(3).standard_normal(int(20 * FS)))  # stationary noise: no activity
    assert low.low_snr and low.snr_db < 6


def test_mvc_below_task_peak_and_missing_reference() -> None:
    raw = clean_emg()
    e = envelope(raw, FS, SETTINGS)
    qc = check(raw, mvc_reference_mV=0.5 * float(np.max(e)))
    assert qc.mvc_below_task_peak and qc.peak_normalised == pytest.approx(2.0)
    assert "MVC below task peak" in qc.problems
    qc = check(raw, mvc_reference_mV=2.0 * float(np.max(e)))
    assert not qc.mvc_below_task_peak and qc.peak_normalised == pytest.approx(0.5)
    qc = check(raw, mvc_reference_mV=0.0)
    assert "MVC reference is zero" in qc.problems


def test_notes_and_filled_samples_reach_the_problems_text() -> None:
    qc = check(clean_emg(), filled_samples=3, notes=("file.csv: truncated last line dropped",))
    assert qc.filled_samples == 3
    assert "3 dropped samples" in qc.problems and "truncated last line" in qc.problems


def test_unusable_samples_are_rail_hits_and_stuck_runs() -> None:
    x = np.random.default_rng(4).standard_normal(1000) * 0.1
    x[100:140] = 1.234  # stuck for 40 samples (0.16 s)
    x[500:505] = 7.0  # stuck for 5 samples only (20 ms): not a stuck input
    x[800] = RAIL  # one sample at the rail
    bad = quality.unusable_samples(x, FS, RAIL)
    assert bad[100:140].all() and not bad[99] and not bad[140]
    assert not bad[500:505].any()
    assert bad[800] and bad.sum() == 41
    wide = quality.spread_mask(bad, FS, 0.1)  # 26 samples each side
    assert wide[74:166].all() and not wide[73] and not wide[166]
    assert quality.unusable_samples(x, FS, None)[800] == False  # noqa: E712 - no rail without a gain

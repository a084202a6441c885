"""The pace: the period estimated from the data, the periodicity score, and segmentation accuracy on
synthetic trials with a jittered pace (whole-recording 0.9-1.1x and per-cycle jitter) against the known
cycle starts. The numbers asserted here are the ones docs/emg.md quotes."""

from __future__ import annotations

import numpy as np
import pytest

from elbowsim.emg import cycles, period
from elbowsim.emg.chain import envelope
from elbowsim.emg.cycles import SegmentationError
from elbowsim.emg.settings import EmgSettings
from tests.emg.paced import FS, paced_trial, sustained_trial

SETTINGS = EmgSettings(sampling_rate_hz=FS, channel_map={})
PACES = np.linspace(0.9, 1.1, 6)
JITTER_SD = 0.05  # per-cycle duration jitter, SD as a fraction of the cycle (clipped at 2.5 SD)


def _trials():
    """Twelve trials: each pace twice, with different jitter and noise."""
    return [(seed, pace, paced_trial(seed, pace, JITTER_SD)) for seed, pace in enumerate(np.tile(PACES, 2))]


@pytest.fixture(scope="module")
def errors() -> dict[str, np.ndarray]:
    """|boundary - true start| (s) of every cycle start and end, per method, over 12 jittered trials."""
    found: dict[str, list[np.ndarray]] = {"motion": [], "envelope": [], "envelope_configured": []}
    for _, _, trial in _trials():
        e = envelope(trial.emg_mV, FS, SETTINGS)
        b, _ = period.segment_motion(trial.accel, FS, "accelerometer", 10, SETTINGS)
        found["motion"].append(np.abs(b - trial.starts_s))
        b, _ = period.segment_envelope(e, FS, 10, SETTINGS)
        found["envelope"].append(np.abs(b - trial.starts_s))
        # The method as it was: a rigid grid of the configured period.
        found["envelope_configured"].append(np.abs(cycles.boundaries_from_envelope(e, FS, 10, 2.0) - trial.starts_s))
    return {k: np.concatenate(v) for k, v in found.items()}


def test_the_period_is_estimated_within_a_few_percent_of_the_true_mean_period() -> None:
    relative = []
    for _, _, trial in _trials():
        true = float(np.mean(np.diff(trial.starts_s)))
        for x in (cycles.angle_proxy(trial.accel, FS, "accelerometer", 2.0), envelope(trial.emg_mV, FS, SETTINGS)):
            estimate, score = period.periodicity(x, FS, 2.0, 0.3)
            relative.append(abs(estimate / true - 1))
            assert score > 0.7
    # With 5 % per-cycle jitter the autocorrelation peak sits near, not at, the mean of ten durations.
    assert np.median(relative) < 0.005 and max(relative) < 0.025


def test_motion_segmentation_follows_a_jittered_pace(errors: dict[str, np.ndarray]) -> None:
    assert np.median(errors["motion"]) < 0.03
    assert errors["motion"].max() < 0.2


def test_envelope_segmentation_follows_a_jittered_pace_better_than_the_configured_grid(errors) -> None:
    assert np.median(errors["envelope"]) < 0.12
    assert errors["envelope"].max() < 0.45
    # A grid of the configured 2.0 s drifts away at paces 0.9-1.1: up to a cycle's tenth times the count.
    assert np.median(errors["envelope_configured"]) > 2 * np.median(errors["envelope"])
    assert errors["envelope_configured"].max() > 1.0


def test_the_issue_pace_of_1_97_s_is_found() -> None:
    # Recordings paced at about 1.97 s, which the configured 2.0 s grid cut ever later.
    new, old = [], []
    for seed in range(7, 12):
        trial = paced_trial(seed, 0.985, 0.02)
        e = envelope(trial.emg_mV, FS, SETTINGS)
        b, found = period.segment_envelope(e, FS, 10, SETTINGS)
        assert found.source == "estimated" and abs(found.period_s - np.mean(np.diff(trial.starts_s))) < 0.01
        new.append(np.abs(b - trial.starts_s))
        old.append(np.abs(cycles.boundaries_from_envelope(e, FS, 10, 2.0) - trial.starts_s))
    assert np.median(new) < 0.05 and np.median(new) < 0.5 * np.median(old)


def test_a_sustained_contraction_has_no_repeating_pattern_and_is_refused() -> None:
    for seed in range(3):
        trial = sustained_trial(seed)
        e = envelope(trial.emg_mV, FS, SETTINGS)
        assert period.periodicity(e, FS, 2.0, 0.3)[1] < 0.2
        with pytest.raises(SegmentationError, match=r"flexor envelope: no repeating pattern \(periodicity score "
                                                     r"0\.\d\d, below emg.period.min_periodicity 0.3"):
            period.segment_envelope(e, FS, 10, SETTINGS)
    with pytest.raises(SegmentationError, match="accelerometer channel: no repeating pattern") as info:
        period.segment_motion(sustained_trial(0).accel, FS, "accelerometer", 10, SETTINGS)
    assert "cut short" not in str(info.value)


def test_noise_and_a_drift_score_low_and_a_sine_scores_high() -> None:
    rng = np.random.default_rng(3)
    t = np.arange(int(30 * FS)) / FS
    assert period.periodicity(rng.standard_normal(len(t)), FS, 2.0, 0.3)[1] < 0.2
    assert period.periodicity(t, FS, 2.0, 0.3)[1] == 0.0  # a ramp: the highest correlation is at the edge
    estimate, score = period.periodicity(np.sin(2 * np.pi * t / 2.1), FS, 2.0, 0.3)
    assert abs(estimate - 2.1) < 0.005 and score > 0.95


def test_estimate_false_cuts_with_the_configured_period_but_still_checks_the_pattern() -> None:
    trial = paced_trial(4, 1.05, 0.0)
    fixed = EmgSettings(sampling_rate_hz=FS, channel_map={}, estimate_period=False)
    _, found = period.segment_motion(trial.accel, FS, "accelerometer", 10, fixed)
    assert found.source == "configured" and found.period_s == 2.0
    assert abs(found.estimated_s - 2.1) < 0.01 and found.score > 0.7
    with pytest.raises(SegmentationError, match="no repeating pattern"):
        period.segment_motion(sustained_trial(1).accel, FS, "accelerometer", 10, fixed)


def test_too_short_a_trial_is_refused_naming_the_duration() -> None:
    with pytest.raises(SegmentationError, match="too short to find a pace near 2 s"):
        period.periodicity(np.sin(np.arange(int(4 * FS)) / FS), FS, 2.0, 0.3)

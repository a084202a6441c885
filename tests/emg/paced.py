"""Synthetic task trials with a jittered pace: a whole-recording pace factor and per-cycle jitter, with the
true cycle starts (full extensions) known. Independent of the demo simulator: the elbow angle and the
flexor's drive follow each cycle's own phase, the EMG is band-limited noise modulated by that drive."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

FS = 256.0
G = 9.81


@dataclass(frozen=True)
class PacedTrial:
    time_s: np.ndarray
    theta_rad: np.ndarray
    accel: np.ndarray  # forearm-axis accelerometer (m/s^2)
    emg_mV: np.ndarray  # the flexor's raw EMG
    starts_s: np.ndarray  # n + 1 true full-extension instants


def paced_trial(seed: int, pace: float, jitter_sd: float, *, n: int = 10, nominal_s: float = 2.0,
                rest_s: float = 3.0, fs: float = FS) -> PacedTrial:
    """n cycles of nominal_s * pace * (1 + jitter) seconds each (jitter ~ N(0, jitter_sd), clipped to
    +-2.5 SD), between rests; the phase runs linearly through each cycle."""
    rng = np.random.default_rng(seed)
    jitter = np.clip(rng.standard_normal(n) * jitter_sd, -2.5 * jitter_sd, 2.5 * jitter_sd)
    durations = nominal_s * pace * (1 + jitter)
    starts = rest_s + np.concatenate([[0.0], np.cumsum(durations)])
    t = np.arange(int(round((starts[-1] + rest_s) * fs))) / fs
    k = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, n - 1)
    phase = np.clip((t - starts[k]) / durations[k], 0.0, 1.0)
    moving = (t >= starts[0]) & (t <= starts[-1])
    theta = np.where(moving, np.deg2rad(65 - 65 * np.cos(2 * np.pi * phase)), 0.0)
    omega = np.gradient(theta, t)
    accel = G * np.cos(theta) - 0.2 * omega**2 + 0.05 * rng.standard_normal(len(t))
    # The flexor leads the motion by about 60 ms and works hardest while lifting (first half of a cycle).
    lead = np.clip((t + 0.06 - starts[k]) / durations[k], 0.0, 1.0)
    ramp = np.clip((t - starts[0] + 0.3) / 0.3, 0, 1) * np.clip((starts[-1] + 0.3 - t) / 0.3, 0, 1)
    drive = 0.03 + ramp * (0.15 + 0.6 * np.sin(np.pi * lead) ** 2 * (lead < 0.6) + 0.2 * np.sin(theta))
    sos = signal.butter(4, (30, 110), btype="bandpass", fs=fs, output="sos")
    carrier = signal.sosfilt(sos, rng.standard_normal(len(t)))
    carrier /= np.std(carrier)
    emg = 3.0 + drive * carrier + 0.005 * rng.standard_normal(len(t))
    return PacedTrial(t, theta, accel, emg, starts)


def sustained_trial(seed: int, duration_s: float = 104.0, fs: float = FS) -> PacedTrial:
    """A sustained, non-cyclic contraction: the arm held still, the drive wandering slowly."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(round(duration_s * fs))) / fs
    slow = signal.sosfiltfilt(signal.butter(2, 0.2, fs=fs, output="sos"), rng.standard_normal(len(t)))
    drive = 0.4 + 0.1 * slow / np.std(slow) + 0.1 * t / duration_s
    sos = signal.butter(4, (30, 110), btype="bandpass", fs=fs, output="sos")
    carrier = signal.sosfilt(sos, rng.standard_normal(len(t)))
    theta = np.deg2rad(90) + 0.02 * slow / np.std(slow)
    accel = G * np.cos(theta) + 0.05 * rng.standard_normal(len(t))
    return PacedTrial(t, theta, accel, 3.0 + drive * carrier / np.std(carrier), np.array([]))

"""The recorded-like signal model of the test cohort (tests/realdata/cohort.py): EMG bursts, motion, ADC.

Its own model, not the project simulator's (docstring of ``tests.realdata.cohort``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from elbowsim.io.device import EXG_FULL_SCALE, EXG_VREF_MV

FS = 256.0
GAIN = 6
MUSCLES = ("biceps", "brachioradialis", "triceps")
ACCEL_STEMS = ("Accel_LN_X", "Accel_LN_Y", "Accel_LN_Z")
ACCEL_COUNTS_PER_M_S2, ACCEL_OFFSET, ACCEL_MAX = 83.0, 2047.0, 4095.0
GRAVITY = 9.81
MODEL_PERIOD_S, MODEL_FRAMES = 2.0, 201  # the model's cycle (config model.motion, model.n_frames)

# Burst envelopes per muscle, in a cycle's phase (0 = extension, ~0.48 = full flexion):
# (level as fraction of MVC, onset, onset ramp, offset, offset ramp).
BURSTS = {
    "biceps": ((0.30, -0.04, 0.08, 0.40, 0.12), (0.11, 0.50, 0.06, 0.78, 0.14)),
    "brachioradialis": ((0.20, 0.03, 0.12, 0.44, 0.10), (0.07, 0.52, 0.08, 0.76, 0.12)),
    "triceps": ((0.09, 0.34, 0.05, 0.47, 0.05), (0.07, 0.86, 0.05, 0.98, 0.05)),
}
CO_CONTRACTION = {"biceps": 0.02, "brachioradialis": 0.015, "triceps": 0.03}
REST_LEVEL = 0.008
# MVC trials: activation of each muscle while pushing for the trial's target muscle.
MVC_SYNERGY = {"biceps": {"brachioradialis": 0.6, "triceps": 0.12},
               "brachioradialis": {"biceps": 0.7, "triceps": 0.1},
               "triceps": {"biceps": 0.15, "brachioradialis": 0.08}}


def _smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def _window(t: np.ndarray, start: float, end: float, ramp: float) -> np.ndarray:
    return _smoothstep((t - start + ramp) / ramp) * (1.0 - _smoothstep((t - end) / ramp))


def slow_noise(rng: np.random.Generator, n: int, cutoff_hz: float) -> np.ndarray:
    """Unit-SD Gaussian noise low-passed at ``cutoff_hz`` (amplitude modulation, drift, tremor)."""
    sos = signal.butter(2, cutoff_hz, fs=FS, output="sos")
    x = signal.sosfiltfilt(sos, rng.standard_normal(n + 512))[256:-256]
    return x / np.std(x)


@dataclass(frozen=True)
class Pattern:
    """One participant's bursts: per muscle, the base bursts scaled and shifted."""

    bursts: dict[str, tuple[tuple[float, float, float, float, float], ...]]

    @classmethod
    def draw(cls, rng: np.random.Generator, load_gain: float) -> Pattern:
        out = {}
        for muscle, bursts in BURSTS.items():
            gain = rng.uniform(0.8, 1.25) * (load_gain if muscle != "triceps" else 1.0)
            shift = rng.normal(0.0, 0.012)
            out[muscle] = tuple((level * gain, on + shift, ramp_on, off + shift + rng.normal(0.0, 0.01), ramp_off)
                                for level, on, ramp_on, off, ramp_off in bursts)
        return cls(out)


def task_activation(t: np.ndarray, boundaries: np.ndarray, pattern: Pattern, cycle_gain: np.ndarray,
                    cycle_shift: np.ndarray) -> dict[str, np.ndarray]:
    """Per muscle, activation (fraction of MVC) at times ``t`` (s, trial reference) for the given cycles."""
    moving = _window(t, boundaries[0], boundaries[-1], 0.3)
    out = {}
    for muscle in MUSCLES:
        a = REST_LEVEL + CO_CONTRACTION[muscle] * moving
        for k in range(len(boundaries) - 1):
            period = boundaries[k + 1] - boundaries[k]
            phase = (t - boundaries[k]) / period - cycle_shift[k]
            for level, on, ramp_on, off, ramp_off in pattern.bursts[muscle]:
                a = a + level * cycle_gain[k] * _smoothstep((phase - on) / ramp_on) * (
                    1.0 - _smoothstep((phase - off) / ramp_off))
        out[muscle] = a
    return out


def elbow_angle_deg(t: np.ndarray, boundaries: np.ndarray, flexion_fraction: np.ndarray,
                    amplitude_deg: np.ndarray) -> np.ndarray:
    """0 at extension; each cycle flexes to its amplitude in ``flexion_fraction`` of it, then extends."""
    angle = np.zeros_like(t)
    for k in range(len(boundaries) - 1):
        inside = (t >= boundaries[k]) & (t < boundaries[k + 1])
        phase = (t[inside] - boundaries[k]) / (boundaries[k + 1] - boundaries[k])
        f = flexion_fraction[k]
        warped = np.where(phase < f, 0.5 * phase / f, 0.5 + 0.5 * (phase - f) / (1.0 - f))
        angle[inside] = amplitude_deg[k] * 0.5 * (1.0 - np.cos(2.0 * np.pi * warped))
    return angle


def accelerometer(rng: np.random.Generator, angle_deg: np.ndarray, tilt_deg: float,
                  tremor: bool) -> dict[str, np.ndarray]:
    """Forearm accelerometer (m/s^2) at 22 cm from the elbow: X along the forearm, Y in flexion, Z lateral."""
    theta = np.deg2rad(angle_deg)
    omega = np.gradient(theta, 1.0 / FS)
    alpha = np.gradient(omega, 1.0 / FS)
    along = -0.22 * omega**2 - GRAVITY * np.cos(theta)
    tangential = 0.22 * alpha + GRAVITY * np.sin(theta)
    if tremor:
        tangential = tangential + 0.06 * slow_noise(rng, len(theta), 10.0)
    tilt = np.deg2rad(tilt_deg)
    axes = (np.cos(tilt) * along + np.sin(tilt) * tangential, -np.sin(tilt) * along + np.cos(tilt) * tangential,
            0.3 * np.sin(tilt) * along)
    return {stem: x + rng.normal(0.0, 0.025, len(x)) for stem, x in zip(ACCEL_STEMS, axes, strict=True)}


def accel_counts(values: np.ndarray) -> np.ndarray:
    return np.clip(np.round(values * ACCEL_COUNTS_PER_M_S2 + ACCEL_OFFSET), 0.0, ACCEL_MAX)


def exg_lsb_mV(gain: int = GAIN) -> float:
    return EXG_VREF_MV / gain / EXG_FULL_SCALE[24]


def exg_counts(values_mV: np.ndarray, gain: int = GAIN) -> np.ndarray:
    full = EXG_FULL_SCALE[24]
    return np.clip(np.round(values_mV / exg_lsb_mV(gain)), -full - 1, full)


def carrier(rng: np.random.Generator, n: int, band_hz: tuple[float, float]) -> np.ndarray:
    """Band-limited Gaussian noise of unit RMS (the EMG's interference pattern)."""
    sos = signal.butter(2, band_hz, btype="bandpass", fs=FS, output="sos")
    impulse = np.zeros(8192)
    impulse[0] = 1.0
    energy = float(np.sum(signal.sosfilt(sos, impulse) ** 2))
    return signal.sosfilt(sos, rng.standard_normal(n + 512))[512:] / np.sqrt(energy)


def artefact(t: np.ndarray, centre_s: float, amplitude_mV: float) -> np.ndarray:
    """Cable and skin movement: a smooth bump of 40 ms SD followed by a small undershoot."""
    return amplitude_mV * (np.exp(-0.5 * ((t - centre_s) / 0.04) ** 2)
                           - 0.4 * np.exp(-0.5 * ((t - centre_s - 0.12) / 0.08) ** 2))


def mvc_activation(rng: np.random.Generator, t: np.ndarray, target: str) -> dict[str, np.ndarray]:
    """Rest 1 s, a 1.5-s ramp, a 3-s hold that fades by 8 %, release: the target at 1, the others co-active."""
    effort = _smoothstep((t - 1.0) / 1.5) * (1.0 - _smoothstep((t - 5.5) / 0.5))
    effort = effort * (1.0 - 0.08 * np.clip((t - 2.5) / 3.0, 0.0, 1.0))
    shake = 1.0 + 0.04 * slow_noise(rng, len(t), 3.0)
    return {m: REST_LEVEL + (1.0 if m == target else MVC_SYNERGY[target][m]) * effort * shake for m in MUSCLES}


def circular_centroid_s(time_s: np.ndarray, values: np.ndarray, period_s: float = MODEL_PERIOD_S) -> float:
    """The angle of sum(values * exp(2 pi i t / T)) as a time in [0, T): a constant offset does not move it."""
    z = np.sum(np.asarray(values) * np.exp(2j * np.pi * np.asarray(time_s) / period_s))
    return float(np.angle(z) / (2 * np.pi) * period_s) % period_s


def circular_distance_s(a: float, b: float, period_s: float = MODEL_PERIOD_S) -> float:
    d = (a - b) % period_s
    return float(min(d, period_s - d))

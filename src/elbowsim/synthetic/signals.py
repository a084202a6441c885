"""Simulated signals of one unit in one trial: EMG (spectrum, artefacts, front end, ADC), accelerometer, timestamps."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from elbowsim.io.device import EXG_FULL_SCALE, EXG_VREF_MV
from elbowsim.synthetic.activation import (
    ParticipantTruth,
    TaskJitter,
    elbow_angle_deg,
    mvc_activation,
    task_activation,
)
from elbowsim.synthetic.design import (
    ACCEL_CHANNELS,
    ACCEL_COUNTS_PER_M_S2,
    ACCEL_MAX_COUNT,
    ACCEL_OFFSET_COUNTS,
    GRAVITY_M_S2,
    SYNC_RESIDUAL_SD_MS,
    TRIALS,
    DemoDesign,
)


def quantise_exg_mV(values_mV: np.ndarray, gain: int) -> np.ndarray:
    """Round to the 24-bit ADC's counts and convert back as Shimmer does: counts x (2420/gain)/(2^23-1)."""
    lsb_mV = (EXG_VREF_MV / gain) / EXG_FULL_SCALE[24]
    counts = np.clip(np.round(np.asarray(values_mV, dtype=float) / lsb_mV), -EXG_FULL_SCALE[24] - 1, EXG_FULL_SCALE[24])
    return counts * lsb_mV


def quantise_accel(values_m_s2: np.ndarray) -> np.ndarray:
    """Round to the 12-bit low-noise accelerometer's counts, calibrated back to m/(s^2)."""
    counts = np.clip(np.round(np.asarray(values_m_s2) * ACCEL_COUNTS_PER_M_S2) + ACCEL_OFFSET_COUNTS,
                     0, ACCEL_MAX_COUNT)
    return (counts - ACCEL_OFFSET_COUNTS) / ACCEL_COUNTS_PER_M_S2


def emg_source_sos(low_hz: float, high_hz: float, fs: float) -> np.ndarray:
    """Shwedyk et al. (1977) EMG spectrum, |H|^2 ~ f^2 / ((f^2+fl^2)(f^2+fh^2)^2), as digital sections."""
    z, p, k = signal.bilinear_zpk([0.0], [-2 * np.pi * low_hz, -2 * np.pi * high_hz, -2 * np.pi * high_hz],
                                  (2 * np.pi * high_hz) ** 2, fs)
    return signal.zpk2sos(z, p, k)


def front_end_sos(design: DemoDesign) -> np.ndarray:
    """The weak analogue-like anti-alias low-pass before sampling (deliberately not ideal)."""
    fs = design.sampling_rate_hz * design.oversampling
    return signal.butter(design.front_end_order, design.front_end_lowpass_hz, fs=fs, output="sos")


def _impulse_energy(sos: np.ndarray, n: int = 8192) -> float:
    impulse = np.zeros(n)
    impulse[0] = 1.0
    return float(np.sum(signal.sosfilt(sos, impulse) ** 2))


def spectrum_summary(low_hz: float, high_hz: float, design: DemoDesign) -> dict[str, float]:
    """Peak frequency of the source spectrum, and the fractions of sampled EMG power that are aliased
    (from above Nyquist) and that fall inside the 20-120 Hz band after sampling."""
    fs_int = design.sampling_rate_hz * design.oversampling
    nyq = design.sampling_rate_hz / 2
    f, h = signal.sosfreqz(emg_source_sos(low_hz, high_hz, fs_int), 2**15, fs=fs_int)
    _, g = signal.sosfreqz(front_end_sos(design), 2**15, fs=fs_int)
    power = np.abs(h * g) ** 2
    folded = np.abs(((f + nyq) % design.sampling_rate_hz) - nyq)  # frequency each component lands on
    band = (folded >= 20.0) & (folded <= 120.0)
    return {"peak_hz": float(f[np.argmax(np.abs(h))]), "aliased_fraction": float(power[f > nyq].sum() / power.sum()),
            "in_20_120_fraction": float(power[band].sum() / power.sum())}


@dataclass(frozen=True)
class UnitRecording:
    """One unit's export of one trial, as arrays, before writing."""

    device: str
    first_sample_s: float  # true time of the first sample from the trial's reference instant
    clock_offset_ms: float
    timestamps_ms: np.ndarray
    columns: list[tuple[str, str, np.ndarray]]  # (channel stem, unit, values)
    exg_analogue_mV: dict[str, np.ndarray]  # channel -> sampled input before noise floor and quantisation


def simulate_unit(rng: np.random.Generator, design: DemoDesign, truth: ParticipantTruth, trial_index: int,
                  unit: str, jitter: TaskJitter | None, reference_unix_s: float) -> UnitRecording:
    """Simulate one unit's recording of one trial (``jitter`` is None for MVC trials)."""
    name, kind, target = TRIALS[trial_index]
    fs, over = design.sampling_rate_hz, design.oversampling
    fs_int = fs * over
    first = rng.uniform(0.0, design.max_start_delay_s)
    last = design.trial_duration_s(kind) + rng.uniform(0.1, 0.6)
    n = int((last - first) * fs)
    warm = int(0.25 * fs_int)
    t_int = first + (np.arange(-warm, n * over)) / fs_int
    t_out = first + np.arange(n) / fs

    if kind == "task":
        onset = design.task_motion_onset_s
        activation = task_activation(t_int - onset, truth, jitter, design)
        angle = elbow_angle_deg(t_out - onset, design)
        reversals = onset + np.arange(2 * design.n_cycles + 1) * design.cycle_period_s / 2
    else:
        activation = mvc_activation(t_int - design.mvc_ramp_start_s, truth, target, design)
        angle = np.full(n, design.mvc_angle_deg)
        reversals = np.array([])

    frontend = front_end_sos(design)
    zi = signal.sosfilt_zi(frontend)
    columns: list[tuple[str, str, np.ndarray]] = []
    analogue: dict[str, np.ndarray] = {}
    if unit == design.motion_unit:
        columns += accelerometer_columns(rng, design, truth, t_out, angle, kind)
    for channel in design.unit_channels(unit):
        key = (unit, channel)
        muscle = design.channel_muscle(unit, channel)
        x = truth.dc_offset_mV[key] + rng.normal(0.0, 0.5)  # electrodes settle between trials
        x = x + baseline_wander(rng, t_int) + mains(rng, t_int, truth.mains_mV[key])
        x = x + motion_artefacts(rng, t_int, reversals, 0.25 if unit == design.motion_unit else 0.08)
        if muscle is not None:
            low, high = truth.spectrum_hz[muscle]
            source = emg_source_sos(low, high, fs_int)
            scale = 1.0 / math.sqrt(_impulse_energy(np.vstack([source, frontend])))
            noise = signal.sosfilt(source, rng.standard_normal(t_int.size)) * scale
            x = x + truth.mvc_rms_mV[muscle] * activation[muscle] * noise
            x = x + electrode_pops(rng, t_int, 1.0 / 60.0)
        x = signal.sosfilt(frontend, x, zi=zi * x[0])[0]
        sampled = x[warm::over][:n]
        analogue[channel] = sampled
        values = sampled + rng.normal(0.0, truth.noise_floor_mV[key], n)
        columns.append((channel, "mV", quantise_exg_mV(values, design.gain)))

    # each trial is its own synchronised session: a shared clock error plus a residual per unit
    offset = truth.clock_offset_ms + rng.normal(0.0, SYNC_RESIDUAL_SD_MS)
    stamps = (reference_unix_s + first) * 1000.0 + offset + np.arange(n) * (1000.0 / fs)
    device = design.device_name(unit, truth.index)
    return UnitRecording(device, first, offset, stamps, columns, analogue)


def accelerometer_columns(rng: np.random.Generator, design: DemoDesign, truth: ParticipantTruth,
                          t_s: np.ndarray, angle_deg: np.ndarray, kind: str) -> list[tuple[str, str, np.ndarray]]:
    """Forearm accelerometer: specific force of a point on the rotating forearm, sensor axes tilted.

    Axis 1 (the configured motion channel) points along the forearm towards the hand, axis 2 in the
    direction of flexion, axis 3 lateral. Angle 0 = forearm hanging: axis 1 reads -g."""
    fs = design.sampling_rate_hz
    theta = np.deg2rad(angle_deg)
    velocity = np.gradient(theta, 1 / fs)
    acceleration = np.gradient(velocity, 1 / fs)
    r = 0.6 * 0.146 * truth.height_m  # sensor 60 % down the forearm (Winter: forearm 0.146 H)
    along = -r * velocity**2 - GRAVITY_M_S2 * np.cos(theta)
    tangential = r * acceleration + GRAVITY_M_S2 * np.sin(theta)
    if kind == "mvc":  # physiological tremor while pushing against the strap
        tangential = tangential + 0.05 * np.sin(2 * np.pi * rng.uniform(8, 12) * t_s)
    tilt = np.deg2rad(truth.accel_tilt_deg)
    axis1 = np.cos(tilt) * along + np.sin(tilt) * tangential
    axis2 = -np.sin(tilt) * along + np.cos(tilt) * tangential
    axis3 = np.zeros_like(axis1)
    first = ACCEL_CHANNELS.index(design.motion_channel)
    order = ACCEL_CHANNELS[first:] + ACCEL_CHANNELS[:first]
    by_name = {order[0]: axis1, order[1]: axis2, order[2]: axis3}
    return [(ch, "m/(s^2)", quantise_accel(by_name[ch] + rng.normal(0.0, 0.02, t_s.size)))
            for ch in ACCEL_CHANNELS]


def baseline_wander(rng: np.random.Generator, t_s: np.ndarray) -> np.ndarray:
    """Slow drift: three sinusoids of 0.05-0.6 Hz and a linear trend (mV)."""
    out = rng.uniform(-0.03, 0.03) * t_s
    for _ in range(3):
        out = out + rng.uniform(0.02, 0.15) * np.sin(2 * np.pi * rng.uniform(0.05, 0.6) * t_s
                                                     + rng.uniform(0, 2 * np.pi))
    return out


def mains(rng: np.random.Generator, t_s: np.ndarray, amplitude_mV: float) -> np.ndarray:
    """50 Hz interference and its 3rd harmonic (150 Hz, which aliases to 106 Hz at 256 Hz)."""
    f = 50.0 + rng.normal(0.0, 0.02)
    return amplitude_mV * (np.sin(2 * np.pi * f * t_s + rng.uniform(0, 2 * np.pi))
                           + 0.3 * np.sin(2 * np.pi * 3 * f * t_s + rng.uniform(0, 2 * np.pi)))


def motion_artefacts(rng: np.random.Generator, t_s: np.ndarray, reversals_s: np.ndarray,
                     max_mV: float) -> np.ndarray:
    """Cable and skin movement at each reversal: smooth bumps of 30-60 ms SD (mostly below 20 Hz)."""
    out = np.zeros_like(t_s)
    for centre in reversals_s:
        width = rng.uniform(0.03, 0.06)
        amp = float(rng.choice([-1.0, 1.0])) * rng.uniform(0.2, 1.0) * max_mV
        near = np.abs(t_s - centre) < 6 * width
        out[near] += amp * np.exp(-0.5 * ((t_s[near] - centre - rng.normal(0, 0.02)) / width) ** 2)
    return out


def electrode_pops(rng: np.random.Generator, t_s: np.ndarray, rate_per_s: float) -> np.ndarray:
    """Electrode pops: sudden shifts decaying over 30-150 ms, at Poisson times (mV)."""
    out = np.zeros_like(t_s)
    count = rng.poisson(rate_per_s * (t_s[-1] - t_s[0]))
    for start in np.sort(rng.uniform(t_s[0], t_s[-1], count)):
        amp = float(rng.choice([-1.0, 1.0])) * rng.uniform(0.1, 0.4)
        after = t_s >= start
        out[after] += amp * np.exp(-(t_s[after] - start) / rng.uniform(0.03, 0.15))
    return out

"""Simulator of the bundled SYNTHETIC demo cohort: Shimmer3 Consensys exports with known ground truth.

Everything here is simulated; no recording of a person is involved. The simulator writes a cohort in
the layout a real study of this design produces (one folder per participant; three MVC trials and one
task trial; one Consensys CSV per unit per trial, gzip-compressed) plus the ground truth beside it.

Signal model (details and limits in the README's section "The demo cohort"):
- ground-truth activation (fraction of MVC): the gravity + inertia demand of the cosine motion, scaled
  up while shortening and down while lengthening, shared between flexors with an angle-dependent
  weight, plus co-contraction, braking bursts of the antagonist at the reversals, cycle-to-cycle gain
  and timing jitter, an electromechanical lead and per-participant gains. It is deliberately its own
  model, independent of ``elbowsim.model.frames``, so that comparing the two is not circular;
- EMG: Gaussian noise shaped by Shwedyk's spectrum (peak 60-100 Hz) at 8 x 256 Hz, amplitude-modulated
  by the activation, plus DC offset, baseline wander, 50 Hz mains (and its 150 Hz harmonic), motion
  artefacts at the reversals and electrode pops; a weak 2nd-order front-end low-pass, then every 8th
  sample is kept, so power between 128 and 256 Hz aliases into the band as in a real 256 Hz recording;
  then an amplifier noise floor and 24-bit quantisation at the configured gain.

Every random draw comes from ``numpy.random.default_rng([seed, cohort, participant, stream])``, so a
participant regenerates identically on its own (tests regenerate a subset).
"""

from __future__ import annotations

import argparse
import datetime as dt
import gzip
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from decimal import Decimal
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from scipy import signal

from elbowsim.io.device import EXG_FULL_SCALE, EXG_GAINS, EXG_VREF_MV, SHIMMER_CLOCK_HZ

MUSCLES = ("biceps", "brachioradialis", "triceps")
EXG_CHANNELS = ("EMG_CH1_24BIT", "EMG_CH2_24BIT")
ACCEL_CHANNELS = ("Accel_LN_X", "Accel_LN_Y", "Accel_LN_Z")
ACCEL_COUNTS_PER_M_S2 = 83.0  # Shimmer3 low-noise accelerometer default calibration (+-2 g, 12 bit)
ACCEL_OFFSET_COUNTS = 2047
ACCEL_MAX_COUNT = 4095
GRAVITY_M_S2 = 9.81
DEFAULT_SEED = 20260302
COHORT_TAGS = {"demo": 0, "hostile": 1}
SYNC_RESIDUAL_SD_MS = 3.0  # residual error of Consensys' unit synchronisation, per unit and trial
SESSION_UTC_OFFSET_H = 1  # folder names use local time (CET) as Consensys does; stamps are Unix UTC

# Trials in recording order: (name, kind, muscle)
TRIALS = (
    ("MVC-biceps", "mvc", "biceps"),
    ("MVC-brachioradialis", "mvc", "brachioradialis"),
    ("MVC-triceps", "mvc", "triceps"),
    ("FlexExt", "task", ""),
)



@dataclass(frozen=True)
class PlantedProblem:
    """One planted problem of the hostile cohort (written to its planted_problems.csv)."""

    participant: str
    trial: str
    unit: str  # "" when the problem concerns the whole trial
    channel: str  # "" when it concerns the whole file
    problem: str  # truncated | disconnected | clipped_mvc | missing_trial
    description: str


HOSTILE_PROBLEMS = (
    PlantedProblem("H02", "FlexExt", "B", "", "truncated",
                   "the export stops in the middle of a data row at 60 % of the recording (no final line end)"),
    PlantedProblem("H03", "FlexExt", "A", "EMG_CH2_24BIT", "disconnected",
                   "brachioradialis electrode comes off 8.0 s into the file: the channel sits at +ADC full "
                   "scale (+201.67 mV at gain 12) from there on"),
    PlantedProblem("H04", "MVC-biceps", "A", "EMG_CH1_24BIT", "clipped_mvc",
                   "a near-rail electrode offset: the positive half of the biceps MVC is clipped at ADC full scale"),
    PlantedProblem("H05", "MVC-triceps", "", "", "missing_trial",
                   "no triceps MVC was recorded: the trial is absent from trials.csv and from the folder"),
)
HOSTILE_PARTICIPANTS = ("H01", "H02", "H03", "H04", "H05")


class DemoConfigError(ValueError):
    """A cohort configuration the simulator cannot honour; the message names the key and the fix."""


@dataclass(frozen=True)
class DemoDesign:
    """What the simulated study looks like. Defaults follow the paper and ``config/config.yaml``."""

    sampling_rate_hz: float = 256.0
    gain: int = 12
    channel_map: tuple[tuple[str, str, str], ...] = (
        ("biceps", "A", "EMG_CH1_24BIT"),
        ("brachioradialis", "A", "EMG_CH2_24BIT"),
        ("triceps", "B", "EMG_CH1_24BIT"),
    )
    motion_unit: str = "A"
    motion_channel: str = "Accel_LN_X"
    devices: tuple[tuple[str, str], ...] = (("A", "Shimmer_8F3A"), ("B", "Shimmer_C27D"))
    # (first participant index, unit, device): unit B was replaced during the study
    device_swaps: tuple[tuple[int, str, str], ...] = ((8, "B", "Shimmer_5E10"),)
    oversampling: int = 8
    n_participants: int = 15
    n_cycles: int = 10
    cycle_period_s: float = 2.0
    theta_mean_deg: float = 65.0
    theta_amplitude_deg: float = -65.0
    n_frames: int = 201
    task_rest_before_s: float = 3.0
    task_rest_after_s: float = 3.0
    mvc_rest_s: float = 1.0
    mvc_ramp_s: float = 1.0
    mvc_hold_s: float = 2.0
    mvc_release_s: float = 0.3
    mvc_rest_after_s: float = 0.7
    mvc_angle_deg: float = 90.0
    max_start_delay_s: float = 0.4  # units start up to this late after the trial's reference instant
    front_end_lowpass_hz: float = 150.0
    front_end_order: int = 2
    first_session: str = "2026-03-02T09:00:00"  # UTC

    @property
    def units(self) -> tuple[str, ...]:
        return tuple(sorted({unit for _, unit, _ in self.channel_map} | {self.motion_unit}))

    def channel_muscle(self, unit: str, channel: str) -> str | None:
        """The muscle recorded on a unit's channel, or None for an unused input."""
        for muscle, u, c in self.channel_map:
            if u == unit and c == channel:
                return muscle
        return None

    def unit_channels(self, unit: str) -> tuple[str, ...]:
        """EMG channels a unit exports: both channels of its ExG chip once any is used."""
        return EXG_CHANNELS if any(u == unit for _, u, _ in self.channel_map) else ()

    def device_name(self, unit: str, participant_index: int) -> str:
        name = dict(self.devices)[unit]
        for first, swap_unit, swap_name in self.device_swaps:
            if swap_unit == unit and participant_index >= first:
                name = swap_name
        return name

    @property
    def task_motion_onset_s(self) -> float:
        return self.max_start_delay_s + self.task_rest_before_s

    @property
    def mvc_ramp_start_s(self) -> float:
        return self.max_start_delay_s + self.mvc_rest_s

    def trial_duration_s(self, kind: str) -> float:
        if kind == "task":
            return self.task_motion_onset_s + self.n_cycles * self.cycle_period_s + self.task_rest_after_s
        return (self.mvc_ramp_start_s + self.mvc_ramp_s + self.mvc_hold_s + self.mvc_release_s
                + self.mvc_rest_after_s)

    @classmethod
    def from_config(cls, cohort: Mapping[str, Any], key: str = "cohorts.demo") -> DemoDesign:
        """The design for a cohort block of ``config/config.yaml`` (rate, gain, channel and motion map)."""
        rate = cohort.get("sampling_rate_hz", cls.sampling_rate_hz)
        if not isinstance(rate, int | float) or rate <= 0:
            raise DemoConfigError(f"{key}.sampling_rate_hz: must be a positive number, got {rate!r}")
        divisor = SHIMMER_CLOCK_HZ / rate
        if abs(divisor - round(divisor)) > 1e-9:
            raise DemoConfigError(f"{key}.sampling_rate_hz: Shimmer rates are 32768/N Hz, got {rate!r}; "
                                  "use e.g. 256, 512 or 1024")
        gain = cohort.get("gain", cls.gain)
        if gain not in EXG_GAINS:
            raise DemoConfigError(f"{key}.gain: must be one of {list(EXG_GAINS)} (the ExG gain of the units), "
                                  f"got {gain!r}")
        raw_map = cohort.get("channel_map")
        if not isinstance(raw_map, Mapping):
            raise DemoConfigError(f"{key}.channel_map: must map each muscle to {{unit, channel}}, got {raw_map!r}")
        if sorted(raw_map) != sorted(MUSCLES):
            raise DemoConfigError(f"{key}.channel_map: the simulator models exactly {list(MUSCLES)}, "
                                  f"got {sorted(raw_map)}")
        entries = []
        for muscle in MUSCLES:
            ref = raw_map[muscle]
            if not isinstance(ref, Mapping) or "unit" not in ref or "channel" not in ref:
                raise DemoConfigError(f"{key}.channel_map.{muscle}: needs 'unit' and 'channel', got {ref!r}")
            if ref["channel"] not in EXG_CHANNELS:
                raise DemoConfigError(f"{key}.channel_map.{muscle}.channel: must be one of "
                                      f"{list(EXG_CHANNELS)}, got {ref['channel']!r}")
            entries.append((muscle, str(ref["unit"]), str(ref["channel"])))
        used = [(u, c) for _, u, c in entries]
        if len(set(used)) != len(used):
            raise DemoConfigError(f"{key}.channel_map: two muscles share one unit and channel: {used}")
        motion = cohort.get("motion_channel", {"unit": cls.motion_unit, "channel": cls.motion_channel})
        if not isinstance(motion, Mapping) or motion.get("channel") not in ACCEL_CHANNELS:
            raise DemoConfigError(f"{key}.motion_channel: must be {{unit, channel}} with channel one of "
                                  f"{list(ACCEL_CHANNELS)}, got {motion!r}")
        units = {u for _, u, _ in entries} | {str(motion["unit"])}
        known = dict(cls.devices)
        if not units <= set(known):
            raise DemoConfigError(f"{key}: the simulator has devices for units {sorted(known)}, "
                                  f"the config names {sorted(units)}")
        return cls(sampling_rate_hz=float(rate), gain=int(gain), channel_map=tuple(entries),
                   motion_unit=str(motion["unit"]), motion_channel=str(motion["channel"]))


# ----------------------------------------------------------------------------------------------
# Number formatting and file writing (Consensys style)


def java_double(x: float) -> str:
    """``x`` as Java's ``Double.toString`` writes it (what Consensys exports): shortest digits,
    plain decimal for 1e-3 <= |x| < 1e7, otherwise ``d.dddE<exp>`` (e.g. ``1.5893587476505737E12``)."""
    if x == 0.0:
        return "-0.0" if math.copysign(1.0, x) < 0 else "0.0"
    if not math.isfinite(x):
        raise ValueError(f"cannot write the non-finite value {x!r} into a Shimmer export")
    text = repr(float(x))
    if 1e-3 <= abs(x) < 1e7:
        return text  # Python's repr is plain decimal with a '.', like Java's, in this range
    number = Decimal(text).normalize()
    sign, digits, _ = number.as_tuple()
    mantissa = str(digits[0]) + "." + ("".join(str(d) for d in digits[1:]) or "0")
    return ("-" if sign else "") + mantissa + "E" + str(number.adjusted())


def consensys_csv(device: str, timestamps_ms: np.ndarray,
                  columns: Sequence[tuple[str, str, np.ndarray]]) -> bytes:
    """A tab-separated Consensys export: ``"sep=\\t"``, names, units, data; trailing tab; CRLF."""
    names = [f"{device}_TimestampSync_Unix_CAL"] + [f"{device}_{stem}_CAL" for stem, _, _ in columns]
    units = ["ms"] + [unit for _, unit, _ in columns]
    text_columns = [[java_double(v) for v in np.asarray(timestamps_ms, dtype=float).tolist()]]
    text_columns += [[java_double(v) for v in np.asarray(values, dtype=float).tolist()]
                     for _, _, values in columns]
    lines = ['"sep=\t"', "\t".join(names) + "\t", "\t".join(units) + "\t"]
    lines += ["\t".join(row) + "\t" for row in zip(*text_columns, strict=True)]
    return ("\r\n".join(lines) + "\r\n").encode("ascii")


def gzip_bytes(data: bytes) -> bytes:
    """Deterministic gzip: no file name, mtime 0, level 9."""
    buffer = io.BytesIO()
    with gzip.GzipFile(filename="", mode="wb", fileobj=buffer, compresslevel=9, mtime=0) as stream:
        stream.write(data)
    return buffer.getvalue()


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


# ----------------------------------------------------------------------------------------------
# Demographics


def _standardised(draws: np.ndarray, mean: float, sd: float) -> np.ndarray:
    z = (draws - draws.mean()) / draws.std(ddof=1)
    return mean + sd * z


def _match_rounded(values: np.ndarray, step: float, mean: float, sd: float, mean_dp: int, sd_dp: int,
                   rng: np.random.Generator) -> np.ndarray:
    """Values on a ``step`` grid whose sample mean and SD (ddof=1) round to the targets."""
    out = np.round(values / step) * step
    for _ in range(10000):
        m, s = out.mean(), out.std(ddof=1)
        if round(m, mean_dp) == round(mean, mean_dp) and round(s, sd_dp) == round(sd, sd_dp):
            return np.round(out, 10)
        # nudge the value that moves mean and SD most towards their targets
        i = int(rng.integers(len(out)))
        sign = np.sign(mean - m) if round(m, mean_dp) != round(mean, mean_dp) else (
            np.sign(out[i] - m) * np.sign(sd - s))
        out[i] += (sign or 1.0) * step
    raise RuntimeError("could not match the demographic targets; change the seed")


def _ages(rng: np.random.Generator, n: int, low: int, high: int, mean: float, sd: float) -> np.ndarray:
    """Integer ages spanning exactly low..high whose mean and SD (ddof=1) match to 1 dp."""

    def loss(a: np.ndarray) -> float:
        return abs(a.sum() - round(mean * n)) + abs(a.std(ddof=1) - sd)

    # The local search can stall in a local minimum; restart from a fresh draw (still seeded).
    for _restart in range(50):
        ages = np.clip(np.round(_standardised(rng.gamma(2.0, 1.0, n), mean, sd)), low, high)
        lo_i, hi_i = int(np.argmin(ages)), int(np.argmax(ages))
        ages[lo_i], ages[hi_i] = low, high
        inner = [i for i in range(n) if i not in (lo_i, hi_i)]
        for _ in range(20000):
            if round(ages.mean(), 1) == mean and round(ages.std(ddof=1), 1) == sd:
                return ages.astype(int)
            # single steps fix the sum; paired opposite steps change the spread at a fixed sum
            i, j = rng.choice(inner, 2, replace=False)
            proposal = ages.copy()
            proposal[i] += rng.choice([-1, 1])
            if rng.random() < 0.5:
                proposal[j] -= proposal[i] - ages[i]
            if proposal[inner].min() > low and proposal[inner].max() < high and loss(proposal) < loss(ages):
                ages = proposal
    raise RuntimeError(f"could not draw {n} ages in {low}-{high} with mean {mean} and SD {sd}; try another seed")


def draw_demographics(rng: np.random.Generator, ids: Sequence[str], match_paper: bool = True) -> list[dict[str, str]]:
    """Participants sheet rows. With ``match_paper`` they match the paper's cohort: aged 23-42,
    27.8 +/- 5.0 years, 179.2 +/- 10.6 cm, 72 +/- 15.3 kg (sample mean and SD, ddof=1, to the printed
    precision). Without (the 5-participant hostile cohort cannot match them), plain plausible draws."""
    n = len(ids)
    male = rng.random(n) < 0.75
    height_draw = np.where(male, rng.normal(180.0, 7.0, n), rng.normal(167.0, 6.0, n))
    bmi = np.clip(rng.lognormal(math.log(22.5), 0.12, n), 18.5, 32.0)
    if match_paper:
        height_cm = _match_rounded(_standardised(height_draw, 179.2, 10.6), 0.1, 179.2, 10.6, 1, 1, rng)
        mass_draw = bmi * (height_cm / 100.0) ** 2  # keeps the height-mass correlation through standardising
        mass = _match_rounded(_standardised(mass_draw, 72.0, 15.3), 0.1, 72.0, 15.3, 0, 1, rng)
        ages = _ages(rng, n, 23, 42, 27.8, 5.0)
    else:
        height_cm = np.round(height_draw, 1)
        mass = np.round(bmi * (height_cm / 100.0) ** 2, 1)
        ages = rng.integers(23, 43, n)
    right = rng.random(n) < 0.9
    return [{"participant": pid, "age_years": str(int(ages[i])), "sex": "M" if male[i] else "F",
             "height_m": f"{height_cm[i] / 100.0:.3f}", "mass_kg": f"{mass[i]:.1f}",
             "dominant_arm": "right" if right[i] else "left"} for i, pid in enumerate(ids)]


# ----------------------------------------------------------------------------------------------
# Ground-truth activation


@dataclass(frozen=True)
class MusclePattern:
    """One muscle's activation pattern parameters (fractions of MVC, seconds)."""

    rest: float  # while the arm hangs still
    cocontraction: float  # tonic level while moving
    drive_gain: float  # activation per unit of normalised flexion demand (0 for the extensor)
    burst_gain: float  # braking burst at the reversal it brakes
    burst_time_s: float  # burst centre relative to that reversal (negative: before it)
    burst_width_s: float  # Gaussian SD of the burst


@dataclass(frozen=True)
class ParticipantTruth:
    """Per-participant parameters of the signal model (all drawn from the participant's stream)."""

    participant: str
    index: int
    height_m: float
    lead_s: float  # activation leads the mechanics (electromechanical delay)
    inertia_ratio: float  # peak inertial / peak gravity moment
    concentric_gain: float  # extra activation per unit normalised shortening speed
    eccentric_factor: float  # activation fraction while lowering at peak speed
    patterns: dict[str, MusclePattern]
    mvc_synergy: dict[str, dict[str, float]]  # MVC trial muscle -> other muscle -> activation
    mvc_rms_mV: dict[str, float]  # EMG RMS at activation 1 (as sampled at 256 Hz, before noise)
    spectrum_hz: dict[str, tuple[float, float]]  # Shwedyk low and high corner
    noise_floor_mV: dict[tuple[str, str], float]
    dc_offset_mV: dict[tuple[str, str], float]
    mains_mV: dict[tuple[str, str], float]
    clock_offset_ms: float  # the synchronised clock (set from the host PC) minus true time
    accel_tilt_deg: float
    session_start_unix_s: float


def draw_participant(rng: np.random.Generator, design: DemoDesign, participant: str, index: int,
                     height_m: float) -> ParticipantTruth:
    """Draw one participant's signal-model parameters."""
    u = rng.uniform
    patterns = {
        "biceps": MusclePattern(u(0.005, 0.012), u(0.01, 0.02), 0.13 * rng.lognormal(0, 0.2),
                                u(0.03, 0.06), u(-0.16, -0.08), u(0.08, 0.12)),
        "brachioradialis": MusclePattern(u(0.005, 0.012), u(0.015, 0.03), 0.10 * rng.lognormal(0, 0.25),
                                         u(0.01, 0.03), u(-0.16, -0.08), u(0.07, 0.1)),
        # the net demand of this unloaded motion is always flexion: the triceps acts only through
        # co-contraction and braking bursts (drive gain 0)
        "triceps": MusclePattern(u(0.005, 0.01), u(0.015, 0.035), 0.0, u(0.045, 0.08),
                                 u(-0.16, -0.06), u(0.08, 0.12)),
    }
    synergy = {
        "biceps": {"brachioradialis": u(0.5, 0.8), "triceps": u(0.08, 0.18)},
        "brachioradialis": {"biceps": u(0.5, 0.8), "triceps": u(0.08, 0.18)},
        "triceps": {"biceps": u(0.08, 0.2), "brachioradialis": u(0.05, 0.15)},
    }
    mvc = {"biceps": u(0.6, 1.4), "brachioradialis": u(0.4, 1.0), "triceps": u(0.4, 1.0)}
    spectrum = {m: (u(50.0, 75.0), u(125.0, 170.0)) for m in MUSCLES}  # peaks 62-88 Hz
    inputs = [(unit, ch) for unit in design.units for ch in design.unit_channels(unit)]
    floor_level = u(0.002, 0.005)  # per-participant skin and amplifier noise
    noise = {k: floor_level * u(0.8, 1.2) for k in inputs}
    dc = {k: float(rng.choice([-1.0, 1.0])) * u(2.0, 12.0) for k in inputs}
    mains = {k: u(0.001, 0.004) for k in inputs}
    clock = rng.normal(0.0, 150.0)
    start = dt.datetime.fromisoformat(design.first_session).replace(tzinfo=dt.UTC) + dt.timedelta(
        days=index, minutes=float(rng.integers(0, 240)), seconds=float(rng.integers(0, 60)))
    return ParticipantTruth(
        participant=participant, index=index, height_m=height_m, lead_s=u(0.03, 0.08),
        inertia_ratio=u(0.25, 0.35), concentric_gain=u(0.2, 0.5), eccentric_factor=u(0.55, 0.8),
        patterns=patterns, mvc_synergy=synergy, mvc_rms_mV=mvc, spectrum_hz=spectrum,
        noise_floor_mV=noise, dc_offset_mV=dc, mains_mV=mains, clock_offset_ms=clock,
        accel_tilt_deg=u(-8.0, 8.0), session_start_unix_s=start.timestamp())


@dataclass(frozen=True)
class TaskJitter:
    """Cycle-to-cycle variation of one task trial, shared by both units."""

    cycle_gain: dict[str, np.ndarray]  # per muscle, one multiplier per cycle
    burst_jitter_s: dict[str, np.ndarray]  # per muscle, one shift per braking burst


def draw_task_jitter(rng: np.random.Generator, design: DemoDesign) -> TaskJitter:
    gains = {m: np.exp(rng.normal(0.0, 0.06, design.n_cycles)) for m in MUSCLES}
    jitter = {m: rng.normal(0.0, 0.015, design.n_cycles) for m in MUSCLES}
    return TaskJitter(gains, jitter)


def elbow_angle_deg(t_s: np.ndarray, design: DemoDesign) -> np.ndarray:
    """Elbow angle of the task (paper eq. 1) from motion onset; full extension outside the cycles."""
    t = np.asarray(t_s, dtype=float)
    inside = (t >= 0) & (t <= design.n_cycles * design.cycle_period_s)
    omega = 2 * np.pi / design.cycle_period_s
    return np.where(inside, design.theta_mean_deg + design.theta_amplitude_deg * np.cos(omega * t),
                    design.theta_mean_deg + design.theta_amplitude_deg)


def _smooth_step(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(np.pi * x)


def task_activation(t_s: np.ndarray, truth: ParticipantTruth, jitter: TaskJitter,
                    design: DemoDesign) -> dict[str, np.ndarray]:
    """True activation (fraction of MVC) per muscle at times ``t_s`` from the task's motion onset."""
    period, n = design.cycle_period_s, design.n_cycles
    u = np.asarray(t_s, dtype=float) + truth.lead_s  # the muscles act ahead of the motion they cause
    inside = (u >= 0) & (u <= n * period)
    theta = np.deg2rad(elbow_angle_deg(u, design))
    phase = 2 * np.pi * u / period
    demand = np.sin(theta) + truth.inertia_ratio * np.cos(phase) * inside  # flexion positive
    speed = np.sin(phase) * inside  # > 0 flexing (flexors shorten), < 0 lowering (flexors lengthen)
    velocity_factor = np.where(speed >= 0, 1 + truth.concentric_gain * speed,
                               1 - (1 - truth.eccentric_factor) * (-speed))
    flexor_demand = np.maximum(demand, 0.0) * velocity_factor
    moving = _smooth_step((u + 0.3) / 0.3) * (1 - _smooth_step((u - n * period) / 0.3))
    centres = (np.arange(n) + 0.5) * period
    # braking: the triceps stops each flexion (reversal at mid-cycle), the flexors each extension
    braked = {"triceps": centres, "biceps": centres + period / 2, "brachioradialis": centres + period / 2}
    flexor_share = {"biceps": np.ones_like(theta),
                    "brachioradialis": 0.4 + 0.6 * theta / np.deg2rad(130.0)}
    out = {}
    for muscle in MUSCLES:
        p = truth.patterns[muscle]
        gain = np.interp(u, centres, jitter.cycle_gain[muscle])
        drive = p.drive_gain * flexor_demand * flexor_share.get(muscle, 0.0)
        times = braked[muscle] + p.burst_time_s + jitter.burst_jitter_s[muscle]
        bursts = p.burst_gain * np.exp(-0.5 * ((u[:, None] - times[None, :]) / p.burst_width_s) ** 2).sum(1)
        out[muscle] = np.clip(p.rest + moving * (p.cocontraction - p.rest) + gain * (drive + bursts), 0, 1)
    return out


def mvc_activation(t_s: np.ndarray, truth: ParticipantTruth, target: str,
                   design: DemoDesign) -> dict[str, np.ndarray]:
    """True activation per muscle in the MVC trial of ``target``, ``t_s`` from the ramp start."""
    t = np.asarray(t_s, dtype=float)
    rise = _smooth_step(t / design.mvc_ramp_s)
    fall = 1 - _smooth_step((t - design.mvc_ramp_s - design.mvc_hold_s) / design.mvc_release_s)
    effort = rise * fall
    out = {}
    for muscle in MUSCLES:
        level = 1.0 if muscle == target else truth.mvc_synergy[target][muscle]
        rest = truth.patterns[muscle].rest
        out[muscle] = rest + effort * (level - rest)
    return out


def ground_truth_cycles(truth: ParticipantTruth, jitter: TaskJitter, design: DemoDesign) -> dict[str, np.ndarray]:
    """True activation per muscle as (cycles x frames) on the model grid 0..period."""
    frames = np.linspace(0.0, design.cycle_period_s, design.n_frames)
    t = (np.arange(design.n_cycles)[:, None] * design.cycle_period_s + frames[None, :]).ravel()
    return {m: a.reshape(design.n_cycles, design.n_frames)
            for m, a in task_activation(t, truth, jitter, design).items()}


# ----------------------------------------------------------------------------------------------
# Signals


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


# ----------------------------------------------------------------------------------------------
# Cohort


def participant_ids(cohort: str, design: DemoDesign) -> tuple[str, ...]:
    if cohort == "hostile":
        return HOSTILE_PARTICIPANTS
    return tuple(f"P{i + 1:02d}" for i in range(design.n_participants))


def _rng(seed: int, cohort: str, participant_index: int, stream: int) -> np.random.Generator:
    return np.random.default_rng([seed, COHORT_TAGS[cohort], participant_index, stream])


def _csv(header: Sequence[str], rows: Sequence[Sequence[str]]) -> bytes:
    return ("\n".join([",".join(header)] + [",".join(r) for r in rows]) + "\n").encode("ascii")


def _damage(problem: str, recording: UnitRecording, channel: str, design: DemoDesign) -> UnitRecording:
    """Apply a planted hostile-cohort problem to the arrays of one unit recording."""
    full_scale = float(quantise_exg_mV(np.array([np.inf]), design.gain)[0])  # +2^23-1 counts
    columns = []
    for stem, unit, values in recording.columns:
        if stem == channel and problem == "disconnected":
            off = int(8.0 * design.sampling_rate_hz)
            values = values.copy()
            values[off:] = full_scale
        if stem == channel and problem == "clipped_mvc":
            analogue = recording.exg_analogue_mV[stem]
            shift = full_scale - 0.5 * float(np.percentile(np.abs(analogue - np.median(analogue)), 99.5))
            values = quantise_exg_mV(values - np.median(analogue) + shift, design.gain)
        columns.append((stem, unit, values))
    return UnitRecording(recording.device, recording.first_sample_s, recording.clock_offset_ms,
                         recording.timestamps_ms, columns, recording.exg_analogue_mV)


def _truncate(csv_bytes: bytes, fraction: float) -> bytes:
    """Cut an export in the middle of a data row, as a dead battery or full SD card leaves it."""
    lines = csv_bytes.split(b"\r\n")
    keep = 3 + int(fraction * (len(lines) - 4))
    partial = lines[keep][: len(lines[keep]) // 2]
    return b"\r\n".join(lines[:keep]) + b"\r\n" + partial


def simulate_cohort(out_dir: Path, design: DemoDesign, seed: int = DEFAULT_SEED, cohort: str = "demo",
                    participants: Sequence[str] | None = None,
                    match_paper_demographics: bool | None = None) -> list[Path]:
    """Write a cohort (``demo`` or ``hostile``) to ``out_dir``; returns the written paths, sorted.

    ``participants`` restricts the output to some ids; each participant's files are identical to
    those of a full run because every participant draws from its own seeded stream.
    ``match_paper_demographics`` (default: for the demo cohort) makes the sample match the paper's
    cohort statistics exactly; plain draws otherwise (large benchmark cohorts)."""
    if cohort not in COHORT_TAGS:
        raise DemoConfigError(f"cohort must be one of {sorted(COHORT_TAGS)}, got {cohort!r}")
    ids = participant_ids(cohort, design)
    chosen = ids if participants is None else tuple(participants)
    unknown = sorted(set(chosen) - set(ids))
    if unknown:
        raise DemoConfigError(f"participants {unknown} are not in the {cohort} cohort (ids {ids[0]}..{ids[-1]})")
    out_dir = Path(out_dir)
    match = cohort == "demo" if match_paper_demographics is None else match_paper_demographics
    demographics = draw_demographics(_rng(seed, cohort, 0, 0), ids, match_paper=match)
    problems = {(p.participant, p.trial): p for p in HOSTILE_PROBLEMS} if cohort == "hostile" else {}
    files: dict[Path, bytes] = {}
    sheets: dict[str, list[list[str]]] = {k: [] for k in ("participants", "trials", "activation", "mvc",
                                                             "timing", "events", "parameters")}
    for index, pid in enumerate(ids):
        if pid not in chosen:
            continue
        row = demographics[index]
        sheets["participants"].append([row[c] for c in ("participant", "age_years", "sex", "height_m",
                                                         "mass_kg", "dominant_arm")])
        truth = draw_participant(_rng(seed, cohort, index + 1, 0), design, pid, index, float(row["height_m"]))
        _participant_truth_rows(truth, design, sheets)
        for trial_index, (name, kind, muscle) in enumerate(TRIALS):
            problem = problems.get((pid, name))
            if problem is not None and problem.problem == "missing_trial":
                continue
            trial_rng = _rng(seed, cohort, index + 1, 10 * (trial_index + 1))
            reference = truth.session_start_unix_s + 150.0 * trial_index + float(trial_rng.integers(0, 30))
            jitter = draw_task_jitter(trial_rng, design) if kind == "task" else None
            local = dt.datetime.fromtimestamp(reference, dt.UTC) + dt.timedelta(hours=SESSION_UTC_OFFSET_H)
            folder = f"{pid}/{local:%Y-%m-%d_%H.%M.%S}_{name}_SD_Session1"
            if kind == "task":
                onset_ms = (reference + design.task_motion_onset_s) * 1000.0
                sheets["events"] += [[pid, name, "motion_onset", java_double(onset_ms)],
                                     [pid, name, "motion_end", java_double(
                                         onset_ms + 1000.0 * design.n_cycles * design.cycle_period_s)]]
                cycles = ground_truth_cycles(truth, jitter, design)
                frames = np.linspace(0.0, design.cycle_period_s, design.n_frames)
                for c in range(design.n_cycles):
                    for j, time_s in enumerate(frames):
                        for m in MUSCLES:
                            sheets["activation"].append([pid, str(c + 1), f"{time_s:.2f}", m,
                                                         f"{cycles[m][c, j]:.6f}"])
            else:
                ramp_ms = (reference + design.mvc_ramp_start_s) * 1000.0
                hold_ms = ramp_ms + 1000.0 * design.mvc_ramp_s
                sheets["events"] += [[pid, name, "ramp_start", java_double(ramp_ms)],
                                     [pid, name, "hold_start", java_double(hold_ms)],
                                     [pid, name, "hold_end", java_double(hold_ms + 1000.0 * design.mvc_hold_s)]]
            for unit_index, unit in enumerate(design.units):
                unit_rng = _rng(seed, cohort, index + 1, 10 * (trial_index + 1) + unit_index + 1)
                rec = simulate_unit(unit_rng, design, truth, trial_index, unit, jitter, reference)
                damaged = problem is not None and problem.unit == unit
                if damaged and problem.problem in ("disconnected", "clipped_mvc"):
                    rec = _damage(problem.problem, rec, problem.channel, design)
                content = consensys_csv(rec.device, rec.timestamps_ms, rec.columns)
                if damaged and problem.problem == "truncated":
                    content = _truncate(content, 0.6)
                rel = f"{folder}/{name}_Session1_{rec.device}_Calibrated_SD.csv.gz"
                files[out_dir / rel] = gzip_bytes(content)
                sheets["trials"].append([pid, name, kind, muscle, unit, rel])
                sheets["timing"].append([pid, name, unit, rec.device, java_double(rec.clock_offset_ms),
                                         java_double((reference + rec.first_sample_s) * 1000.0),
                                         str(rec.timestamps_ms.size)])
    gt = out_dir / "ground_truth"
    files[out_dir / "participants.csv"] = _csv(
        ("participant", "age_years", "sex", "height_m", "mass_kg", "dominant_arm"), sheets["participants"])
    files[out_dir / "trials.csv"] = _csv(("participant", "trial", "kind", "muscle", "unit", "file"),
                                         sheets["trials"])
    files[gt / "activation.csv"] = _csv(("participant", "cycle", "time_s", "muscle", "activation"),
                                        sheets["activation"])
    files[gt / "mvc.csv"] = _csv(("participant", "muscle", "unit", "channel", "mvc_rms_mV", "spectrum_peak_hz",
                                  "aliased_fraction", "in_20_120_fraction"), sheets["mvc"])
    files[gt / "timing.csv"] = _csv(("participant", "trial", "unit", "device", "clock_offset_ms",
                                     "first_sample_true_unix_ms", "n_samples"), sheets["timing"])
    files[gt / "events.csv"] = _csv(("participant", "trial", "event", "true_unix_ms"), sheets["events"])
    files[gt / "parameters.csv"] = _csv(("participant", "parameter", "value"), sheets["parameters"])
    if cohort == "hostile":
        files[out_dir / "planted_problems.csv"] = _csv(
            ("participant", "trial", "unit", "channel", "problem", "description"),
            [[p.participant, p.trial, p.unit, p.channel, p.problem, f'"{p.description}"']
             for p in HOSTILE_PROBLEMS if p.participant in chosen])
    for path in sorted(files):
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(files[path])
    return sorted(files)


def _participant_truth_rows(truth: ParticipantTruth, design: DemoDesign, sheets: dict[str, list[list[str]]]) -> None:
    """Ground-truth rows of one participant: MVC amplitudes and the drawn signal-model parameters."""
    pid = truth.participant
    for muscle, unit, channel in design.channel_map:
        low, high = truth.spectrum_hz[muscle]
        summary = spectrum_summary(low, high, design)
        sheets["mvc"].append([pid, muscle, unit, channel, java_double(truth.mvc_rms_mV[muscle]),
                              f"{summary['peak_hz']:.1f}", f"{summary['aliased_fraction']:.4f}",
                              f"{summary['in_20_120_fraction']:.4f}"])
    params: list[tuple[str, float]] = [("lead_s", truth.lead_s), ("inertia_ratio", truth.inertia_ratio),
                                       ("concentric_gain", truth.concentric_gain),
                                       ("eccentric_factor", truth.eccentric_factor),
                                       ("accel_tilt_deg", truth.accel_tilt_deg)]
    for muscle in MUSCLES:
        p = truth.patterns[muscle]
        params += [(f"{muscle}.{name}", getattr(p, name)) for name in MusclePattern.__dataclass_fields__]
        params += [(f"{muscle}.spectrum_low_hz", truth.spectrum_hz[muscle][0]),
                   (f"{muscle}.spectrum_high_hz", truth.spectrum_hz[muscle][1])]
        params += [(f"mvc_{muscle}.{other}", v) for other, v in sorted(truth.mvc_synergy[muscle].items())]
    for (unit, channel) in sorted(truth.noise_floor_mV):
        params += [(f"{unit}.{channel}.noise_floor_mV", truth.noise_floor_mV[(unit, channel)]),
                   (f"{unit}.{channel}.dc_offset_mV", truth.dc_offset_mV[(unit, channel)]),
                   (f"{unit}.{channel}.mains_mV", truth.mains_mV[(unit, channel)])]
    params += [("clock_offset_ms", truth.clock_offset_ms)]
    sheets["parameters"] += [[pid, name, java_double(float(value))] for name, value in params]


# ----------------------------------------------------------------------------------------------
# Command line


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``simulate-demo`` (shared by ``python -m elbowsim.synthetic.demo`` and the console command)."""
    parser.add_argument("--out", type=Path, required=True, help="output folder, e.g. data/raw/demo")
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED, help=f"random seed (default {DEFAULT_SEED})")
    parser.add_argument("--cohort", choices=sorted(COHORT_TAGS), default="demo",
                        help="demo: 15 clean participants; hostile: 5 participants with planted problems")
    parser.add_argument("--config", type=Path, default=Path("config/config.yaml"),
                        help="configuration whose cohorts.<cohort-key> block gives rate, gain and channels")
    parser.add_argument("--cohort-key", default="demo", help="which cohorts.<key> block to follow (default demo)")
    parser.add_argument("--participants", default=None, help="comma-separated subset of ids, e.g. P01,P02")


def run(args: argparse.Namespace) -> int:
    """Run ``simulate-demo`` with parsed arguments."""
    if not Path(args.config).exists():
        raise DemoConfigError(f"{args.config}: configuration not found; run from the repository root or pass "
                              "--config path/to/config.yaml")
    config = yaml.safe_load(Path(args.config).read_text())
    cohorts = (config or {}).get("cohorts", {})
    if args.cohort_key not in cohorts:
        raise DemoConfigError(f"{args.config}: no cohorts.{args.cohort_key} block; add it or pass --cohort-key")
    design = DemoDesign.from_config(cohorts[args.cohort_key], key=f"cohorts.{args.cohort_key}")
    subset = None if args.participants is None else [p.strip() for p in args.participants.split(",") if p.strip()]
    paths = simulate_cohort(args.out, design, seed=args.seed, cohort=args.cohort, participants=subset)
    print(f"wrote {len(paths)} files of the SYNTHETIC {args.cohort} cohort to {args.out} (seed {args.seed})")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m elbowsim.synthetic.demo",
                                     description="Write the SYNTHETIC demo cohort (Shimmer3 exports + ground truth).")
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())

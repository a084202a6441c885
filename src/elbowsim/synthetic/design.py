"""The simulated study's design: trials, devices, channel map, timing, and the hostile cohort's planted problems."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from elbowsim.io.device import EXG_GAINS, SHIMMER_CLOCK_HZ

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

"""Settings of the EMG stage for one cohort, built from the ``emg`` section and the cohort's block."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from elbowsim.io.device import EXG_GAINS

RMS_EDGES = ("shortened", "nan", "reflect")
MVC_METHODS = ("peak", "plateau")
SEGMENTATION_METHODS = ("events", "motion", "envelope")


class EmgSettingsError(ValueError):
    """A configuration value the EMG chain cannot use; the message names the key."""


@dataclass(frozen=True)
class ChannelRef:
    """Where a signal lives in a trial: unit label (as in trials.csv) and channel stem."""

    unit: str
    channel: str


@dataclass(frozen=True)
class EmgSettings:
    """Every parameter of the EMG stage for one cohort (see the README's section "EMG processing" for meanings and sources)."""

    sampling_rate_hz: float
    channel_map: dict[str, ChannelRef]
    gain: float | None = None
    remove_dc: bool = True
    bandpass_low_hz: float = 20.0
    bandpass_high_hz: float = 120.0
    bandpass_order_per_pass: int = 4
    notch_enabled: bool = False
    notch_mains_hz: float = 50.0
    notch_quality_factor: float = 30.0
    notch_harmonics: bool = True
    rms_window_s: float = 0.1
    rms_edge: str = "shortened"
    n_cycles: int = 10
    cycle_period_s: float = 2.0
    motion_channel: ChannelRef | None = None
    segmentation: str = "envelope"
    events_file: str | None = None
    mvc_method: str = "plateau"
    mvc_plateau_s: float = 1.0
    emg_delay_s: float = 0.05
    cohort_key: str = "cohorts.<cohort>"

    @property
    def muscles(self) -> tuple[str, ...]:
        return tuple(self.channel_map)

    @property
    def rms_window_samples(self) -> int:
        return rms_window_samples(self.rms_window_s, self.sampling_rate_hz)

    @classmethod
    def from_config(cls, emg_section: Mapping[str, Any], cohort_section: Mapping[str, Any], *,
                    cohort_name: str = "<cohort>") -> EmgSettings:
        """Read and check the ``emg`` section and one cohort block; errors name the offending key."""
        emg = _mapping(emg_section, "emg")
        cohort = _mapping(cohort_section, f"cohorts.{cohort_name}")
        ck = f"cohorts.{cohort_name}"

        fs = _number(cohort, "sampling_rate_hz", ck, required=True)
        if fs <= 0:
            raise EmgSettingsError(f"{ck}.sampling_rate_hz: must be > 0, got {fs}")
        nyquist = fs / 2.0
        gain = cohort.get("gain")
        if gain is not None:
            gain = _number(cohort, "gain", ck)
            if gain not in EXG_GAINS:
                raise EmgSettingsError(f"{ck}.gain: must be one of the ExG gains {list(EXG_GAINS)} or null, got {gain}")

        channel_map = _channel_map(cohort.get("channel_map"), f"{ck}.channel_map")
        motion = cohort.get("motion_channel")
        motion_channel = None if motion is None else _channel_ref(motion, f"{ck}.motion_channel")

        bp = _mapping(emg.get("bandpass", {}), "emg.bandpass")
        low = _number(bp, "low_hz", "emg.bandpass", default=20.0)
        high = _number(bp, "high_hz", "emg.bandpass", default=120.0)
        order = _integer(bp, "order_per_pass", "emg.bandpass", default=4)
        if low <= 0:
            raise EmgSettingsError(f"emg.bandpass.low_hz: must be > 0, got {low}")
        if high >= nyquist:
            raise EmgSettingsError(
                f"emg.bandpass.high_hz: must be below Nyquist ({nyquist:g} Hz at {fs:g} Hz), got {high:g}; "
                f"lower it or record at a higher rate")
        if low >= high:
            raise EmgSettingsError(f"emg.bandpass.low_hz: must be below emg.bandpass.high_hz ({high:g}), got {low:g}")
        if not 1 <= order <= 10:
            raise EmgSettingsError(f"emg.bandpass.order_per_pass: must be 1..10, got {order}")

        nt = _mapping(emg.get("notch", {}), "emg.notch")
        notch_enabled = _boolean(nt, "enabled", "emg.notch", default=False)
        mains = _number(nt, "mains_hz", "emg.notch", default=50.0)
        quality = _number(nt, "quality_factor", "emg.notch", default=30.0)
        harmonics = _boolean(nt, "harmonics", "emg.notch", default=True)
        if mains <= 0:
            raise EmgSettingsError(f"emg.notch.mains_hz: must be > 0 (50 or 60), got {mains}")
        if notch_enabled and mains >= nyquist:
            raise EmgSettingsError(
                f"emg.notch.mains_hz: must be below Nyquist ({nyquist:g} Hz at {fs:g} Hz), got {mains:g}")
        if quality <= 0:
            raise EmgSettingsError(f"emg.notch.quality_factor: must be > 0, got {quality}")

        window = _number(emg, "rms_window_s", "emg", default=0.1)
        if window <= 0:
            raise EmgSettingsError(f"emg.rms_window_s: must be > 0, got {window}")
        if rms_window_samples(window, fs) < 3:
            raise EmgSettingsError(
                f"emg.rms_window_s: {window:g} s is fewer than 3 samples at {fs:g} Hz; use at least {3 / fs:.4g} s")
        edge = emg.get("rms_edge", "shortened")
        if edge not in RMS_EDGES:
            raise EmgSettingsError(f"emg.rms_edge: must be one of {list(RMS_EDGES)}, got {edge!r}")
        n_cycles = _integer(emg, "n_cycles", "emg", default=10)
        if n_cycles < 1:
            raise EmgSettingsError(f"emg.n_cycles: must be >= 1, got {n_cycles}")
        period = _number(emg, "cycle_period_s", "emg", default=2.0)
        if period <= 0:
            raise EmgSettingsError(f"emg.cycle_period_s: must be > 0, got {period}")

        segmentation = cohort.get("segmentation", "envelope")
        if segmentation not in SEGMENTATION_METHODS:
            raise EmgSettingsError(f"{ck}.segmentation: must be one of {list(SEGMENTATION_METHODS)}, got {segmentation!r}")
        events_file = cohort.get("events_file")
        if segmentation == "events" and not events_file:
            raise EmgSettingsError(f"{ck}.events_file: segmentation is 'events' but no events file is given; "
                                   "set it to a CSV with columns participant, trial, cycle, start_s")
        if segmentation == "motion" and motion_channel is None:
            raise EmgSettingsError(f"{ck}.motion_channel: segmentation is 'motion' but no motion channel is given; "
                                   "set {unit, channel} (an Accel_* or Gyro_* channel) or use 'envelope'")
        if motion_channel is not None and motion_kind(motion_channel.channel) is None:
            raise EmgSettingsError(f"{ck}.motion_channel.channel: {motion_channel.channel!r} is neither an "
                                   "accelerometer (Accel_*) nor a gyroscope (Gyro_*) channel")
        mvc_method = cohort.get("mvc_method", "plateau")
        if mvc_method not in MVC_METHODS:
            raise EmgSettingsError(f"{ck}.mvc_method: must be one of {list(MVC_METHODS)}, got {mvc_method!r}")
        plateau = _number(cohort, "mvc_plateau_s", ck, default=1.0)
        if plateau <= 0:
            raise EmgSettingsError(f"{ck}.mvc_plateau_s: must be > 0, got {plateau}")
        delay = _number(cohort, "emg_delay_s", ck, default=0.05)
        if not 0 <= delay <= 0.3:
            raise EmgSettingsError(f"{ck}.emg_delay_s: must be within 0..0.3 s, got {delay}")

        return cls(
            sampling_rate_hz=fs, channel_map=channel_map, gain=gain,
            remove_dc=_boolean(emg, "remove_dc", "emg", default=True),
            bandpass_low_hz=low, bandpass_high_hz=high, bandpass_order_per_pass=order,
            notch_enabled=notch_enabled, notch_mains_hz=mains, notch_quality_factor=quality,
            notch_harmonics=harmonics, rms_window_s=window, rms_edge=edge, n_cycles=n_cycles,
            cycle_period_s=period, motion_channel=motion_channel, segmentation=segmentation,
            events_file=events_file, mvc_method=mvc_method, mvc_plateau_s=plateau, emg_delay_s=delay,
            cohort_key=ck,
        )


def motion_kind(channel: str) -> str | None:
    """'accelerometer' for Accel_* stems, 'gyroscope' for Gyro_* stems, otherwise None."""
    stem = channel.lower()
    if stem.startswith("accel"):
        return "accelerometer"
    if stem.startswith("gyro"):
        return "gyroscope"
    return None


def rms_window_samples(window_s: float, fs: float) -> int:
    """The odd window length W for ``window_s`` seconds: the odd integer nearest window_s * fs (ties up).

    Odd so the window is centred on its sample (an even window shifts the envelope by half a sample).
    """
    if window_s <= 0 or fs <= 0:
        raise ValueError(f"RMS window and fs must be > 0, got {window_s} s at {fs} Hz")
    return 2 * int(math.floor(window_s * fs / 2.0)) + 1


def _mapping(value: Any, key: str) -> Mapping[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise EmgSettingsError(f"{key}: must be a mapping of settings, got {type(value).__name__}")
    return value


def _number(section: Mapping[str, Any], name: str, prefix: str, *, default: float | None = None,
            required: bool = False) -> float:
    if name not in section or section[name] is None:
        if required or default is None:
            raise EmgSettingsError(f"{prefix}.{name}: missing; give a number")
        return float(default)
    value = section[name]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise EmgSettingsError(f"{prefix}.{name}: must be a finite number, got {value!r}")
    return float(value)


def _integer(section: Mapping[str, Any], name: str, prefix: str, *, default: int) -> int:
    value = section.get(name, default)
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, float) and value.is_integer():
            return int(value)
        raise EmgSettingsError(f"{prefix}.{name}: must be an integer, got {value!r}")
    return int(value)


def _boolean(section: Mapping[str, Any], name: str, prefix: str, *, default: bool) -> bool:
    value = section.get(name, default)
    if not isinstance(value, bool):
        raise EmgSettingsError(f"{prefix}.{name}: must be true or false, got {value!r}")
    return value


def _channel_ref(value: Any, key: str) -> ChannelRef:
    if not isinstance(value, Mapping) or not {"unit", "channel"} <= set(value):
        raise EmgSettingsError(f"{key}: must be a mapping {{unit: A, channel: EMG_CH1_24BIT}}, got {value!r}")
    unit, channel = value["unit"], value["channel"]
    if not isinstance(unit, str) or not unit:
        raise EmgSettingsError(f"{key}.unit: must be a non-empty unit label as in trials.csv, got {unit!r}")
    if not isinstance(channel, str) or not channel:
        raise EmgSettingsError(f"{key}.channel: must be a channel stem such as EMG_CH1_24BIT, got {channel!r}")
    return ChannelRef(unit=unit, channel=channel)


def _channel_map(value: Any, key: str) -> dict[str, ChannelRef]:
    if not isinstance(value, Mapping) or not value:
        raise EmgSettingsError(f"{key}: must map each muscle to {{unit, channel}}, got {value!r}")
    refs = {str(muscle): _channel_ref(ref, f"{key}.{muscle}") for muscle, ref in value.items()}
    seen: dict[tuple[str, str], str] = {}
    for muscle, ref in refs.items():
        if (ref.unit, ref.channel) in seen:
            raise EmgSettingsError(f"{key}.{muscle}: unit {ref.unit} channel {ref.channel} is already mapped to "
                                   f"{seen[(ref.unit, ref.channel)]}; each muscle needs its own channel")
        seen[(ref.unit, ref.channel)] = muscle
    return refs

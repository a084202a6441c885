"""What the Shimmer reader returns: one export file as arrays with units."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


class DataError(ValueError):
    """Input data (an export, a sheet, a trial, a signal) that cannot be used: the base of the project's data errors.

    The EMG stage marks a participant unusable for these and only these; anything else is a bug and
    propagates with its traceback. A ValueError, so callers that catch ValueError keep working.
    """


class ShimmerFormatError(DataError):
    """A Shimmer export that cannot be read; the message names the file, the line and the problem."""


@dataclass(frozen=True)
class Channel:
    """One signal column: values in ``unit`` (ExG channels always in mV after reading)."""

    name: str  # channel stem without device prefix and CAL/UNCAL suffix, e.g. "EMG_CH1_24BIT"
    column: str  # the column name exactly as in the file
    unit: str  # unit after reading (e.g. "mV"); for UNCAL ExG converted with the gain
    source_unit: str  # unit as written in the file's units row (e.g. "no_units")
    calibrated: bool  # True for _CAL columns in the file
    values: np.ndarray
    filled: np.ndarray | None = None  # True where an empty cell was filled by interpolation (None: none was)


@dataclass(frozen=True)
class Gap:
    """Dropped packets: samples missing between two consecutive rows."""

    after_sample: int  # index of the last row before the gap
    time_s: float  # time of that row, from the file's start
    missing_samples: int


@dataclass(frozen=True)
class Recording:
    """One Shimmer export file."""

    path: Path
    variant: str  # "consensys" | "shimmercapture"
    device: str  # device-name prefix, e.g. "Shimmer_B64E"
    delimiter: str
    timestamp_column: str  # e.g. "TimestampSync_Unix_CAL"
    timestamps_ms: np.ndarray  # as in the file (Unix ms); for formatted stamps, parsed to Unix ms
    sampling_rate_hz: float  # matched to the 32768/N grid
    start_unix_ms: float
    channels: dict[str, Channel]  # keyed by channel stem (Channel.name)
    gaps: tuple[Gap, ...] = ()
    warnings: tuple[str, ...] = field(default=())

    @property
    def n_samples(self) -> int:
        return len(self.timestamps_ms)

    @property
    def duration_s(self) -> float:
        return float((self.timestamps_ms[-1] - self.timestamps_ms[0]) / 1000.0) if self.n_samples else 0.0

    @property
    def time_s(self) -> np.ndarray:
        """Seconds from the first sample, from the timestamps (gaps included)."""
        return (self.timestamps_ms - self.timestamps_ms[0]) / 1000.0

    def channel(self, stem: str) -> Channel:
        """The channel whose stem is ``stem``; a clear error when the file lacks it."""
        if stem in self.channels:
            return self.channels[stem]
        raise ShimmerFormatError(
            f"{self.path}: no channel {stem!r} in this file (it has {sorted(self.channels)}); "
            "fix the channel_map in config/config.yaml or check the unit's export settings"
        )

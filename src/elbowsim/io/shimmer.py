"""Reader for Shimmer3 CSV exports (Consensys and the older ShimmerCapture layout): ``read_export``, ``describe``.

The header is read by ``elbowsim.io.shimmer_header``, the numeric block by ``elbowsim.io.shimmer_data``
(one ``pandas.read_csv`` call, so reading costs little more than the parse itself); this module puts
them together into a ``Recording`` on a checked time base. The variants accepted and the refusals are
listed in docs/shimmer-reader.md.
"""

from __future__ import annotations

import numbers
import re
import warnings
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from elbowsim.io.device import EXG_FULL_SCALE, EXG_GAINS, EXG_VREF_MV
from elbowsim.io.recording import Channel, Gap, Recording, ShimmerFormatError
from elbowsim.io.shimmer_data import (
    check_timestamps,
    comma_decimal_suspected,
    decimal_mark_of,
    formatted_stamps_ms,
    numeric_column,
    parse_block,
    repair_missing,
    trim_data,
)
from elbowsim.io.shimmer_header import (
    DELIMITER_NAMES,
    SHIMMERCAPTURE_EXG,
    Header,
    HeaderColumn,
    Source,
    format_error,
    read_header,
)
from elbowsim.io.timebase import Timebase, TimebaseError, estimate_timebase, grid_times_ms

__all__ = [
    "EXG_GAINS",
    "ShimmerWarning",
    "describe",
    "exg_counts_to_mV",
    "is_exg_stem",
    "read_export",
]

_EXG_STEM = re.compile(r"^(?:EMG|ECG|ExG\d|Test_CHIP\d)_.+_(24|16)BIT$", re.IGNORECASE)
# Unix ms below this (1973) are clocks counting from power-on, not wall time.
_MIN_UNIX_MS = 1e11
_SHIMMERCAPTURE_UNITS = {"mSecs": "ms", "mVolts": "mV"}


class ShimmerWarning(UserWarning):
    """Something in an export was repaired (a truncated last line, missing values)."""


def is_exg_stem(stem: str) -> bool:
    """True for ExG signal channels (EMG/ECG/ExG/test-signal, 16 or 24 bit), not status bytes."""
    return _EXG_STEM.match(stem) is not None


def exg_counts_to_mV(counts: np.ndarray, *, gain: float, bits: int) -> np.ndarray:
    """ADS1292R counts to mV: counts * (2420 / gain) / (2^(bits-1) - 1)."""
    if bits not in EXG_FULL_SCALE:
        raise ValueError(f"ExG resolution must be 16 or 24 bits, got {bits}")
    return np.asarray(counts, dtype=float) * (EXG_VREF_MV / gain) / EXG_FULL_SCALE[bits]


def _check_gain(gain: float | None) -> float | None:
    if gain is None:
        return None
    if isinstance(gain, bool) or not isinstance(gain, numbers.Real) or gain not in EXG_GAINS:
        raise ValueError(
            f"gain: must be one of the Shimmer3 ExG gains {list(EXG_GAINS)} (the cohort's `gain` in "
            f"config/config.yaml), got {gain!r}"
        )
    return float(gain)


def _check_expected_rate(rate: float | None) -> float | None:
    if rate is None:
        return None
    if isinstance(rate, bool) or not isinstance(rate, numbers.Real) or not np.isfinite(rate) or rate <= 0:
        raise ValueError(
            f"expected_rate_hz: must be a positive number of Hz (the cohort's `sampling_rate_hz` in "
            f"config/config.yaml), got {rate!r}"
        )
    return float(rate)


def _check_counts(header: Header, col: HeaderColumn, values: np.ndarray, filled: np.ndarray | None) -> None:
    """ADC counts are whole numbers: a fraction means the column holds something else (mV under a units
    row that says counts), and converting it with the gain would scale it wrongly."""
    read = values if filled is None else np.where(filled, np.round(values), values)
    fractional = np.flatnonzero(read != np.round(read))
    if len(fractional):
        row = int(fractional[0])
        raise format_error(
            header.path,
            header.n_header_lines + 1 + row,
            f"column {col.name!r} is UNCAL (its units row says ADC counts, {col.source_unit!r}) but holds "
            f"{len(fractional)} non-integer value(s), first {float(values[row])!r}: the values are not counts "
            "(mV under a counts header?). Re-export the file, or fix its units row and column suffix (_CAL, mV)",
        )


def _channel(header: Header, col: HeaderColumn, values: np.ndarray, gain: float | None,
             filled: np.ndarray | None = None) -> Channel:
    unit = _SHIMMERCAPTURE_UNITS.get(col.source_unit, col.source_unit)
    exg = is_exg_stem(col.stem) or (
        header.variant == "shimmercapture" and SHIMMERCAPTURE_EXG.match(col.stem)
    )
    if exg and col.calibrated and unit != "mV":
        raise format_error(
            header.path,
            header.n_header_lines,
            f"calibrated ExG column {col.name!r} has unit {col.source_unit!r}; Shimmer writes mV",
        )
    if exg and not col.calibrated:
        if gain is None:
            raise format_error(
                header.path,
                header.n_header_lines,
                f"ExG column {col.name!r} is UNCAL (ADC counts) and no gain was given to convert it to mV: set the "
                f"cohort's `gain` in config/config.yaml (one of {list(EXG_GAINS)}; the ExG gain configured in "
                "Consensys) or pass --gain to elbowsim inspect",
            )
        _check_counts(header, col, values, filled)
        bits = 16 if col.stem.upper().endswith("16BIT") else 24
        values = exg_counts_to_mV(values, gain=gain, bits=bits)
        unit = "mV"
    return Channel(
        name=col.stem,
        column=col.name,
        unit=unit,
        source_unit=col.source_unit,
        calibrated=col.calibrated,
        values=values,
        filled=filled,
    )


def _read_body(
    header: Header,
    source: Source,
    *,
    gain: float | None,
    required_channels: Sequence[str],
    expected_rate_hz: float | None,
) -> Recording:
    stems = [c.stem for c in header.columns]
    missing_channels = [c for c in required_channels if c not in stems]
    if missing_channels:
        raise format_error(
            header.path,
            2,
            f"channel(s) {missing_channels} required by the configuration are missing; the file has {stems}. "
            "Fix the cohort's channel_map in config/config.yaml or check which unit this file belongs to",
        )
    notes = list(header.warnings)
    end, trim_notes = trim_data(header, source)
    notes += trim_notes
    frame = parse_block(header, source, end, ".")
    if comma_decimal_suspected(header, frame):
        decimal = decimal_mark_of(header, source.whole()[header.data_offset : end])
        frame = parse_block(header, source, end, decimal)
    stamps, timebase = _timebase(header, frame, expected_rate_hz)

    channels: dict[str, Channel] = {}
    for col in header.columns:
        values = numeric_column(header, frame, col)
        values, filled, note = repair_missing(header, col, values, stamps)
        if note:
            notes.append(note)
        channels[col.stem] = _channel(header, col, values, gain, filled)
    for note in notes:
        warnings.warn(note, ShimmerWarning, stacklevel=3)
    return Recording(
        path=header.path,
        variant=header.variant,
        device=header.device,
        delimiter=header.delimiter,
        timestamp_column=header.timestamp.name,
        timestamps_ms=stamps,
        sampling_rate_hz=timebase.sampling_rate_hz,
        start_unix_ms=_start_unix_ms(header, frame, stamps),
        channels=channels,
        gaps=timebase.gaps,
        warnings=tuple(notes),
    )


def _timebase(header: Header, frame: pd.DataFrame, expected_rate_hz: float | None) -> tuple[np.ndarray, Timebase]:
    """The checked timestamps (ms) and the sampling clock they come from."""
    formatted = header.timestamp.stem == "Timestamp_FormattedUnix"
    if formatted:
        stamps = formatted_stamps_ms(header, frame)
    else:
        stamps = numeric_column(header, frame, header.timestamp)
    check_timestamps(header, stamps, repeats_allowed=formatted)
    try:
        timebase = estimate_timebase(
            stamps, quantum_ms=1.0 if formatted else 0.0, prefer_rate_hz=expected_rate_hz
        )
    except TimebaseError as exc:
        raise format_error(header.path, None, f"{header.timestamp.name}: {exc}") from exc
    if formatted:
        # Millisecond text repeats and skips: time comes from the rate, the stamps only place it.
        grid = grid_times_ms(stamps, timebase)
        worst = float(np.max(np.abs(grid - stamps)))
        if worst > 2.0 + 1e-3 * (stamps[-1] - stamps[0]) / 1000.0:
            row = int(np.argmax(np.abs(grid - stamps)))
            raise format_error(
                header.path,
                header.n_header_lines + 1 + row,
                f"the formatted timestamps stray {worst:.3g} ms from a {timebase.sampling_rate_hz:.6g} Hz grid; "
                "they do not describe a steady Shimmer sampling clock",
            )
        stamps = grid
    rate = timebase.sampling_rate_hz
    if expected_rate_hz is not None and abs(rate - expected_rate_hz) > 5e-3 * expected_rate_hz:
        raise format_error(
            header.path,
            None,
            f"sampled at {rate:.6g} Hz (from its timestamps) but the configuration expects {expected_rate_hz:g} Hz "
            "(the cohort's `sampling_rate_hz` in config/config.yaml); fix the configuration or re-record at that rate",
        )
    return stamps, timebase


def _start_unix_ms(header: Header, frame: pd.DataFrame, stamps: np.ndarray) -> float:
    """Wall-clock time of the first sample; from the wall-clock column when the stamps count from power-on."""
    start = float(stamps[0])
    if start >= _MIN_UNIX_MS:
        return start
    if header.start_clock is not None:
        clock = numeric_column(header, frame, header.start_clock)
        if np.isfinite(clock[0]) and clock[0] >= _MIN_UNIX_MS:
            return float(clock[0])
    return float("nan")


def read_export(
    path: str | Path,
    *,
    gain: float | None = None,
    required_channels: Sequence[str] = (),
    expected_rate_hz: float | None = None,
) -> Recording:
    """Read one Shimmer3 CSV export (``.csv`` or ``.csv.gz``).

    ``gain`` converts UNCAL ExG counts to mV (required when the file holds any);
    ``required_channels`` are channel stems (e.g. ``EMG_CH1_24BIT``) the file must have;
    ``expected_rate_hz`` refuses a file sampled at another rate. Raises ShimmerFormatError naming
    the file, the line and the problem; repairs (a truncated last line, missing values)
    are reported with ShimmerWarning and in ``Recording.warnings``.
    """
    path = Path(path)
    gain = _check_gain(gain)
    expected_rate_hz = _check_expected_rate(expected_rate_hz)
    if isinstance(required_channels, str):
        required_channels = (required_channels,)
    source = Source(path)
    header = read_header(path, source.head)
    return _read_body(
        header,
        source,
        gain=gain,
        required_channels=tuple(required_channels),
        expected_rate_hz=expected_rate_hz,
    )


def _iso_utc(unix_ms: float) -> str | None:
    if not np.isfinite(unix_ms):
        return None
    return (
        datetime.fromtimestamp(unix_ms / 1000.0, tz=UTC)
        .isoformat(timespec="milliseconds")
        .replace("+00:00", "Z")
    )


def _gap_dict(gap: Gap) -> dict[str, Any]:
    return {"after_sample": gap.after_sample, "time_s": gap.time_s, "missing_samples": gap.missing_samples}


def describe(
    path: str | Path,
    *,
    gain: float | None = None,
    required_channels: Sequence[str] = (),
    expected_rate_hz: float | None = None,
) -> dict[str, Any]:
    """What ``elbowsim inspect`` reports for one file; never raises for a bad file.

    Keys: file, ok, variant, device, delimiter, timestamp_column, sampling_rate_hz, n_samples,
    duration_s, start_time (ISO 8601 UTC or None), channels (list of {name, unit, calibrated,
    column, source_unit}), gaps (list of {after_sample, time_s, missing_samples}), problems and
    warnings (lists of strings). ``ok`` is False when the file would be refused by read_export.
    """
    path = Path(path)
    report: dict[str, Any] = {
        "file": str(path),
        "ok": False,
        "variant": None,
        "device": None,
        "delimiter": None,
        "timestamp_column": None,
        "sampling_rate_hz": None,
        "n_samples": None,
        "duration_s": None,
        "start_time": None,
        "channels": [],
        "gaps": [],
        "problems": [],
        "warnings": [],
    }
    try:
        gain = _check_gain(gain)
        expected_rate_hz = _check_expected_rate(expected_rate_hz)
        source = Source(path)
        header = read_header(path, source.head)
        report.update(_header_report(header))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ShimmerWarning)
            recording = _read_body(
                header,
                source,
                gain=gain,
                required_channels=tuple(required_channels),
                expected_rate_hz=expected_rate_hz,
            )
    except (ShimmerFormatError, ValueError) as exc:
        report["problems"].append(str(exc))
        return report
    except Exception as exc:  # inspect must report every file, whatever breaks
        report["problems"].append(f"{path}: unexpected {type(exc).__name__} while reading: {exc}")
        return report
    report.update(_recording_report(recording))
    return report


def _header_report(header: Header) -> dict[str, Any]:
    """What the header alone tells (reported even when the data block is refused)."""
    return {
        "variant": header.variant,
        "device": header.device,
        "delimiter": DELIMITER_NAMES.get(header.delimiter, header.delimiter),
        "timestamp_column": header.timestamp.name,
        "channels": [
            {"name": c.stem, "unit": c.source_unit, "calibrated": c.calibrated, "column": c.name,
             "source_unit": c.source_unit}
            for c in header.columns
        ],
    }


def _recording_report(recording: Recording) -> dict[str, Any]:
    return {
        "ok": True,
        "sampling_rate_hz": recording.sampling_rate_hz,
        "n_samples": recording.n_samples,
        "duration_s": recording.duration_s,
        "start_time": _iso_utc(recording.start_unix_ms),
        "channels": [
            {"name": c.name, "unit": c.unit, "calibrated": c.calibrated, "column": c.column,
             "source_unit": c.source_unit}
            for c in recording.channels.values()
        ],
        "gaps": [_gap_dict(g) for g in recording.gaps],
        "warnings": list(recording.warnings),
    }

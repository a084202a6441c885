"""Reader for Shimmer3 CSV exports (Consensys and the older ShimmerCapture layout).

The header lines are checked by hand; the numeric block is parsed with one ``pandas.read_csv``
call (C engine) and validated with vectorised checks, so reading costs little more than the
parse itself. See the README's section "Reading Shimmer exports" for the variants accepted and the refusals.
"""

from __future__ import annotations

import gzip
import io
import numbers
import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from elbowsim.io.device import EXG_FULL_SCALE, EXG_GAINS, EXG_VREF_MV
from elbowsim.io.recording import Channel, Gap, Recording, ShimmerFormatError
from elbowsim.io.timebase import TimebaseError, estimate_timebase, grid_times_ms

__all__ = [
    "EXG_GAINS",
    "ShimmerWarning",
    "describe",
    "exg_counts_to_mV",
    "is_exg_stem",
    "read_export",
]


# Timestamp stems in order of preference: synchronised Unix ms, Unix ms, formatted text, then the
# streaming clocks (device ms since start, PC Unix ms).
TIMESTAMP_STEMS = (
    "TimestampSync_Unix",
    "Timestamp_FormattedUnix",
    "Timestamp_Unix",
    "System_Timestamp",
    "Timestamp",
)
_TIMESTAMP_PREFERENCE = (
    "TimestampSync_Unix",
    "Timestamp_Unix",
    "Timestamp_FormattedUnix",
    "Timestamp",
    "System_Timestamp",
)
FORMATTED_STAMP_PATTERN = "%Y/%m/%d %H:%M:%S.%f"
_EXG_STEM = re.compile(r"^(?:EMG|ECG|ExG\d|Test_CHIP\d)_.+_(24|16)BIT$", re.IGNORECASE)
_SHIMMERCAPTURE_EXG = re.compile(r"^(?:EMG|ECG|ExG)", re.IGNORECASE)
_SPREADSHEET_TIME = re.compile(r"^\d{1,2}:\d{2}(?:\.\d+)?$")
# Unix ms below this (1973) are clocks counting from power-on, not wall time.
_MIN_UNIX_MS = 1e11
_NA_VALUES = ["", "NaN", "nan"]
_SHIMMERCAPTURE_UNITS = {"mSecs": "ms", "mVolts": "mV"}
_DELIMITER_NAMES = {"\t": "tab", ",": "comma", ";": "semicolon"}


class ShimmerWarning(UserWarning):
    """Something in an export was repaired (a truncated last line, an isolated missing value)."""


@dataclass
class _Column:
    index: int  # position in the row
    name: str  # as in the file
    stem: str
    calibrated: bool
    source_unit: str


@dataclass
class _Header:
    path: Path
    variant: str
    delimiter: str
    device: str
    n_header_lines: int
    n_fields: int  # non-empty names in the header
    timestamp: _Column
    start_clock: _Column | None  # a wall-clock column when the main stamps count from power-on
    columns: list[_Column]  # signal columns kept as channels
    data_offset: int  # byte offset of the first data line
    warnings: list[str] = field(default_factory=list)


# ---------------------------------------------------------------------------------------------
# Small pure helpers others may call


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


# ---------------------------------------------------------------------------------------------
# Header


def _error(path: Path, line: int | None, problem: str) -> ShimmerFormatError:
    where = f"{path}: line {line}: " if line is not None else f"{path}: "
    return ShimmerFormatError(where + problem)


_HEAD_BYTES = 1 << 18  # the header of any real export fits in far less
_TAIL_BYTES = 1 << 16


class _Source:
    """The file's bytes: the head and tail read eagerly, the whole only when needed.

    Plain files are handed to pandas by path so that the numeric block is read once; gzip files
    are decompressed into memory.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self._whole: bytes | None = None
        try:
            with path.open("rb") as handle:
                self.head = handle.read(_HEAD_BYTES)
                self.size = handle.seek(0, 2)
                if self.head[:2] == b"\x1f\x8b":
                    handle.seek(0)
                    self._whole = self._gunzip(handle.read())
                    self.size = len(self._whole)
                    self.head = self._whole[:_HEAD_BYTES]
                    self.tail = self._whole[-_TAIL_BYTES:]
                else:
                    handle.seek(max(0, self.size - _TAIL_BYTES))
                    self.tail = handle.read()
        except OSError as exc:
            raise ShimmerFormatError(f"{path}: cannot read the file ({exc.strerror or exc})") from exc
        if self.size == 0 or not self.head.strip():
            raise _error(path, None, "the file is empty; re-export it from Consensys")

    def _gunzip(self, data: bytes) -> bytes:
        try:
            return gzip.decompress(data)
        except (OSError, EOFError) as exc:
            raise ShimmerFormatError(
                f"{self.path}: the gzip stream is damaged ({exc}); re-compress the export"
            ) from exc

    @property
    def in_memory(self) -> bool:
        return self._whole is not None

    def whole(self) -> bytes:
        if self._whole is None:
            try:
                self._whole = self.path.read_bytes()
            except OSError as exc:
                raise ShimmerFormatError(
                    f"{self.path}: cannot read the file ({exc.strerror or exc})"
                ) from exc
        return self._whole

    @property
    def tail_offset(self) -> int:
        return self.size - len(self.tail)


def _header_lines(raw: bytes, path: Path, count: int) -> tuple[list[str], int]:
    """The first ``count`` lines as text (line ending removed) and the byte offset after them."""
    lines: list[str] = []
    offset = 0
    for number in range(1, count + 1):
        end = raw.find(b"\n", offset)
        chunk = raw[offset:] if end < 0 else raw[offset:end]
        try:
            text = chunk.decode("ascii")
        except UnicodeDecodeError:
            try:
                text = chunk.decode("utf-8")
            except UnicodeDecodeError as exc:
                raise _error(
                    path, number, "is not text (not ASCII/UTF-8); this is not a Shimmer CSV export"
                ) from exc
        if end < 0 and len(raw) >= _HEAD_BYTES:
            raise _error(
                path, number, f"is longer than {_HEAD_BYTES // 1024} KB; this is not a Shimmer header"
            )
        lines.append(text.rstrip("\r"))
        if end < 0:
            offset = len(raw)
            break
        offset = end + 1
    return lines, offset


def _split(line: str, delimiter: str) -> list[str]:
    cells = line.split(delimiter)
    if cells and cells[-1].strip() == "":
        cells = cells[:-1]  # the trailing delimiter Shimmer writes on every line
    return cells


def _strip_cal_suffix(name: str) -> tuple[str, bool] | None:
    if name.endswith("_CAL"):
        return name[: -len("_CAL")], True
    if name.endswith("_UNCAL"):
        return name[: -len("_UNCAL")], False
    return None


def _timestamp_stem(base: str) -> tuple[str, str] | None:
    """(device, stem) when ``base`` (a name without _CAL) ends with a timestamp stem."""
    for stem in TIMESTAMP_STEMS:
        if base == stem:
            return "", stem
        if base.endswith("_" + stem):
            return base[: -len(stem) - 1], stem
    return None


def _looks_like_consensys_names(line: str) -> str | None:
    """The delimiter if ``line`` is a row of Consensys column names."""
    for delimiter in ("\t", ",", ";"):
        cells = [c.strip().strip('"') for c in _split(line, delimiter)]
        if len(cells) >= 2 and all(_strip_cal_suffix(c) for c in cells):
            return delimiter
    return None


def _parse_sep_line(line: str) -> str | None:
    # Not .strip(): an unquoted "sep=<TAB>" would lose its delimiter.
    match = re.fullmatch(r'\ufeff?"?sep=(.)"?[ ]*', line, flags=re.DOTALL)
    return match.group(1) if match else None


def _read_header(path: Path, raw: bytes) -> _Header:
    lines, _ = _header_lines(raw, path, 4)
    first = lines[0]
    delimiter = _parse_sep_line(first)
    if delimiter is not None:
        return _consensys_header(path, raw, delimiter)
    capture = _shimmercapture_delimiter(lines)
    if capture is not None:
        return _shimmercapture_header(path, raw, capture)
    names_delimiter = _looks_like_consensys_names(first)
    if names_delimiter is not None:
        detail = ""
        data_lines, _ = _header_lines(raw, path, 3)
        if len(data_lines) == 3:
            cells = _split(data_lines[2], names_delimiter)
            if cells and _SPREADSHEET_TIME.match(cells[0].strip()):
                detail = f"; its timestamps are written as {cells[0].strip()!r} (line 3), a spreadsheet's rendering"
        raise _error(
            path,
            1,
            "this looks like a Consensys export re-saved by a spreadsheet program: line 1 holds the column "
            "names but the '\"sep=...\"' line Consensys writes first is missing"
            f"{detail}. Spreadsheets drop columns and round timestamps; export the trial again from "
            "Consensys and use that file unchanged",
        )
    shown = first if len(first) <= 60 else first[:57] + "..."
    raise _error(
        path,
        1,
        f"no Shimmer header: found {shown!r}; expected '\"sep=\\t\"' or '\"sep=,\"' (Consensys export) or the "
        "four-row ShimmerCapture header (device, names, RAW/CAL, units). Is this a Shimmer CSV export?",
    )


def _consensys_header(path: Path, raw: bytes, delimiter: str) -> _Header:
    if delimiter not in _DELIMITER_NAMES:
        raise _error(
            path, 1, f"unknown separator {delimiter!r} in the sep= line; Consensys writes tab or comma"
        )
    lines, offset = _header_lines(raw, path, 3)
    if len(lines) < 3:
        raise _error(
            path,
            len(lines) + 1,
            "the header ends early: expected a names row (line 2) and a units row (line 3)",
        )
    names = [c.strip() for c in _split(lines[1], delimiter)]
    units = [c.strip() for c in _split(lines[2], delimiter)]
    if not names or any(n == "" for n in names):
        raise _error(path, 2, "the names row has an empty column name; the header is damaged")
    if len(units) != len(names):
        raise _error(
            path,
            3,
            f"the units row has {len(units)} entries but the names row has {len(names)}; the header is damaged",
        )
    parsed: list[tuple[str, bool]] = []
    for position, name in enumerate(names, start=1):
        split = _strip_cal_suffix(name)
        if split is None:
            raise _error(
                path,
                2,
                f"column {position} {name!r} does not end in _CAL or _UNCAL, so this is not a Consensys names row "
                "(unknown header)",
            )
        parsed.append(split)

    found = [(i, _timestamp_stem(base)) for i, (base, _) in enumerate(parsed)]
    stamps = {ts[1]: i for i, ts in found if ts is not None and parsed[i][1]}
    chosen = next((s for s in _TIMESTAMP_PREFERENCE if s in stamps), None)
    if chosen is None:
        raise _error(
            path,
            2,
            "no calibrated timestamp column: expected a name ending in one of "
            + ", ".join(f"{s}_CAL" for s in _TIMESTAMP_PREFERENCE),
        )
    ts_index = stamps[chosen]
    device_result = _timestamp_stem(parsed[ts_index][0])
    assert device_result is not None
    device = device_result[0]
    prefix = device + "_" if device else ""

    def column(i: int) -> _Column:
        base, calibrated = parsed[i]
        if prefix and not base.startswith(prefix):
            raise _error(
                path,
                2,
                f"column {names[i]!r} does not start with the device name {device!r} of the timestamp column; "
                "one file per device is expected",
            )
        return _Column(i, names[i], base[len(prefix) :], calibrated, units[i])

    timestamp = column(ts_index)
    start_clock = None
    if chosen == "Timestamp" and "System_Timestamp" in stamps:
        start_clock = column(stamps["System_Timestamp"])
    signal = [column(i) for i, ts in found if ts is None]
    by_stem: dict[str, _Column] = {}
    for col in signal:
        previous = by_stem.get(col.stem)
        # Consensys can export CAL and UNCAL of the same channel side by side: keep CAL.
        if previous is None or (col.calibrated and not previous.calibrated):
            by_stem[col.stem] = col
    return _Header(
        path=path,
        variant="consensys",
        delimiter=delimiter,
        device=device,
        n_header_lines=3,
        n_fields=len(names),
        timestamp=timestamp,
        start_clock=start_clock,
        columns=sorted(by_stem.values(), key=lambda c: c.index),
        data_offset=offset,
    )


def _shimmercapture_delimiter(lines: list[str]) -> str | None:
    if len(lines) < 4:
        return None
    for delimiter in (",", "\t", ";"):
        kinds = [c.strip() for c in _split(lines[2], delimiter)]
        if len(kinds) >= 2 and all(k in ("RAW", "CAL") for k in kinds):
            return delimiter
    return None


def _shimmercapture_header(path: Path, raw: bytes, delimiter: str) -> _Header:
    lines, offset = _header_lines(raw, path, 4)
    devices, names, kinds, units = ([c.strip() for c in _split(line, delimiter)] for line in lines)
    n = len(kinds)
    for number, row in ((1, devices), (2, names), (4, units)):
        if len(row) != n:
            raise _error(
                path,
                number,
                f"has {len(row)} entries but the RAW/CAL row (line 3) has {n}; the header is damaged",
            )
    device_names = sorted({d for d in devices if d})
    if len(device_names) != 1:
        raise _error(path, 1, f"expected one device id for every column, found {device_names or 'none'}")
    columns: dict[str, _Column] = {}
    for i in range(n):
        stem = re.sub(r"\s+", "_", names[i])
        if not stem:
            raise _error(path, 2, f"column {i + 1} has no name; the header is damaged")
        col = _Column(i, names[i], stem, kinds[i] == "CAL", units[i])
        previous = columns.get(stem)
        if previous is None or (col.calibrated and not previous.calibrated):
            columns[stem] = col  # RAW and CAL sit side by side: keep CAL
    timestamp = columns.pop("Timestamp", None)
    if timestamp is None or not timestamp.calibrated:
        raise _error(path, 2, "no CAL 'Timestamp' column; re-export from ShimmerCapture with calibrated data")
    start_clock = None
    for clock in ("System_Timestamp", "System_Time_Stamp"):
        candidate = columns.pop(clock, None)
        if candidate is not None and candidate.calibrated:
            start_clock = candidate
    for col in columns.values():
        if _SHIMMERCAPTURE_EXG.match(col.stem) and not col.calibrated:
            raise _error(
                path,
                3,
                f"ExG column {col.name!r} is RAW only; its resolution is not recorded in this layout, so it "
                "cannot be converted to mV. Re-export with CAL data",
            )
    return _Header(
        path=path,
        variant="shimmercapture",
        delimiter=delimiter,
        device=device_names[0],
        n_header_lines=4,
        n_fields=n,
        timestamp=timestamp,
        start_clock=start_clock,
        columns=sorted(columns.values(), key=lambda c: c.index),
        data_offset=offset,
    )


# ---------------------------------------------------------------------------------------------
# Data block


def _trim_data(header: _Header, source: _Source) -> tuple[int, list[str]]:
    """End (byte offset) of the data block without trailing blank lines or a truncated last line."""
    notes: list[str] = []
    tail, base = source.tail, source.tail_offset
    end = source.size
    ends_with_newline = tail.endswith(b"\n")
    while end > header.data_offset and tail[end - base - 1 : end - base] in (b"\n", b"\r", b" "):
        end -= 1
    if end <= header.data_offset:
        raise _error(header.path, header.n_header_lines + 1, "no data rows after the header")
    newline = tail.rfind(b"\n", 0, end - base)
    if newline < 0 and base > 0:  # a last line longer than the tail: look in the whole file
        start = source.whole().rfind(b"\n", 0, end) + 1
    else:
        start = base + newline + 1
    start = max(start, header.data_offset)
    last_bytes = source.whole()[start:end] if start < base else tail[start - base : end - base]
    last = last_bytes.decode("ascii", errors="replace")
    cells = last.split(header.delimiter)
    ends_with_delimiter = last.endswith(header.delimiter)
    if ends_with_delimiter:
        cells = cells[:-1]
    if len(cells) < header.n_fields or not (ends_with_newline or ends_with_delimiter):
        last_number = header.n_header_lines + 1 + source.whole().count(b"\n", header.data_offset, start)
        reason = (
            f"has {len(cells)} of {header.n_fields} fields"
            if len(cells) < header.n_fields
            else "ends without a line ending, so its last number may be cut"
        )
        notes.append(
            f"{header.path}: line {last_number}: the last line is truncated ({reason}); it was dropped"
        )
        end = start
        if end <= header.data_offset:
            raise _error(header.path, last_number, "the only data row is truncated; no data left")
    elif source.size - end <= 2 and tail[end - base :] in (b"", b"\n", b"\r\n"):
        end = source.size  # just the final line ending: the file can be parsed as it is
    return end, notes


_DECIMAL_COMMA_CELL = re.compile(r"^\s*[-+]?\d+,\d+(?:[eE][-+]?\d+)?\s*$")


def _comma_decimal_suspected(header: _Header, frame: pd.DataFrame) -> bool:
    """A text column whose first non-number looks like '5,27' (possible only without ',' delimiter)."""
    if header.delimiter == ",":
        return False
    for col in [header.timestamp, *header.columns]:
        series = frame[col.index]
        if pd.api.types.is_numeric_dtype(series.dtype):
            continue
        bad = pd.to_numeric(series, errors="coerce").isna() & series.notna()
        if bad.any() and _DECIMAL_COMMA_CELL.match(str(series[bad].iloc[0])):
            return True
    return False


def _decimal_mark_of(header: _Header, data: bytes) -> str:
    """',' when every number uses a decimal comma; refuse a mix of '.' and ','."""
    line = header.n_header_lines + 1 + data.count(b"\n", 0, max(0, data.find(b",")))
    if b"." in data:
        raise _error(
            header.path,
            line,
            "a comma appears inside a number while other cells use '.', so the decimal mark is ambiguous; "
            "re-export with '.' as the decimal symbol (Windows region settings) or fix the file",
        )
    return ","


def _reads_by_path(source: _Source, end: int) -> bool:
    return not source.in_memory and end == source.size


def _read_csv(header: _Header, source: _Source, end: int, options: dict[str, Any]) -> pd.DataFrame:
    if not _reads_by_path(source, end):
        return pd.read_csv(io.BytesIO(source.whole()[header.data_offset : end]), **options)
    return pd.read_csv(source.path, skiprows=header.n_header_lines, compression=None, **options)


def _parse_block(header: _Header, source: _Source, end: int, decimal: str) -> pd.DataFrame:
    # One spare column takes the trailing delimiter (or an extra field, which is then refused).
    options: dict[str, Any] = dict(
        sep=header.delimiter,
        header=None,
        names=list(range(header.n_fields + 1)),
        index_col=False,
        engine="c",
        decimal=decimal,
        skip_blank_lines=False,
        keep_default_na=False,
        na_values=_NA_VALUES,
    )
    # pandas silently drops the surplus of a too-long FIRST row (index_col=False): check it here.
    first_end = source.head.find(b"\n", header.data_offset)
    first = source.head[header.data_offset : first_end if first_end >= 0 else len(source.head)]
    first_fields = _split(first.decode("ascii", errors="replace").rstrip("\r"), header.delimiter)
    if len(first_fields) > header.n_fields:
        raise _error(header.path, header.n_header_lines + 1, _too_many_fields(header, len(first_fields)))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", pd.errors.ParserWarning)
            frame = _read_csv(header, source, end, options)
    except pd.errors.ParserWarning as exc:
        raise _error(header.path, None, f"the data rows do not match the header: {exc}") from exc
    except pd.errors.ParserError as exc:
        match = re.search(r"line (\d+), saw (\d+)", str(exc))
        if match is None:
            raise _error(header.path, None, f"the data cannot be parsed: {exc}") from exc
        # pandas counts the skipped header lines when it reads the file itself, not from a buffer.
        line = int(match.group(1)) + (0 if _reads_by_path(source, end) else header.n_header_lines)
        text = source.whole().split(b"\n", line)[line - 1]
        seen = len(_split(text.decode("ascii", errors="replace").rstrip("\r"), header.delimiter))
        raise _error(header.path, line, _too_many_fields(header, seen)) from exc
    except UnicodeDecodeError as exc:
        raise _error(
            header.path, None, f"the data is not ASCII text ({exc.reason}); not a Shimmer export"
        ) from exc
    extra = frame[header.n_fields]
    if extra.notna().any():
        row = int(np.flatnonzero(extra.notna().to_numpy())[0])
        raise _error(
            header.path, header.n_header_lines + 1 + row, _too_many_fields(header, header.n_fields + 1)
        )
    return frame


def _too_many_fields(header: _Header, seen: int) -> str:
    text = f"has {seen} fields but the header names {header.n_fields} columns"
    if header.delimiter == ",":
        text += (
            "; with ',' as the delimiter this usually means a comma decimal mark (e.g. '5,27'), which is "
            "ambiguous. Re-export with '.' as the decimal symbol or with tab as the delimiter"
        )
    return text


def _numeric_column(header: _Header, frame: pd.DataFrame, col: _Column) -> np.ndarray:
    series = frame[col.index]
    if not pd.api.types.is_numeric_dtype(series.dtype):
        coerced = pd.to_numeric(series, errors="coerce")
        bad = coerced.isna().to_numpy() & series.notna().to_numpy()
        row = int(np.flatnonzero(bad)[0])
        cell = str(series.iloc[row])
        hint = ""
        if _SPREADSHEET_TIME.match(cell.strip()):
            hint = " (a spreadsheet program writes times like this when it re-saves a file; re-export from Consensys)"
        raise _error(
            header.path,
            header.n_header_lines + 1 + row,
            f"non-numeric cell {cell!r} in column {col.name!r}{hint}",
        )
    # A copy: pandas hands out read-only views that would also keep the whole table alive.
    values = np.array(series.to_numpy(dtype=float), dtype=float, copy=True)
    infinite = np.isinf(values)
    if infinite.any():
        row = int(np.flatnonzero(infinite)[0])
        raise _error(header.path, header.n_header_lines + 1 + row, f"infinite value in column {col.name!r}")
    return values


def _formatted_stamps_ms(header: _Header, frame: pd.DataFrame) -> np.ndarray:
    series = frame[header.timestamp.index].astype("string")
    parsed = pd.to_datetime(series, format=FORMATTED_STAMP_PATTERN, errors="coerce")
    bad = parsed.isna().to_numpy()
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        cell = series.iloc[row]
        hint = ""
        if isinstance(cell, str) and _SPREADSHEET_TIME.match(cell.strip()):
            hint = "; a spreadsheet program writes times like this when it re-saves a file, re-export from Consensys"
        raise _error(
            header.path,
            header.n_header_lines + 1 + row,
            f"timestamp {cell!r} in column {header.timestamp.name!r} is not 'yyyy/mm/dd hh:mm:ss.000'{hint}",
        )
    return ((parsed - pd.Timestamp("1970-01-01")) / pd.Timedelta(milliseconds=1)).to_numpy(dtype=float)


def _check_timestamps(header: _Header, stamps: np.ndarray, *, repeats_allowed: bool) -> None:
    missing = np.isnan(stamps)
    if missing.any():
        row = int(np.flatnonzero(missing)[0])
        raise _error(
            header.path,
            header.n_header_lines + 1 + row,
            f"the timestamp ({header.timestamp.name!r}) is empty (a blank or damaged line)",
        )
    steps = np.diff(stamps)
    bad = steps < 0 if repeats_allowed else steps <= 0
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        line = header.n_header_lines + 2 + i
        if steps[i] == 0:
            problem = f"duplicated timestamp: {float(stamps[i + 1])!r} ms, the same as line {line - 1}"
        else:
            problem = (
                f"timestamps go backwards: {float(stamps[i + 1])!r} ms is {-float(steps[i]):.6g} ms before "
                f"line {line - 1}"
            )
        raise _error(
            header.path,
            line,
            problem + " (rows appended twice, or files concatenated?); timestamps must increase",
        )


def _repair_missing(
    header: _Header, col: _Column, values: np.ndarray, stamps: np.ndarray
) -> tuple[np.ndarray, str | None]:
    """Interpolate an isolated missing value; refuse a run of two or more."""
    missing = np.isnan(values)
    if not missing.any():
        return values, None
    rows = np.flatnonzero(missing)
    first_line = header.n_header_lines + 1
    starts = missing & ~np.concatenate(([False], missing[:-1]))
    ends = missing & ~np.concatenate((missing[1:], [False]))
    lengths = np.flatnonzero(ends) - np.flatnonzero(starts) + 1
    if lengths.max() >= 2:
        k = int(np.argmax(lengths >= 2))
        start = int(np.flatnonzero(starts)[k])
        raise _error(
            header.path,
            first_line + start,
            f"{int(lengths[k])} consecutive missing (empty or NaN) values in column {col.name!r}, lines "
            f"{first_line + start}-{first_line + start + int(lengths[k]) - 1}; a run of missing samples cannot be "
            "filled without inventing signal: re-export the file or cut the trial before the damage",
        )
    if len(rows) == len(values):
        raise _error(header.path, first_line, f"column {col.name!r} holds no values")
    good = ~missing
    values = values.copy()
    values[missing] = np.interp(stamps[missing], stamps[good], values[good])
    shown = ", ".join(str(first_line + r) for r in rows[:5]) + (" ..." if len(rows) > 5 else "")
    return values, (
        f"{header.path}: column {col.name!r}: {len(rows)} isolated missing value(s) (line(s) {shown}) "
        "filled by linear interpolation between their neighbours"
    )


def _channel(header: _Header, col: _Column, values: np.ndarray, gain: float | None) -> Channel:
    unit = _SHIMMERCAPTURE_UNITS.get(col.source_unit, col.source_unit)
    exg = is_exg_stem(col.stem) or (
        header.variant == "shimmercapture" and _SHIMMERCAPTURE_EXG.match(col.stem)
    )
    if exg and col.calibrated and unit != "mV":
        raise _error(
            header.path,
            header.n_header_lines,
            f"calibrated ExG column {col.name!r} has unit {col.source_unit!r}; Shimmer writes mV",
        )
    if exg and not col.calibrated:
        if gain is None:
            raise _error(
                header.path,
                header.n_header_lines,
                f"ExG column {col.name!r} is UNCAL (ADC counts) and no gain was given to convert it to mV: set the "
                f"cohort's `gain` in config/config.yaml (one of {list(EXG_GAINS)}; the ExG gain configured in "
                "Consensys) or pass --gain to elbowsim inspect",
            )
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
    )


def _read_body(
    header: _Header,
    source: _Source,
    *,
    gain: float | None,
    required_channels: Sequence[str],
    expected_rate_hz: float | None,
) -> Recording:
    stems = [c.stem for c in header.columns]
    missing_channels = [c for c in required_channels if c not in stems]
    if missing_channels:
        raise _error(
            header.path,
            2,
            f"channel(s) {missing_channels} required by the configuration are missing; the file has {stems}. "
            "Fix the cohort's channel_map in config/config.yaml or check which unit this file belongs to",
        )
    notes = list(header.warnings)
    end, trim_notes = _trim_data(header, source)
    notes += trim_notes
    frame = _parse_block(header, source, end, ".")
    if _comma_decimal_suspected(header, frame):
        decimal = _decimal_mark_of(header, source.whole()[header.data_offset : end])
        frame = _parse_block(header, source, end, decimal)

    formatted = header.timestamp.stem == "Timestamp_FormattedUnix"
    if formatted:
        stamps = _formatted_stamps_ms(header, frame)
    else:
        stamps = _numeric_column(header, frame, header.timestamp)
    _check_timestamps(header, stamps, repeats_allowed=formatted)
    try:
        timebase = estimate_timebase(
            stamps, quantum_ms=1.0 if formatted else 0.0, prefer_rate_hz=expected_rate_hz
        )
    except TimebaseError as exc:
        raise _error(header.path, None, f"{header.timestamp.name}: {exc}") from exc
    if formatted:
        # Millisecond text repeats and skips: time comes from the rate, the stamps only place it.
        grid = grid_times_ms(stamps, timebase)
        worst = float(np.max(np.abs(grid - stamps)))
        if worst > 2.0 + 1e-3 * (stamps[-1] - stamps[0]) / 1000.0:
            row = int(np.argmax(np.abs(grid - stamps)))
            raise _error(
                header.path,
                header.n_header_lines + 1 + row,
                f"the formatted timestamps stray {worst:.3g} ms from a {timebase.sampling_rate_hz:.6g} Hz grid; "
                "they do not describe a steady Shimmer sampling clock",
            )
        stamps = grid
    rate = timebase.sampling_rate_hz
    if expected_rate_hz is not None and abs(rate - expected_rate_hz) > 5e-3 * expected_rate_hz:
        raise _error(
            header.path,
            None,
            f"sampled at {rate:.6g} Hz (from its timestamps) but the configuration expects {expected_rate_hz:g} Hz "
            "(the cohort's `sampling_rate_hz` in config/config.yaml); fix the configuration or re-record at that rate",
        )

    channels: dict[str, Channel] = {}
    for col in header.columns:
        values = _numeric_column(header, frame, col)
        values, note = _repair_missing(header, col, values, stamps)
        if note:
            notes.append(note)
        channels[col.stem] = _channel(header, col, values, gain)

    start = float(stamps[0])
    if start < _MIN_UNIX_MS:
        start = float("nan")
        if header.start_clock is not None:
            clock = _numeric_column(header, frame, header.start_clock)
            if np.isfinite(clock[0]) and clock[0] >= _MIN_UNIX_MS:
                start = float(clock[0])
    for note in notes:
        warnings.warn(note, ShimmerWarning, stacklevel=3)
    return Recording(
        path=header.path,
        variant=header.variant,
        device=header.device,
        delimiter=header.delimiter,
        timestamp_column=header.timestamp.name,
        timestamps_ms=stamps,
        sampling_rate_hz=rate,
        start_unix_ms=start,
        channels=channels,
        gaps=timebase.gaps,
        warnings=tuple(notes),
    )


# ---------------------------------------------------------------------------------------------
# Public entry points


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
    the file, the line and the problem; repairs (a truncated last line, an isolated missing value)
    are reported with ShimmerWarning and in ``Recording.warnings``.
    """
    path = Path(path)
    gain = _check_gain(gain)
    expected_rate_hz = _check_expected_rate(expected_rate_hz)
    if isinstance(required_channels, str):
        required_channels = (required_channels,)
    source = _Source(path)
    header = _read_header(path, source.head)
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
        source = _Source(path)
        header = _read_header(path, source.head)
        report.update(
            variant=header.variant,
            device=header.device,
            delimiter=_DELIMITER_NAMES.get(header.delimiter, header.delimiter),
            timestamp_column=header.timestamp.name,
            channels=[
                {
                    "name": c.stem,
                    "unit": c.source_unit,
                    "calibrated": c.calibrated,
                    "column": c.name,
                    "source_unit": c.source_unit,
                }
                for c in header.columns
            ],
        )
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
    report.update(
        ok=True,
        sampling_rate_hz=recording.sampling_rate_hz,
        n_samples=recording.n_samples,
        duration_s=recording.duration_s,
        start_time=_iso_utc(recording.start_unix_ms),
        channels=[
            {
                "name": c.name,
                "unit": c.unit,
                "calibrated": c.calibrated,
                "column": c.column,
                "source_unit": c.source_unit,
            }
            for c in recording.channels.values()
        ],
        gaps=[_gap_dict(g) for g in recording.gaps],
        warnings=list(recording.warnings),
    )
    return report

"""The numeric block of a Shimmer3 export: one ``pandas.read_csv`` call (C engine), then vectorised checks.

Trailing blank lines and a truncated last line are trimmed (reported), a decimal comma is detected,
cells are checked (numbers, finite, timestamps increasing) and missing values are filled by
interpolation (reported and masked, like dropped packets); anything worse is refused naming the file and line.
"""

from __future__ import annotations

import io
import re
import warnings
from typing import Any

import numpy as np
import pandas as pd

from elbowsim.io.shimmer_header import (
    SPREADSHEET_TIME,
    Header,
    HeaderColumn,
    Source,
    format_error,
    split_cells,
)

FORMATTED_STAMP_PATTERN = "%Y/%m/%d %H:%M:%S.%f"
_NA_VALUES = ["", "NaN", "nan"]


def trim_data(header: Header, source: Source) -> tuple[int, list[str]]:
    """End (byte offset) of the data block without trailing blank lines or a truncated last line."""
    notes: list[str] = []
    tail, base = source.tail, source.tail_offset
    end = source.size
    ends_with_newline = tail.endswith(b"\n")
    while end > header.data_offset and tail[end - base - 1 : end - base] in (b"\n", b"\r", b" "):
        end -= 1
    if end <= header.data_offset:
        raise format_error(header.path, header.n_header_lines + 1, "no data rows after the header")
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
            raise format_error(header.path, last_number, "the only data row is truncated; no data left")
    elif source.size - end <= 2 and tail[end - base :] in (b"", b"\n", b"\r\n"):
        end = source.size  # just the final line ending: the file can be parsed as it is
    return end, notes


_DECIMAL_COMMA_CELL = re.compile(r"^\s*[-+]?\d+,\d+(?:[eE][-+]?\d+)?\s*$")


def comma_decimal_suspected(header: Header, frame: pd.DataFrame) -> bool:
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


def decimal_mark_of(header: Header, data: bytes) -> str:
    """',' when every number uses a decimal comma; refuse a mix of '.' and ','."""
    line = header.n_header_lines + 1 + data.count(b"\n", 0, max(0, data.find(b",")))
    if b"." in data:
        raise format_error(
            header.path,
            line,
            "a comma appears inside a number while other cells use '.', so the decimal mark is ambiguous; "
            "re-export with '.' as the decimal symbol (Windows region settings) or fix the file",
        )
    return ","


def _reads_by_path(source: Source, end: int) -> bool:
    return not source.in_memory and end == source.size


def _read_csv(header: Header, source: Source, end: int, options: dict[str, Any]) -> pd.DataFrame:
    if not _reads_by_path(source, end):
        return pd.read_csv(io.BytesIO(source.whole()[header.data_offset : end]), **options)
    return pd.read_csv(source.path, skiprows=header.n_header_lines, compression=None, **options)


def parse_block(header: Header, source: Source, end: int, decimal: str) -> pd.DataFrame:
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
    first_fields = split_cells(first.decode("ascii", errors="replace").rstrip("\r"), header.delimiter)
    if len(first_fields) > header.n_fields:
        raise format_error(header.path, header.n_header_lines + 1, _too_many_fields(header, len(first_fields)))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", pd.errors.ParserWarning)
            frame = _read_csv(header, source, end, options)
    except pd.errors.ParserWarning as exc:
        raise format_error(header.path, None, f"the data rows do not match the header: {exc}") from exc
    except pd.errors.ParserError as exc:
        match = re.search(r"line (\d+), saw (\d+)", str(exc))
        if match is None:
            raise format_error(header.path, None, f"the data cannot be parsed: {exc}") from exc
        # pandas counts the skipped header lines when it reads the file itself, not from a buffer.
        line = int(match.group(1)) + (0 if _reads_by_path(source, end) else header.n_header_lines)
        text = source.whole().split(b"\n", line)[line - 1]
        seen = len(split_cells(text.decode("ascii", errors="replace").rstrip("\r"), header.delimiter))
        raise format_error(header.path, line, _too_many_fields(header, seen)) from exc
    except UnicodeDecodeError as exc:
        raise format_error(
            header.path, None, f"the data is not ASCII text ({exc.reason}); not a Shimmer export"
        ) from exc
    extra = frame[header.n_fields]
    if extra.notna().any():
        row = int(np.flatnonzero(extra.notna().to_numpy())[0])
        raise format_error(
            header.path, header.n_header_lines + 1 + row, _too_many_fields(header, header.n_fields + 1)
        )
    return frame


def _too_many_fields(header: Header, seen: int) -> str:
    text = f"has {seen} fields but the header names {header.n_fields} columns"
    if header.delimiter == ",":
        text += (
            "; with ',' as the delimiter this usually means a comma decimal mark (e.g. '5,27'), which is "
            "ambiguous. Re-export with '.' as the decimal symbol or with tab as the delimiter"
        )
    return text


def numeric_column(header: Header, frame: pd.DataFrame, col: HeaderColumn) -> np.ndarray:
    series = frame[col.index]
    if not pd.api.types.is_numeric_dtype(series.dtype):
        coerced = pd.to_numeric(series, errors="coerce")
        bad = coerced.isna().to_numpy() & series.notna().to_numpy()
        row = int(np.flatnonzero(bad)[0])
        cell = str(series.iloc[row])
        hint = ""
        if SPREADSHEET_TIME.match(cell.strip()):
            hint = " (a spreadsheet program writes times like this when it re-saves a file; re-export from Consensys)"
        raise format_error(
            header.path,
            header.n_header_lines + 1 + row,
            f"non-numeric cell {cell!r} in column {col.name!r}{hint}",
        )
    # A copy: pandas hands out read-only views that would also keep the whole table alive.
    values = np.array(series.to_numpy(dtype=float), dtype=float, copy=True)
    infinite = np.isinf(values)
    if infinite.any():
        row = int(np.flatnonzero(infinite)[0])
        raise format_error(header.path, header.n_header_lines + 1 + row, f"infinite value in column {col.name!r}")
    return values


def formatted_stamps_ms(header: Header, frame: pd.DataFrame) -> np.ndarray:
    series = frame[header.timestamp.index].astype("string")
    parsed = pd.to_datetime(series, format=FORMATTED_STAMP_PATTERN, errors="coerce")
    bad = parsed.isna().to_numpy()
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        cell = series.iloc[row]
        hint = ""
        if isinstance(cell, str) and SPREADSHEET_TIME.match(cell.strip()):
            hint = "; a spreadsheet program writes times like this when it re-saves a file, re-export from Consensys"
        raise format_error(
            header.path,
            header.n_header_lines + 1 + row,
            f"timestamp {cell!r} in column {header.timestamp.name!r} is not 'yyyy/mm/dd hh:mm:ss.000'{hint}",
        )
    return ((parsed - pd.Timestamp("1970-01-01")) / pd.Timedelta(milliseconds=1)).to_numpy(dtype=float)


def check_timestamps(header: Header, stamps: np.ndarray, *, repeats_allowed: bool) -> None:
    missing = np.isnan(stamps)
    if missing.any():
        row = int(np.flatnonzero(missing)[0])
        raise format_error(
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
        raise format_error(
            header.path,
            line,
            problem + " (rows appended twice, or files concatenated?); timestamps must increase",
        )


def repair_missing(
    header: Header, col: HeaderColumn, values: np.ndarray, stamps: np.ndarray
) -> tuple[np.ndarray, np.ndarray | None, str | None]:
    """Interpolate missing (empty or NaN) values in time; return the values, the mask of filled samples
    (None when nothing was missing) and a note. Empty cells are treated exactly like dropped packets:
    filled, counted, and left to the data-quality policy (``elbowsim.emg.policy``), which drops the
    cycles holding too many of them. A column without any value is refused."""
    missing = np.isnan(values)
    if not missing.any():
        return values, None, None
    first_line = header.n_header_lines + 1
    if missing.all():
        raise format_error(header.path, first_line, f"column {col.name!r} holds no values")
    rows = np.flatnonzero(missing)
    starts = missing & ~np.concatenate(([False], missing[:-1]))
    ends = missing & ~np.concatenate((missing[1:], [False]))
    lengths = np.flatnonzero(ends) - np.flatnonzero(starts) + 1
    good = ~missing
    values = values.copy()
    values[missing] = np.interp(stamps[missing], stamps[good], values[good])
    shown = ", ".join(str(first_line + r) for r in rows[:5]) + (" ..." if len(rows) > 5 else "")
    return values, missing, (
        f"{header.path}: column {col.name!r}: {len(rows)} missing value(s) in {len(lengths)} run(s), longest "
        f"{int(lengths.max())} (line(s) {shown}), filled by linear interpolation between their neighbours"
    )

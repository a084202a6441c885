"""Header of a Shimmer3 CSV export: which layout (Consensys or ShimmerCapture), delimiter, device and columns.

The header lines are checked by hand, with an error naming the file, the line and the problem; the
numeric block that follows is parsed by ``elbowsim.io.shimmer_data``.
"""

from __future__ import annotations

import gzip
import re
import zlib
from dataclasses import dataclass, field
from pathlib import Path

from elbowsim.io.recording import ShimmerFormatError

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
SHIMMERCAPTURE_EXG = re.compile(r"^(?:EMG|ECG|ExG)", re.IGNORECASE)
SPREADSHEET_TIME = re.compile(r"^\d{1,2}:\d{2}(?:\.\d+)?$")
DELIMITER_NAMES = {"\t": "tab", ",": "comma", ";": "semicolon"}


@dataclass
class HeaderColumn:
    index: int  # position in the row
    name: str  # as in the file
    stem: str
    calibrated: bool
    source_unit: str


@dataclass
class Header:
    path: Path
    variant: str
    delimiter: str
    device: str
    n_header_lines: int
    n_fields: int  # non-empty names in the header
    timestamp: HeaderColumn
    start_clock: HeaderColumn | None  # a wall-clock column when the main stamps count from power-on
    columns: list[HeaderColumn]  # signal columns kept as channels
    data_offset: int  # byte offset of the first data line
    warnings: list[str] = field(default_factory=list)


def format_error(path: Path, line: int | None, problem: str) -> ShimmerFormatError:
    where = f"{path}: line {line}: " if line is not None else f"{path}: "
    return ShimmerFormatError(where + problem)


_HEAD_BYTES = 1 << 18  # the header of any real export fits in far less
_TAIL_BYTES = 1 << 16


class Source:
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
            raise format_error(path, None, "the file is empty; re-export it from Consensys")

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


def read_head(path: Path, size: int = _HEAD_BYTES) -> bytes:
    """The first ``size`` bytes of an export, decompressed when gzipped (only as far as needed: checking
    a header does not read the data)."""
    try:
        with path.open("rb") as handle:
            magic = handle.read(2)
            handle.seek(0)
            if magic != b"\x1f\x8b":
                return handle.read(size)
            with gzip.GzipFile(fileobj=handle) as stream:
                return stream.read(size)
    except (EOFError, gzip.BadGzipFile, zlib.error) as exc:
        raise ShimmerFormatError(f"{path}: the gzip stream is damaged ({exc}); re-compress the export") from exc
    except OSError as exc:
        raise ShimmerFormatError(f"{path}: cannot read the file ({exc.strerror or exc})") from exc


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
                raise format_error(
                    path, number, "is not text (not ASCII/UTF-8); this is not a Shimmer CSV export"
                ) from exc
        if end < 0 and len(raw) >= _HEAD_BYTES:
            raise format_error(
                path, number, f"is longer than {_HEAD_BYTES // 1024} KB; this is not a Shimmer header"
            )
        lines.append(text.rstrip("\r"))
        if end < 0:
            offset = len(raw)
            break
        offset = end + 1
    return lines, offset


def split_cells(line: str, delimiter: str) -> list[str]:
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
        cells = [c.strip().strip('"') for c in split_cells(line, delimiter)]
        if len(cells) >= 2 and all(_strip_cal_suffix(c) for c in cells):
            return delimiter
    return None


def _parse_sep_line(line: str) -> str | None:
    # Not .strip(): an unquoted "sep=<TAB>" would lose its delimiter.
    match = re.fullmatch(r'\ufeff?"?sep=(.)"?[ ]*', line, flags=re.DOTALL)
    return match.group(1) if match else None


def read_header(path: Path, raw: bytes) -> Header:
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
            cells = split_cells(data_lines[2], names_delimiter)
            if cells and SPREADSHEET_TIME.match(cells[0].strip()):
                detail = f"; its timestamps are written as {cells[0].strip()!r} (line 3), a spreadsheet's rendering"
        raise format_error(
            path,
            1,
            "this looks like a Consensys export re-saved by a spreadsheet program: line 1 holds the column "
            "names but the '\"sep=...\"' line Consensys writes first is missing"
            f"{detail}. Spreadsheets drop columns and round timestamps; export the trial again from "
            "Consensys and use that file unchanged",
        )
    shown = first if len(first) <= 60 else first[:57] + "..."
    raise format_error(
        path,
        1,
        f"no Shimmer header: found {shown!r}; expected '\"sep=\\t\"' or '\"sep=,\"' (Consensys export) or the "
        "four-row ShimmerCapture header (device, names, RAW/CAL, units). Is this a Shimmer CSV export?",
    )


def _consensys_rows(path: Path, raw: bytes, delimiter: str) -> tuple[list[str], list[str], int]:
    """The names and units rows (lines 2 and 3) and the byte offset of the data."""
    if delimiter not in DELIMITER_NAMES:
        raise format_error(
            path, 1, f"unknown separator {delimiter!r} in the sep= line; Consensys writes tab or comma"
        )
    lines, offset = _header_lines(raw, path, 3)
    if len(lines) < 3:
        raise format_error(
            path,
            len(lines) + 1,
            "the header ends early: expected a names row (line 2) and a units row (line 3)",
        )
    names = [c.strip() for c in split_cells(lines[1], delimiter)]
    units = [c.strip() for c in split_cells(lines[2], delimiter)]
    if not names or any(n == "" for n in names):
        raise format_error(path, 2, "the names row has an empty column name; the header is damaged")
    if len(units) != len(names):
        raise format_error(
            path,
            3,
            f"the units row has {len(units)} entries but the names row has {len(names)}; the header is damaged",
        )
    return names, units, offset


def _consensys_names(path: Path, names: list[str]) -> list[tuple[str, bool]]:
    """(name without _CAL/_UNCAL, calibrated) for every column."""
    parsed: list[tuple[str, bool]] = []
    for position, name in enumerate(names, start=1):
        split = _strip_cal_suffix(name)
        if split is None:
            raise format_error(
                path,
                2,
                f"column {position} {name!r} does not end in _CAL or _UNCAL, so this is not a Consensys names row "
                "(unknown header)",
            )
        parsed.append(split)
    return parsed


def _consensys_header(path: Path, raw: bytes, delimiter: str) -> Header:
    names, units, offset = _consensys_rows(path, raw, delimiter)
    parsed = _consensys_names(path, names)
    found = [(i, _timestamp_stem(base)) for i, (base, _) in enumerate(parsed)]
    stamps = {ts[1]: i for i, ts in found if ts is not None and parsed[i][1]}
    chosen = next((s for s in _TIMESTAMP_PREFERENCE if s in stamps), None)
    if chosen is None:
        raise format_error(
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

    def column(i: int) -> HeaderColumn:
        base, calibrated = parsed[i]
        if prefix and not base.startswith(prefix):
            raise format_error(
                path,
                2,
                f"column {names[i]!r} does not start with the device name {device!r} of the timestamp column; "
                "one file per device is expected",
            )
        return HeaderColumn(i, names[i], base[len(prefix) :], calibrated, units[i])

    start_clock = None
    if chosen == "Timestamp" and "System_Timestamp" in stamps:
        start_clock = column(stamps["System_Timestamp"])
    return Header(
        path=path,
        variant="consensys",
        delimiter=delimiter,
        device=device,
        n_header_lines=3,
        n_fields=len(names),
        timestamp=column(ts_index),
        start_clock=start_clock,
        columns=_calibrated_first([column(i) for i, ts in found if ts is None]),
        data_offset=offset,
    )


def _calibrated_first(signal: list[HeaderColumn]) -> list[HeaderColumn]:
    """One column per stem, in file order: Consensys can export CAL and UNCAL side by side, keep CAL."""
    by_stem: dict[str, HeaderColumn] = {}
    for col in signal:
        previous = by_stem.get(col.stem)
        if previous is None or (col.calibrated and not previous.calibrated):
            by_stem[col.stem] = col
    return sorted(by_stem.values(), key=lambda c: c.index)


def _shimmercapture_delimiter(lines: list[str]) -> str | None:
    if len(lines) < 4:
        return None
    for delimiter in (",", "\t", ";"):
        kinds = [c.strip() for c in split_cells(lines[2], delimiter)]
        if len(kinds) >= 2 and all(k in ("RAW", "CAL") for k in kinds):
            return delimiter
    return None


def _shimmercapture_header(path: Path, raw: bytes, delimiter: str) -> Header:
    lines, offset = _header_lines(raw, path, 4)
    devices, names, kinds, units = ([c.strip() for c in split_cells(line, delimiter)] for line in lines)
    n = len(kinds)
    for number, row in ((1, devices), (2, names), (4, units)):
        if len(row) != n:
            raise format_error(
                path,
                number,
                f"has {len(row)} entries but the RAW/CAL row (line 3) has {n}; the header is damaged",
            )
    device_names = sorted({d for d in devices if d})
    if len(device_names) != 1:
        raise format_error(path, 1, f"expected one device id for every column, found {device_names or 'none'}")
    columns: dict[str, HeaderColumn] = {}
    for i in range(n):
        stem = re.sub(r"\s+", "_", names[i])
        if not stem:
            raise format_error(path, 2, f"column {i + 1} has no name; the header is damaged")
        col = HeaderColumn(i, names[i], stem, kinds[i] == "CAL", units[i])
        previous = columns.get(stem)
        if previous is None or (col.calibrated and not previous.calibrated):
            columns[stem] = col  # RAW and CAL sit side by side: keep CAL
    timestamp = columns.pop("Timestamp", None)
    if timestamp is None or not timestamp.calibrated:
        raise format_error(path, 2, "no CAL 'Timestamp' column; re-export from ShimmerCapture with calibrated data")
    start_clock = None
    for clock in ("System_Timestamp", "System_Time_Stamp"):
        candidate = columns.pop(clock, None)
        if candidate is not None and candidate.calibrated:
            start_clock = candidate
    for col in columns.values():
        if SHIMMERCAPTURE_EXG.match(col.stem) and not col.calibrated:
            raise format_error(
                path,
                3,
                f"ExG column {col.name!r} is RAW only; its resolution is not recorded in this layout, so it "
                "cannot be converted to mV. Re-export with CAL data",
            )
    return Header(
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

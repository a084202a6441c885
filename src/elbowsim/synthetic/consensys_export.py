"""Writing the simulated recordings as Consensys exports: Java number formatting, tab-separated CSV, gzip."""

from __future__ import annotations

import gzip
import io
import math
from collections.abc import Sequence
from decimal import Decimal

import numpy as np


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

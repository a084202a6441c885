"""Writing result tables: tidy CSV, fixed float format, written atomically."""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

# 12 significant digits: far below any physical precision here, and stable across BLAS builds.
FLOAT_FORMAT = "%.12g"


def write_table(table: pd.DataFrame, path: str | os.PathLike[str]) -> None:
    """Write ``table`` as CSV without index; a crash never leaves a half-written file at ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".partial")
    table.to_csv(tmp, index=False, float_format=FLOAT_FORMAT, lineterminator="\n")
    os.replace(tmp, path)


def read_table(path: str | os.PathLike[str]) -> pd.DataFrame:
    return pd.read_csv(path, keep_default_na=True)

"""Writing result tables: tidy CSV, fixed float format, written atomically."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd

# 12 significant digits: far below any physical precision here, and stable across BLAS builds.
FLOAT_FORMAT = "%.12g"


def _formatted_floats(table: pd.DataFrame) -> pd.DataFrame:
    """``table`` with its NumPy float columns as the text ``to_csv(float_format=FLOAT_FORMAT)`` writes (NaN
    empty): the same bytes, written two to three times faster (pandas formats floats one call at a time
    when given a float_format; the uncertainty stage's wide tables have millions)."""
    floats = [i for i, dtype in enumerate(table.dtypes) if isinstance(dtype, np.dtype) and dtype.kind == "f"]
    if not floats:
        return table
    out = table.copy(deep=False)
    for i in floats:
        out.isetitem(i, ["" if v != v else FLOAT_FORMAT % v for v in table.iloc[:, i].to_numpy().tolist()])
    return out


def write_table(table: pd.DataFrame, path: str | os.PathLike[str]) -> None:
    """Write ``table`` as CSV without index, floats as :data:`FLOAT_FORMAT`; a crash never leaves a
    half-written file at ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".partial")
    _formatted_floats(table).to_csv(tmp, index=False, float_format=FLOAT_FORMAT, lineterminator="\n")
    os.replace(tmp, path)


def read_table(path: str | os.PathLike[str]) -> pd.DataFrame:
    return pd.read_csv(path, keep_default_na=True)

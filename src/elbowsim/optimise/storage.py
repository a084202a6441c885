"""Activations and forces as OpenSim Storage files (.sto, version 1), one pair per criterion and method,
with the layout OpenSim Static Optimization writes: a time column, then one column per muscle.

Frames without a solution (infeasible) are left out: OpenSim's Storage reads NaN as 0, which would turn
"no solution" into "no activation".
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

QUANTITIES = {"activation": "activation", "force": "force_N"}


def storage_text(name: str, time_s: np.ndarray, columns: dict[str, np.ndarray]) -> str:
    """An OpenSim Storage file: header, ``endheader``, tab-separated rows; rows with a NaN are dropped."""
    labels = ["time", *columns]
    data = np.column_stack([np.asarray(time_s, dtype=float), *(np.asarray(v, dtype=float) for v in columns.values())])
    data = data[~np.isnan(data).any(axis=1)]
    header = f"{name}\nversion=1\nnRows={data.shape[0]}\nnColumns={data.shape[1]}\ninDegrees=no\nendheader\n"
    rows = "\n".join("\t".join(f"{x:.10g}" for x in row) for row in data)
    return header + "\t".join(labels) + "\n" + rows + "\n"


def storage_stem(criterion: str, method: str) -> str:
    """A file-name-safe stem for one criterion and method."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", f"{criterion}__{method}")


def write_storages(activations: pd.DataFrame, directory: str | Path) -> list[Path]:
    """``<criterion>__<method>_activation.sto`` and ``_force.sto`` (N) for every criterion and method of
    the activations table; muscles in table order. Returns the written paths."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for (criterion, method), group in activations.groupby(["criterion", "method"], sort=False):
        muscles = list(dict.fromkeys(group["muscle"]))
        for quantity, column in QUANTITIES.items():
            wide = group.pivot(index="time_s", columns="muscle", values=column)[muscles]
            path = directory / f"{storage_stem(criterion, method)}_{quantity}.sto"
            path.write_text(storage_text(f"{criterion} {method} {quantity}", wide.index.to_numpy(),
                                         {m: wide[m].to_numpy() for m in muscles}))
            written.append(path)
    return written

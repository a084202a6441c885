"""The model against an OpenSim model: geometry, fibre lengths and J1 activations every 10 deg.

Pure functions on the frames table (``elbowsim.model.frames``) and the activations table
(``elbowsim.optimise.solve``); the values are read on the flexion half of the cycle (the angle rising
from its minimum to its maximum) and interpolated linearly at each angle of the grid.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

GEOMETRY_COLUMNS = ("moment_arm_m", "mt_length_m", "fibre_length_norm", "passive_force_N")


def _flexion_half(table: pd.DataFrame, angle: pd.Series) -> pd.DataFrame:
    """Rows from the frame of the smallest angle to the frame of the largest."""
    per_time = angle.groupby(table["time_s"]).first().sort_index()
    start, stop = per_time.idxmin(), per_time.idxmax()
    lo, hi = min(start, stop), max(start, stop)
    return table[(table["time_s"] >= lo) & (table["time_s"] <= hi)]


def _at_angles(angle: np.ndarray, values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    order = np.argsort(angle, kind="stable")
    out = np.interp(grid, angle[order], values[order])
    return np.where((grid < angle.min() - 1e-9) | (grid > angle.max() + 1e-9), np.nan, out)


def geometry_by_angle(frames: pd.DataFrame, heads: Mapping[str, str] | None = None,
                      grid_deg: Sequence[float] = tuple(range(0, 131, 10))) -> pd.DataFrame:
    """Per angle of ``grid_deg`` and head: ``GEOMETRY_COLUMNS`` (long format: angle_deg, head, value columns).

    ``heads`` renames heads (e.g. {"biceps": "BIClong"}) so that two models' tables share their names.
    """
    grid = np.asarray(grid_deg, dtype=float)
    half = _flexion_half(frames, frames["angle_deg"])
    rows = []
    for head, part in half.groupby("head" if "head" in half else "muscle", sort=False):
        angle = part["angle_deg"].to_numpy(dtype=float)
        values = {c: _at_angles(angle, part[c].to_numpy(dtype=float), grid) for c in GEOMETRY_COLUMNS}
        name = (heads or {}).get(head, head)
        rows.append(pd.DataFrame({"angle_deg": grid, "head": name} | values))
    return pd.concat(rows, ignore_index=True)


def activations_by_angle(activations: pd.DataFrame, frames: pd.DataFrame, *, criterion: str = "sum_squared_activation",
                         method: str = "global", grid_deg: Sequence[float] = tuple(range(0, 131, 10))) -> pd.DataFrame:
    """Activations of ``criterion``/``method`` per angle of ``grid_deg`` (rows) and muscle (columns)."""
    sel = activations[(activations["criterion"] == criterion) & (activations["method"] == method)]
    if sel.empty:
        raise ValueError(f"activations have no rows for {criterion}/{method}")
    angle_of = frames.groupby("time_s")["angle_deg"].first()
    sel = sel.assign(angle_deg=sel["time_s"].map(angle_of))
    half = _flexion_half(sel, sel["angle_deg"])
    grid = np.asarray(grid_deg, dtype=float)
    out = {muscle: _at_angles(part["angle_deg"].to_numpy(dtype=float), part["activation"].to_numpy(dtype=float), grid)
           for muscle, part in half.groupby("muscle", sort=False)}
    return pd.DataFrame(out, index=pd.Index(grid, name="angle_deg"))


def compare_models(tables: Mapping[str, pd.DataFrame], reference: str) -> pd.DataFrame:
    """Side by side: each model's value and its difference from ``reference`` (same index and columns)."""
    base = tables[reference]
    parts = {}
    for label, table in tables.items():
        parts[label] = table
        if label != reference:
            parts[f"{label} - {reference}"] = table - base
    return pd.concat(parts, axis=1)

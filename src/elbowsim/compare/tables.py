"""The tables every comparison reads: column sets, solver statuses, argument checks, and the wide
time_s x muscle selections of the activations with undetermined rows left out.

A row is *solved* when its status is in :data:`SOLVED_STATUSES` (optimal, optimal_inaccurate,
local_optimum, zero_capacity) and a *frame* is solved when none of its rows has another status. Frames
not solved carry no trusted activation: they become NaN, and so do *undetermined* rows: ``zero_capacity``
rows and rows whose active capacity is below ``min_capacity_fraction`` * F0 (default
:data:`MIN_CAPACITY_FRACTION`; capacity from :func:`active_capacity_fraction`).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from typing import Any

import numpy as np
import pandas as pd

J1 = "sum_squared_activation"
# The one definition of a solved row, used by metrics, claims, the solver comparison and the figures.
# ``zero_capacity`` marks a muscle without active capacity in a solved frame (activation undetermined).
ZERO_CAPACITY_STATUS = "zero_capacity"
SOLVED_STATUSES = frozenset({"optimal", "optimal_inaccurate", "local_optimum", ZERO_CAPACITY_STATUS})
# The one determinacy threshold: a muscle's row is *undetermined* when its active capacity is below this
# fraction of F0 (there a force-based criterion can drive the activation to 1 for a few newtons). Used by
# the metrics, the claims (hence the criteria tests' input) and the shading of Figs. 4 and 5.
MIN_CAPACITY_FRACTION = 0.05

ACTIVATION_COLUMNS = ("criterion", "method", "time_s", "muscle", "activation", "force_N", "moment_Nm",
                      "status", "objective")
SUMMARY_COLUMNS = ("participant", "time_s", "muscle", "mean")
COHORT_COLUMNS = ("time_s", "muscle", "mean")


# ------------------------------------------------------------------------------ argument checks
# Checks of library arguments (the config schema checks the config file; these name the argument).

def check_number(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ValueError(f"{key}: must be a number, got {value!r}")
    value = float(value)
    if not np.isfinite(value):
        raise ValueError(f"{key}: must be finite, got {value}")
    return value


def check_positive(value: Any, key: str, *, allow_zero: bool = False) -> float:
    value = check_number(value, key)
    if value < 0 or (value == 0 and not allow_zero):
        raise ValueError(f"{key}: must be {'>= 0' if allow_zero else '> 0'}, got {value:g}")
    return value


def check_fraction(value: Any, key: str) -> float:
    value = check_number(value, key)
    if not 0 < value < 1:
        raise ValueError(f"{key}: must be between 0 and 1 (exclusive), got {value:g}")
    return value


def require_columns(table: pd.DataFrame, columns: Iterable[str], name: str) -> None:
    if not isinstance(table, pd.DataFrame):
        raise TypeError(f"{name}: expected a pandas DataFrame, got {type(table).__name__}")
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise ValueError(f"{name} table lacks columns {missing}; it has {list(table.columns)}. "
                         "Re-run the stage that writes it.")


# ------------------------------------------------------------------- criteria, statuses and selections

def criterion_order(names: Iterable[str]) -> list[str]:
    """J1 first, then Hill-Langmuir criteria by k, then anything else alphabetically."""
    def key(name: str) -> tuple[int, float, str]:
        if name == J1:
            return (0, 0.0, name)
        m = re.fullmatch(r"hill_langmuir_k(\d+(?:\.\d+)?)(.*)", name)
        if m:
            return (1, float(m.group(1)), m.group(2))
        return (2, 0.0, name)
    return sorted(dict.fromkeys(names), key=key)


def hill_criterion(k: int) -> str:
    """The criterion name the optimisation stage writes for J2 with Hill coefficient k."""
    return f"hill_langmuir_k{k}"


def solved_rows(status: pd.Series) -> pd.Series:
    """True where a row's status is one of :data:`SOLVED_STATUSES`."""
    return status.astype(str).isin(SOLVED_STATUSES)


def solved_frames(table: pd.DataFrame) -> pd.Series:
    """Per ``time_s`` of one method/criterion table: True when none of the frame's rows is unsolved."""
    return solved_rows(table["status"]).groupby(table["time_s"]).all().sort_index()


def check_capacity_fraction(value: Any) -> float:
    value = check_number(value, "min_capacity_fraction")
    if not 0 <= value < 1:
        raise ValueError(f"min_capacity_fraction: must be in [0, 1), got {value:g}")
    return value


def active_capacity_fraction(activations: pd.DataFrame, *, method: str = "global",
                             frames: pd.DataFrame | None = None) -> pd.DataFrame:
    """Active capacity / F0 per frame (index ``time_s``) and muscle (columns).

    From the model ``frames`` table (``active_capacity_N``, ``max_isometric_force_N``) when given. Otherwise
    recovered from the activations: in one frame the passive force is the same under every criterion, so
    capacity / F0 = (difference in ``normalised_force``) / (difference in activation) between the
    criteria with the lowest and highest activation; NaN where every criterion gives the same activation
    (or the table has no ``normalised_force``), 0 on ``zero_capacity`` rows.
    """
    if frames is not None:
        require_columns(frames, ("time_s", "muscle", "active_capacity_N", "max_isometric_force_N"), "model frames")
        # A muscle with heads has a row per head: its capacity and F0 are the heads' sums.
        per = frames.groupby(["time_s", "muscle"], sort=True)[["active_capacity_N", "max_isometric_force_N"]].sum()
        return (per["active_capacity_N"] / per["max_isometric_force_N"]).unstack("muscle").astype(float)
    sel = activations[activations["method"] == method]
    zero = (sel["status"].astype(str) == ZERO_CAPACITY_STATUS).groupby([sel["time_s"], sel["muscle"]]).any()
    if "normalised_force" not in sel.columns:
        out = pd.Series(np.nan, index=zero.index)
    else:
        ok = sel[solved_rows(sel["status"]) & np.isfinite(sel["activation"]) & np.isfinite(sel["normalised_force"])]
        g = ok.groupby(["time_s", "muscle"], sort=True)
        lo = ok.loc[g["activation"].idxmin()].set_index(["time_s", "muscle"])
        hi = ok.loc[g["activation"].idxmax()].set_index(["time_s", "muscle"])
        da = hi["activation"] - lo["activation"]
        out = ((hi["normalised_force"] - lo["normalised_force"]) / da).where(da > 1e-6).reindex(zero.index)
    return out.where(~zero, 0.0).unstack("muscle").astype(float).sort_index()


def low_capacity_table(activations: pd.DataFrame, *, method: str = "global",
                       min_capacity_fraction: float = MIN_CAPACITY_FRACTION,
                       frames: pd.DataFrame | None = None) -> pd.DataFrame:
    """time_s x muscle, True where the active capacity is known and < ``min_capacity_fraction`` * F0."""
    fraction = check_capacity_fraction(min_capacity_fraction)
    capacity = active_capacity_fraction(activations, method=method, frames=frames)
    return capacity.lt(fraction) & capacity.notna()


def determined_rows(table: pd.DataFrame, *, low_capacity: pd.DataFrame | None = None) -> pd.Series:
    """Rows whose value is trusted: the frame is solved, the muscle is not ``zero_capacity`` and (given
    ``low_capacity``, see :func:`low_capacity_table`) its active capacity is not below the threshold."""
    frame_ok = solved_rows(table["status"]).groupby(table["time_s"]).transform("all")
    ok = frame_ok & (table["status"].astype(str) != ZERO_CAPACITY_STATUS)
    if low_capacity is not None and not low_capacity.empty:
        low = low_capacity.stack()
        low = low[low]
        keys = pd.MultiIndex.from_arrays([table["time_s"].astype(float), table["muscle"]])
        low.index = pd.MultiIndex.from_arrays([low.index.get_level_values(0).astype(float),
                                               low.index.get_level_values(1)])
        ok = ok & ~pd.Series(keys.isin(low.index), index=table.index)
    return ok


def method_criterion_rows(activations: pd.DataFrame, method: str, criterion: str) -> pd.DataFrame:
    sel = activations[(activations["method"] == method) & (activations["criterion"] == criterion)]
    if sel.empty:
        raise ValueError(f"activations table has no rows for method {method!r} and criterion {criterion!r} "
                         f"(methods {sorted(activations['method'].unique())}, criteria "
                         f"{sorted(activations['criterion'].unique())}); check config methods and criteria")
    if sel.duplicated(["time_s", "muscle"]).any():
        raise ValueError(f"activations table has duplicate (time_s, muscle) rows for {method}/{criterion}")
    return sel


def predicted_table(activations: pd.DataFrame, *, method: str, criterion: str,
                    value: str = "activation", min_capacity_fraction: float = MIN_CAPACITY_FRACTION,
                    frames: pd.DataFrame | None = None, low_capacity: pd.DataFrame | None = None) -> pd.DataFrame:
    """Wide table time_s x muscle of one column (``activation``, ``normalised_force``, ``force_N``...)
    of one criterion; unsolved frames and undetermined rows (``zero_capacity`` or active capacity below
    ``min_capacity_fraction`` * F0, capacity from ``frames`` or recovered from ``activations``) are NaN.
    ``low_capacity``: :func:`low_capacity_table` of the same activations, method, fraction and frames, from a
    caller that reads several criteria (computed here otherwise; it is most of this function's time)."""
    sel = method_criterion_rows(activations, method, criterion)
    if value not in sel.columns:
        raise ValueError(f"activations table lacks column {value!r}; it has {list(sel.columns)}")
    low = low_capacity if low_capacity is not None else capacity_mask(
        activations, method=method, min_capacity_fraction=min_capacity_fraction, frames=frames)
    values = sel[value].astype(float).where(determined_rows(sel, low_capacity=low))
    return sel.assign(**{value: values}).pivot(index="time_s", columns="muscle", values=value).sort_index()


def predicted_activation_table(activations: pd.DataFrame, *, method: str, criterion: str,
                               min_capacity_fraction: float = MIN_CAPACITY_FRACTION,
                               frames: pd.DataFrame | None = None,
                               low_capacity: pd.DataFrame | None = None) -> pd.DataFrame:
    """Wide table time_s x muscle of one criterion's activations; unsolved frames and undetermined rows
    are NaN (see :func:`predicted_table`)."""
    return predicted_table(activations, method=method, criterion=criterion, value="activation",
                           min_capacity_fraction=min_capacity_fraction, frames=frames, low_capacity=low_capacity)


def capacity_mask(activations: pd.DataFrame, *, method: str, min_capacity_fraction: float,
                  frames: pd.DataFrame | None = None) -> pd.DataFrame | None:
    """The ``low_capacity`` argument of :func:`predicted_table` for these activations, method, fraction and
    frames: their :func:`low_capacity_table`, None when the fraction is 0 (no row is left out for capacity)."""
    return (low_capacity_table(activations, method=method, min_capacity_fraction=min_capacity_fraction, frames=frames)
            if min_capacity_fraction else None)


def emg_wide(table: pd.DataFrame, name: str) -> pd.DataFrame:
    if table.duplicated(["time_s", "muscle"]).any():
        raise ValueError(f"{name} table has duplicate (time_s, muscle) rows")
    return table.pivot(index="time_s", columns="muscle", values="mean").sort_index()


def check_same_times(model_t: np.ndarray, emg_t: np.ndarray, name: str) -> None:
    if len(model_t) != len(emg_t) or not np.allclose(model_t, emg_t, rtol=0, atol=1e-9):
        raise ValueError(f"{name} table time_s ({len(emg_t)} points, {emg_t[0]:g}-{emg_t[-1]:g} s) differs from "
                         f"the model frames ({len(model_t)} points, {model_t[0]:g}-{model_t[-1]:g} s); the EMG "
                         "summary must be resampled onto the model's frame times (model.n_frames, "
                         "model.motion.duration_s)")


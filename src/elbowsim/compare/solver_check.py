"""The paper's SLSQP against the certified global optimum, frame by frame."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from elbowsim.compare.tables import (
    ACTIVATION_COLUMNS,
    check_positive,
    criterion_order,
    predicted_table,
    require_columns,
    solved_frames,
)

# SLSQP is worse than the global optimum when its objective exceeds it by more than this, absolute for
# objectives up to 1 and relative above: gap > OBJECTIVE_TOL * max(1, |objective_global|).
OBJECTIVE_TOL = 1e-9


def _per_frame(table: pd.DataFrame) -> pd.DataFrame:
    """One row per frame: objective, solved (no row unsolved), infeasible, certified gap."""
    g = table.groupby("time_s")
    frame = pd.DataFrame({"objective": g["objective"].first().astype(float),
                          "solved": solved_frames(table),
                          "infeasible": g["status"].agg(lambda s: bool((s.astype(str) == "infeasible").any()))})
    if "certified_gap" in table.columns:
        frame["certified_gap"] = g["certified_gap"].first().astype(float)
    return frame


def _median(x: np.ndarray) -> float:
    return float(np.median(x)) if len(x) else float("nan")


def _max(x: np.ndarray) -> float:
    return float(np.max(x)) if len(x) else float("nan")


def _criterion_row(sub: pd.DataFrame, criterion: str, activation_tol: float,
                   objective_tol: float) -> dict[str, object]:
    """The solver_comparison row of one criterion (``sub``: its rows of both methods)."""
    g, s = sub[sub["method"] == "global"], sub[sub["method"] == "slsqp"]
    if g.empty or s.empty:
        raise ValueError(f"criterion {criterion!r} lacks {'global' if g.empty else 'slsqp'} rows in the "
                         "activations table")
    # Solver agreement is judged on every row with capacity (only zero_capacity rows left out).
    ga = predicted_table(sub, method="global", criterion=criterion, min_capacity_fraction=0.0)
    sa = predicted_table(sub, method="slsqp", criterion=criterion, min_capacity_fraction=0.0).reindex_like(ga)
    gf = _per_frame(g)
    sf = _per_frame(s).reindex(gf.index)
    global_ok = gf["solved"].to_numpy(dtype=bool)
    slsqp_ok = sf["solved"].eq(True).to_numpy(dtype=bool)  # frames SLSQP never wrote count as failed
    both = global_ok & slsqp_ok
    failed = global_ok & ~slsqp_ok
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        da = np.nanmax(np.abs(sa.to_numpy(dtype=float) - ga.to_numpy(dtype=float)), axis=1)
    da = np.where(np.isfinite(da), da, 0.0)  # a frame with every muscle at zero capacity: no difference
    g_obj = gf["objective"].to_numpy(dtype=float)
    gap = sf["objective"].to_numpy(dtype=float) - g_obj
    tol = objective_tol * np.maximum(1.0, np.abs(g_obj))
    worse = both & (gap > tol)
    better = both & (gap < -tol)
    act_differ = both & (da > activation_tol)
    differs = failed | worse | act_differ
    n_compared = int(both.sum())
    n_global = int(global_ok.sum())
    return {
        "criterion": criterion,
        "n_frames": len(gf.index),
        "n_infeasible": int(gf["infeasible"].sum()),
        "n_global_not_solved": int((~global_ok).sum()),
        "n_frames_compared": n_global,
        "n_both_solved": n_compared,
        "n_slsqp_failed": int(failed.sum()),
        "n_slsqp_worse": int(worse.sum()),
        "share_slsqp_worse": float(worse.sum() / n_compared) if n_compared else float("nan"),
        "n_slsqp_better": int(better.sum()),
        "median_objective_gap": _median(gap[both]),
        "max_objective_gap": _max(gap[both]),
        "median_objective_gap_worse": _median(gap[worse]),
        "n_frames_activation_differ": int(act_differ.sum()),
        "max_activation_difference": _max(da[both]),
        "median_activation_difference": _median(da[both]),
        "n_frames_differ": int(differs.sum()),
        "share_differ": float(differs.sum() / n_global) if n_global else float("nan"),
        "max_certified_gap": (float(gf.loc[gf["solved"], "certified_gap"].max())
                              if "certified_gap" in gf.columns and global_ok.any() else float("nan")),
    }


def solver_comparison(activations: pd.DataFrame, *, activation_tol: float = 1e-4,
                      objective_tol: float = OBJECTIVE_TOL) -> pd.DataFrame:
    """Per criterion: how the paper's SLSQP compares with the certified global optimum.

    Frames and rows are solved as in :data:`~elbowsim.compare.tables.SOLVED_STATUSES`. Frames compared
    (``n_frames_compared``) are those the global method solved; ``n_both_solved`` of them SLSQP solved
    too (``local_optimum``), and on those the objective gap is
    ``objective_slsqp - objective_global`` and SLSQP is **worse** when the gap exceeds
    ``objective_tol * max(1, |objective_global|)`` (absolute up to 1, relative above), **better** when it
    is below minus that (would contradict the certificate). ``n_slsqp_failed``: frames the global method
    solved but SLSQP did not (``slsqp_failed`` or missing). Activation differences are over compared
    frames and muscles with capacity (``zero_capacity`` rows left out). A frame **differs** when SLSQP
    failed, is worse, or some activation differs by more than ``activation_tol``.
    """
    require_columns(activations, ACTIVATION_COLUMNS, "activations")
    objective_tol = check_positive(objective_tol, "objective_tol")
    methods = set(activations["method"].unique())
    if not {"global", "slsqp"} <= methods:
        raise ValueError(f"activations table must hold both methods 'global' and 'slsqp' for the solver "
                         f"comparison, it has {sorted(methods)}; set methods: [global, slsqp] in config")
    rows = [_criterion_row(activations[activations["criterion"] == criterion], criterion, activation_tol,
                           objective_tol)
            for criterion in criterion_order(activations["criterion"].unique())]
    return pd.DataFrame(rows)

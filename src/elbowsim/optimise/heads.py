"""Muscle rows from per-head results: what a muscle does when each of its heads is an unknown."""

from __future__ import annotations

import numpy as np
import pandas as pd

from elbowsim.optimise.problem import Problem

# A muscle row takes the first of its heads' statuses in this order (a muscle is only as solved as its
# least solved head); zero_capacity only when every head has none.
_STATUS_ORDER = ("infeasible", "failed", "local_optimum", "optimal_inaccurate", "optimal", "zero_capacity")


def _muscle_status(statuses: pd.Series) -> str:
    present = set(statuses.astype(str))
    return next((s for s in _STATUS_ORDER if s in present), sorted(present)[0])


def with_muscle_rows(table: pd.DataFrame, problem: Problem) -> pd.DataFrame:
    """The per-head activations table followed, per criterion, method and frame, by one row per muscle:
    the force-weighted activation sum(F0_h a_h) / sum(F0_h), the summed force and moment, and the force
    normalised by the muscles' summed F0. A problem without ``owners`` (shared activation) is returned as is.
    """
    if problem.owners is None:
        return table
    f0 = dict(zip(problem.muscles, problem.max_isometric_force_N, strict=True))
    owner = dict(zip(problem.muscles, problem.owners, strict=True))
    heads = table.assign(_owner=table["muscle"].map(owner), _f0=table["muscle"].map(f0))
    keys = ["criterion", "method", "time_s", "_owner"]
    grouped = heads.assign(_weighted=heads["_f0"] * heads["activation"]).groupby(keys, sort=False)
    muscles = grouped.agg(activation=("_weighted", lambda x: x.sum(min_count=1)), force_N=("force_N", "sum"),
                          moment_Nm=("moment_Nm", "sum"), _f0=("_f0", "sum"), status=("status", _muscle_status),
                          objective=("objective", "first"), certified_gap=("certified_gap", "first"),
                          _nan=("force_N", lambda x: x.isna().any())).reset_index()
    muscles["activation"] = muscles["activation"] / muscles["_f0"]
    for col in ("force_N", "moment_Nm"):
        muscles.loc[muscles["_nan"], col] = np.nan
    muscles["normalised_force"] = muscles["force_N"] / muscles["_f0"]
    muscles = muscles.rename(columns={"_owner": "muscle"})[list(table.columns)]
    both = pd.concat([table.assign(_order=0), muscles.assign(_order=1)], ignore_index=True)
    frame = both.groupby(["criterion", "method"], sort=False).ngroup()
    both = both.assign(_frame=frame).sort_values(["_frame", "time_s", "_order"], kind="stable")
    return both.drop(columns=["_order", "_frame"]).reset_index(drop=True)

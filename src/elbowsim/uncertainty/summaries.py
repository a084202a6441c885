"""Summaries over the propagation draws: activation quantiles, the draws' metrics, and claim robustness."""

from __future__ import annotations

import numpy as np
import pandas as pd

from elbowsim.compare.claims import CLAIM_STATEMENTS
from elbowsim.compare.tables import require_columns

QUANTILES = {"q05": 0.05, "q25": 0.25, "median": 0.5, "q75": 0.75, "q95": 0.95}


def _quantile_rows(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(count of finite values per row, rows x quantiles) with numpy's default (linear) quantile."""
    n = np.isfinite(values).sum(axis=1)
    out = np.full((values.shape[0], len(QUANTILES)), np.nan)
    some = n > 0
    if some.any():
        out[some] = np.nanquantile(values[some], list(QUANTILES.values()), axis=1).T
    return n, out


def activation_quantiles(activations: pd.DataFrame) -> pd.DataFrame:
    """Per criterion, muscle and frame, over the draws where the activation is determined: ``n_draws``
    and the 5, 25, 50 (``median``), 75 and 95 % quantiles (numpy's linear interpolation)."""
    require_columns(activations, ("draw", "criterion", "muscle", "time_s", "activation"), "uncertainty activations")
    keys = ["criterion", "muscle", "time_s"]
    wide = activations.pivot_table(index=keys, columns="draw", values="activation", aggfunc="first", dropna=False,
                                   sort=False)
    n, q = _quantile_rows(wide.to_numpy(dtype=float))
    out = wide.index.to_frame(index=False)
    out["n_draws"] = n
    for j, name in enumerate(QUANTILES):
        out[name] = q[:, j]
    order = {c: i for i, c in enumerate(dict.fromkeys(activations["criterion"]))}
    muscles = {m: i for i, m in enumerate(dict.fromkeys(activations["muscle"]))}
    out = out.assign(_c=out["criterion"].map(order), _m=out["muscle"].map(muscles))
    return out.sort_values(["_c", "_m", "time_s"], kind="stable").drop(columns=["_c", "_m"]).reset_index(drop=True)


def metrics_summary(metrics: pd.DataFrame, nominal: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per criterion, muscle and metric (``rmse``, ``pearson_r``, ...): ``n_draws`` with a finite value,
    the median and the 5 and 95 % quantiles over the draws, and (given the nominal cohort metrics) the
    nominal value."""
    metric_columns = [c for c in ("rmse", "pearson_r", "rmse_delayed", "pearson_r_delayed") if c in metrics.columns]
    long = metrics.melt(id_vars=["draw", "criterion", "muscle"], value_vars=metric_columns, var_name="metric")
    rows = []
    for (criterion, muscle, metric), g in long.groupby(["criterion", "muscle", "metric"], sort=False):
        n, q = _quantile_rows(g["value"].to_numpy(dtype=float)[None, :])
        rows.append({"criterion": criterion, "muscle": muscle, "metric": metric, "n_draws": int(n[0]),
                     "q05": q[0, 0], "median": q[0, 2], "q95": q[0, 4]})
    out = pd.DataFrame(rows)
    if nominal is not None:
        cohort = nominal[(nominal["level"] == "cohort") & (nominal["method"] == "global")] if "level" in nominal else nominal
        nom = cohort.melt(id_vars=["criterion", "muscle"], value_vars=metric_columns, var_name="metric",
                          value_name="nominal")
        out = out.merge(nom, on=["criterion", "muscle", "metric"], how="left")
    return out


def claims_robustness(claims: pd.DataFrame, nominal: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per paper claim: ``n_draws``, ``n_testable`` (draws where it could be tested), ``n_holds`` and
    ``fraction_holds`` = n_holds / n_testable (NaN when never testable); given the nominal claims table
    (``comparison/claims.csv``), whether the claim holds on the nominal model."""
    require_columns(claims, ("draw", "claim", "holds"), "uncertainty claims")
    rows = []
    for claim in CLAIM_STATEMENTS:
        g = claims[claims["claim"] == claim]
        holds = g["holds"].astype("boolean")
        testable = int(holds.notna().sum())
        n_holds = int(holds.fillna(False).sum())
        rows.append({"claim": claim, "statement": CLAIM_STATEMENTS[claim], "n_draws": int(g["draw"].nunique()),
                     "n_testable": testable, "n_holds": n_holds,
                     "fraction_holds": n_holds / testable if testable else float("nan")})
    out = pd.DataFrame(rows)
    if nominal is not None:
        out["nominal_holds"] = out["claim"].map(dict(zip(nominal["claim"], nominal["holds"], strict=True)))
    return out

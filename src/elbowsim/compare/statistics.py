"""Tests on the comparison metrics: Pearson's p and Fisher CI, Friedman with pairwise Wilcoxon and a linear
mixed model with a likelihood-ratio test from SciPy or statsmodels, and Holm's correction (checked against
statsmodels)."""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Sequence
from itertools import combinations
from typing import Any

import numpy as np
import pandas as pd

from elbowsim.compare.tables import check_fraction, criterion_order, require_columns

REPEATED_MEASURES = ("friedman", "mixedlm")
CONFIDENCE = 0.95


def _stats() -> Any:
    """scipy.stats, imported when a test runs: it takes about a second, and most jobs that import this
    module (through the metrics: the uncertainty chunks, the inference) never run one."""
    return importlib.import_module("scipy.stats")


def pearson_test(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """(p, ci_low, ci_high) of Pearson's r of ``x`` and ``y``: two-sided p of H0 rho = 0 (t with n - 2
    df, samples taken as independent) and the 95 % Fisher-z interval tanh(atanh r -/+ z_0.975 / sqrt(n - 3)),
    both from :func:`scipy.stats.pearsonr`. p is NaN below 3 samples and the CI below 4 (SciPy would give
    (-1, 1) there, which is no estimate). The caller checks that neither curve is constant."""
    nan = float("nan")
    if len(x) < 3:
        return nan, nan, nan
    result = _stats().pearsonr(x, y)
    if len(x) < 4:
        return float(result.pvalue), nan, nan
    with np.errstate(divide="ignore"):  # r = +/-1 maps to z = +/-inf and back to a CI of (r, r)
        ci = result.confidence_interval(CONFIDENCE)
    return float(result.pvalue), float(ci.low), float(ci.high)


def holm_adjust(p_values: Sequence[float]) -> np.ndarray:
    """Holm (1979) step-down adjusted p-values: the i-th smallest of m p-values times (m - i), i from 0,
    made non-decreasing by a running maximum and capped at 1. NaN entries stay NaN and do not count in m.

    Written out rather than called from statsmodels' ``multipletests(method="holm")``, which gives the
    same numbers (tests/compare/test_statistics_library.py checks it on ties, NaN and the demo's values)
    but runs a full ``gc.collect()`` on every call: 60-90 ms in a comparison job or a test process, six
    calls per comparison, more than the rest of the tests' arithmetic."""
    p = np.asarray(p_values, dtype=float)
    out = np.full(p.shape, np.nan)
    finite = np.flatnonzero(np.isfinite(p))
    order = finite[np.argsort(p[finite], kind="stable")]
    steps = np.arange(len(order), 0, -1, dtype=float)  # m, m - 1, ..., 1
    out[order] = np.minimum(np.maximum.accumulate(p[order] * steps), 1.0)
    return out


def _complete_cases(part: pd.DataFrame, metric: str, criteria: list[str]) -> tuple[pd.DataFrame, list[str]]:
    """Participants x criteria; a criterion undefined for everyone (e.g. r of a silent muscle) is dropped
    rather than every participant, then participants missing any remaining criterion are dropped."""
    wide = part.pivot_table(index="participant", columns="criterion", values=metric, aggfunc="first",
                            dropna=False)
    wide = wide.reindex(columns=criteria)
    undefined = [c for c in criteria if wide[c].isna().all()]
    return wide.drop(columns=undefined).dropna(axis=0, how="any"), undefined


def _friedman_rows(wide: pd.DataFrame, alpha: float, levels: str = "criteria") -> list[dict[str, Any]]:
    criteria = list(wide.columns)
    n, k = wide.shape
    rows: list[dict[str, Any]] = []
    base = {"n_participants": n}
    if n < 3 or k < 2:
        rows.append({**base, "test": "friedman", "criterion_a": "", "criterion_b": "", "statistic": np.nan,
                     "df": k - 1, "p_value": np.nan, "p_holm": np.nan, "significant": False, "estimate": np.nan,
                     "note": f"needs >= 3 participants with complete data and >= 2 {levels} (have {n}, {k})"})
        return rows
    if k == 2:
        chi2, p, note = np.nan, np.nan, f"Friedman needs >= 3 {levels}; see the Wilcoxon row"
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            chi2, p = _stats().friedmanchisquare(*(wide[c].to_numpy() for c in criteria))
        note = "" if np.isfinite(chi2) else f"all {levels} tied within every participant"
    rows.append({**base, "test": "friedman", "criterion_a": "", "criterion_b": "", "statistic": float(chi2),
                 "df": k - 1, "p_value": float(p), "p_holm": float(p), "significant": bool(p < alpha),
                 "estimate": np.nan, "note": note})
    pairs = []
    for a, b in combinations(criteria, 2):
        diff = wide[b].to_numpy() - wide[a].to_numpy()
        if np.all(diff == 0):
            stat, pw, pnote = 0.0, 1.0, "identical in every participant"
        else:
            res = _stats().wilcoxon(wide[b].to_numpy(), wide[a].to_numpy())
            stat, pw, pnote = float(res.statistic), float(res.pvalue), ""
        pairs.append({**base, "test": "wilcoxon", "criterion_a": a, "criterion_b": b, "statistic": stat,
                      "df": np.nan, "p_value": pw, "estimate": float(np.median(diff)), "note": pnote})
    adjusted = holm_adjust([r["p_value"] for r in pairs])
    for r, padj in zip(pairs, adjusted, strict=True):
        r["p_holm"] = float(padj)
        r["significant"] = bool(padj < alpha)
    return rows + pairs


def _mixedlm_fits(wide: pd.DataFrame) -> tuple[Any, Any, str]:
    """ML fits of metric ~ criterion and metric ~ 1, random intercept per participant; and a note."""
    import statsmodels.formula.api as smf

    criteria = list(wide.columns)
    long = wide.stack().rename("value").reset_index()
    # Treatment coding against the first criterion (J1 when present): coefficient = mean difference.
    long["criterion"] = pd.Categorical(long["criterion"], categories=criteria)
    long["participant"] = long["participant"].astype(str)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        # ML (not REML) so the two fits' likelihoods are comparable in the likelihood-ratio test.
        full = smf.mixedlm("value ~ criterion", long, groups="participant").fit(reml=False)
        null = smf.mixedlm("value ~ 1", long, groups="participant").fit(reml=False)
    notes = sorted({type(w.message).__name__ for w in caught if issubclass(w.category, Warning)})
    note = ("warnings: " + ", ".join(notes)) if notes else ""
    if not (full.converged and null.converged):
        note = (note + "; " if note else "") + "fit did not converge"
    return full, null, note


def _mixedlm_rows(wide: pd.DataFrame, alpha: float, levels: str = "criteria") -> list[dict[str, Any]]:
    criteria = list(wide.columns)
    n, k = wide.shape
    base = {"n_participants": n}
    if n < 3 or k < 2:
        return [{**base, "test": "mixedlm_lrt", "criterion_a": "", "criterion_b": "", "statistic": np.nan,
                 "df": k - 1, "p_value": np.nan, "p_holm": np.nan, "significant": False, "estimate": np.nan,
                 "note": f"needs >= 3 participants with complete data and >= 2 {levels} (have {n}, {k})"}]
    full, null, note = _mixedlm_fits(wide)
    lr = max(0.0, 2.0 * (full.llf - null.llf))
    p_lr = float(_stats().chi2.sf(lr, k - 1))
    rows: list[dict[str, Any]] = [{**base, "test": "mixedlm_lrt", "criterion_a": "", "criterion_b": "",
                                   "statistic": float(lr), "df": k - 1, "p_value": p_lr, "p_holm": p_lr,
                                   "significant": bool(p_lr < alpha), "estimate": np.nan, "note": note}]
    coef_rows = []
    for c in criteria[1:]:
        term = f"criterion[T.{c}]"
        coef_rows.append({**base, "test": "mixedlm", "criterion_a": criteria[0], "criterion_b": c,
                          "statistic": float(full.tvalues[term]), "df": np.nan,
                          "p_value": float(full.pvalues[term]), "estimate": float(full.params[term]),
                          "note": note})
    adjusted = holm_adjust([r["p_value"] for r in coef_rows])
    for r, padj in zip(coef_rows, adjusted, strict=True):
        r["p_holm"] = float(padj)
        r["significant"] = bool(padj < alpha)
    return rows + coef_rows


def repeated_measures_rows(wide: pd.DataFrame, *, method: str = "friedman", alpha: float = 0.05,
                           levels: str = "criteria") -> list[dict[str, Any]]:
    """The rows of one repeated-measures block on ``wide`` (participants x levels, complete cases): the
    omnibus row and the pairwise rows of :func:`criteria_tests`, the levels named in ``criterion_a`` and
    ``criterion_b`` (any within-participant factor: criteria, conditions; ``levels`` is its plural name in
    the notes)."""
    if method not in REPEATED_MEASURES:
        raise ValueError(f"comparison.repeated_measures: must be one of {list(REPEATED_MEASURES)}, got {method!r}")
    alpha = check_fraction(alpha, "comparison.alpha")
    return (_friedman_rows if method == "friedman" else _mixedlm_rows)(wide, alpha, levels)


def criteria_tests(metrics: pd.DataFrame, *, method: str = "friedman",
                   metric_columns: Sequence[str] = ("rmse", "pearson_r"), alpha: float = 0.05) -> pd.DataFrame:
    """Do the criteria differ across participants? One block per solver method, muscle and metric.

    Uses the ``level == "participant"`` rows of :func:`~elbowsim.compare.metrics.comparison_metrics`
    and only participants with a finite value under every criterion. ``method="friedman"``: a ``friedman`` row (chi2, df = k - 1) and
    one ``wilcoxon`` signed-rank row per criterion pair (``estimate`` = median of b - a, ``p_holm``
    Holm-adjusted within the block). ``method="mixedlm"``: a ``mixedlm_lrt`` row (likelihood ratio of
    metric ~ criterion against metric ~ 1, both with a random intercept per participant, ML fits of the
    statsmodels formula API) and
    one ``mixedlm`` row per criterion against the first (``estimate`` = fixed-effect difference b - a,
    ``statistic`` = z, ``p_holm`` Holm-adjusted). ``significant`` compares ``p_holm`` with ``alpha``.
    """
    if method not in REPEATED_MEASURES:
        raise ValueError(f"comparison.repeated_measures: must be one of {list(REPEATED_MEASURES)}, got {method!r}")
    alpha = check_fraction(alpha, "comparison.alpha")
    require_columns(metrics, ("level", "participant", "muscle", "criterion", *metric_columns), "metrics")
    part = metrics[metrics["level"] == "participant"]
    if part.empty:
        raise ValueError("metrics table has no level == 'participant' rows; compute comparison_metrics with "
                         "the per-participant EMG summary")
    if "method" not in part.columns:
        part = part.assign(method="")
    run = _friedman_rows if method == "friedman" else _mixedlm_rows
    blocks = []
    for (solver, muscle), sub in part.groupby(["method", "muscle"], sort=True):
        criteria = criterion_order(sub["criterion"].unique())
        for metric in metric_columns:
            wide, undefined = _complete_cases(sub, metric, criteria)
            for row in run(wide, alpha):
                if undefined:
                    left_out = f"left out (undefined for every participant): {', '.join(undefined)}"
                    row["note"] = f"{row['note']}; {left_out}" if row["note"] else left_out
                blocks.append({"method": solver, "muscle": muscle, "metric": metric, **row})
    columns = ["method", "muscle", "metric", "test", "criterion_a", "criterion_b", "n_participants",
               "statistic", "df", "p_value", "p_holm", "significant", "estimate", "note"]
    return pd.DataFrame(blocks, columns=columns)


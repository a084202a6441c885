"""The paper's claims C1-C4 measured on the data, the co-activation measures they use, and the claims
evaluated on each solver's solutions (definitions in docs/comparison.md)."""

from __future__ import annotations

import inspect
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from elbowsim.compare.claim_checks import (
    C1_QUANTITIES,
    J1_J2_COLUMNS,
    KS,
    CohortEmg,
    Curves,
    claim_rows,
    flexor_overlap,
    j1_j2_arrays,
)
from elbowsim.compare.metrics import comparison_metrics
from elbowsim.compare.tables import (
    ACTIVATION_COLUMNS,
    COHORT_COLUMNS,
    J1,
    MIN_CAPACITY_FRACTION,
    capacity_mask,
    check_capacity_fraction,
    check_number,
    hill_criterion,
    method_criterion_rows,
    predicted_activation_table,
    predicted_table,
    require_columns,
    solved_rows,
)

CLAIM_STATEMENTS = {
    "C1": "J1 and J2 differ little",
    "C2": "k = 4 gives the lowest biceps, the highest brachioradialis and the most co-activation",
    "C3": "k = 1 gives the highest biceps and a silent brachioradialis",
    "C4": "k = 4 fits EMG best in mid-range and the triceps deviates most",
}


def coactivation_index(activations: pd.DataFrame, *, method: str, criterion: str) -> float:
    """Mean over solved frames of the Falconer & Winter (1985) index 2 M_antagonist / (M_ag + M_antag).

    Not part of any claim: computed on moments, which the moment constraint largely fixes, it barely
    depends on the criterion (identical for k = 1..4 on the demo run).

    Per frame, M_ag is the summed moment (``moment_Nm``) of the muscles acting in the direction of the
    net muscle moment and M_antag the summed magnitude of those acting against it; 0 = no antagonist
    activity, 1 = equal and opposite. Frames with no muscle moment are left out.
    """
    sel = method_criterion_rows(activations, method, criterion)
    sel = sel[solved_rows(sel["status"]).groupby(sel["time_s"]).transform("all")]
    moments = sel.pivot(index="time_s", columns="muscle", values="moment_Nm").to_numpy(dtype=float)
    positive = np.where(moments > 0, moments, 0.0).sum(axis=1)
    negative = np.where(moments < 0, -moments, 0.0).sum(axis=1)
    total = positive + negative
    keep = total > 0
    if not keep.any():
        return float("nan")
    return float(np.mean(2.0 * np.minimum(positive, negative)[keep] / total[keep]))


def flexor_coactivation(activations: pd.DataFrame, *, method: str, criterion: str,
                        muscles: Sequence[str] = ("biceps", "brachioradialis"),
                        min_capacity_fraction: float = MIN_CAPACITY_FRACTION,
                        frames: pd.DataFrame | None = None) -> float:
    """Load sharing between synergists: cycle mean of min(a_1, a_2) of the two ``muscles``.

    The common area of the two activation curves divided by the cycle time (Winter's co-contraction
    overlap, without normalisation): 0 when either muscle is silent, large when both work together.
    Averaged over frames where both activations are determined (see
    :func:`~elbowsim.compare.tables.predicted_table`).
    """
    if len(muscles) != 2:
        raise ValueError(f"flexor_coactivation needs exactly two muscles, got {list(muscles)}")
    wide = predicted_activation_table(activations, method=method, criterion=criterion,
                                      min_capacity_fraction=min_capacity_fraction, frames=frames)
    return flexor_overlap(Curves.of_tables({"wide": wide}), "wide", muscles)


# What each claim needs: criteria in the activations table, muscles in the predictions (C2, C3 are about
# the model alone) and muscles with EMG (C4 compares the model with the EMG of all three).
CLAIM_CRITERIA = {"C1": (J1, *(hill_criterion(k) for k in KS)), "C2": tuple(hill_criterion(k) for k in KS),
                  "C3": tuple(hill_criterion(k) for k in KS), "C4": (hill_criterion(4),)}
CLAIM_MUSCLES = {"C1": (), "C2": ("biceps", "brachioradialis"), "C3": ("biceps", "brachioradialis"),
                 "C4": ("biceps", "brachioradialis", "triceps")}
CLAIM_EMG_MUSCLES = {"C1": (), "C2": (), "C3": (), "C4": ("biceps", "brachioradialis", "triceps")}


def muscles_with_emg(cohort_summary: pd.DataFrame, metrics: pd.DataFrame | None = None,
                     method: str | None = None) -> list[str]:
    """Muscles with a cohort-mean EMG curve (a finite ``mean`` somewhere) and, given ``metrics`` with
    cohort rows (of ``method``), a metric row: the muscles a comparison with EMG can use."""
    have = dict.fromkeys(cohort_summary.loc[cohort_summary["mean"].notna(), "muscle"].astype(str))
    if metrics is not None:
        rows = metrics[metrics["level"] == "cohort"]
        if method is not None and "method" in rows.columns:
            rows = rows[rows["method"] == method]
        if len(rows):  # no rows at all is a caller's error, reported where the metrics are used
            have = {m: None for m in have if m in set(rows["muscle"].astype(str))}
    return list(have)


def claims_testability(criteria: Iterable[str], predicted: Iterable[str], cohort_summary: pd.DataFrame,
                       metrics: pd.DataFrame | None, *, method: str,
                       sharing_muscles: Sequence[str] = ("biceps", "brachioradialis")) -> dict[str, str]:
    """Per claim why it cannot be tested ("" when it can), given the ``criteria`` solved with ``method``
    and the muscles (and heads) ``predicted``: a criterion that is not configured, a muscle that is not
    modelled, or a muscle the claim compares with EMG that has none ("no triceps EMG")."""
    have, muscles = set(criteria), set(predicted)
    return {c: _why_not_testable(c, have, muscles, cohort_summary, method, sharing_muscles if c == "C2" else (),
                                 metrics) for c in CLAIM_STATEMENTS}


def _why_not_testable(claim: str, have: set[str], predicted: set[str], cohort_summary: pd.DataFrame, method: str,
                      muscles: Iterable[str], metrics: pd.DataFrame | None = None) -> str:
    criteria = [n for n in CLAIM_CRITERIA[claim] if n not in have]
    if criteria:
        return (f"not testable: criteria {criteria} are not configured (method {method!r}); add them to the "
                "criteria list in config/config.yaml")
    needed = list(dict.fromkeys((*CLAIM_MUSCLES[claim], *muscles)))
    not_modelled = [m for m in needed if m not in predicted]
    if not_modelled:
        return (f"not testable: {' and '.join(not_modelled)} not modelled; add "
                f"{'it' if len(not_modelled) == 1 else 'them'} to model.active_muscles")
    with_emg = set(muscles_with_emg(cohort_summary, metrics, method))
    no_emg = [m for m in CLAIM_EMG_MUSCLES[claim] if m not in with_emg]
    if no_emg:
        return (f"not testable: no {' and no '.join(no_emg)} EMG (not in the cohort's channel_map, not recorded "
                "for any participant, or left out by quality control; see muscle_coverage.csv and the QC table)")
    return ""


def j1_j2_differences(activations: pd.DataFrame, *, method: str = "global",
                      ks: Sequence[int] = (1, 2, 3, 4), min_capacity_fraction: float = MIN_CAPACITY_FRACTION,
                      frames: pd.DataFrame | None = None) -> pd.DataFrame:
    """J1 against each J2,k, per muscle: RMS over the cycle of the activation and normalised-force
    differences and the largest activation difference with where it occurs.

    Frames are those determined under both criteria (solved, muscle not ``zero_capacity``, active
    capacity >= ``min_capacity_fraction`` * F0). Columns:
    ``k``, ``muscle``, ``n_frames``, ``rms_activation``, ``rms_normalised_force`` (F/F0; NaN without a
    ``normalised_force`` column), ``max_activation``, ``max_activation_time_s`` and
    ``max_activation_capacity``: the muscle's active capacity there as a fraction of F0, recovered exactly
    as (difference in F/F0) / (difference in activation) since the passive force is the same for both.
    """
    opts = {"method": method, "min_capacity_fraction": min_capacity_fraction, "frames": frames}
    names = [J1, *(hill_criterion(k) for k in ks)]
    pred = {c: predicted_table(activations, criterion=c, **opts) for c in names}
    force = ({c: predicted_table(activations, criterion=c, value="normalised_force", **opts) for c in names}
             if "normalised_force" in activations.columns else None)
    arrays = j1_j2_arrays(Curves.of_tables(pred), Curves.of_tables(force) if force is not None else None, ks)
    return pd.DataFrame(arrays, columns=list(J1_J2_COLUMNS))


_OPTION_NAMES = ("mid_range_s", "little_threshold", "silent_threshold", "c1_quantity", "sharing_muscles",
                 "min_capacity_fraction")


def claim_options(**given: Any) -> dict[str, Any]:
    """The options of :func:`claims_from_predictions`: :func:`paper_claims`'s keyword defaults updated with
    ``given`` (the configuration's ``comparison.claims``), checked as :func:`paper_claims` checks them."""
    unknown = sorted(set(given) - set(_OPTION_NAMES))
    if unknown:
        raise ValueError(f"comparison.claims.{unknown[0]}: not a claim option; allowed: {', '.join(_OPTION_NAMES)}")
    defaults = inspect.signature(paper_claims).parameters
    opts = {name: defaults[name].default for name in _OPTION_NAMES} | given
    lo, hi = (check_number(v, "mid_range_s") for v in opts["mid_range_s"])
    if not lo < hi:
        raise ValueError(f"mid_range_s must be (start, end) with start < end, got {opts['mid_range_s']}")
    if opts["c1_quantity"] not in C1_QUANTITIES:
        raise ValueError(f"c1_quantity: must be one of {list(C1_QUANTITIES)}, got {opts['c1_quantity']!r}")
    opts["min_capacity_fraction"] = check_capacity_fraction(opts["min_capacity_fraction"])
    return opts | {"mid_range_s": (lo, hi)}


def _check_claim_inputs(activations: pd.DataFrame, cohort_summary: pd.DataFrame, metrics: pd.DataFrame,
                        mid_range_s: tuple[float, float], c1_quantity: str) -> tuple[float, float]:
    require_columns(activations, ACTIVATION_COLUMNS, "activations")
    require_columns(cohort_summary, COHORT_COLUMNS, "cohort summary")
    require_columns(metrics, ("level", "muscle", "criterion", "rmse"), "metrics")
    lo, hi = (check_number(v, "mid_range_s") for v in mid_range_s)
    if not lo < hi:
        raise ValueError(f"mid_range_s must be (start, end) with start < end, got {mid_range_s}")
    if c1_quantity not in C1_QUANTITIES:
        raise ValueError(f"c1_quantity: must be one of {list(C1_QUANTITIES)}, got {c1_quantity!r}")
    if c1_quantity == "normalised_force" and "normalised_force" not in activations.columns:
        raise ValueError("activations table lacks column 'normalised_force' needed for C1 "
                         "(c1_quantity='normalised_force'); re-run the optimisation stage or use 'activation'")
    return lo, hi


def paper_claims(activations: pd.DataFrame, cohort_summary: pd.DataFrame, metrics: pd.DataFrame, *,
                 method: str = "global", mid_range_s: tuple[float, float] = (0.5, 1.5),
                 little_threshold: float = 0.05, silent_threshold: float = 0.01,
                 c1_quantity: str = "normalised_force",
                 sharing_muscles: Sequence[str] = ("biceps", "brachioradialis"),
                 min_capacity_fraction: float = MIN_CAPACITY_FRACTION,
                 frames: pd.DataFrame | None = None) -> pd.DataFrame:
    """The paper's claims C1-C4, each measured on the data.

    Columns: ``claim``, ``statement``, ``quantity`` (what was measured), ``value`` (the numbers, as text),
    ``holds`` (boolean; NA when the claim is not testable: ``value`` says why, e.g. a criterion that is not
    configured or a muscle without usable EMG), ``method``. ``metrics`` are the cohort rows of
    :func:`~elbowsim.compare.metrics.comparison_metrics` for this ``method`` (computed with the same
    ``min_capacity_fraction``); every quantity uses determined rows
    only: solved frames, neither ``zero_capacity`` nor active capacity < ``min_capacity_fraction`` * F0
    (capacity from ``frames`` or recovered from ``activations``). C1 holds when the worst per-muscle RMS
    difference over the cycle is <= ``little_threshold`` for BOTH F/F0 and the activation;
    ``c1_quantity`` (``normalised_force`` or ``activation``) only chooses which is reported first. C2's
    co-activation is :func:`flexor_coactivation` of ``sharing_muscles``.
    """
    lo, hi = _check_claim_inputs(activations, cohort_summary, metrics, mid_range_s, c1_quantity)
    min_capacity_fraction = check_capacity_fraction(min_capacity_fraction)
    det = {"method": method, "min_capacity_fraction": min_capacity_fraction, "frames": frames}
    have = activations.loc[activations["method"] == method, "criterion"]
    why = claims_testability(have, activations["muscle"], cohort_summary, metrics, method=method,
                             sharing_muscles=sharing_muscles)
    low = capacity_mask(activations, **det) if len(have) else None  # once for every criterion
    pred = {c: predicted_activation_table(activations, criterion=c, **det, low_capacity=low)
            for c in dict.fromkeys([J1, *(hill_criterion(k) for k in KS)]) if c in set(have)}
    force = ({c: predicted_table(activations, criterion=c, value="normalised_force", **det, low_capacity=low)
              for c in pred} if not why["C1"] and "normalised_force" in activations.columns else None)
    return claims_from_predictions(pred, force, cohort_summary, metrics, why=why, method=method,
                                   mid_range_s=(lo, hi), little_threshold=little_threshold,
                                   silent_threshold=silent_threshold, c1_quantity=c1_quantity,
                                   sharing_muscles=sharing_muscles, min_capacity_fraction=min_capacity_fraction)


def claims_from_predictions(pred: Mapping[str, pd.DataFrame], force: Mapping[str, pd.DataFrame] | None,
                            cohort_summary: pd.DataFrame, metrics: pd.DataFrame, *, why: Mapping[str, str],
                            method: str, mid_range_s: tuple[float, float], little_threshold: float,
                            silent_threshold: float, c1_quantity: str, sharing_muscles: Sequence[str],
                            min_capacity_fraction: float, emg: CohortEmg | None = None) -> pd.DataFrame:
    """:func:`paper_claims` from the wide time_s x muscle tables of determined activations (``pred``) and
    normalised forces (``force``, for C1; None without them) of J1 and J2,k=1..4, and ``why`` from
    :func:`claims_testability`: the claims of a model whose tables were built as arrays (the uncertainty
    stage's draws) are the same code's. ``emg``: :meth:`CohortEmg.of` the cohort summary, when the caller has it."""
    curves = Curves.of_tables(pred) if pred else Curves(np.empty(0), (), {})  # no criterion: nothing testable
    forces = Curves.of_tables(force) if force else None
    rows = claim_rows(curves, forces, CohortEmg.of(cohort_summary) if emg is None else emg,
                      None if why["C4"] else cohort_rmse_k4(metrics, method), why=why, mid_range_s=mid_range_s,
                      little_threshold=little_threshold, silent_threshold=silent_threshold,
                      c1_quantity=c1_quantity, sharing_muscles=sharing_muscles,
                      min_capacity_fraction=min_capacity_fraction)
    return claims_table(rows, method)


def cohort_rmse_k4(metrics: pd.DataFrame, method: str) -> dict[str, float]:
    """The cohort rows' full-cycle RMSE per muscle at k = 4 (of ``method``), in the metrics' order, as
    claim C4 reads them."""
    cohort_rows = metrics[(metrics["level"] == "cohort") & (metrics["criterion"] == hill_criterion(4))]
    if "method" in metrics.columns:
        cohort_rows = cohort_rows[cohort_rows["method"] == method]
    if cohort_rows.empty or "triceps" not in set(cohort_rows["muscle"]):
        raise ValueError(f"metrics table lacks cohort rows for criterion {hill_criterion(4)!r}, method "
                         f"{method!r} and muscle 'triceps'; compute comparison_metrics for that method")
    return {str(m): float(v) for m, v in cohort_rows.set_index("muscle")["rmse"].astype(float).items()}


def claims_table(rows: Mapping[str, Mapping[str, Any]], method: str) -> pd.DataFrame:
    """The claims table (:func:`paper_claims`'s columns) of one row per claim, in claim order."""
    table = pd.DataFrame([rows[c] for c in CLAIM_STATEMENTS])
    table["holds"] = table["holds"].astype("boolean")  # NA: not testable
    table.insert(1, "statement", table["claim"].map(CLAIM_STATEMENTS))
    table["method"] = method
    return table[["claim", "statement", "quantity", "value", "holds", "method"]]


def claims_by_solver(activations: pd.DataFrame, cohort_summary: pd.DataFrame, *, delay_s: float,
                     lag_search_s: float, onset_threshold: float,
                     min_capacity_fraction: float = MIN_CAPACITY_FRACTION, frames: pd.DataFrame | None = None,
                     **claim_options: Any) -> pd.DataFrame:
    """The claims evaluated on the global optimum and on SLSQP's solutions: does any conclusion change?

    Columns: ``claim``, ``statement``, ``quantity``, ``value_global``, ``holds_global``, ``value_slsqp``,
    ``holds_slsqp``, ``conclusion_changes``. ``claim_options`` go to :func:`paper_claims`; the same
    ``min_capacity_fraction`` (and ``frames``) decide the determined rows of metrics and claims.
    """
    per_method = {}
    det = {"min_capacity_fraction": min_capacity_fraction, "frames": frames}
    for m in ("global", "slsqp"):
        metrics = comparison_metrics(activations, None, cohort_summary, method=m, delay_s=delay_s,
                                     lag_search_s=lag_search_s, onset_threshold=onset_threshold, **det)
        per_method[m] = paper_claims(activations, cohort_summary, metrics, method=m, **det, **claim_options)
    g, s = per_method["global"], per_method["slsqp"]
    out = g[["claim", "statement", "quantity"]].copy()
    out["value_global"], out["holds_global"] = g["value"], g["holds"]
    out["value_slsqp"], out["holds_slsqp"] = s["value"].to_numpy(), s["holds"].to_numpy()
    # A claim not testable (NA) under both solvers does not change; testable under one only, it does.
    out["conclusion_changes"] = [bool(pd.isna(a) != pd.isna(b)) if pd.isna(a) or pd.isna(b) else bool(a != b)
                                 for a, b in zip(out["holds_global"], out["holds_slsqp"], strict=True)]
    return out

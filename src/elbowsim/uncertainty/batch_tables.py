"""The tables of a chunk of draws from their arrays (:class:`~elbowsim.uncertainty.batch.DrawSolutions`),
built once per chunk: every draw's outputs, and the propagation draws' activations, metrics against the
cohort-mean EMG and the paper's claims (the comparison's own functions on each draw's curves)."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import pandas as pd

from elbowsim.compare.claim_checks import KS, CohortEmg, Curves, claim_rows
from elbowsim.compare.claims import J1, claim_options, claims_testability
from elbowsim.compare.metrics import rmse_and_r, shift_later
from elbowsim.compare.tables import check_fraction, check_positive, criterion_order, hill_criterion
from elbowsim.uncertainty.batch import DrawSolutions
from elbowsim.uncertainty.context import DrawContext
from elbowsim.uncertainty.summaries import ACTIVATION_KEYS, frame_column

METRIC_COLUMNS = ("rmse", "pearson_r", "rmse_delayed", "pearson_r_delayed")
# The activations are wide: these keys, then one column per frame (summaries.frame_column).
CHUNK_COLUMNS = {"activations": list(ACTIVATION_KEYS),
                 "metrics": ["draw", "criterion", "muscle", *METRIC_COLUMNS],
                 "claims": ["draw", "claim", "holds", "value"],
                 "outputs": ["draw", "design", "criterion", "muscle", "output", "value"]}


def batch_outputs(ctx: DrawContext, sol: DrawSolutions, emg: pd.DataFrame, draws: np.ndarray,
                  designs: np.ndarray) -> pd.DataFrame:
    """Every draw's outputs (as ``draw_outputs``, in its row order): per criterion and column
    ``mean_activation`` over the determined frames, ``solved_fraction`` of the frames and, for columns with
    EMG, ``rmse`` against the cohort-mean EMG over the samples where both are finite."""
    act = sol.activation  # draws x criteria x columns x frames
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a column never determined: NaN, as draw_outputs
        mean = np.nanmean(act, axis=-1)
    solved = sol.solved.mean(axis=-1)  # draws x criteria
    keys: list[tuple[str, str, str]] = []
    values: list[np.ndarray] = []
    for ci, criterion in enumerate(ctx.criteria):
        for j, column in enumerate(sol.columns):
            keys += [(criterion.label, column, "mean_activation"), (criterion.label, column, "solved_fraction")]
            values += [mean[:, ci, j], solved[:, ci]]
            if column in emg.columns:
                o = emg[column].to_numpy(dtype=float)
                ok = np.isfinite(act[:, ci, j]) & np.isfinite(o)
                n = ok.sum(axis=-1)
                squared = np.where(ok, act[:, ci, j] - o, 0.0) ** 2
                with np.errstate(invalid="ignore", divide="ignore"):
                    values.append(np.where(n > 0, np.sqrt(squared.sum(axis=-1) / n), np.nan))
                keys.append((criterion.label, column, "rmse"))
    table = np.stack(values, axis=1)  # draws x keys
    d, k = table.shape
    labels = np.array(keys, dtype=object)
    return pd.DataFrame({"draw": np.repeat(draws, k), "design": np.repeat(designs, k),
                         "criterion": np.tile(labels[:, 0], d), "muscle": np.tile(labels[:, 1], d),
                         "output": np.tile(labels[:, 2], d), "value": table.ravel()},
                        columns=CHUNK_COLUMNS["outputs"])


def _curve_options(comparison: Any, duration: float) -> float:
    """``delay_s``, checked as :func:`~elbowsim.compare.metrics.compare_curves` checks its options."""
    delay = check_positive(comparison["delay_s"], "delay_s (cohorts.<name>.emg_delay_s)", allow_zero=True)
    check_positive(comparison["lag_search_s"], "lag_search_s (comparison.lag_search_s)", allow_zero=True)
    check_fraction(comparison["onset_threshold"], "onset_threshold (comparison.onset_threshold)")
    if delay > duration:
        raise ValueError(f"delay_s = {delay:g} s exceeds the curve duration {duration:g} s")
    return delay


def propagation_tables(ctx: DrawContext, sol: DrawSolutions, emg: pd.DataFrame, rows: np.ndarray,
                       draws: np.ndarray) -> dict[str, pd.DataFrame]:
    """The propagation draws' (batch rows ``rows``, draw ids ``draws``) activations (wide, as
    :func:`~elbowsim.uncertainty.summaries.wide_activations`; NaN where undetermined), metrics (:data:`METRIC_COLUMNS` of :func:`~elbowsim.compare.metrics.compare_curves`,
    criteria in :func:`~elbowsim.compare.tables.criterion_order`) and claims
    (:func:`~elbowsim.compare.claim_checks.claim_rows`)."""
    t = sol.time_s
    labels = [c.label for c in ctx.criteria]
    act, force = sol.activation[rows], sol.normalised_force[rows]
    p, c, k, n = act.shape
    keys = pd.DataFrame({"draw": np.repeat(draws, c * k), "criterion": np.tile(np.repeat(labels, k), p),
                         "muscle": np.tile(np.array(sol.columns, dtype=object), p * c)})
    values = pd.DataFrame(act.reshape(p * c * k, n), columns=[frame_column(x) for x in t])
    activations = pd.concat([keys, values], axis=1)
    delay = _curve_options(ctx.comparison, float(t[-1] - t[0]))
    with_emg = [(j, m) for j, m in enumerate(sol.columns) if m in emg.columns and emg[m].notna().any()]
    observed = {m: (emg[m].to_numpy(dtype=float), shift_later(emg[m].to_numpy(dtype=float), t, delay))
                for _, m in with_emg}
    order = [(labels.index(label), label) for label in criterion_order(labels)]
    metric_rows = []
    for i, draw in enumerate(draws):
        for ci, label in order:
            for j, m in with_emg:
                o, o_delayed = observed[m]
                _, rmse, r = rmse_and_r(act[i, ci, j], o)
                _, rmse_d, r_d = rmse_and_r(act[i, ci, j], o_delayed)
                metric_rows.append((draw, label, m, rmse, r, rmse_d, r_d))
    metrics = pd.DataFrame(metric_rows, columns=CHUNK_COLUMNS["metrics"])
    return {"activations": activations, "metrics": metrics,
            "claims": _claims(ctx, sol, act, force, metrics, draws, labels)}


def _claims(ctx: DrawContext, sol: DrawSolutions, act: np.ndarray, force: np.ndarray, metrics: pd.DataFrame,
            draws: np.ndarray, labels: list[str]) -> pd.DataFrame:
    """Every draw's claims, by :func:`~elbowsim.compare.claim_checks.claim_rows` on its arrays (the code
    :func:`~elbowsim.compare.claims.claims_from_predictions` runs on tables)."""
    opts = claim_options(**dict(ctx.comparison.get("claims", {})),
                         min_capacity_fraction=float(ctx.comparison["min_capacity_fraction"]))
    first = metrics[metrics["draw"] == draws[0]] if len(draws) else metrics
    why = claims_testability(labels, sol.columns, ctx.cohort_summary, first.assign(level="cohort", method="global"),
                             method="global", sharing_muscles=opts["sharing_muscles"])
    wanted = [name for name in dict.fromkeys([J1, *(hill_criterion(k) for k in KS)]) if name in labels]
    k4 = metrics[metrics["criterion"] == hill_criterion(4)]
    rmse_k4: dict[Any, dict[str, float]] = {draw: {} for draw in draws}
    for draw, muscle, rmse in zip(k4["draw"], k4["muscle"], k4["rmse"], strict=True):
        rmse_k4[draw][str(muscle)] = float(rmse)
    emg, columns = CohortEmg.of(ctx.cohort_summary), tuple(sol.columns)
    rows = []
    for i, draw in enumerate(draws):
        pred = Curves(sol.time_s, columns, {name: act[i, labels.index(name)] for name in wanted})
        forces = Curves(sol.time_s, columns, {name: force[i, labels.index(name)] for name in wanted})
        found = claim_rows(pred, forces, emg, rmse_k4[draw], why=why, **opts)
        rows += [(draw, claim, row["holds"], row["value"]) for claim, row in found.items()]
    table = pd.DataFrame(rows, columns=["draw", "claim", "holds", "value"])
    table["holds"] = table["holds"].astype("boolean")  # NA: not testable
    return table[CHUNK_COLUMNS["claims"]]

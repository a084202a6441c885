"""Out of sample across conditions: leave one condition out, fit on the others, predict the one left out.

A cohort with conditions (loads, grips) runs each condition as a cohort of its own, with its own model;
the inference stage of each writes its predictions (:func:`predictions_table`). Here the conditions meet:
for each held-out condition, every criterion's delay (and, for "fitted k", the k with it) is fitted on
the other conditions' participants (the least pooled MSE, one gain per participant and condition, as
:mod:`elbowsim.compare.out_of_sample` fits), and the held-out condition is predicted by its own model with
that delay and each participant's gain from the other conditions (their mean over the participant's other
conditions; the others' mean gain for a participant recorded in no other condition). No number of the
prediction comes from the condition predicted. Per condition, participant, muscle and criterion the
held-out RMSE and Pearson r are reported, and the repeated-measures test of the criteria runs on each
participant's held-out errors averaged over the conditions (docs/criteria-inference.md).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from elbowsim.compare.inverse import Curves, fit_sums, participants_emg, pooled_fit
from elbowsim.compare.out_of_sample import FITTED, held_out_rows
from elbowsim.compare.statistics import criteria_tests
from elbowsim.compare.tables import check_same_times, require_columns

# The predictions table of one condition (the inference stage's, one row per model, criterion and frame).
PREDICTION_KEYS = ("model", "criterion", "k", "configured", "time_s")
COHORT_MODEL = "cohort"


def predictions_table(curves: Curves, configured: Sequence[str]) -> pd.DataFrame:
    """The curves' predictions as a table: ``model`` (``cohort``, or a participant's id where each
    participant has a model of their own), ``criterion, k, configured`` (one of the comparison's criteria,
    else a grid point of the fitted family), ``time_s`` and one column per muscle (NaN where undetermined)."""
    models = list(curves.participants) if curves.per_participant else [COHORT_MODEL]
    cube = curves.predicted if curves.per_participant else curves.predicted[None]
    p, c, t, m = cube.shape
    table = pd.DataFrame(cube.reshape(p * c * t, m), columns=list(curves.muscles))
    keys = pd.DataFrame({"model": np.repeat(models, c * t), "criterion": np.tile(np.repeat(curves.labels, t), p),
                         "k": np.tile(np.repeat(curves.k, t), p),
                         "configured": np.tile(np.repeat([label in set(configured) for label in curves.labels], t), p),
                         "time_s": np.tile(curves.time_s, c * p)})
    return pd.concat([keys, table], axis=1)


def curves_from_tables(predictions: pd.DataFrame, summary: pd.DataFrame, where: str) -> tuple[Curves, list[str]]:
    """The Curves of one condition from its predictions table and EMG summary, and its configured criteria."""
    require_columns(predictions, PREDICTION_KEYS, f"{where} predictions")
    muscles = [c for c in predictions.columns if c not in PREDICTION_KEYS]
    models = list(dict.fromkeys(predictions["model"].astype(str)))
    first = predictions[predictions["model"].astype(str) == models[0]]
    labels = list(dict.fromkeys(first["criterion"].astype(str)))
    parts = [first[first["criterion"].astype(str) == label] for label in labels]
    time_s = parts[0]["time_s"].to_numpy(dtype=float)
    people, emg = participants_emg(summary, time_s, muscles)

    def cube(model: str) -> np.ndarray:
        rows = predictions[predictions["model"].astype(str) == model]
        out = []
        for label in labels:
            part = rows[rows["criterion"].astype(str) == label]
            check_same_times(time_s, part["time_s"].to_numpy(dtype=float), f"{where} predictions of {label} ({model})")
            out.append(part[muscles].to_numpy(dtype=float))
        return np.array(out)

    if models == [COHORT_MODEL]:
        predicted = cube(COHORT_MODEL)
    else:
        missing = sorted(set(people) - set(models))
        if missing:
            raise ValueError(f"{where} predictions: no model for participants {missing} with EMG; re-run its "
                             "inference job")
        predicted = np.array([cube(pid) for pid in people])
    curves = Curves(time_s=time_s, muscles=tuple(muscles), labels=tuple(labels),
                    k=np.array([float(p["k"].iloc[0]) for p in parts]), predicted=predicted,
                    participants=people, emg=emg)
    configured = [label for label, p in zip(labels, parts, strict=True) if bool(p["configured"].iloc[0])]
    return curves, configured


def leave_one_condition_out(curves: Mapping[str, Curves], configured: Sequence[str],
                            delays_s: np.ndarray) -> pd.DataFrame:
    """Held-out metrics per condition, participant, muscle and criterion: the ``configured`` criteria by
    their labels and the family's fitted k (every criterion with a finite k) as :data:`FITTED`, each fitted
    on the other conditions only. ``curves``: per condition (at least two), on the same criteria and muscles."""
    names = list(curves)
    if len(names) < 2:
        raise ValueError(f"leave-one-condition-out needs >= 2 conditions, have {len(names)}")
    first = curves[names[0]]
    for name in names[1:]:
        if curves[name].labels != first.labels or curves[name].muscles != first.muscles:
            raise ValueError(f"condition {name!r} was fitted on other criteria or muscles than {names[0]!r} "
                             f"({curves[name].labels} vs {first.labels}); run every condition with one configuration")
    delays = np.asarray(delays_s, dtype=float)
    d = len(delays)
    pooled = {name: fit_sums(c, delays).pooled() for name, c in curves.items()}
    units = [(name, pid) for name in names for pid in curves[name].participants]
    gain = np.concatenate([pooled[name][0] for name in names])  # units x criteria x delays
    sse = np.concatenate([pooled[name][1] for name in names])
    n = np.concatenate([pooled[name][2] for name in names])
    unit_condition = np.array([u[0] for u in units])
    unit_participant = np.array([u[1] for u in units])
    weights = np.array([(unit_condition != held).astype(float) for held in names])  # held-out x units
    family = np.array([i for i in np.argsort(first.k, kind="stable") if np.isfinite(first.k[i])], dtype=int)
    # Each configured criterion on its own, and the fitted k over the family.
    choices = [(label, np.array([first.labels.index(label)])) for label in configured]
    if len(family):
        choices.append((FITTED, family))
    rows: list[dict] = []
    for label, columns in choices:
        best, _ = pooled_fit(sse[:, columns], n[:, columns], weights)
        for h, held in enumerate(names):
            c, j = int(columns[best[h] // d]), int(best[h] % d)
            train = weights[h] > 0
            target = curves[held]
            for i, pid in enumerate(target.participants):
                own = train & (unit_participant == pid)
                g = float(gain[own, c, j].mean()) if own.any() else float(gain[train, c, j].mean())
                for row in held_out_rows(target, i, c, float(delays[j]), g, label):
                    rows.append({"condition": held, "fitted_on": " ".join(x for x in names if x != held),
                                 "gain_from": "own other conditions" if own.any() else "others' mean", **row})
    return pd.DataFrame(rows)


def out_of_condition_summary(table: pd.DataFrame, order: Sequence[str]) -> pd.DataFrame:
    """Per held-out condition, muscle and criterion the mean (and SD) over participants of the held-out RMSE
    and r, and the rank of the mean RMSE within the condition and muscle (1 = lowest)."""
    g = table.groupby(["condition", "muscle", "criterion"], sort=False)
    out = g.agg(n_participants=("participant", "nunique"), rmse_mean=("rmse", "mean"), rmse_sd=("rmse", "std"),
                pearson_r_mean=("pearson_r", "mean"), k_mean=("k", "mean"),
                delay_s_mean=("delay_s", "mean")).reset_index()
    out["criterion"] = pd.Categorical(out["criterion"], categories=list(order), ordered=True)
    conditions = list(dict.fromkeys(table["condition"]))
    out["condition"] = pd.Categorical(out["condition"], categories=conditions, ordered=True)
    out = out.sort_values(["condition", "muscle", "criterion"]).reset_index(drop=True)
    out["rmse_rank"] = out.groupby(["condition", "muscle"], observed=True)["rmse_mean"].rank(method="min").astype(int)
    return out.astype({"criterion": str, "condition": str})


def out_of_condition_tests(table: pd.DataFrame, *, method: str, alpha: float) -> pd.DataFrame:
    """The repeated-measures test of the criteria on each participant's held-out RMSE and r averaged over
    the held-out conditions (a participant in several conditions is one block, not several)."""
    per = (table.groupby(["participant", "muscle", "criterion"], sort=False)[["rmse", "pearson_r"]].mean()
           .reset_index())
    return criteria_tests(per.assign(level="participant", method="global"), method=method, alpha=alpha)

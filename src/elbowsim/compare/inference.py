"""Which criterion explains the EMG: the inference stage as one function (docs/criteria-inference.md).

From the cohort model's frames, the optimisation stage's activations (the configured criteria) and the
participants' EMG: the Hill-Langmuir criterion solved (certified) on a grid of k, the per-participant and
cohort fits of k and the delay (:mod:`elbowsim.compare.inverse`), leave-one-participant-out predictions
(:mod:`elbowsim.compare.out_of_sample`) with the repeated-measures test of the held-out errors, and the
EMG-informed ceiling (:mod:`elbowsim.compare.ceiling`). The Snakemake adapter (scripts/inference.py)
reads and writes; tests call this directly.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from elbowsim.compare.ceiling import ceiling_tables
from elbowsim.compare.inverse import Curves, family_indices, fit_sums, fit_tables, participants_emg
from elbowsim.compare.out_of_condition import predictions_table
from elbowsim.compare.out_of_sample import FITTED, leave_one_participant_out, out_of_sample_summary
from elbowsim.compare.statistics import criteria_tests
from elbowsim.compare.tables import (
    J1,
    SUMMARY_COLUMNS,
    check_same_times,
    criterion_order,
    determined_rows,
    low_capacity_table,
    predicted_activation_table,
    require_columns,
)
from elbowsim.optimise.criteria import HillLangmuir
from elbowsim.optimise.heads import with_muscle_rows
from elbowsim.optimise.problem import Problem
from elbowsim.optimise.solve import solve

# The tables the stage writes, in the order of the rule's outputs.
STAGE_TABLES = ("fit", "profile", "grid_solver", "out_of_sample", "out_of_sample_summary", "out_of_sample_tests",
                "ceiling", "ceiling_summary", "predictions")
# The family fitted: the configured default Hill-Langmuir criterion (corrected form, half-saturation 0.5,
# total force), whose label is hill_langmuir_k<k>.
FAMILY_LABEL = re.compile(r"hill_langmuir_k(\d+(?:\.\d+)?)")


def k_grid(start: float, stop: float, step: float) -> np.ndarray:
    """The grid of k (start, start + step, ..., up to stop), rounded to 1e-9 so labels are stable."""
    n = int(np.floor((stop - start) / step + 1e-9)) + 1
    return np.round(start + step * np.arange(n), 9)


def delay_grid(lower: float, upper: float, step: float) -> np.ndarray:
    n = int(np.floor((upper - lower) / step + 1e-9)) + 1
    return np.round(lower + step * np.arange(n), 9)


def solve_grid(frames: pd.DataFrame, muscles: Sequence[str], activation: str,
               ks: Sequence[float]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The certified global optimum of the Hill-Langmuir criterion at every k of the grid: (activations
    table as the optimisation stage writes it, one row per k with its certification status)."""
    problem = Problem.from_frames(frames, muscles=list(muscles), activation=activation)
    tables, info = [], []
    for k in ks:
        criterion = HillLangmuir(float(k))
        table = solve(problem, criterion, "global")
        per_frame = table.drop_duplicates("time_s")
        solved = per_frame["status"].isin(["optimal", "infeasible"])
        gap = float(per_frame["certified_gap"].max()) if per_frame["certified_gap"].notna().any() else float("nan")
        not_certified = int((~solved).sum())
        info.append({"criterion": criterion.label, "k": float(k), "n_frames": len(per_frame),
                     "n_infeasible": int((per_frame["status"] == "infeasible").sum()),
                     "n_not_certified": not_certified, "max_certified_gap": gap,
                     "status": "certified" if not_certified == 0 and gap <= 1e-9 else
                     f"not certified on {not_certified} frames (max gap {gap:.3g})"})
        full = with_muscle_rows(table, problem) if activation == "per_head" else table
        tables.append(full)
    return pd.concat(tables, ignore_index=True), pd.DataFrame(info)


def family_k(label: str) -> float:
    """k of a label of the fitted family, NaN for any other criterion."""
    m = FAMILY_LABEL.fullmatch(label)
    return float(m.group(1)) if m else float("nan")


def as_envelope(predicted: np.ndarray, time_s: np.ndarray, rms_window_s: float) -> np.ndarray:
    """The predicted activations as the EMG chain would see them: the centred moving RMS over
    ``rms_window_s`` (... x frames x muscles, along the frames; the cycle repeats, so the window wraps).
    A frame whose window touches an undetermined (NaN) frame becomes NaN: its envelope would carry values
    no fit can trust. ``rms_window_s`` 0 leaves the predictions as they are."""
    dt = float(time_s[1] - time_s[0])
    half = int(round(rms_window_s / dt / 2))
    if half <= 0:
        return predicted
    closed = np.allclose(predicted[..., 0, :], predicted[..., -1, :], equal_nan=True)
    body = predicted[..., :-1, :] if closed else predicted
    sq = body * body
    total = np.zeros_like(sq)
    for shift in range(-half, half + 1):
        total = total + np.roll(sq, shift, axis=-2)
    out = np.sqrt(total / (2 * half + 1))
    return np.concatenate([out, out[..., :1, :]], axis=-2) if closed else out


def model_predictions(activations: pd.DataFrame, grid: pd.DataFrame, frames: pd.DataFrame, muscles: Sequence[str],
                      min_capacity_fraction: float) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """One model's configured criteria (global method) then its grid of k: (labels, time_s, determined
    activations as criteria x frames x muscles, NaN where undetermined)."""
    configured = criterion_order(activations.loc[activations["method"] == "global", "criterion"].unique())
    grid_labels = [c for c in criterion_order(grid["criterion"].unique()) if c not in configured]
    predicted, time_s = [], None
    for label in configured:
        wide = predicted_activation_table(activations, method="global", criterion=label, frames=frames,
                                          min_capacity_fraction=min_capacity_fraction)
        time_s = wide.index.to_numpy(dtype=float)
        predicted.append(wide.reindex(columns=list(muscles)).to_numpy(dtype=float))
    # The grid's tables in one pass: the same rule as predicted_activation_table (solved frames, not
    # zero_capacity, capacity >= min_capacity_fraction F0), the capacity computed once.
    low = low_capacity_table(grid, frames=frames, min_capacity_fraction=min_capacity_fraction)
    sel = grid[grid["criterion"].isin(grid_labels) & grid["muscle"].isin(list(muscles))]
    values = sel["activation"].astype(float).where(determined_rows(sel, low_capacity=low))
    cube = (sel.assign(activation=values).pivot_table(index=["criterion", "time_s"], columns="muscle",
                                                      values="activation", dropna=False, aggfunc="first")
            .reindex(columns=list(muscles)))
    for label in grid_labels:
        wide = cube.loc[label]
        if time_s is None:
            time_s = wide.index.to_numpy(dtype=float)
        check_same_times(time_s, wide.index.to_numpy(dtype=float), f"grid solve {label}")
        predicted.append(wide.to_numpy(dtype=float))
    return (*configured, *grid_labels), time_s, np.array(predicted)


def build_curves(activations: pd.DataFrame, grid: pd.DataFrame, summary: pd.DataFrame, frames: pd.DataFrame,
                 muscles: Sequence[str], min_capacity_fraction: float, rms_window_s: float = 0.0,
                 own: Mapping[str, tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]] | None = None) -> Curves:
    """The configured criteria (global method) and the grid as one Curves, with the participants' EMG; with
    ``rms_window_s`` the predictions as envelopes (:func:`as_envelope`). ``own``: per participant with a
    model of their own, its (activations, grid, frames); those participants are fitted to their own
    model's predictions, the others to the cohort model's (``predicted`` is then per participant)."""
    require_columns(summary, SUMMARY_COLUMNS, "EMG summary")
    labels, time_s, cohort = model_predictions(activations, grid, frames, muscles, min_capacity_fraction)
    people, emg = participants_emg(summary, time_s, muscles)
    mine = {p: v for p, v in (own or {}).items() if p in people}
    predicted = cohort
    if mine:
        per = []
        for pid in people:
            if pid not in mine:
                per.append(cohort)
                continue
            their_labels, their_t, theirs = model_predictions(*mine[pid], muscles, min_capacity_fraction)
            if their_labels != labels:
                raise ValueError(f"participant {pid}'s own model was solved for other criteria ({their_labels}) "
                                 f"than the cohort model ({labels}); re-run its optimisation")
            check_same_times(time_s, their_t, f"participant {pid}'s own model")
            per.append(theirs)
        predicted = np.array(per)
    return Curves(time_s=time_s, muscles=tuple(muscles), labels=labels,
                  k=np.array([family_k(label) for label in labels]),
                  predicted=as_envelope(predicted, time_s, rms_window_s),
                  participants=people, emg=emg)


def inference_stage(activations: pd.DataFrame, frames: pd.DataFrame, summary: pd.DataFrame, *,
                    settings: Mapping[str, Any], muscles: Sequence[str], activation: str = "shared",
                    min_capacity_fraction: float, repeated_measures: str, alpha: float,
                    rms_window_s: float = 0.0,
                    own_models: Mapping[str, tuple[pd.DataFrame, pd.DataFrame]] | None = None) -> dict[str, pd.DataFrame]:
    """Every table of the stage (keys: :data:`STAGE_TABLES`); ``settings`` is the config's ``inference``
    block (k_grid, delay_s, confidence_level, bootstrap_resamples, seed, ceiling); ``rms_window_s`` the EMG
    chain's moving-RMS window (``emg.rms_window_s``), applied to the predictions before they are fitted.
    ``own_models``: per participant with a model of their own (own hand load, per-participant scaling) its
    (frames, activations); the grid is solved on each, and those participants are fitted, held out and
    given the ceiling on their own model, never on the cohort's (the comparison stage's rule)."""
    ks = k_grid(**settings["k_grid"])
    delays = delay_grid(settings["delay_s"]["lower"], settings["delay_s"]["upper"], settings["delay_s"]["step"])
    grid, grid_info = solve_grid(frames, muscles, activation, ks)
    infos = [grid_info.assign(model="cohort")]
    with_emg = set(map(str, summary["participant"].unique()))
    own: dict[str, tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]] = {}
    for pid, (own_frames, own_activations) in sorted((own_models or {}).items()):
        if pid in with_emg:
            own_grid, own_info = solve_grid(own_frames, muscles, activation, ks)
            infos.append(own_info.assign(model=f"participant {pid}"))
            own[pid] = (own_activations, own_grid, own_frames)
    grid_info = pd.concat(infos, ignore_index=True)
    grid_info = grid_info[["model", *[c for c in grid_info.columns if c != "model"]]]
    curves = build_curves(activations, grid, summary, frames, muscles, min_capacity_fraction, rms_window_s,
                          own=own)
    sums = fit_sums(curves, delays)
    family = family_indices(curves, [HillLangmuir(float(k)).label for k in ks])
    j1 = curves.labels.index(J1) if J1 in curves.labels else None
    fit, profile = fit_tables(curves, sums, family, j1, level=settings["confidence_level"],
                              resamples=settings["bootstrap_resamples"], seed=settings["seed"])
    configured = [i for i, label in enumerate(curves.labels)
                  if label in set(activations.loc[activations["method"] == "global", "criterion"])]
    order = [curves.labels[i] for i in configured] + [FITTED]
    if len(curves.participants) < 2:  # nobody to fit on or calibrate on: the tables say why
        note = f"needs >= 2 participants with EMG, have {len(curves.participants)}"
        held, tests = pd.DataFrame({"note": [note]}), pd.DataFrame({"note": [note]})
        summary = pd.DataFrame({"note": [note]})
    else:
        held = leave_one_participant_out(curves, sums, configured, family)
        summary = out_of_sample_summary(held, order)
        tests = criteria_tests(held.assign(level="participant", method="global"), method=repeated_measures,
                               alpha=alpha)
    if len(curves.participants) < 2 or activation != "shared":
        note = ("model.activation: per_head (the ceiling needs one activation per muscle, as the EMG has)"
                if activation != "shared" else f"needs >= 2 participants with EMG, have {len(curves.participants)}")
        ceiling, ceiling_summary = pd.DataFrame({"note": [note]}), pd.DataFrame({"note": [note]})
    else:
        models = [own[pid][2] if pid in own else frames for pid in curves.participants]
        ceiling, ceiling_summary = ceiling_tables(curves, models, muscles, activation, settings["ceiling"], delays)
    return {"fit": fit, "profile": profile, "grid_solver": grid_info, "out_of_sample": held,
            "out_of_sample_summary": summary, "out_of_sample_tests": tests,
            "ceiling": ceiling, "ceiling_summary": ceiling_summary,
            # What was fitted, for the conditions' leave-one-condition-out (elbowsim.compare.out_of_condition).
            "predictions": predictions_table(curves, [curves.labels[i] for i in configured])}

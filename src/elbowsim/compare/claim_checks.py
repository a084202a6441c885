"""The paper's claims C1-C4 evaluated on arrays: one model's determined activations (and normalised forces)
per criterion as columns x frames arrays. :func:`elbowsim.compare.claims.claims_from_predictions` turns
wide tables into these arrays; the uncertainty stage passes its draws' arrays directly, so every draw's
claims are this module's code without a table per draw."""

from __future__ import annotations

import re
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from elbowsim.compare.tables import J1, check_positive, check_same_times, emg_wide, hill_criterion

KS = (1, 2, 3, 4)
C1_QUANTITIES = ("normalised_force", "activation")
_C1_TEXT = {"rms_normalised_force": "the muscle force normalised by F0", "rms_activation": "the activation"}
J1_J2_COLUMNS = ("k", "muscle", "n_frames", "rms_activation", "rms_normalised_force", "max_activation",
                 "max_activation_time_s", "max_activation_capacity")


@dataclass(frozen=True)
class Curves:
    """One model's curves of several criteria: ``values[criterion]`` is columns x frames (NaN where
    undetermined), the columns named by ``columns`` (muscles or heads), the frames at ``time_s``."""

    time_s: np.ndarray
    columns: tuple[str, ...]
    values: Mapping[str, np.ndarray]

    @classmethod
    def of_tables(cls, tables: Mapping[str, pd.DataFrame]) -> Curves:
        """The wide time_s x column tables as arrays, every table aligned with the J1 table if there is
        one, else with the first."""
        like = tables[J1] if J1 in tables else next(iter(tables.values()))

        def aligned(table: pd.DataFrame) -> np.ndarray:
            same = table.index.equals(like.index) and table.columns.equals(like.columns)
            return np.ascontiguousarray((table if same else table.reindex_like(like)).to_numpy(dtype=float).T)

        return cls(time_s=like.index.to_numpy(dtype=float), columns=tuple(str(c) for c in like.columns),
                   values={name: aligned(table) for name, table in tables.items()})

    def column(self, criterion: str, name: str) -> np.ndarray:
        if name not in self.columns:
            raise KeyError(name)
        return self.values[criterion][self.columns.index(name)]


@dataclass(frozen=True)
class CohortEmg:
    """The cohort-mean EMG as claim C4 reads it (:meth:`of` a cohort summary), built once when the claims
    of many models are evaluated against the same EMG."""

    time_s: np.ndarray
    curves: dict[str, np.ndarray]
    counts_text: str

    @classmethod
    def of(cls, cohort_summary: pd.DataFrame) -> CohortEmg:
        wide = emg_wide(cohort_summary, "cohort summary")
        return cls(time_s=wide.index.to_numpy(dtype=float),
                   curves={str(m): wide[m].to_numpy(dtype=float) for m in wide.columns},
                   counts_text=_emg_counts_text(cohort_summary))


def emg_participant_counts(cohort_summary: pd.DataFrame) -> dict[str, int]:
    """Per muscle with EMG: the largest number of participants in its cohort mean (``n_participants``)."""
    if "n_participants" not in cohort_summary.columns:
        return {}
    rows = cohort_summary[cohort_summary["mean"].notna()]
    return {str(m): int(n) for m, n in rows.groupby("muscle", sort=False)["n_participants"].max().items()}


def _emg_counts_text(cohort_summary: pd.DataFrame) -> str:
    counts = emg_participant_counts(cohort_summary)
    return ("; EMG of " + ", ".join(f"{m} n = {n}" for m, n in counts.items())) if counts else ""


def _rms(x: np.ndarray) -> float:
    x = x[np.isfinite(x)]
    return float(np.sqrt(np.mean(x * x))) if len(x) else float("nan")


def _nanmean(x: np.ndarray) -> float:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all NaN: NaN, as a table's skipna mean
        return float(np.nanmean(x))


def _first_max(values: Sequence[float], what: str) -> int:
    """The position of the first largest non-NaN value (as a table's ``idxmax``)."""
    x = np.asarray(values, dtype=float)
    if np.isnan(x).all():
        raise ValueError(f"{what} is undefined everywhere (no determined frames); check the criteria's "
                         "solutions and comparison.min_capacity_fraction")
    return int(np.nanargmax(x))


def j1_j2_arrays(pred: Curves, force: Curves | None, ks: Sequence[int]) -> dict[str, list[Any]]:
    """J1 against each J2,k per column (as :func:`~elbowsim.compare.claims.j1_j2_differences`'s table, in
    its row order: k, then column), from the determined activations and normalised forces."""
    out: dict[str, list[Any]] = {name: [] for name in J1_J2_COLUMNS}
    a0 = pred.values[J1]
    f0 = force.values[J1] if force is not None else None
    for k in ks:
        other_a = pred.values[hill_criterion(k)]
        other_f = force.values[hill_criterion(k)] if force is not None else None
        for j, muscle in enumerate(pred.columns):
            da = other_a[j] - a0[j]
            df = other_f[j] - f0[j] if other_f is not None and f0 is not None else np.full(da.shape, np.nan)
            finite = np.isfinite(da)
            df = np.where(finite, df, np.nan)
            if finite.any():
                i = int(np.nanargmax(np.abs(da)))
                peak, at = float(abs(da[i])), float(pred.time_s[i])
                capacity = float(df[i] / da[i]) if peak > 1e-9 and np.isfinite(df[i]) else float("nan")
            else:
                peak = at = capacity = float("nan")
            for name, value in zip(J1_J2_COLUMNS, (k, muscle, int(finite.sum()), _rms(da), _rms(df), peak, at,
                                                   capacity), strict=True):
                out[name].append(value)
    return out


def claim_c1(c1: Mapping[str, Sequence[Any]], c1_quantity: str, little_threshold: float,
             min_capacity_fraction: float) -> dict[str, Any]:
    """C1 from :func:`j1_j2_arrays`: the worst muscle and k decide; it holds only when both the force
    (F/F0) and the activation differences are little."""
    key = "rms_normalised_force" if c1_quantity == "normalised_force" else "rms_activation"
    other = "rms_activation" if key == "rms_normalised_force" else "rms_normalised_force"

    def row(i: int) -> dict[str, Any]:
        return {name: c1[name][i] for name in J1_J2_COLUMNS}

    worst = row(_first_max(c1[key], f"claim C1: the RMS difference of {_C1_TEXT[key]}"))
    worst_other = row(_first_max(c1[other], f"claim C1: the RMS difference of {_C1_TEXT[other]}"))
    top = row(_first_max(c1["max_activation"], "claim C1: the largest activation difference"))
    values = np.asarray(c1[key], dtype=float)
    ks = np.asarray(c1["k"])
    per_k = {int(k): float(np.max(v[~np.isnan(v)])) if (~np.isnan(v)).any() else float("nan")
             for k in sorted(set(ks.tolist())) for v in [values[ks == k]]}
    unit = "F/F0" if key == "rms_normalised_force" else "activation"
    other_unit = "activation" if unit == "F/F0" else "F/F0"
    ok_key = bool(worst[key] <= little_threshold)
    ok_other = bool(worst_other[other] <= little_threshold)
    where = f"{top['muscle']} k{int(top['k'])} at t = {top['max_activation_time_s']:g} s"
    if np.isfinite(top["max_activation_capacity"]):
        where += f", active capacity {100 * top['max_activation_capacity']:.1f} % of F0"
    force_ok, activation_ok = (ok_key, ok_other) if unit == "F/F0" else (ok_other, ok_key)
    verdict = {(True, True): "holds on force and on activation", (True, False): "holds on force, not on activation",
               (False, True): "holds on activation, not on force",
               (False, False): "fails on force and on activation"}[(force_ok, activation_ok)]
    return {"claim": "C1", "quantity": f"RMS over the cycle of {_C1_TEXT[key]} and of {_C1_TEXT[other]} "
            f"(J1 - J2,k), per muscle and k = 1..4, determined frames only (active capacity >= "
            f"{100 * min_capacity_fraction:g} % of F0); holds if the worst of BOTH <= {little_threshold:g}. "
            "Also: max |a_J1 - a_J2,k| over frames",
            "value": f"worst RMS {unit} {worst[key]:.4f} ({worst['muscle']} k{int(worst['k'])}; "
            "per k " + ", ".join(f"k{k} {v:.4f}" for k, v in per_k.items())
            + f"); worst RMS {other_unit} {worst_other[other]:.4f} "
            f"({worst_other['muscle']} k{int(worst_other['k'])}); max |da| {top['max_activation']:.4f} "
            f"({where}); {verdict}",
            "holds": ok_key and ok_other}


def require_muscles(columns: Sequence[str], names: Sequence[str], claim: str) -> None:
    missing = [n for n in names if n not in set(columns)]
    if missing:
        raise ValueError(f"claim {claim} needs muscles {missing}; add them to model.active_muscles")


def flexor_overlap(pred: Curves, criterion: str, muscles: Sequence[str]) -> float:
    """Cycle mean of min(a_1, a_2) of the two ``muscles`` under ``criterion`` (determined frames)."""
    require_muscles(pred.columns, muscles, "C2")
    both = np.minimum(pred.column(criterion, muscles[0]), pred.column(criterion, muscles[1]))
    return float(np.nanmean(both)) if np.isfinite(both).any() else float("nan")


def claims_c2_c3(pred: Curves, sharing: Mapping[int, float], sharing_muscles: Sequence[str],
                 silent_threshold: float) -> list[dict[str, Any]]:
    """C2: among k = 1..4, k = 4 has the lowest mean biceps, highest mean brachioradialis and the most
    flexor load sharing (``sharing``, :func:`flexor_overlap`). The moment-based Falconer-Winter index
    is not reported: the moment constraint fixes the moments almost entirely, so it is the same for every
    k. C3: k = 1 has the highest mean biceps; its brachioradialis never exceeds ``silent_threshold``."""
    biceps = {k: _nanmean(pred.column(hill_criterion(k), "biceps")) for k in KS}
    brachio = {k: _nanmean(pred.column(hill_criterion(k), "brachioradialis")) for k in KS}
    holds2 = (min(biceps, key=biceps.get) == 4 and max(brachio, key=brachio.get) == 4
              and max(sharing, key=sharing.get) == 4)
    pair = "+".join(sharing_muscles)
    c2 = {"claim": "C2", "quantity": "among k = 1..4: cycle-mean biceps activation (lowest?), cycle-mean "
          f"brachioradialis activation (highest?), flexor co-activation = cycle-mean min(a) of {pair} "
          "(highest?); determined frames only",
          "value": "biceps " + _fmt(biceps) + "; brachioradialis " + _fmt(brachio) + f"; co-activation "
          f"{pair} " + _fmt(sharing),
          "holds": bool(holds2)}
    k1_brachio = pred.column(hill_criterion(1), "brachioradialis")
    brachio_peak = float("nan") if np.isnan(k1_brachio).all() else float(np.nanmax(k1_brachio))
    holds3 = max(biceps, key=biceps.get) == 1 and brachio_peak <= silent_threshold
    c3 = {"claim": "C3", "quantity": "among k = 1..4: cycle-mean biceps activation (highest?); peak "
          f"brachioradialis activation at k = 1 (silent if <= {silent_threshold:g})",
          "value": "biceps " + _fmt(biceps) + f"; brachioradialis peak k1 {brachio_peak:.4f}",
          "holds": bool(holds3)}
    return [c2, c3]


def claim_c4(pred: Curves, emg: CohortEmg, rmse_k4: Mapping[str, float], lo: float, hi: float) -> dict[str, Any]:
    """C4: mid-range RMSE (mean over muscles) lowest for k = 4 among all criteria; triceps worst at k = 4
    (``rmse_k4``: the full-cycle cohort RMSE per muscle at k = 4, in the metrics' order)."""
    check_same_times(pred.time_s, emg.time_s, "cohort summary")
    window = (pred.time_s >= lo - 1e-12) & (pred.time_s <= hi + 1e-12)
    mid = {}
    for c, values in pred.values.items():
        per_muscle = [np.sqrt(_nanmean((values[j, window] - emg.curves[m][window]) ** 2))
                      for j, m in enumerate(pred.columns) if m in emg.curves]
        mid[c] = float(np.mean(per_muscle))
    if "triceps" not in rmse_k4:
        raise ValueError(f"metrics lack a cohort row for criterion {hill_criterion(4)!r} and muscle 'triceps'; "
                         "compute comparison_metrics for that method")
    names = list(rmse_k4)
    worst = names[_first_max([rmse_k4[m] for m in names], "claim C4: the k = 4 RMSE")]
    holds4 = min(mid, key=mid.get) == hill_criterion(4) and worst == "triceps"
    return {"claim": "C4", "quantity": f"mean over muscles of RMSE vs cohort-mean EMG for {lo:g} <= t <= "
            f"{hi:g} s (lowest for k = 4 among all criteria?); full-cycle cohort RMSE per muscle at k = 4 "
            "(largest for triceps?)",
            "value": "mid-range RMSE " + ", ".join(f"{short_name(c)} {v:.4f}" for c, v in mid.items())
            + "; k4 RMSE " + ", ".join(f"{m} {v:.4f}" for m, v in rmse_k4.items()) + emg.counts_text,
            "holds": bool(holds4)}


def claim_rows(pred: Curves, force: Curves | None, emg: CohortEmg, rmse_k4: Mapping[str, float] | None, *,
               why: Mapping[str, str], mid_range_s: tuple[float, float], little_threshold: float,
               silent_threshold: float, c1_quantity: str, sharing_muscles: Sequence[str],
               min_capacity_fraction: float) -> dict[str, dict[str, Any]]:
    """Per claim of ``why`` (in its order) its row: ``claim``, ``quantity``, ``value`` (text) and ``holds``;
    a claim that is not testable (``why[claim]`` says why) has that reason as its value and NA. ``force``:
    for C1; ``rmse_k4``: for C4 (None when C4 is not testable)."""
    little_threshold = check_positive(little_threshold, "little_threshold")
    silent_threshold = check_positive(silent_threshold, "silent_threshold")
    rows: dict[str, dict[str, Any]] = {}
    if not why["C1"]:
        rows["C1"] = claim_c1(j1_j2_arrays(pred, force, KS), c1_quantity, little_threshold, min_capacity_fraction)
    if not why["C2"] or not why["C3"]:
        sharing = {k: float("nan") if why["C2"] else flexor_overlap(pred, hill_criterion(k), sharing_muscles)
                   for k in KS}
        c2, c3 = claims_c2_c3(pred, sharing, sharing_muscles, silent_threshold)
        rows.update({c["claim"]: c for c in (c2, c3) if not why[c["claim"]]})
    if not why["C4"]:
        if rmse_k4 is None:
            raise ValueError("claim C4 needs the cohort RMSE per muscle at k = 4")
        rows["C4"] = claim_c4(pred, emg, rmse_k4, *mid_range_s)
    return {c: rows.get(c) or {"claim": c, "quantity": "", "value": why[c], "holds": pd.NA} for c in why}


def _fmt(values: Mapping[int, float]) -> str:
    return ", ".join(f"k{k} {v:.4f}" for k, v in values.items())


def short_name(criterion: str) -> str:
    """J1, or k<k> for a Hill-Langmuir criterion; other names as they are."""
    if criterion == J1:
        return "J1"
    m = re.fullmatch(r"hill_langmuir_k(\d+)", criterion)
    return f"k{m.group(1)}" if m else criterion

"""Agreement of one predicted activation curve with one EMG curve, and the table of them.

Conventions (see docs/comparison.md):

- ``predicted`` is a model activation curve, ``observed`` the EMG envelope normalised to MVC, both on the
  same uniform time grid (the 201 model frames over one 2-s cycle).
- EMG *leads* force by the electromechanical delay, so the EMG is shifted *later* by ``delay_s`` before
  the delayed metrics: ``observed_delayed(t) = observed(t - delay_s)``, compared where ``t - delay_s``
  lies on the grid.
- ``lag_s`` is the shift applied to the EMG (positive = EMG moved later, i.e. EMG leads the prediction)
  that maximises the Pearson correlation of the overlapping samples within ``+/- lag_search_s``.
- Undetermined rows (see :mod:`elbowsim.compare.tables`) are NaN; every metric uses only samples where
  both curves are finite (``n_samples`` says how many).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from elbowsim.compare.own_models import cohort_prediction
from elbowsim.compare.statistics import pearson_test
from elbowsim.compare.tables import (
    ACTIVATION_COLUMNS,
    COHORT_COLUMNS,
    MIN_CAPACITY_FRACTION,
    SUMMARY_COLUMNS,
    capacity_mask,
    check_capacity_fraction,
    check_fraction,
    check_positive,
    check_same_times,
    criterion_order,
    emg_wide,
    predicted_activation_table,
    require_columns,
)

# Curves whose range is below this are constant: correlation and onset are undefined (NaN), not noise.
FLAT_RANGE = 1e-9


def _pearson(x: np.ndarray, y: np.ndarray) -> float:
    if len(x) < 3 or np.ptp(x) < FLAT_RANGE or np.ptp(y) < FLAT_RANGE:
        return float("nan")
    dx, dy = x - x.mean(), y - y.mean()
    return float(np.clip(np.sum(dx * dy) / np.sqrt(np.sum(dx * dx) * np.sum(dy * dy)), -1.0, 1.0))


def _uniform_step(time_s: np.ndarray) -> float:
    steps = np.diff(time_s)
    if len(steps) == 0 or np.any(steps <= 0):
        raise ValueError("time_s must be strictly increasing with at least two samples")
    dt = float(np.median(steps))
    if np.max(np.abs(steps - dt)) > 1e-6 * dt:
        raise ValueError(f"time_s must be uniformly spaced (steps range {steps.min():g}-{steps.max():g} s); "
                         "resample both curves onto the model's frame grid first")
    return dt


def _onset_offset(x: np.ndarray, t: np.ndarray, fraction: float) -> tuple[float, float]:
    """First up-crossing and last down-crossing of min + fraction (max - min), linearly interpolated.

    A curve already above the level at the first (last) sample has its onset (offset) at that sample.
    """
    ok = np.isfinite(x)
    x, t = x[ok], t[ok]
    if len(x) < 2 or np.ptp(x) < FLAT_RANGE:
        return float("nan"), float("nan")
    level = x.min() + fraction * (x.max() - x.min())
    above = np.flatnonzero(x >= level)
    i0, i1 = above[0], above[-1]
    if i0 == 0:
        onset = t[0]
    else:
        onset = t[i0 - 1] + (level - x[i0 - 1]) / (x[i0] - x[i0 - 1]) * (t[i0] - t[i0 - 1])
    if i1 == len(x) - 1:
        offset = t[-1]
    else:
        offset = t[i1] + (x[i1] - level) / (x[i1] - x[i1 + 1]) * (t[i1 + 1] - t[i1])
    return float(onset), float(offset)


def _sprague_geers(computed: np.ndarray, measured: np.ndarray, t: np.ndarray) -> tuple[float, float, float]:
    """Sprague & Geers (2004) magnitude, phase and combined errors; integrals by the trapezoid rule."""
    psi_mm = np.trapezoid(measured * measured, t)
    psi_cc = np.trapezoid(computed * computed, t)
    psi_mc = np.trapezoid(measured * computed, t)
    magnitude = float(np.sqrt(psi_cc / psi_mm) - 1.0) if psi_mm > 0 else float("nan")
    if psi_mm > 0 and psi_cc > 0:
        phase = float(np.arccos(np.clip(psi_mc / np.sqrt(psi_mm * psi_cc), -1.0, 1.0)) / np.pi)
    else:
        phase = float("nan")
    return magnitude, phase, float(np.hypot(magnitude, phase))


def shift_later(values: np.ndarray, time_s: np.ndarray, shift_s: float) -> np.ndarray:
    """values(t - shift_s) by linear interpolation; NaN where t - shift_s falls before the first sample."""
    source_t = time_s - shift_s
    out = np.interp(source_t, time_s, values)
    out[source_t < time_s[0] - 1e-12] = np.nan
    return out


def rmse_and_r(predicted: np.ndarray, observed: np.ndarray) -> tuple[int, float, float]:
    """(samples where both curves are finite, RMSE and Pearson r over them) of two curves on one grid."""
    ok = np.isfinite(predicted) & np.isfinite(observed)
    n = int(ok.sum())
    rmse = float(np.sqrt(np.mean((predicted[ok] - observed[ok]) ** 2))) if n else float("nan")
    return n, rmse, _pearson(predicted[ok], observed[ok])


def _lag_search(p: np.ndarray, o: np.ndarray, dt: float, lag_search_s: float) -> tuple[float, float, bool]:
    """(lag_s, r_at_lag, lag_at_bound) of the EMG shift maximising r; ties go to the smallest |lag|."""
    max_shift = int(np.floor(lag_search_s / dt + 1e-9))
    best_lag, best_r, best_shift = float("nan"), -np.inf, 0
    for shift in sorted(range(-max_shift, max_shift + 1), key=lambda s: (abs(s), s)):
        # EMG moved later by `shift` samples: pair p[i] with o[i - shift].
        if shift >= 0:
            pp, oo = p[shift:], o[: len(o) - shift]
        else:
            pp, oo = p[: len(p) + shift], o[-shift:]
        keep = np.isfinite(pp) & np.isfinite(oo)
        r_s = _pearson(pp[keep], oo[keep])
        if np.isfinite(r_s) and r_s > best_r + 1e-12:
            best_lag, best_r, best_shift = shift * dt, r_s, shift
    r_at_lag = best_r if np.isfinite(best_lag) else float("nan")
    # At the edge of the search window r still rises outward: the lag is "at least" this, no maximum found.
    at_bound = bool(np.isfinite(best_lag) and max_shift > 0 and abs(best_shift) == max_shift)
    return best_lag, r_at_lag, at_bound


def _checked_curves(predicted: np.ndarray, observed: np.ndarray,
                    time_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    p = np.asarray(predicted, dtype=float)
    o = np.asarray(observed, dtype=float)
    t = np.asarray(time_s, dtype=float)
    if p.ndim != 1 or o.shape != p.shape or t.shape != p.shape:
        raise ValueError(f"predicted, observed and time_s must be 1-D of equal length, got shapes "
                         f"{p.shape}, {o.shape}, {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError("time_s contains NaN or inf")
    return p, o, t, _uniform_step(t)


def compare_curves(predicted: np.ndarray, observed: np.ndarray, time_s: np.ndarray, *, delay_s: float,
                   lag_search_s: float, onset_threshold: float) -> dict[str, float]:
    """All agreement metrics between one predicted activation curve and one EMG curve.

    Returns a dict with: ``n_samples``, ``rmse``, ``pearson_r``, ``r_ci_low``, ``r_ci_high`` (Fisher z,
    95 %), ``p_value`` (two-sided, t with n - 2 df; both from :func:`~elbowsim.compare.statistics.pearson_test`),
    ``delay_s``, ``n_samples_delayed``, ``rmse_delayed``,
    ``pearson_r_delayed`` (EMG shifted later by ``delay_s``), ``lag_s`` and ``r_at_lag`` (shift of the EMG,
    positive = later, maximising r within +/- ``lag_search_s``; ties go to the smallest |lag|),
    ``lag_at_bound`` (True when the best lag is the largest shift searched, +/- ``lag_search_s``: no
    interior maximum, the lag is *at least* that), ``sg_magnitude``, ``sg_phase``, ``sg_combined``
    (Sprague-Geers, EMG as the measurement), ``onset_*_s``/``offset_*_s`` for predicted and observed and
    their ``*_difference_s`` (predicted - observed; positive = prediction later), and ``note``: empty, or
    why some metrics are NaN (e.g. "prediction constant: r, CI, lag, Sprague-Geers, onset/offset undefined").
    """
    p, o, t, dt = _checked_curves(predicted, observed, time_s)
    delay_s = check_positive(delay_s, "delay_s (cohorts.<name>.emg_delay_s)", allow_zero=True)
    lag_search_s = check_positive(lag_search_s, "lag_search_s (comparison.lag_search_s)", allow_zero=True)
    onset_threshold = check_fraction(onset_threshold, "onset_threshold (comparison.onset_threshold)")
    if delay_s > t[-1] - t[0]:
        raise ValueError(f"delay_s = {delay_s:g} s exceeds the curve duration {t[-1] - t[0]:g} s")

    out: dict[str, float] = {}
    ok = np.isfinite(p) & np.isfinite(o)
    n, out["rmse"], r = rmse_and_r(p, o)
    out["n_samples"] = n
    out["pearson_r"] = r
    nan = float("nan")
    # Inference only where r is defined (the flat-curve rule above, not SciPy's constant-input warning).
    p_value, out["r_ci_low"], out["r_ci_high"] = pearson_test(p[ok], o[ok]) if np.isfinite(r) else (nan, nan, nan)
    out["p_value"] = p_value

    out["delay_s"] = delay_s
    out["n_samples_delayed"], out["rmse_delayed"], out["pearson_r_delayed"] = rmse_and_r(p, shift_later(o, t, delay_s))
    out["lag_s"], out["r_at_lag"], out["lag_at_bound"] = _lag_search(p, o, dt, lag_search_s)

    if n >= 2:
        out["sg_magnitude"], out["sg_phase"], out["sg_combined"] = _sprague_geers(p[ok], o[ok], t[ok])
    else:
        out["sg_magnitude"] = out["sg_phase"] = out["sg_combined"] = nan

    on_p, off_p = _onset_offset(p, t, onset_threshold)
    on_o, off_o = _onset_offset(o, t, onset_threshold)
    out.update(onset_predicted_s=on_p, onset_observed_s=on_o, onset_difference_s=on_p - on_o,
               offset_predicted_s=off_p, offset_observed_s=off_o, offset_difference_s=off_p - off_o)
    out["note"] = _undefined_note(out, p[ok], o[ok])
    return out


_UNDEFINED_GROUPS = (("r", ("pearson_r",)), ("CI", ("r_ci_low",)), ("lag", ("lag_s",)),
                     ("Sprague-Geers", ("sg_combined",)), ("onset/offset", ("onset_difference_s",)))


def _undefined_note(out: Mapping[str, Any], p: np.ndarray, o: np.ndarray) -> str:
    """Why some metrics are NaN, e.g. "prediction constant: r, CI, lag, Sprague-Geers undefined"; "" if none."""
    undefined = [label for label, keys in _UNDEFINED_GROUPS if any(not np.isfinite(out[k]) for k in keys)]
    if not undefined:
        return ""
    reasons = []
    if len(p) < 4:
        reasons.append(f"only {len(p)} determined samples")
    else:
        if np.ptp(p) < FLAT_RANGE:
            reasons.append("prediction constant")
        if np.ptp(o) < FLAT_RANGE:
            reasons.append("EMG constant")
    return f"{' and '.join(reasons) or 'undefined'}: {', '.join(undefined)} undefined"



# --------------------------------------------------------------------------------- tables of metrics

def _emg_sets(cohort_summary: pd.DataFrame, summary: pd.DataFrame | None) -> list[tuple[str, str, pd.DataFrame]]:
    """(level, participant, wide EMG) for the cohort mean and, given ``summary``, each participant."""
    sets: list[tuple[str, str, pd.DataFrame]] = [("cohort", "all", emg_wide(cohort_summary, "cohort summary"))]
    if summary is not None:
        for pid, part in summary.groupby("participant", sort=True):
            sets.append(("participant", str(pid), emg_wide(part, f"EMG summary (participant {pid})")))
    return sets


# Long: the argument checks, the cohort's prediction and one loop over criteria, EMG sets and muscles.
def comparison_metrics(activations: pd.DataFrame, summary: pd.DataFrame | None, cohort_summary: pd.DataFrame,
                       *, method: str = "global", delay_s: float, lag_search_s: float,
                       onset_threshold: float,
                       participant_activations: Mapping[str, pd.DataFrame] | None = None,
                       every_participant_own: bool = True,
                       min_capacity_fraction: float = MIN_CAPACITY_FRACTION,
                       frames: pd.DataFrame | None = None) -> pd.DataFrame:
    """Metrics of every criterion x muscle on the cohort mean EMG and on each participant's mean EMG.

    Columns: ``level`` (cohort | participant), ``participant`` ("all" for the cohort), ``muscle``,
    ``criterion``, ``method`` and every key of :func:`compare_curves`. Muscles compared are those present
    in both the activations and the EMG (per participant: those with a finite EMG curve, so a muscle not
    recorded for a participant has no rows for them); ``summary=None`` gives the cohort rows only.
    ``participant_activations``: each listed participant's EMG is compared with the predictions of the
    model made for that participant (scaled to them, or with their own hand load) instead of the
    cohort-mean model, and the cohort rows compare the cohort-mean EMG with the mean over the participants
    with EMG of their own predictions (:func:`~elbowsim.compare.own_models.cohort_prediction`; a
    participant not listed contributes the cohort model's). With ``every_participant_own`` (per-participant scaling) every participant with
    EMG must be listed; otherwise the others are compared with the cohort-mean model.
    Undetermined rows (``zero_capacity`` or active capacity < ``min_capacity_fraction`` * F0; capacity
    from ``frames`` for the cohort model, else recovered from each activations table) are left out.
    """
    require_columns(activations, ACTIVATION_COLUMNS, "activations")
    min_capacity_fraction = check_capacity_fraction(min_capacity_fraction)
    require_columns(cohort_summary, COHORT_COLUMNS, "cohort summary")
    if summary is not None:
        require_columns(summary, SUMMARY_COLUMNS, "EMG summary")
    criteria = criterion_order(activations.loc[activations["method"] == method, "criterion"].unique())
    if not criteria:
        raise ValueError(f"activations table has no rows for method {method!r}; it has methods "
                         f"{sorted(activations['method'].unique())}")
    emg_sets = _emg_sets(cohort_summary, summary)
    own = dict(participant_activations or {})
    missing = (sorted({pid for level, pid, _ in emg_sets if level == "participant"} - set(own))
               if own and every_participant_own else [])
    if missing:
        raise ValueError(f"per-participant activations are missing for participants {missing}")
    curve_options = {"delay_s": delay_s, "lag_search_s": lag_search_s, "onset_threshold": onset_threshold}
    det = {"min_capacity_fraction": min_capacity_fraction}
    # The cohort's EMG against the mean of the participants' own predictions (a participant without an own
    # model is predicted by the cohort model), never against a model nobody performed.
    emg_people = [pid for level, pid, _ in emg_sets if level == "participant"] or sorted(own)
    cohort_acts, cohort_frames = ((cohort_prediction(activations, {p: t for p, t in own.items() if p in emg_people},
                                                     emg_people, frames=frames, **det), None)
                                  if own else (activations, frames))
    # Each table's low-capacity rows once for every criterion.
    model_low = capacity_mask(activations, method=method, frames=frames, **det)
    cohort_low = capacity_mask(cohort_acts, method=method, frames=cohort_frames, **det) if own else None
    own_low = {pid: capacity_mask(own[pid], method=method, **det)
               for level, pid, _ in emg_sets if level == "participant" and pid in own}
    rows = []
    for criterion in criteria:
        model_pred = predicted_activation_table(activations, method=method, criterion=criterion, frames=frames,
                                                low_capacity=model_low, **det)
        cohort_pred = (predicted_activation_table(cohort_acts, method=method, criterion=criterion,
                                                  frames=cohort_frames, low_capacity=cohort_low, **det)
                       if own else model_pred)
        for level, pid, emg in emg_sets:
            if level == "cohort":
                pred = cohort_pred
            elif pid in own:
                pred = predicted_activation_table(own[pid], method=method, criterion=criterion,
                                                  low_capacity=own_low[pid], **det)
            else:
                pred = model_pred
            t = pred.index.to_numpy(dtype=float)
            check_same_times(t, emg.index.to_numpy(dtype=float),
                             "cohort summary" if level == "cohort" else f"EMG summary (participant {pid})")
            # A muscle without EMG here (no rows, or all NaN) gets no metric row rather than NaN metrics.
            for muscle in [m for m in pred.columns if m in emg.columns and emg[m].notna().any()]:
                metrics = compare_curves(pred[muscle].to_numpy(), emg[muscle].to_numpy(dtype=float), t,
                                         **curve_options)
                rows.append({"level": level, "participant": pid, "muscle": muscle, "criterion": criterion,
                             "method": method, **metrics})
    if not rows:
        raise ValueError("no muscle is present in both the activations and the EMG tables; check the "
                         "muscle names in model.active_muscles and cohorts.<name>.channel_map")
    return pd.DataFrame(rows)

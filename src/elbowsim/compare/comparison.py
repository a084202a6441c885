"""Predicted activations against EMG: curve metrics, repeated-measures tests, solver check, paper claims.

Conventions used throughout (see the README's section "Comparing predictions with EMG"):

- ``predicted`` is a model activation curve, ``observed`` the EMG envelope normalised to MVC, both on the
  same uniform time grid (the 201 model frames over one 2-s cycle).
- EMG *leads* force by the electromechanical delay, so the EMG is shifted *later* by ``delay_s`` before
  the delayed metrics: ``observed_delayed(t) = observed(t - delay_s)``, compared where ``t - delay_s``
  lies on the grid.
- ``lag_s`` is the shift applied to the EMG (positive = EMG moved later, i.e. EMG leads the prediction)
  that maximises the Pearson correlation of the overlapping samples within ``+/- lag_search_s``.
- A row is *solved* when its status is in :data:`SOLVED_STATUSES` (optimal, optimal_inaccurate,
  local_optimum, zero_capacity) and a *frame* is solved when none of its rows has another status. Frames
  not solved carry no trusted activation: they become NaN, and so do *undetermined* rows: ``zero_capacity``
  rows and rows whose active capacity is below ``min_capacity_fraction`` * F0 (default
  :data:`MIN_CAPACITY_FRACTION`; capacity from :func:`active_capacity_fraction`). Every metric uses only
  samples where both curves are finite (``n_samples`` says how many).
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Iterable, Mapping, Sequence
from itertools import combinations
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats

J1 = "sum_squared_activation"
# The one definition of a solved row, used by metrics, claims, the solver comparison and the figures.
# ``zero_capacity`` marks a muscle without active capacity in a solved frame (activation undetermined).
ZERO_CAPACITY_STATUS = "zero_capacity"
SOLVED_STATUSES = frozenset({"optimal", "optimal_inaccurate", "local_optimum", ZERO_CAPACITY_STATUS})
# The one determinacy threshold: a muscle's row is *undetermined* when its active capacity is below this
# fraction of F0 (there a force-based criterion can drive the activation to 1 for a few newtons). Used by
# the metrics, the claims (hence the criteria tests' input) and the shading of Figs. 4 and 5.
MIN_CAPACITY_FRACTION = 0.05
# SLSQP is worse than the global optimum when its objective exceeds it by more than this, absolute for
# objectives up to 1 and relative above: gap > OBJECTIVE_TOL * max(1, |objective_global|).
OBJECTIVE_TOL = 1e-9
# Curves whose range is below this are constant: correlation and onset are undefined (NaN), not noise.
FLAT_RANGE = 1e-9
REPEATED_MEASURES = ("friedman", "mixedlm")
Z_975 = stats.norm.ppf(0.975)

ACTIVATION_COLUMNS = ("criterion", "method", "time_s", "muscle", "activation", "force_N", "moment_Nm",
                      "status", "objective")
SUMMARY_COLUMNS = ("participant", "time_s", "muscle", "mean")
COHORT_COLUMNS = ("time_s", "muscle", "mean")


# ----------------------------------------------------------------------------------------- validation

def validate_comparison_config(section: Mapping[str, Any]) -> dict[str, Any]:
    """Check the ``comparison`` config section; return it with the validated values.

    Keys: ``lag_search_s`` (> 0), ``onset_threshold`` (0 < x < 1), ``repeated_measures``
    (friedman | mixedlm), ``alpha`` (0 < x < 1).
    """
    if not isinstance(section, Mapping):
        raise ValueError(f"comparison: must be a mapping of settings, got {type(section).__name__}")
    out: dict[str, Any] = {}
    for key in ("lag_search_s", "onset_threshold", "repeated_measures", "alpha"):
        if key not in section:
            raise ValueError(f"comparison.{key}: missing; add it to the comparison section of config/config.yaml")
    out["lag_search_s"] = _positive(section["lag_search_s"], "comparison.lag_search_s", allow_zero=True)
    out["onset_threshold"] = _fraction(section["onset_threshold"], "comparison.onset_threshold")
    out["alpha"] = _fraction(section["alpha"], "comparison.alpha")
    rm = section["repeated_measures"]
    if rm not in REPEATED_MEASURES:
        raise ValueError(f"comparison.repeated_measures: must be one of {list(REPEATED_MEASURES)}, got {rm!r}")
    out["repeated_measures"] = rm
    return out


def _number(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ValueError(f"{key}: must be a number, got {value!r}")
    value = float(value)
    if not np.isfinite(value):
        raise ValueError(f"{key}: must be finite, got {value}")
    return value


def _positive(value: Any, key: str, *, allow_zero: bool = False) -> float:
    value = _number(value, key)
    if value < 0 or (value == 0 and not allow_zero):
        raise ValueError(f"{key}: must be {'>= 0' if allow_zero else '> 0'}, got {value:g}")
    return value


def _fraction(value: Any, key: str) -> float:
    value = _number(value, key)
    if not 0 < value < 1:
        raise ValueError(f"{key}: must be between 0 and 1 (exclusive), got {value:g}")
    return value


def _require_columns(table: pd.DataFrame, columns: Iterable[str], name: str) -> None:
    if not isinstance(table, pd.DataFrame):
        raise TypeError(f"{name}: expected a pandas DataFrame, got {type(table).__name__}")
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise ValueError(f"{name} table lacks columns {missing}; it has {list(table.columns)}. "
                         "Re-run the stage that writes it.")


# ------------------------------------------------------------------------------------- curve metrics

def _pearson(x: np.ndarray, y: np.ndarray) -> float:
    if len(x) < 3 or np.ptp(x) < FLAT_RANGE or np.ptp(y) < FLAT_RANGE:
        return float("nan")
    dx, dy = x - x.mean(), y - y.mean()
    return float(np.clip(np.sum(dx * dy) / np.sqrt(np.sum(dx * dx) * np.sum(dy * dy)), -1.0, 1.0))


def _pearson_p(r: float, n: int) -> float:
    """Two-sided p of H0 rho = 0 from the t statistic with n - 2 df (samples taken as independent)."""
    if not np.isfinite(r) or n < 3:
        return float("nan")
    if abs(r) == 1.0:
        return 0.0
    t = r * np.sqrt((n - 2) / (1.0 - r * r))
    return float(2.0 * stats.t.sf(abs(t), n - 2))


def _fisher_ci(r: float, n: int) -> tuple[float, float]:
    if not np.isfinite(r) or n < 4:
        return float("nan"), float("nan")
    with np.errstate(divide="ignore"):  # r = +/-1 maps to z = +/-inf and back to a CI of (r, r)
        z, half = np.arctanh(r), Z_975 / np.sqrt(n - 3)
    return float(np.tanh(z - half)), float(np.tanh(z + half))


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


def _shift_later(values: np.ndarray, time_s: np.ndarray, shift_s: float) -> np.ndarray:
    """values(t - shift_s) by linear interpolation; NaN where t - shift_s falls before the first sample."""
    source_t = time_s - shift_s
    out = np.interp(source_t, time_s, values)
    out[source_t < time_s[0] - 1e-12] = np.nan
    return out


def compare_curves(predicted: np.ndarray, observed: np.ndarray, time_s: np.ndarray, *, delay_s: float,
                   lag_search_s: float, onset_threshold: float) -> dict[str, float]:
    """All agreement metrics between one predicted activation curve and one EMG curve.

    Returns a dict with: ``n_samples``, ``rmse``, ``pearson_r``, ``r_ci_low``, ``r_ci_high`` (Fisher z,
    95 %), ``p_value`` (two-sided, t with n - 2 df), ``delay_s``, ``n_samples_delayed``, ``rmse_delayed``,
    ``pearson_r_delayed`` (EMG shifted later by ``delay_s``), ``lag_s`` and ``r_at_lag`` (shift of the EMG,
    positive = later, maximising r within +/- ``lag_search_s``; ties go to the smallest |lag|),
    ``lag_at_bound`` (True when the best lag is the largest shift searched, +/- ``lag_search_s``: no
    interior maximum, the lag is *at least* that), ``sg_magnitude``, ``sg_phase``, ``sg_combined``
    (Sprague-Geers, EMG as the measurement), ``onset_*_s``/``offset_*_s`` for predicted and observed and
    their ``*_difference_s`` (predicted - observed; positive = prediction later), and ``note``: empty, or
    why some metrics are NaN (e.g. "prediction constant: r, CI, lag, Sprague-Geers, onset/offset undefined").
    """
    p = np.asarray(predicted, dtype=float)
    o = np.asarray(observed, dtype=float)
    t = np.asarray(time_s, dtype=float)
    if p.ndim != 1 or o.shape != p.shape or t.shape != p.shape:
        raise ValueError(f"predicted, observed and time_s must be 1-D of equal length, got shapes "
                         f"{p.shape}, {o.shape}, {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError("time_s contains NaN or inf")
    dt = _uniform_step(t)
    delay_s = _positive(delay_s, "delay_s (cohorts.<name>.emg_delay_s)", allow_zero=True)
    lag_search_s = _positive(lag_search_s, "lag_search_s (comparison.lag_search_s)", allow_zero=True)
    onset_threshold = _fraction(onset_threshold, "onset_threshold (comparison.onset_threshold)")
    if delay_s > t[-1] - t[0]:
        raise ValueError(f"delay_s = {delay_s:g} s exceeds the curve duration {t[-1] - t[0]:g} s")

    out: dict[str, float] = {}
    ok = np.isfinite(p) & np.isfinite(o)
    n = int(ok.sum())
    out["n_samples"] = n
    out["rmse"] = float(np.sqrt(np.mean((p[ok] - o[ok]) ** 2))) if n else float("nan")
    r = _pearson(p[ok], o[ok])
    out["pearson_r"] = r
    out["r_ci_low"], out["r_ci_high"] = _fisher_ci(r, n)
    out["p_value"] = _pearson_p(r, n)

    o_delayed = _shift_later(o, t, delay_s)
    ok_d = np.isfinite(p) & np.isfinite(o_delayed)
    out["delay_s"] = delay_s
    out["n_samples_delayed"] = int(ok_d.sum())
    out["rmse_delayed"] = float(np.sqrt(np.mean((p[ok_d] - o_delayed[ok_d]) ** 2))) if ok_d.any() else float("nan")
    out["pearson_r_delayed"] = _pearson(p[ok_d], o_delayed[ok_d])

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
    out["lag_s"] = best_lag
    out["r_at_lag"] = best_r if np.isfinite(best_lag) else float("nan")
    # At the edge of the search window r still rises outward: the lag is "at least" this, no maximum found.
    out["lag_at_bound"] = bool(np.isfinite(best_lag) and max_shift > 0 and abs(best_shift) == max_shift)

    if n >= 2:
        out["sg_magnitude"], out["sg_phase"], out["sg_combined"] = _sprague_geers(p[ok], o[ok], t[ok])
    else:
        out["sg_magnitude"] = out["sg_phase"] = out["sg_combined"] = float("nan")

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

def criterion_order(names: Iterable[str]) -> list[str]:
    """J1 first, then Hill-Langmuir criteria by k, then anything else alphabetically."""
    def key(name: str) -> tuple[int, float, str]:
        if name == J1:
            return (0, 0.0, name)
        m = re.fullmatch(r"hill_langmuir_k(\d+(?:\.\d+)?)(.*)", name)
        if m:
            return (1, float(m.group(1)), m.group(2))
        return (2, 0.0, name)
    return sorted(dict.fromkeys(names), key=key)


def hill_criterion(k: int) -> str:
    """The criterion name the optimisation stage writes for J2 with Hill coefficient k."""
    return f"hill_langmuir_k{k}"


def solved_rows(status: pd.Series) -> pd.Series:
    """True where a row's status is one of :data:`SOLVED_STATUSES`."""
    return status.astype(str).isin(SOLVED_STATUSES)


def solved_frames(table: pd.DataFrame) -> pd.Series:
    """Per ``time_s`` of one method/criterion table: True when none of the frame's rows is unsolved."""
    return solved_rows(table["status"]).groupby(table["time_s"]).all().sort_index()


def _capacity_fraction_value(value: Any) -> float:
    value = _number(value, "min_capacity_fraction")
    if not 0 <= value < 1:
        raise ValueError(f"min_capacity_fraction: must be in [0, 1), got {value:g}")
    return value


def active_capacity_fraction(activations: pd.DataFrame, *, method: str = "global",
                             frames: pd.DataFrame | None = None) -> pd.DataFrame:
    """Active capacity / F0 per frame (index ``time_s``) and muscle (columns).

    From the model ``frames`` table (``active_capacity_N``, ``max_isometric_force_N``) when given. Otherwise
    recovered from the activations: in one frame the passive force is the same under every criterion, so
    capacity / F0 = (difference in ``normalised_force``) / (difference in activation) between the
    criteria with the lowest and highest activation; NaN where every criterion gives the same activation
    (or the table has no ``normalised_force``), 0 on ``zero_capacity`` rows.
    """
    if frames is not None:
        _require_columns(frames, ("time_s", "muscle", "active_capacity_N", "max_isometric_force_N"), "model frames")
        per = frames.groupby(["time_s", "muscle"], sort=True)[["active_capacity_N", "max_isometric_force_N"]].first()
        return (per["active_capacity_N"] / per["max_isometric_force_N"]).unstack("muscle").astype(float)
    sel = activations[activations["method"] == method]
    zero = (sel["status"].astype(str) == ZERO_CAPACITY_STATUS).groupby([sel["time_s"], sel["muscle"]]).any()
    if "normalised_force" not in sel.columns:
        out = pd.Series(np.nan, index=zero.index)
    else:
        ok = sel[solved_rows(sel["status"]) & np.isfinite(sel["activation"]) & np.isfinite(sel["normalised_force"])]
        g = ok.groupby(["time_s", "muscle"], sort=True)
        lo = ok.loc[g["activation"].idxmin()].set_index(["time_s", "muscle"])
        hi = ok.loc[g["activation"].idxmax()].set_index(["time_s", "muscle"])
        da = hi["activation"] - lo["activation"]
        out = ((hi["normalised_force"] - lo["normalised_force"]) / da).where(da > 1e-6).reindex(zero.index)
    return out.where(~zero, 0.0).unstack("muscle").astype(float).sort_index()


def low_capacity_table(activations: pd.DataFrame, *, method: str = "global",
                       min_capacity_fraction: float = MIN_CAPACITY_FRACTION,
                       frames: pd.DataFrame | None = None) -> pd.DataFrame:
    """time_s x muscle, True where the active capacity is known and < ``min_capacity_fraction`` * F0."""
    fraction = _capacity_fraction_value(min_capacity_fraction)
    capacity = active_capacity_fraction(activations, method=method, frames=frames)
    return capacity.lt(fraction) & capacity.notna()


def determined_rows(table: pd.DataFrame, *, low_capacity: pd.DataFrame | None = None) -> pd.Series:
    """Rows whose value is trusted: the frame is solved, the muscle is not ``zero_capacity`` and (given
    ``low_capacity``, see :func:`low_capacity_table`) its active capacity is not below the threshold."""
    frame_ok = solved_rows(table["status"]).groupby(table["time_s"]).transform("all")
    ok = frame_ok & (table["status"].astype(str) != ZERO_CAPACITY_STATUS)
    if low_capacity is not None and not low_capacity.empty:
        low = low_capacity.stack()
        low = low[low]
        keys = pd.MultiIndex.from_arrays([table["time_s"].astype(float), table["muscle"]])
        low.index = pd.MultiIndex.from_arrays([low.index.get_level_values(0).astype(float),
                                               low.index.get_level_values(1)])
        ok = ok & ~pd.Series(keys.isin(low.index), index=table.index)
    return ok


def _selection(activations: pd.DataFrame, method: str, criterion: str) -> pd.DataFrame:
    sel = activations[(activations["method"] == method) & (activations["criterion"] == criterion)]
    if sel.empty:
        raise ValueError(f"activations table has no rows for method {method!r} and criterion {criterion!r} "
                         f"(methods {sorted(activations['method'].unique())}, criteria "
                         f"{sorted(activations['criterion'].unique())}); check config methods and criteria")
    if sel.duplicated(["time_s", "muscle"]).any():
        raise ValueError(f"activations table has duplicate (time_s, muscle) rows for {method}/{criterion}")
    return sel


def predicted_table(activations: pd.DataFrame, *, method: str, criterion: str,
                    value: str = "activation", min_capacity_fraction: float = MIN_CAPACITY_FRACTION,
                    frames: pd.DataFrame | None = None) -> pd.DataFrame:
    """Wide table time_s x muscle of one column (``activation``, ``normalised_force``, ``force_N``...)
    of one criterion; unsolved frames and undetermined rows (``zero_capacity`` or active capacity below
    ``min_capacity_fraction`` * F0, capacity from ``frames`` or recovered from ``activations``) are NaN."""
    sel = _selection(activations, method, criterion)
    if value not in sel.columns:
        raise ValueError(f"activations table lacks column {value!r}; it has {list(sel.columns)}")
    low = (low_capacity_table(activations, method=method, min_capacity_fraction=min_capacity_fraction,
                              frames=frames) if min_capacity_fraction else None)
    values = sel[value].astype(float).where(determined_rows(sel, low_capacity=low))
    return sel.assign(**{value: values}).pivot(index="time_s", columns="muscle", values=value).sort_index()


def predicted_activation_table(activations: pd.DataFrame, *, method: str, criterion: str,
                               min_capacity_fraction: float = MIN_CAPACITY_FRACTION,
                               frames: pd.DataFrame | None = None) -> pd.DataFrame:
    """Wide table time_s x muscle of one criterion's activations; unsolved frames and undetermined rows
    are NaN (see :func:`predicted_table`)."""
    return predicted_table(activations, method=method, criterion=criterion, value="activation",
                           min_capacity_fraction=min_capacity_fraction, frames=frames)


def _emg_wide(table: pd.DataFrame, name: str) -> pd.DataFrame:
    if table.duplicated(["time_s", "muscle"]).any():
        raise ValueError(f"{name} table has duplicate (time_s, muscle) rows")
    return table.pivot(index="time_s", columns="muscle", values="mean").sort_index()


def _check_same_times(model_t: np.ndarray, emg_t: np.ndarray, name: str) -> None:
    if len(model_t) != len(emg_t) or not np.allclose(model_t, emg_t, rtol=0, atol=1e-9):
        raise ValueError(f"{name} table time_s ({len(emg_t)} points, {emg_t[0]:g}-{emg_t[-1]:g} s) differs from "
                         f"the model frames ({len(model_t)} points, {model_t[0]:g}-{model_t[-1]:g} s); the EMG "
                         "summary must be resampled onto the model's frame times (model.n_frames, "
                         "model.motion.duration_s)")


def comparison_metrics(activations: pd.DataFrame, summary: pd.DataFrame | None, cohort_summary: pd.DataFrame,
                       *, method: str = "global", delay_s: float, lag_search_s: float,
                       onset_threshold: float,
                       participant_activations: Mapping[str, pd.DataFrame] | None = None,
                       min_capacity_fraction: float = MIN_CAPACITY_FRACTION,
                       frames: pd.DataFrame | None = None) -> pd.DataFrame:
    """Metrics of every criterion x muscle on the cohort mean EMG and on each participant's mean EMG.

    Columns: ``level`` (cohort | participant), ``participant`` ("all" for the cohort), ``muscle``,
    ``criterion``, ``method`` and every key of :func:`compare_curves`. Muscles compared are those present
    in both the activations and the EMG; ``summary=None`` gives the cohort rows only.
    ``participant_activations`` (per-participant model scaling): each participant's EMG is compared with
    the predictions of the model scaled to that participant instead of the cohort-mean model.
    Undetermined rows (``zero_capacity`` or active capacity < ``min_capacity_fraction`` * F0; capacity
    from ``frames`` for the cohort model, else recovered from each activations table) are left out.
    """
    _require_columns(activations, ACTIVATION_COLUMNS, "activations")
    min_capacity_fraction = _capacity_fraction_value(min_capacity_fraction)
    _require_columns(cohort_summary, COHORT_COLUMNS, "cohort summary")
    if summary is not None:
        _require_columns(summary, SUMMARY_COLUMNS, "EMG summary")
    criteria = criterion_order(activations.loc[activations["method"] == method, "criterion"].unique())
    if not criteria:
        raise ValueError(f"activations table has no rows for method {method!r}; it has methods "
                         f"{sorted(activations['method'].unique())}")
    emg_sets: list[tuple[str, str, pd.DataFrame]] = [("cohort", "all", _emg_wide(cohort_summary, "cohort summary"))]
    if summary is not None:
        for pid, part in summary.groupby("participant", sort=True):
            emg_sets.append(("participant", str(pid), _emg_wide(part, f"EMG summary (participant {pid})")))

    own = dict(participant_activations or {})
    missing = sorted({pid for level, pid, _ in emg_sets if level == "participant"} - set(own)) if own else []
    if missing:
        raise ValueError(f"per-participant activations are missing for participants {missing}")
    rows = []
    for criterion in criteria:
        cohort_pred = predicted_activation_table(activations, method=method, criterion=criterion,
                                                 min_capacity_fraction=min_capacity_fraction, frames=frames)
        for level, pid, emg in emg_sets:
            pred = (predicted_activation_table(own[pid], method=method, criterion=criterion,
                                               min_capacity_fraction=min_capacity_fraction)
                    if level == "participant" and own else cohort_pred)
            t = pred.index.to_numpy(dtype=float)
            _check_same_times(t, emg.index.to_numpy(dtype=float),
                              "cohort summary" if level == "cohort" else f"EMG summary (participant {pid})")
            for muscle in [m for m in pred.columns if m in emg.columns]:
                metrics = compare_curves(pred[muscle].to_numpy(), emg[muscle].to_numpy(dtype=float), t,
                                         delay_s=delay_s, lag_search_s=lag_search_s,
                                         onset_threshold=onset_threshold)
                rows.append({"level": level, "participant": pid, "muscle": muscle, "criterion": criterion,
                             "method": method, **metrics})
    if not rows:
        raise ValueError("no muscle is present in both the activations and the EMG tables; check the "
                         "muscle names in model.active_muscles and cohorts.<name>.channel_map")
    return pd.DataFrame(rows)


# -------------------------------------------------------------------------------- repeated measures

def holm_adjust(p_values: Sequence[float]) -> np.ndarray:
    """Holm (1979) step-down adjusted p-values; NaN entries stay NaN and do not count in m."""
    p = np.asarray(p_values, dtype=float)
    out = np.full(p.shape, np.nan)
    idx = np.flatnonzero(np.isfinite(p))
    m = len(idx)
    if m == 0:
        return out
    order = idx[np.argsort(p[idx], kind="stable")]
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        out[i] = running
    return out


def _complete_cases(part: pd.DataFrame, metric: str, criteria: list[str]) -> tuple[pd.DataFrame, list[str]]:
    """Participants x criteria; a criterion undefined for everyone (e.g. r of a silent muscle) is dropped
    rather than every participant, then participants missing any remaining criterion are dropped."""
    wide = part.pivot_table(index="participant", columns="criterion", values=metric, aggfunc="first",
                            dropna=False)
    wide = wide.reindex(columns=criteria)
    undefined = [c for c in criteria if wide[c].isna().all()]
    return wide.drop(columns=undefined).dropna(axis=0, how="any"), undefined


def _friedman_rows(wide: pd.DataFrame, alpha: float) -> list[dict[str, Any]]:
    criteria = list(wide.columns)
    n, k = wide.shape
    rows: list[dict[str, Any]] = []
    base = {"n_participants": n}
    if n < 3 or k < 2:
        rows.append({**base, "test": "friedman", "criterion_a": "", "criterion_b": "", "statistic": np.nan,
                     "df": k - 1, "p_value": np.nan, "p_holm": np.nan, "significant": False, "estimate": np.nan,
                     "note": f"needs >= 3 participants with complete data and >= 2 criteria (have {n}, {k})"})
        return rows
    if k == 2:
        chi2, p, note = np.nan, np.nan, "Friedman needs >= 3 criteria; see the Wilcoxon row"
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            chi2, p = stats.friedmanchisquare(*(wide[c].to_numpy() for c in criteria))
        note = "" if np.isfinite(chi2) else "all criteria tied within every participant"
    rows.append({**base, "test": "friedman", "criterion_a": "", "criterion_b": "", "statistic": float(chi2),
                 "df": k - 1, "p_value": float(p), "p_holm": float(p), "significant": bool(p < alpha),
                 "estimate": np.nan, "note": note})
    pairs = []
    for a, b in combinations(criteria, 2):
        diff = wide[b].to_numpy() - wide[a].to_numpy()
        if np.all(diff == 0):
            stat, pw, pnote = 0.0, 1.0, "identical in every participant"
        else:
            res = stats.wilcoxon(wide[b].to_numpy(), wide[a].to_numpy())
            stat, pw, pnote = float(res.statistic), float(res.pvalue), ""
        pairs.append({**base, "test": "wilcoxon", "criterion_a": a, "criterion_b": b, "statistic": stat,
                      "df": np.nan, "p_value": pw, "estimate": float(np.median(diff)), "note": pnote})
    adjusted = holm_adjust([r["p_value"] for r in pairs])
    for r, padj in zip(pairs, adjusted, strict=True):
        r["p_holm"] = float(padj)
        r["significant"] = bool(padj < alpha)
    return rows + pairs


def _mixedlm_rows(wide: pd.DataFrame, alpha: float) -> list[dict[str, Any]]:
    import statsmodels.api as sm

    criteria = list(wide.columns)
    n, k = wide.shape
    base = {"n_participants": n}
    if n < 3 or k < 2:
        return [{**base, "test": "mixedlm_lrt", "criterion_a": "", "criterion_b": "", "statistic": np.nan,
                 "df": k - 1, "p_value": np.nan, "p_holm": np.nan, "significant": False, "estimate": np.nan,
                 "note": f"needs >= 3 participants with complete data and >= 2 criteria (have {n}, {k})"}]
    long = wide.stack().rename("value").reset_index()
    endog = long["value"].to_numpy(dtype=float)
    groups = long["participant"].astype(str).to_numpy()
    # Treatment coding against the first criterion (J1 when present): coefficient = mean difference.
    dummies = np.column_stack([(long["criterion"] == c).to_numpy(dtype=float) for c in criteria[1:]])
    exog_full = np.column_stack([np.ones(len(long)), dummies])
    exog_null = np.ones((len(long), 1))
    notes: list[str] = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        # ML (not REML) so the two fits' likelihoods are comparable in the likelihood-ratio test.
        full = sm.MixedLM(endog, exog_full, groups=groups).fit(reml=False)
        null = sm.MixedLM(endog, exog_null, groups=groups).fit(reml=False)
    notes = sorted({type(w.message).__name__ for w in caught if issubclass(w.category, Warning)})
    note = ("warnings: " + ", ".join(notes)) if notes else ""
    if not (full.converged and null.converged):
        note = (note + "; " if note else "") + "fit did not converge"
    lr = max(0.0, 2.0 * (full.llf - null.llf))
    p_lr = float(stats.chi2.sf(lr, k - 1))
    rows: list[dict[str, Any]] = [{**base, "test": "mixedlm_lrt", "criterion_a": "", "criterion_b": "",
                                   "statistic": float(lr), "df": k - 1, "p_value": p_lr, "p_holm": p_lr,
                                   "significant": bool(p_lr < alpha), "estimate": np.nan, "note": note}]
    params, bse, pvals = np.asarray(full.params), np.asarray(full.bse), np.asarray(full.pvalues)
    coef_rows = []
    for j, c in enumerate(criteria[1:], start=1):
        coef_rows.append({**base, "test": "mixedlm", "criterion_a": criteria[0], "criterion_b": c,
                          "statistic": float(params[j] / bse[j]), "df": np.nan, "p_value": float(pvals[j]),
                          "estimate": float(params[j]), "note": note})
    adjusted = holm_adjust([r["p_value"] for r in coef_rows])
    for r, padj in zip(coef_rows, adjusted, strict=True):
        r["p_holm"] = float(padj)
        r["significant"] = bool(padj < alpha)
    return rows + coef_rows


def criteria_tests(metrics: pd.DataFrame, *, method: str = "friedman",
                   metric_columns: Sequence[str] = ("rmse", "pearson_r"), alpha: float = 0.05) -> pd.DataFrame:
    """Do the criteria differ across participants? One block per solver method, muscle and metric.

    Uses the ``level == "participant"`` rows of :func:`comparison_metrics` and only participants with a
    finite value under every criterion. ``method="friedman"``: a ``friedman`` row (chi2, df = k - 1) and
    one ``wilcoxon`` signed-rank row per criterion pair (``estimate`` = median of b - a, ``p_holm``
    Holm-adjusted within the block). ``method="mixedlm"``: a ``mixedlm_lrt`` row (likelihood ratio of
    metric ~ criterion against metric ~ 1, both with a random intercept per participant, ML fits) and
    one ``mixedlm`` row per criterion against the first (``estimate`` = fixed-effect difference b - a,
    ``statistic`` = z, ``p_holm`` Holm-adjusted). ``significant`` compares ``p_holm`` with ``alpha``.
    """
    if method not in REPEATED_MEASURES:
        raise ValueError(f"comparison.repeated_measures: must be one of {list(REPEATED_MEASURES)}, got {method!r}")
    alpha = _fraction(alpha, "comparison.alpha")
    _require_columns(metrics, ("level", "participant", "muscle", "criterion", *metric_columns), "metrics")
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


# -------------------------------------------------------------------------------- solver comparison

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


def solver_comparison(activations: pd.DataFrame, *, activation_tol: float = 1e-4,
                      objective_tol: float = OBJECTIVE_TOL) -> pd.DataFrame:
    """Per criterion: how the paper's SLSQP compares with the certified global optimum.

    Frames and rows are solved as in :data:`SOLVED_STATUSES`. Frames compared (``n_frames_compared``) are
    those the global method solved; ``n_both_solved`` of them SLSQP solved too (``local_optimum``), and on
    those the objective gap is
    ``objective_slsqp - objective_global`` and SLSQP is **worse** when the gap exceeds
    ``objective_tol * max(1, |objective_global|)`` (absolute up to 1, relative above), **better** when it
    is below minus that (would contradict the certificate). ``n_slsqp_failed``: frames the global method
    solved but SLSQP did not (``slsqp_failed`` or missing). Activation differences are over compared
    frames and muscles with capacity (``zero_capacity`` rows left out). A frame **differs** when SLSQP
    failed, is worse, or some activation differs by more than ``activation_tol``.
    """
    _require_columns(activations, ACTIVATION_COLUMNS, "activations")
    objective_tol = _positive(objective_tol, "objective_tol")
    methods = set(activations["method"].unique())
    if not {"global", "slsqp"} <= methods:
        raise ValueError(f"activations table must hold both methods 'global' and 'slsqp' for the solver "
                         f"comparison, it has {sorted(methods)}; set methods: [global, slsqp] in config")
    rows = []
    for criterion in criterion_order(activations["criterion"].unique()):
        sub = activations[activations["criterion"] == criterion]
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
        rows.append({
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
        })
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------------------- claims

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
    sel = _selection(activations, method, criterion)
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
    Averaged over frames where both activations are determined (see :func:`predicted_table`).
    """
    if len(muscles) != 2:
        raise ValueError(f"flexor_coactivation needs exactly two muscles, got {list(muscles)}")
    wide = predicted_activation_table(activations, method=method, criterion=criterion,
                                      min_capacity_fraction=min_capacity_fraction, frames=frames)
    _require_muscles(wide, muscles, "C2")
    both = np.minimum(wide[muscles[0]].to_numpy(dtype=float), wide[muscles[1]].to_numpy(dtype=float))
    return float(np.nanmean(both)) if np.isfinite(both).any() else float("nan")


def _require_criteria(activations: pd.DataFrame, method: str, names: Iterable[str], claim: str) -> None:
    have = set(activations.loc[activations["method"] == method, "criterion"])
    missing = [n for n in names if n not in have]
    if missing:
        raise ValueError(f"claim {claim} needs criteria {missing} (method {method!r}) in the activations table; "
                         "add them to the criteria list in config/config.yaml")


def _require_muscles(table: pd.DataFrame, names: Iterable[str], claim: str) -> None:
    missing = [n for n in names if n not in set(table.columns)]
    if missing:
        raise ValueError(f"claim {claim} needs muscles {missing}; add them to model.active_muscles")


C1_QUANTITIES = ("normalised_force", "activation")
_C1_TEXT = {"rms_normalised_force": "the muscle force normalised by F0", "rms_activation": "the activation"}


def _rms(x: np.ndarray) -> float:
    x = x[np.isfinite(x)]
    return float(np.sqrt(np.mean(x * x))) if len(x) else float("nan")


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
    base_a = predicted_table(activations, criterion=J1, **opts)
    has_force = "normalised_force" in activations.columns
    base_f = predicted_table(activations, criterion=J1, value="normalised_force", **opts) if has_force else None
    rows = []
    for k in ks:
        other_a = predicted_table(activations, criterion=hill_criterion(k), **opts).reindex_like(base_a)
        other_f = (predicted_table(activations, criterion=hill_criterion(k), value="normalised_force",
                                   **opts).reindex_like(base_f) if has_force else None)
        for muscle in base_a.columns:
            da = (other_a[muscle] - base_a[muscle]).to_numpy(dtype=float)
            df = ((other_f[muscle] - base_f[muscle]).to_numpy(dtype=float) if has_force
                  else np.full(da.shape, np.nan))
            df = np.where(np.isfinite(da), df, np.nan)
            finite = np.isfinite(da)
            if finite.any():
                i = int(np.nanargmax(np.abs(da)))
                peak, at = float(abs(da[i])), float(base_a.index[i])
                capacity = float(df[i] / da[i]) if peak > 1e-9 and np.isfinite(df[i]) else float("nan")
            else:
                peak = at = capacity = float("nan")
            rows.append({"k": k, "muscle": muscle, "n_frames": int(finite.sum()), "rms_activation": _rms(da),
                         "rms_normalised_force": _rms(df), "max_activation": peak, "max_activation_time_s": at,
                         "max_activation_capacity": capacity})
    return pd.DataFrame(rows)


def paper_claims(activations: pd.DataFrame, cohort_summary: pd.DataFrame, metrics: pd.DataFrame, *,
                 method: str = "global", mid_range_s: tuple[float, float] = (0.5, 1.5),
                 little_threshold: float = 0.05, silent_threshold: float = 0.01,
                 c1_quantity: str = "normalised_force",
                 sharing_muscles: Sequence[str] = ("biceps", "brachioradialis"),
                 min_capacity_fraction: float = MIN_CAPACITY_FRACTION,
                 frames: pd.DataFrame | None = None) -> pd.DataFrame:
    """The paper's claims C1-C4, each measured on the data (definitions in the README's section "Comparing predictions with EMG").

    Columns: ``claim``, ``statement``, ``quantity`` (what was measured), ``value`` (the numbers, as text),
    ``holds`` (bool), ``method``. ``metrics`` are the cohort rows of :func:`comparison_metrics` for this
    ``method`` (computed with the same ``min_capacity_fraction``); every quantity uses determined rows
    only: solved frames, neither ``zero_capacity`` nor active capacity < ``min_capacity_fraction`` * F0
    (capacity from ``frames`` or recovered from ``activations``). C1 holds when the worst per-muscle RMS
    difference over the cycle is <= ``little_threshold`` for BOTH F/F0 and the activation;
    ``c1_quantity`` (``normalised_force`` or ``activation``) only chooses which is reported first. C2's
    co-activation is :func:`flexor_coactivation` of ``sharing_muscles``.
    """
    _require_columns(activations, ACTIVATION_COLUMNS, "activations")
    _require_columns(cohort_summary, COHORT_COLUMNS, "cohort summary")
    _require_columns(metrics, ("level", "muscle", "criterion", "rmse"), "metrics")
    lo, hi = (_number(v, "mid_range_s") for v in mid_range_s)
    if not lo < hi:
        raise ValueError(f"mid_range_s must be (start, end) with start < end, got {mid_range_s}")
    little_threshold = _positive(little_threshold, "little_threshold")
    silent_threshold = _positive(silent_threshold, "silent_threshold")
    if c1_quantity not in C1_QUANTITIES:
        raise ValueError(f"c1_quantity: must be one of {list(C1_QUANTITIES)}, got {c1_quantity!r}")
    if c1_quantity == "normalised_force" and "normalised_force" not in activations.columns:
        raise ValueError("activations table lacks column 'normalised_force' needed for C1 "
                         "(c1_quantity='normalised_force'); re-run the optimisation stage or use 'activation'")
    min_capacity_fraction = _capacity_fraction_value(min_capacity_fraction)
    det = {"min_capacity_fraction": min_capacity_fraction, "frames": frames}
    ks = (1, 2, 3, 4)
    hill = [hill_criterion(k) for k in ks]
    _require_criteria(activations, method, [J1, *hill], "C1-C4")
    pred = {c: predicted_activation_table(activations, method=method, criterion=c, **det) for c in [J1, *hill]}
    for c in pred:
        _require_muscles(pred[c], ("biceps", "brachioradialis", "triceps"), "C2-C4")
    mean_act = {c: pred[c].mean(axis=0, skipna=True) for c in pred}
    rows = []

    # C1: RMS over the cycle of the J1 - J2,k difference per muscle; worst muscle and k decide. It holds
    # only when both the force (F/F0) and the activation differences are little.
    c1 = j1_j2_differences(activations, method=method, **det)
    key = "rms_normalised_force" if c1_quantity == "normalised_force" else "rms_activation"
    other = "rms_activation" if key == "rms_normalised_force" else "rms_normalised_force"
    worst = c1.loc[c1[key].idxmax()]
    worst_other = c1.loc[c1[other].idxmax()]
    top = c1.loc[c1["max_activation"].idxmax()]
    per_k = c1.groupby("k")[key].max()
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
    rows.append({"claim": "C1", "quantity": f"RMS over the cycle of {_C1_TEXT[key]} and of {_C1_TEXT[other]} "
                 f"(J1 - J2,k), per muscle and k = 1..4, determined frames only (active capacity >= "
                 f"{100 * min_capacity_fraction:g} % of F0); holds if the worst of BOTH <= {little_threshold:g}. "
                 "Also: max |a_J1 - a_J2,k| over frames",
                 "value": f"worst RMS {unit} {worst[key]:.4f} ({worst['muscle']} k{int(worst['k'])}; "
                 "per k " + ", ".join(f"k{k} {v:.4f}" for k, v in per_k.items())
                 + f"); worst RMS {other_unit} {worst_other[other]:.4f} "
                 f"({worst_other['muscle']} k{int(worst_other['k'])}); max |da| {top['max_activation']:.4f} "
                 f"({where}); {verdict}",
                 "holds": ok_key and ok_other})

    # C2: among k = 1..4, k = 4 has the lowest mean biceps, highest mean brachioradialis and the most
    # flexor load sharing (flexor_coactivation). The moment-based Falconer-Winter index is not reported:
    # the moment constraint fixes the moments almost entirely, so it is the same for every k.
    biceps = {k: float(mean_act[hill_criterion(k)]["biceps"]) for k in ks}
    brachio = {k: float(mean_act[hill_criterion(k)]["brachioradialis"]) for k in ks}
    sharing = {k: flexor_coactivation(activations, method=method, criterion=hill_criterion(k),
                                      muscles=sharing_muscles, **det) for k in ks}
    holds2 = (min(biceps, key=biceps.get) == 4 and max(brachio, key=brachio.get) == 4
              and max(sharing, key=sharing.get) == 4)
    pair = "+".join(sharing_muscles)
    rows.append({"claim": "C2", "quantity": "among k = 1..4: cycle-mean biceps activation (lowest?), cycle-mean "
                 f"brachioradialis activation (highest?), flexor co-activation = cycle-mean min(a) of {pair} "
                 "(highest?); determined frames only",
                 "value": "biceps " + _fmt(biceps) + "; brachioradialis " + _fmt(brachio) + f"; co-activation "
                 f"{pair} " + _fmt(sharing),
                 "holds": bool(holds2)})

    # C3: among k = 1..4, k = 1 has the highest mean biceps; its brachioradialis never exceeds the threshold.
    brachio_peak = float(np.nanmax(pred[hill_criterion(1)]["brachioradialis"].to_numpy()))
    holds3 = max(biceps, key=biceps.get) == 1 and brachio_peak <= silent_threshold
    rows.append({"claim": "C3", "quantity": "among k = 1..4: cycle-mean biceps activation (highest?); peak "
                 f"brachioradialis activation at k = 1 (silent if <= {silent_threshold:g})",
                 "value": "biceps " + _fmt(biceps) + f"; brachioradialis peak k1 {brachio_peak:.4f}",
                 "holds": bool(holds3)})

    # C4: mid-range RMSE (mean over muscles) lowest for k = 4 among all criteria; triceps worst at k = 4.
    emg = _emg_wide(cohort_summary, "cohort summary")
    mid = {}
    for c, table in pred.items():
        t = table.index.to_numpy(dtype=float)
        _check_same_times(t, emg.index.to_numpy(dtype=float), "cohort summary")
        window = (t >= lo - 1e-12) & (t <= hi + 1e-12)
        muscles = [m for m in table.columns if m in emg.columns]
        per_muscle = [np.sqrt(np.nanmean((table[m].to_numpy()[window] - emg[m].to_numpy(dtype=float)[window]) ** 2))
                      for m in muscles]
        mid[c] = float(np.mean(per_muscle))
    cohort_rows = metrics[(metrics["level"] == "cohort") & (metrics["criterion"] == hill_criterion(4))]
    if "method" in metrics.columns:
        cohort_rows = cohort_rows[cohort_rows["method"] == method]
    if cohort_rows.empty or "triceps" not in set(cohort_rows["muscle"]):
        raise ValueError(f"metrics table lacks cohort rows for criterion {hill_criterion(4)!r}, method "
                         f"{method!r} and muscle 'triceps'; compute comparison_metrics for that method")
    rmse_k4 = cohort_rows.set_index("muscle")["rmse"].astype(float)
    holds4 = min(mid, key=mid.get) == hill_criterion(4) and rmse_k4.idxmax() == "triceps"
    rows.append({"claim": "C4", "quantity": f"mean over muscles of RMSE vs cohort-mean EMG for {lo:g} <= t <= "
                 f"{hi:g} s (lowest for k = 4 among all criteria?); full-cycle cohort RMSE per muscle at k = 4 "
                 "(largest for triceps?)",
                 "value": "mid-range RMSE " + ", ".join(f"{_short(c)} {v:.4f}" for c, v in mid.items())
                 + "; k4 RMSE " + ", ".join(f"{m} {v:.4f}" for m, v in rmse_k4.items()),
                 "holds": bool(holds4)})

    table = pd.DataFrame(rows)
    table.insert(1, "statement", table["claim"].map(CLAIM_STATEMENTS))
    table["method"] = method
    return table[["claim", "statement", "quantity", "value", "holds", "method"]]


def _fmt(values: Mapping[int, float]) -> str:
    return ", ".join(f"k{k} {v:.4f}" for k, v in values.items())


def _short(criterion: str) -> str:
    if criterion == J1:
        return "J1"
    m = re.fullmatch(r"hill_langmuir_k(\d+)", criterion)
    return f"k{m.group(1)}" if m else criterion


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
    out["conclusion_changes"] = out["holds_global"] != out["holds_slsqp"]
    return out

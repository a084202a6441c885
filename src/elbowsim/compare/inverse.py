"""Inverse optimisation: which Hill coefficient k (and which electromechanical delay) best explains each
participant's EMG, with its profile (fit against k) and an interval.

Everything is an array pass over participants x criteria x delays (docs/criteria-inference.md):

- ``predicted`` (criteria x frames x muscles): each criterion's determined activations on the model's
  frames (NaN where undetermined), from the certified global solver; with participants' own models (own
  hand load, per-participant scaling) one such array per participant, each fitted to their own EMG;
- ``emg`` (participants x frames x muscles): each participant's mean EMG envelope, shifted later by each
  candidate delay ``d`` (``e(t - d)``: the EMG leads the force it causes), NaN where ``t - d`` is off the
  cycle;
- for every participant, criterion and delay the least-squares gain ``g >= 0`` of ``e ~ g a`` shared by
  the participant's muscles (so the ratios between muscles inform k, the overall level does not: the EMG
  may be normalised to MVC or to the task peak) and the mean squared error (MSE) of the fit.

The profile of a participant is the MSE minimised over the delay (and the gain) at each k of the grid;
k-hat is the vertex of the parabola through the grid minimum and its two neighbours. The interval is a
profile-likelihood one: the k whose profiled MSE is within ``exp(chi2_1(level) / n_eff)`` of the
minimum, with ``n_eff`` the samples' count shrunk by the lag-1 autocorrelation of the residuals
(``n (1 - rho) / (1 + rho)``): neighbouring frames of an envelope are not independent. The cohort's k is
the fit of all participants at once (one k and one delay, a gain each), its interval a percentile
bootstrap over participants.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from elbowsim.compare.tables import SUMMARY_COLUMNS, check_same_times, emg_wide, require_columns

# Residual autocorrelations are capped here, so that n_eff stays >= n / 399 (a flat residual would give 0).
MAX_RHO = 0.995


@dataclass(frozen=True)
class Curves:
    """The inputs of the fit as arrays: the criteria's predictions and the participants' EMG on one grid."""

    time_s: np.ndarray  # frames
    muscles: tuple[str, ...]
    labels: tuple[str, ...]  # one per criterion
    k: np.ndarray  # the criterion's Hill coefficient, NaN for a criterion outside the family (J1)
    # criteria x frames x muscles (one model for everyone), or participants x criteria x frames x muscles
    # (each participant's own model: own hand load, per-participant scaling); NaN where undetermined
    predicted: np.ndarray
    participants: tuple[str, ...]
    emg: np.ndarray  # participants x frames x muscles, NaN where not recorded

    @property
    def per_participant(self) -> bool:
        """Whether each participant has a prediction of their own (``predicted`` is 4-D)."""
        return self.predicted.ndim == 4

    def of(self, participant: int) -> np.ndarray:
        """The predictions participant ``participant`` (an index) is compared with: criteria x frames x muscles."""
        return self.predicted[participant] if self.per_participant else self.predicted


@dataclass(frozen=True)
class FitSums:
    """Per participant, criterion, delay and muscle the sums of the least-squares fit ``e(t - d) ~ g a(t)``
    over the frames where both are finite."""

    delays_s: np.ndarray
    see: np.ndarray
    sea: np.ndarray
    saa: np.ndarray
    n: np.ndarray

    def pooled(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(gain, SSE, n) per participant x criterion x delay with one gain for all muscles."""
        see, sea, saa, n = (x.sum(axis=3) for x in (self.see, self.sea, self.saa, self.n))
        gain = np.where(saa > 0, np.maximum(sea, 0.0) / np.where(saa > 0, saa, 1.0), 0.0)
        sse = np.maximum(see - 2 * gain * sea + gain * gain * saa, 0.0)
        return gain, sse, n


def participants_emg(summary: pd.DataFrame, time_s: np.ndarray,
                     muscles: Sequence[str]) -> tuple[tuple[str, ...], np.ndarray]:
    """(participants in id order, their mean EMG as participants x frames x muscles; NaN where not recorded)."""
    require_columns(summary, SUMMARY_COLUMNS, "EMG summary")
    people = sorted(map(str, summary["participant"].unique()))
    emg = []
    for pid in people:
        wide = emg_wide(summary[summary["participant"].astype(str) == pid], f"EMG summary (participant {pid})")
        check_same_times(time_s, wide.index.to_numpy(dtype=float), f"EMG summary (participant {pid})")
        emg.append(wide.reindex(columns=list(muscles)).to_numpy(dtype=float))
    return tuple(people), np.array(emg)


def shifted_later(values: np.ndarray, time_s: np.ndarray, delays_s: np.ndarray) -> np.ndarray:
    """``values(t - d)`` for every delay d (linear interpolation along the frames, axis -2), NaN where
    ``t - d`` lies before the first frame: (..., frames, muscles) -> (..., delays, frames, muscles)."""
    t = np.asarray(time_s, dtype=float)
    dt = float(t[1] - t[0])
    pos = (t[None, :] - t[0] - np.asarray(delays_s, dtype=float)[:, None]) / dt  # delays x frames
    before = pos < -1e-9
    pos = np.clip(pos, 0.0, len(t) - 1.0)
    lo = np.minimum(np.floor(pos).astype(int), len(t) - 2)
    w = (pos - lo)[..., None]
    out = values[..., lo, :] * (1 - w) + values[..., lo + 1, :] * w
    out[..., before, :] = np.nan
    return out


def fit_sums(curves: Curves, delays_s: np.ndarray) -> FitSums:
    """The sums of every (participant, criterion, delay, muscle) fit in one array pass."""
    e = shifted_later(curves.emg, curves.time_s, delays_s)[:, None]  # P x 1 x D x T x M
    # 1 x K x 1 x T x M, or P x K x 1 x T x M with each participant's own model
    a = curves.predicted[:, :, None] if curves.per_participant else curves.predicted[None, :, None]
    ok = np.isfinite(e) & np.isfinite(a)
    e0, a0 = np.where(ok, e, 0.0), np.where(ok, a, 0.0)
    return FitSums(np.asarray(delays_s, dtype=float), (e0 * e0).sum(axis=3), (e0 * a0).sum(axis=3),
                   (a0 * a0).sum(axis=3), ok.sum(axis=3))


def _mse(sse: np.ndarray, n: np.ndarray) -> np.ndarray:
    return np.where(n > 0, sse / np.maximum(n, 1), np.nan)


def parabolic_vertex(x: np.ndarray, y: np.ndarray, i: int) -> float:
    """The vertex of the parabola through (x, y) at i - 1, i, i + 1 (x[i] at an end of the grid, or where
    the three points are not convex), kept between the neighbours."""
    if i <= 0 or i >= len(x) - 1 or not np.all(np.isfinite(y[i - 1:i + 2])):
        return float(x[i])
    x0, x1, x2 = x[i - 1:i + 2]
    y0, y1, y2 = y[i - 1:i + 2]
    den = (x0 - x1) * (x0 - x2) * (x1 - x2)
    a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / den
    b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / den
    if not a > 0:
        return float(x[i])
    return float(np.clip(-b / (2 * a), x0, x2))


def residual_rho(curves: Curves, criterion: int, participant: int, delay_s: float, gain: float) -> float:
    """Lag-1 autocorrelation of the residuals ``e(t - d) - g a(t)`` along the frames, pooled over muscles."""
    e = shifted_later(curves.emg[participant], curves.time_s, np.array([delay_s]))[0]
    r = e - gain * curves.of(participant)[criterion]
    pair = np.isfinite(r[1:]) & np.isfinite(r[:-1])
    r0, r1 = np.where(pair, r[:-1], 0.0), np.where(pair, r[1:], 0.0)
    den = np.sqrt((r0 * r0).sum() * (r1 * r1).sum())
    return float(np.clip((r0 * r1).sum() / den, 0.0, MAX_RHO)) if den > 0 else MAX_RHO


def effective_samples(n: int, rho: float) -> float:
    """``n (1 - rho) / (1 + rho)``, at least 2 and at most n (AR(1) samples; Bayley & Hammersley 1946)."""
    return float(np.clip(n * (1 - rho) / (1 + rho), min(2.0, n), n))


def profile_interval(k: np.ndarray, mse: np.ndarray, i_best: int, k_hat: float, n_eff: float,
                     level: float) -> tuple[float, float, bool, bool]:
    """(low, high, open_low, open_high): the k around ``k_hat`` whose profiled MSE is below
    ``mse_min exp(chi2_1(level) / n_eff)``, ends interpolated linearly between grid points; an end that
    reaches the end of the grid is open (the interval extends past the grid, at least that far)."""
    from scipy import stats  # here: the report notebook imports this module for its names (about 1 s)

    best = float(np.nanmin(mse))
    limit = best * np.exp(stats.chi2.ppf(level, 1) / n_eff)
    inside = mse <= limit
    lo = i_best
    while lo > 0 and inside[lo - 1]:
        lo -= 1
    hi = i_best
    while hi < len(k) - 1 and inside[hi + 1]:
        hi += 1

    def cross(i_in: int, i_out: int) -> float:
        y0, y1 = mse[i_in], mse[i_out]
        w = (limit - y0) / (y1 - y0) if y1 != y0 else 0.0
        return float(k[i_in] + w * (k[i_out] - k[i_in]))

    low = float(k[0]) if lo == 0 else cross(lo, lo - 1)
    high = float(k[-1]) if hi == len(k) - 1 else cross(hi, hi + 1)
    return min(low, k_hat), max(high, k_hat), lo == 0, hi == len(k) - 1


@dataclass(frozen=True)
class KFit:
    """One fit of the Hill-Langmuir family: the estimate, its interval and the profile."""

    k_hat: float
    k_low: float
    k_high: float
    open_low: bool
    open_high: bool
    delay_s: float
    rmse: float
    n_samples: int
    n_eff: float
    profile_rmse: np.ndarray  # per k of the grid, minimised over the delay (and gains)
    profile_delay_s: np.ndarray


def _refined_delay(delays: np.ndarray, mse_d: np.ndarray) -> float:
    j = int(np.nanargmin(mse_d))
    return parabolic_vertex(delays, mse_d, j)


# Long: one fit written out, estimate, delay, residual autocorrelation and interval in order.
def fit_participant(curves: Curves, sums: FitSums, family: np.ndarray, participant: int,
                    level: float) -> KFit:
    """The k (over the criteria ``family``, indices into the curves' criteria, in increasing k) and delay
    that best fit one participant's EMG, with the profile and the interval."""
    gain, sse, n = sums.pooled()
    mse = _mse(sse[participant][family], n[participant][family])  # K x D
    best_d = np.nanargmin(mse, axis=1)
    profile = mse[np.arange(len(family)), best_d]
    k = curves.k[family]
    i = int(np.nanargmin(profile))
    k_hat = parabolic_vertex(k, profile, i)
    delay = _refined_delay(sums.delays_s, mse[i])
    rho = residual_rho(curves, int(family[i]), participant, float(sums.delays_s[best_d[i]]),
                       float(gain[participant, family[i], best_d[i]]))
    n_i = int(n[participant, family[i], best_d[i]])
    n_eff = effective_samples(n_i, rho)
    low, high, open_low, open_high = profile_interval(k, profile, i, k_hat, n_eff, level)
    step = float(np.min(np.diff(k)))  # never narrower than the grid's resolution (see fit_cohort)
    low, high = max(min(low, k_hat - step / 2), float(k[0])), min(max(high, k_hat + step / 2), float(k[-1]))
    return KFit(k_hat, low, high, open_low, open_high, delay, float(np.sqrt(profile[i])), n_i, n_eff,
                np.sqrt(profile), sums.delays_s[best_d])


def pooled_fit(sse: np.ndarray, n: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per weighting of the participants (rows of ``weights``, e.g. bootstrap counts), the index of the
    best (criterion, delay) of the pooled fit over ``sse``/``n`` (participants x criteria x delays) and the
    pooled MSE over criteria x delays: (best flat indices, MSE rows x criteria x delays)."""
    p, kk, d = sse.shape
    total = weights @ sse.reshape(p, kk * d)
    count = weights @ n.reshape(p, kk * d)
    mse = np.where(count > 0, total / np.maximum(count, 1), np.inf)
    return np.argmin(mse, axis=1), mse.reshape(-1, kk, d)


def fit_cohort(curves: Curves, sums: FitSums, family: np.ndarray, level: float, resamples: int,
               seed: int) -> tuple[KFit, np.ndarray]:
    """One k and one delay for every participant (a gain each); the interval is the percentile bootstrap
    over participants of the grid-refined k-hat. Returns the fit and the bootstrap's k-hats."""
    _, sse, n = sums.pooled()
    sse_f, n_f = sse[:, family], n[:, family]
    k = curves.k[family]
    d = len(sums.delays_s)
    _, mse = pooled_fit(sse_f, n_f, np.ones((1, len(curves.participants))))
    profile = mse[0].min(axis=1)
    i = int(np.argmin(profile))
    k_hat = parabolic_vertex(k, profile, i)
    delay = _refined_delay(sums.delays_s, mse[0, i])
    rng = np.random.default_rng(seed)
    p = len(curves.participants)
    draws = rng.integers(0, p, size=(resamples, p))
    weights = np.zeros((resamples, p))
    np.add.at(weights, (np.repeat(np.arange(resamples), p), draws.ravel()), 1.0)
    best, boot = pooled_fit(sse_f, n_f, weights)
    boot_profile = boot.min(axis=2)
    boot_k = np.array([parabolic_vertex(k, boot_profile[b], int(best[b] // d)) for b in range(resamples)])
    alpha = 1 - level
    low, high = (float(q) for q in np.quantile(boot_k, [alpha / 2, 1 - alpha / 2]))
    # k-hat is refined between grid points by a parabola, which is exact only for a parabolic profile:
    # the interval is never narrower than the grid's resolution around k-hat.
    step = float(np.min(np.diff(k)))
    low, high = min(low, k_hat - step / 2), max(high, k_hat + step / 2)
    n_total = int(n_f[:, i, int(np.argmin(mse[0, i]))].sum())
    fit = KFit(k_hat, min(low, k_hat), max(high, k_hat), bool(low <= k[0]), bool(high >= k[-1]), delay,
               float(np.sqrt(profile[i])), n_total, float("nan"), np.sqrt(profile),
               sums.delays_s[np.argmin(mse[0], axis=1)])
    return fit, boot_k


def family_indices(curves: Curves, labels: Sequence[str]) -> np.ndarray:
    """Indices of ``labels`` in the curves' criteria, ordered by k."""
    idx = np.array([curves.labels.index(label) for label in labels], dtype=int)
    return idx[np.argsort(curves.k[idx], kind="stable")]


def fit_tables(curves: Curves, sums: FitSums, family: np.ndarray, j1: int | None, *, level: float,
               resamples: int, seed: int) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(fit, profile): per participant and for the cohort ("all") the fitted k, its interval, the delay
    and the RMSE, beside J1's best RMSE; the profile of each, one row per k of the grid."""
    _, sse, n = sums.pooled()
    fits = [(p, fit_participant(curves, sums, family, i, level)) for i, p in enumerate(curves.participants)]
    cohort, _ = fit_cohort(curves, sums, family, level, resamples, seed)
    fits.append(("all", cohort))
    mse_j1 = _mse(sse[:, j1], n[:, j1]) if j1 is not None else None
    rows, profile_rows = [], []
    for idx, (pid, fit) in enumerate(fits):
        if mse_j1 is None:
            rmse_j1 = float("nan")
        elif pid == "all":
            rmse_j1 = float(np.sqrt(np.min(sse[:, j1].sum(axis=0) / np.maximum(n[:, j1].sum(axis=0), 1))))
        else:
            rmse_j1 = float(np.sqrt(np.nanmin(mse_j1[idx])))
        rows.append({"participant": pid, "k_hat": fit.k_hat, "k_low": fit.k_low, "k_high": fit.k_high,
                     "k_interval_open_low": fit.open_low, "k_interval_open_high": fit.open_high,
                     "interval": "profile likelihood" if pid != "all" else "bootstrap over participants",
                     "delay_s": fit.delay_s,
                     "delay_at_bound": bool(min(abs(fit.delay_s - sums.delays_s[0]),
                                                abs(fit.delay_s - sums.delays_s[-1])) < 1e-9),
                     "rmse": fit.rmse, "rmse_j1": rmse_j1, "n_samples": fit.n_samples,
                     "n_effective": fit.n_eff})
        for kk, r, d in zip(curves.k[family], fit.profile_rmse, fit.profile_delay_s, strict=True):
            profile_rows.append({"participant": pid, "k": float(kk), "rmse": float(r), "delay_s": float(d)})
    return pd.DataFrame(rows), pd.DataFrame(profile_rows)

"""The EMG-informed ceiling: the activations closest to the scaled EMG that still produce the joint moment.

Per muscle an EMG-to-activation scale factor ``s`` and an electromechanical delay ``d`` (both bounded,
sources in docs/criteria-inference.md) turn the EMG into a target ``t = s e(t - d)``; every frame is then
the convex problem

    minimise sum_i (a_i - t_i)^2   subject to   sum_i c_i a_i = b,   l <= a <= u

(a muscle without EMG has the target 0, i.e. J1 for it). KKT: ``a_i = clip(t_i + lambda c_i, l_i, u_i)``,
whose moment is nondecreasing and piecewise linear in ``lambda``; the multiplier is located exactly on the
breakpoints (where a muscle reaches a bound) and the segment holding the root is solved in closed form,
for all frames at once, as the power-law solver does. The scale factors and delays are calibrated on one
half of the participants (alternating by id) and the ceiling is reported on the other half, and the
other way round: the RMSE of ``a / s`` against the EMG says how close any criterion could come with this
model, the activations how much co-activation the data demand.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from elbowsim.compare.inverse import Curves
from elbowsim.compare.metrics import rmse_and_r
from elbowsim.optimise.power_law import shortfall_Nm
from elbowsim.optimise.problem import Problem
from elbowsim.optimise.solve import build_frame_arrays


def emg_assisted(coef: np.ndarray, rhs: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                 target: np.ndarray) -> np.ndarray:
    """The exact minimiser of ``||a - target||^2`` on ``{coef a = rhs, lower <= a <= upper}`` per frame
    (frames x muscles); NaN rows where the moment is out of reach."""
    n, m = coef.shape
    safe = np.where(coef != 0, coef, 1.0)
    bp = np.concatenate([np.where(coef != 0, (lower - target) / safe, np.nan),
                         np.where(coef != 0, (upper - target) / safe, np.nan)], axis=1)  # n x 2m
    bp = np.sort(np.where(np.isfinite(bp), bp, np.inf), axis=1)

    def moment(lam: np.ndarray) -> np.ndarray:  # lam: n x L -> n x L
        a = np.clip(target[:, None, :] + lam[:, :, None] * coef[:, None, :], lower[:, None, :], upper[:, None, :])
        return (a * coef[:, None, :]).sum(axis=2)

    finite = np.isfinite(bp)
    count = finite.sum(axis=1)
    at = np.where(finite, moment(np.where(finite, bp, 0.0)), np.inf)
    # The first breakpoint whose moment reaches b; the moment is linear between it and the one before.
    reach = at >= rhs[:, None] - 1e-12 * (1 + np.abs(rhs[:, None]))
    found = reach.any(axis=1) & (count > 0)
    j = np.where(found, np.argmax(reach, axis=1), 0)
    rows = np.arange(n)
    lam_hi, m_hi = bp[rows, j], at[rows, j]
    i = np.maximum(j - 1, 0)
    lam_lo, m_lo = bp[rows, i], at[rows, i]
    span = m_hi - m_lo
    w = np.where((j > 0) & (span > 0), (rhs - m_lo) / np.where(span > 0, span, 1.0), 1.0)
    lam = np.where(found, lam_lo + np.clip(w, 0.0, 1.0) * (lam_hi - lam_lo), 0.0)
    a = np.clip(target + lam[:, None] * coef, lower, upper)
    scale = np.abs(coef).sum(axis=1) + np.abs(rhs) + 1e-300
    bad = np.abs((a * coef).sum(axis=1) - rhs) > 1e-9 * scale
    a[bad] = np.nan
    return a


class CeilingModel:
    """Each participant's model frames (the cohort model's, or their own), and the ceiling for given scales
    and delays."""

    def __init__(self, curves: Curves, frames: pd.DataFrame | Sequence[pd.DataFrame], muscles: Sequence[str],
                 activation: str) -> None:
        if activation != "shared":
            raise ValueError("the EMG-informed ceiling needs model.activation: shared (one activation per "
                             "muscle, as the EMG has); per_head is not supported")
        per = [frames] * len(curves.participants) if isinstance(frames, pd.DataFrame) else list(frames)
        if len(per) != len(curves.participants):
            raise ValueError(f"the ceiling needs one model's frames per participant ({len(curves.participants)}), "
                             f"got {len(per)}")
        arrays: dict[int, Any] = {}
        for table in per:  # each distinct model once
            if id(table) not in arrays:
                problem = Problem.from_frames(table, muscles=list(muscles), activation=activation)
                arrays[id(table)] = build_frame_arrays(problem.moment_arm_m, problem.active_capacity_N,
                                                       problem.passive_force_N, problem.max_isometric_force_N,
                                                       problem.required_moment_Nm, problem.lower, problem.upper)
        self.curves = curves
        self.models = [arrays[id(table)] for table in per]  # per participant
        self.feasible = np.array([shortfall_Nm(fa) == 0 for fa in self.models])  # participants x frames
        # Frames where the criteria are determined (the same mask as the metrics): any criterion's finite
        # rows, per participant (participants x frames x muscles).
        self.determined = np.array([np.isfinite(curves.of(i)).any(axis=0) for i in range(len(curves.participants))])

    def targets(self, participants: np.ndarray, scale: np.ndarray, delay_s: np.ndarray) -> np.ndarray:
        """s e(t - d) per participant x frame x muscle (target 0 where a muscle has no EMG)."""
        c = self.curves
        t = c.time_s
        out = np.empty((len(participants), len(t), len(c.muscles)))
        for j in range(len(c.muscles)):
            e = c.emg[participants, :, j]
            shifted = np.array([np.interp(t - delay_s[j], t, row, left=np.nan) for row in e])
            out[:, :, j] = scale[j] * shifted
        return out

    def solve(self, participants: np.ndarray, scale: np.ndarray, delay_s: np.ndarray) -> tuple[np.ndarray,
                                                                                                np.ndarray]:
        """(activations, EMG shifted by the delays): participants x frames x muscles each."""
        target = self.targets(participants, scale, delay_s)
        observed = target / scale[None, None, :]
        p, n, m = target.shape
        tgt = np.where(np.isfinite(target), target, 0.0).reshape(p * n, m)
        fas = [self.models[i] for i in participants]
        a = emg_assisted(np.concatenate([fa.coef for fa in fas]), np.concatenate([fa.rhs for fa in fas]),
                         np.concatenate([fa.lower for fa in fas]), np.concatenate([fa.upper for fa in fas]), tgt)
        a = a.reshape(p, n, m)
        a[~self.feasible[participants]] = np.nan
        return a, observed

    def loss(self, participants: np.ndarray, scale: np.ndarray, delay_s: np.ndarray) -> float:
        """Mean squared error of a / s against the EMG over the determined samples."""
        a, observed = self.solve(participants, scale, delay_s)
        err = a / scale[None, None, :] - observed
        ok = np.isfinite(err) & self.determined[participants]
        return float(np.mean(err[ok] ** 2)) if ok.any() else float("inf")


# Rounds of (each muscle's delay, then the scales) after the shared start: the muscles share the moment, so
# one muscle's delay moves the others' best scales.
ROUNDS = 2


def calibrate(model: CeilingModel, participants: np.ndarray, scale_bounds: tuple[float, float],
              delay_bounds: tuple[float, float], delays: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scale factors and delays per muscle minimising the ceiling's error on ``participants``, by blocks:
    one shared delay on the grid (scales 1), the scales by SciPy's bounded Powell search, then ROUNDS
    times each muscle's delay on the grid (the others fixed) and the scales again. A muscle without EMG keeps scale 1."""
    from scipy.optimize import minimize

    m = len(model.curves.muscles)
    with_emg = np.isfinite(model.curves.emg[participants]).any(axis=(0, 1))
    grid = delays[(delays >= delay_bounds[0] - 1e-12) & (delays <= delay_bounds[1] + 1e-12)]
    scale = np.clip(np.ones(m), *scale_bounds)
    delay = np.full(m, grid[int(np.argmin([model.loss(participants, scale, np.full(m, d)) for d in grid]))])

    def fit_scales(delay: np.ndarray, start: np.ndarray) -> np.ndarray:
        free = np.nonzero(with_emg)[0]

        def objective(x: np.ndarray) -> float:
            s = start.copy()
            s[free] = x
            return model.loss(participants, s, delay)

        # Tolerance 1e-3 of a scale factor, well below what the data determine (docs/criteria-inference.md).
        res = minimize(objective, start[free], method="Powell", bounds=[scale_bounds] * len(free),
                       options={"xtol": 1e-3, "ftol": 1e-6, "maxfev": 400})
        out = start.copy()
        out[free] = res.x
        return out

    scale = fit_scales(delay, scale)
    for _ in range(ROUNDS):
        for j in np.nonzero(with_emg)[0]:
            trial = [model.loss(participants, scale, np.where(np.arange(m) == j, d, delay)) for d in grid]
            delay[j] = grid[int(np.argmin(trial))]
        scale = fit_scales(delay, scale)
    return scale, delay


# Long: the two folds, then one row per held-out participant and muscle, then the summary per muscle.
def ceiling_tables(curves: Curves, frames: pd.DataFrame | Sequence[pd.DataFrame], muscles: Sequence[str],
                   activation: str,
                   settings: Mapping[str, Any], delays: np.ndarray) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(per participant and muscle, per muscle) tables of the ceiling, each participant reported with the
    scales and delays calibrated on the other fold; ``frames``: the cohort model's, or one model's frames
    per participant (in the curves' order)."""
    model = CeilingModel(curves, frames, muscles, activation)
    p = len(curves.participants)
    if p < 2:
        raise ValueError(f"the ceiling is calibrated on some participants and reported on others; it needs >= 2 "
                         f"participants with EMG, have {p}")
    folds = np.arange(p) % 2
    scale_bounds = (float(settings["scale"]["lower"]), float(settings["scale"]["upper"]))
    delay_bounds = (float(delays[0]), float(delays[-1]))
    rows = []
    for fold in (0, 1):
        report, calib = np.nonzero(folds == fold)[0], np.nonzero(folds != fold)[0]
        scale, delay = calibrate(model, calib, scale_bounds, delay_bounds, delays)
        a, observed = model.solve(report, scale, delay)
        for r, held in enumerate(report):
            for j, muscle in enumerate(curves.muscles):
                has_emg = np.isfinite(curves.emg[held, :, j]).any()
                pred = np.where(model.determined[held, :, j], a[r, :, j], np.nan)
                n, rmse, corr = rmse_and_r(pred / scale[j], observed[r, :, j]) if has_emg else (0, np.nan, np.nan)
                rows.append({"participant": curves.participants[held], "muscle": muscle,
                             "calibrated_on": " ".join(curves.participants[i] for i in calib),
                             "has_emg": bool(has_emg), "scale": float(scale[j]), "delay_s": float(delay[j]),
                             # A calibrated value at its bound: the bound, not the data, set it.
                             "scale_at_bound": bool(has_emg and min(abs(scale[j] - b) for b in scale_bounds) < 1e-3),
                             "delay_at_bound": bool(has_emg and min(abs(delay[j] - b) for b in delay_bounds) < 1e-9),
                             "n_samples": n, "rmse": rmse, "pearson_r": corr,
                             "mean_activation": float(np.nanmean(pred)) if np.isfinite(pred).any() else np.nan})
    table = pd.DataFrame(rows)
    summary = table.groupby("muscle", sort=False).agg(
        has_emg=("has_emg", "any"), n_participants=("participant", "nunique"), rmse_mean=("rmse", "mean"),
        rmse_sd=("rmse", "std"), pearson_r_mean=("pearson_r", "mean"), mean_activation=("mean_activation", "mean"),
        scale_mean=("scale", "mean"), delay_s_mean=("delay_s", "mean"), scale_at_bound=("scale_at_bound", "any"),
        delay_at_bound=("delay_at_bound", "any")).reset_index()
    return table, summary

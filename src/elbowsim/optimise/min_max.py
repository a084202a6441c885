"""Min-max activation: minimise the largest activation of every frame (a linear program), exactly.

The largest and smallest moments reachable with every activation capped at t are piecewise linear in t,
with kinks at the largest lower bound and the upper bounds above it; the least t that reaches the demand
lies on the segment between two kinks and is interpolated there, for every frame at once. Ties: the
least-squares point among the optima.
"""

from __future__ import annotations

import numpy as np

from elbowsim.optimise.power_law import FrameArrays, GlobalSolution, solve_power_law


def _reach_level(levels: np.ndarray, values: np.ndarray, target: np.ndarray, increasing: bool) -> np.ndarray:
    """Per frame, the smallest t with S(t) >= target (increasing S) or S(t) <= target (decreasing S); S
    piecewise linear with values at the sorted levels (frames x kinks) and constant beyond the last one;
    inf when none."""
    n = values.shape[0]
    hit = values >= target[:, None] if increasing else values <= target[:, None]
    idx = np.argmax(hit, axis=1)
    rows = np.arange(n)
    prev = np.maximum(idx - 1, 0)
    t0, t1 = levels[rows, prev], levels[rows, idx]
    s0, s1 = values[rows, prev], values[rows, idx]
    denom = s1 - s0
    frac = np.where(denom != 0, (target - s0) / np.where(denom != 0, denom, 1.0), 1.0)
    t = np.where(idx > 0, t0 + np.clip(frac, 0.0, 1.0) * (t1 - t0), t1)
    return np.where(hit.any(axis=1), t, np.inf)


def min_max_levels(frames: FrameArrays) -> tuple[np.ndarray, np.ndarray]:
    """Per frame, the least largest activation: a proven lower bound (targets relaxed by rounding) and a
    level that is surely feasible (targets tightened; the largest level for frames on the boundary)."""
    c, lo, hi = frames.coef, frames.lower, frames.upper
    floor = lo.max(axis=1)
    levels = np.sort(np.concatenate([floor[:, None], np.maximum(hi, floor[:, None])], axis=1), axis=1)
    capped = np.maximum(np.minimum(hi[:, None, :], levels[:, :, None]), lo[:, None, :])
    cc, low = c[:, None, :], (c * lo)[:, None, :]
    smax = np.sum(np.where(cc > 0, cc * capped, np.where(cc < 0, low, 0.0)), axis=2)
    smin = np.sum(np.where(cc < 0, cc * capped, np.where(cc > 0, low, 0.0)), axis=2)
    slack = 1e-13 * frames.moment_scale()
    b, top = frames.rhs, levels[:, -1]
    # A frame accepted as feasible within rounding may miss even the relaxed target: then only the top
    # level (every muscle at its upper bound) can hold its optimum, which bounds it.
    bound = np.minimum(top, np.maximum(floor, np.maximum(_reach_level(levels, smax, b - slack, True),
                                                         _reach_level(levels, smin, b + slack, False))))
    t_up = _reach_level(levels, smax, b + slack, True)
    t_down = _reach_level(levels, smin, b - slack, False)
    level = np.maximum(floor, np.maximum(np.where(np.isinf(t_up), top, t_up), np.where(np.isinf(t_down), top, t_down)))
    return bound, level


def solve_min_max(frames: FrameArrays) -> GlobalSolution:
    """Minimise the largest activation; ties broken by the least sum of squared activations."""
    bound, level = min_max_levels(frames)
    capped_frames = FrameArrays(frames.coef, frames.rhs, frames.lower, np.minimum(frames.upper, level[:, None]),
                                frames.active_capacity_N, frames.passive_force_N, frames.max_isometric_force_N,
                                frames.fixed)
    a = solve_power_law(capped_frames, 2.0).activation
    return GlobalSolution(a, np.maximum(a.max(axis=1) - bound, 0.0))

"""Min-max activation: minimise the largest activation of every frame (a linear program), exactly.

The largest and smallest moments reachable with every activation capped at t are piecewise linear in t,
with kinks at the largest lower bound and the upper bounds above it; the least t that reaches the demand
is found on those kinks per frame (a compiled loop: NumPy passes over (frame, level, muscle) arrays cost
more in call overhead than the arithmetic). Ties: the least-squares point among the optima.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from elbowsim.optimise.power_law import FrameArrays, GlobalSolution, solve_power_law


@njit(cache=True, _nrt=False)  # no allocation: skip reference counting (see solvers_sigmoid)
def _reach_level(levels: np.ndarray, values: np.ndarray, target: float, increasing: bool) -> float:
    """Smallest t with S(t) >= target (increasing S) or S(t) <= target (decreasing S); S piecewise linear
    with values at the sorted levels and constant beyond the last one; inf when none."""
    for idx in range(levels.size):
        if (values[idx] >= target) if increasing else (values[idx] <= target):
            if idx == 0:
                return levels[0]
            t0, t1, s0, s1 = levels[idx - 1], levels[idx], values[idx - 1], values[idx]
            frac = (target - s0) / (s1 - s0) if s1 != s0 else 1.0
            return t0 + min(max(frac, 0.0), 1.0) * (t1 - t0)
    return math.inf


@njit(cache=True)
def _min_max_levels(coef: np.ndarray, rhs: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                    slack: np.ndarray, bound: np.ndarray, level: np.ndarray) -> None:
    """Per frame, the least largest activation: a proven lower bound (targets relaxed by the slack) and a
    level that is surely feasible (targets tightened; the largest level for frames on the boundary)."""
    n, m = coef.shape
    levels = np.empty(m + 1)
    smax, smin = np.empty(m + 1), np.empty(m + 1)
    for f in range(n):
        floor = lower[f, 0]
        for i in range(1, m):
            floor = max(floor, lower[f, i])
        levels[0] = floor
        for i in range(m):
            levels[i + 1] = max(upper[f, i], floor)
        levels.sort()
        for q in range(m + 1):
            hi_sum, lo_sum = 0.0, 0.0
            for i in range(m):
                c, lo = coef[f, i], lower[f, i]
                capped = max(min(upper[f, i], levels[q]), lo)
                hi_sum += c * capped if c > 0 else (c * lo if c < 0 else 0.0)
                lo_sum += c * capped if c < 0 else (c * lo if c > 0 else 0.0)
            smax[q], smin[q] = hi_sum, lo_sum
        b, sl = rhs[f], slack[f]
        top = levels[m]
        # A frame accepted as feasible within rounding may miss even the relaxed target: then only the
        # top level (every muscle at its upper bound) can hold its optimum, which bounds it.
        bound[f] = min(top, max(floor, max(_reach_level(levels, smax, b - sl, True),
                                           _reach_level(levels, smin, b + sl, False))))
        t_up = _reach_level(levels, smax, b + sl, True)
        t_down = _reach_level(levels, smin, b - sl, False)
        level[f] = max(floor, max(top if math.isinf(t_up) else t_up, top if math.isinf(t_down) else t_down))


def solve_min_max(frames: FrameArrays) -> GlobalSolution:
    """Minimise the largest activation; ties broken by the least sum of squared activations."""
    c, lo, hi = frames.coef, frames.lower, frames.upper
    n = c.shape[0]
    bound, level = np.empty(n), np.empty(n)
    _min_max_levels(np.ascontiguousarray(c, dtype=np.float64), np.ascontiguousarray(frames.rhs, dtype=np.float64),
                    np.ascontiguousarray(lo, dtype=np.float64), np.ascontiguousarray(hi, dtype=np.float64),
                    1e-13 * frames.moment_scale(), bound, level)
    capped_frames = FrameArrays(c, frames.rhs, lo, np.minimum(hi, level[:, None]), frames.active_capacity_N,
                                frames.passive_force_N, frames.max_isometric_force_N, frames.fixed)
    tie_break = solve_power_law(capped_frames, 2.0)
    a = tie_break.activation
    return GlobalSolution(a, np.maximum(a.max(axis=1) - bound, 0.0))

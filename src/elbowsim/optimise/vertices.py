"""Polygon vertices of the constraint set and the deterministic choice among candidate optima.

The feasible set of a frame is ``{a : sum_i c_i a_i = b, l <= a <= u}``; its vertices have every muscle
but one (the slack muscle, solved from the moment equation) at a bound.
"""

from __future__ import annotations

import functools
import itertools

import numpy as np

from elbowsim.optimise.power_law import FrameArrays

# Candidates whose costs differ by less than TIE_TOLERANCE (1 + |best cost|) are ties.
TIE_TOLERANCE = 1e-12


@functools.lru_cache(maxsize=8)
def vertex_layout(m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The vertices' order: slack muscle s = 0..m-1, then the bound combinations of the others
    (itertools.product order, the first other muscle varying slowest); returns the slack muscle per vertex,
    which muscles sit at their upper bound, and as 0/1 matrices (muscles x vertices) which sit at their
    lower and at their upper bound."""
    combos = np.array(list(itertools.product((False, True), repeat=m - 1)), dtype=bool).reshape(2 ** (m - 1), m - 1)
    slack = np.repeat(np.arange(m), combos.shape[0])
    at_upper = np.zeros((slack.size, m), dtype=bool)
    for s in range(m):
        others = [i for i in range(m) if i != s]
        at_upper[s * combos.shape[0]:(s + 1) * combos.shape[0], others] = combos
    at_lower = ~at_upper & (np.arange(m)[None, :] != slack[:, None])
    out = (slack, at_upper, at_lower.T.astype(float), at_upper.T.astype(float))
    for x in out:
        x.setflags(write=False)  # cached: shared by every call
    return out


def vertex_candidates(frames: FrameArrays) -> tuple[np.ndarray, np.ndarray]:
    """Every polygon vertex: all muscles but one at a bound, that one solved from the constraint.

    Returns candidates (frames x V x muscles) with NaN rows where the vertex is not feasible (the slack
    muscle leaves its bounds, or the moment is missed beyond rounding), and the slack muscles' activations
    (frames x V, clipped to their bounds).
    """
    n, m = frames.shape
    slack, at_upper, lower_mat, upper_mat = vertex_layout(m)
    c, lo, hi = frames.coef, frames.lower, frames.upper
    # The moment of the muscles at their bounds, per vertex: a small matrix product.
    rest = (c * lo) @ lower_mat + (c * hi) @ upper_mat
    c_s, lo_s, hi_s = c[:, slack], lo[:, slack], hi[:, slack]
    ok = c_s != 0
    new = np.where(ok, (frames.rhs[:, None] - rest) / np.where(ok, c_s, 1.0), lo_s)
    width_tol = 1e-9 * np.maximum(hi_s - lo_s, 1e-300) + 1e-13
    inside = (new >= lo_s - width_tol) & (new <= hi_s + width_tol)
    a_s = np.clip(new, lo_s, hi_s)
    residual = np.abs(rest + c_s * a_s - frames.rhs[:, None])
    feasible = inside & (residual <= 1e-10 * frames.moment_scale()[:, None])
    a = np.where(at_upper[None], hi[:, None, :], lo[:, None, :])
    a[:, np.arange(slack.size), slack] = a_s
    a[~feasible] = np.nan
    return a, a_s


def choose_best(candidates: np.ndarray, costs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Deterministic tie-break over candidates (frames x K x muscles): lowest cost; among costs within
    TIE_TOLERANCE (1 + |best|) of it, the least sum of squared activations; then the first in order.
    Returns (activations, best cost); frames without a finite candidate get NaN activations."""
    costs = np.where(np.isfinite(costs), costs, np.inf)
    best = costs.min(axis=1)
    near = costs <= best[:, None] + TIE_TOLERANCE * (1.0 + np.abs(best[:, None]))
    pick = np.argmin(costs, axis=1)  # the only near candidate, where there is one
    tied = np.nonzero(near.sum(axis=1) > 1)[0]
    if tied.size:
        # (Candidates are all-NaN rows or finite ones; NaN rows cost inf and are never near.)
        at = candidates[tied]
        squares = np.where(near[tied], (at * at).sum(axis=2), np.inf)
        pick[tied] = np.argmin(squares, axis=1)
    rows = np.arange(candidates.shape[0])
    chosen = candidates[rows, pick]
    return np.where(np.isfinite(best)[:, None], chosen, np.nan), best

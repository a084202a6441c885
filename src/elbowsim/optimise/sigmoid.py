"""Certified global optima of sigmoid criteria (Hill-Langmuir, both forms), vectorised over frames.

Every frame is: minimise ``sum_i g(y_i)``, ``y_i = u_i a_i + v_i``, subject to ``sum_i c_i a_i = b`` and
``l <= a <= u``, where g has one inflection y* (convex on one side, concave on the other).

Every KKT point is enumerated. A local minimum has at most one free muscle on the concave side of the
inflection (two would give a direction of negative curvature inside the constraint plane); every other
muscle is at a bound or a "responder" on its convex segment, where ``g'(y_i) = lambda w_i`` (w = c / u) has
the unique solution ``y = phi(lambda w_i)``, clipped to the segment. Each pattern (responder / lower / upper
/ concave-free, per muscle) is a region of the feasible set, and together they hold every candidate optimum:

* vertices (all muscles but one at a bound) are evaluated exactly (vertices);
* patterns without a concave-free muscle are convex: the multiplier is the root of a nondecreasing
  residual; the pattern's lower bound is the Lagrangian dual value at that multiplier (sigmoid_convex);
* patterns with one concave-free muscle are solved by branch and bound on its activation
  (sigmoid_branch_bound).

The certificate is ``certified_gap = best - min(lower bounds of every region not ruled out)``. Patterns
whose cheapest options or reachable moments already rule them out (at the best vertex cost) are skipped
before any work. Arrays run over (frame, pattern) rows, so the work is a few hundred array passes whatever
the number of frames.
"""

from __future__ import annotations

import numpy as np

from elbowsim.optimise.power_law import FrameArrays, GlobalSolution
from elbowsim.optimise.shapes import SigmoidShape
from elbowsim.optimise.sigmoid_branch_bound import solve_free_patterns
from elbowsim.optimise.sigmoid_convex import solve_responder_patterns
from elbowsim.optimise.sigmoid_patterns import (
    FREE,
    SigmoidSetup,
    pattern_rows,
    pattern_sums,
    patterns,
    sigmoid_setup,
)
from elbowsim.optimise.vertices import TIE_TOLERANCE, choose_best, vertex_candidates, vertex_layout


def solve_sigmoid(frames: FrameArrays, shape: SigmoidShape, u: np.ndarray, v: np.ndarray) -> GlobalSolution:
    """Certified global minimiser of sum g(u a + v) on every (feasible) frame.

    Ties between candidates within TIE_TOLERANCE (1 + |best|) of the best cost go to the least sum of squared
    activations, then to the first in enumeration order (vertices, patterns without, patterns with a
    concave-free muscle). Frames where nothing meets the moment get NaN activations.
    """
    n, m = frames.shape
    scale = frames.moment_scale()
    setup = sigmoid_setup(frames, shape, u, v)
    verts, vert_cost = _vertices(frames, setup)
    upper_bound = vert_cost.min(axis=1)
    cand_a, cand_cost, lower_bounds = [verts], [vert_cost], [upper_bound]
    codes = patterns(m)
    ok, least, low, high = pattern_sums(setup)
    tol_m = 1e-12 * scale[:, None]
    b = frames.rhs[:, None]
    live = (ok & (low <= b + tol_m) & (high >= b - tol_m)
            & (least <= upper_bound[:, None] + TIE_TOLERANCE * (1 + np.abs(upper_bound[:, None]))))
    has_free = (codes == FREE).any(axis=1)
    # Patterns without a concave-free muscle first: their costs tighten the bound that prunes the others.
    rows, pats = np.nonzero(live & ~has_free[None, :])
    if rows.size:
        a_rows, cost_rows, lb_rows = solve_responder_patterns(setup, pattern_rows(frames, setup, rows, codes[pats],
                                                                                  scale))
        _collect(cand_a, cand_cost, lower_bounds, n, m, rows, a_rows, cost_rows, lb_rows)
        upper_bound = np.minimum(upper_bound, _group_min(n, rows, cost_rows))
    rows, pats = np.nonzero(live & has_free[None, :])
    if rows.size:
        a_rows, cost_rows, lb_rows = solve_free_patterns(setup, pattern_rows(frames, setup, rows, codes[pats], scale),
                                                         upper_bound)
        _collect(cand_a, cand_cost, lower_bounds, n, m, rows, a_rows, cost_rows, lb_rows)
    activation, best = choose_best(np.concatenate(cand_a, axis=1), np.concatenate(cand_cost, axis=1))
    proven = np.min(np.stack(lower_bounds, axis=1), axis=1)
    gap = np.where(np.isfinite(best), np.maximum(best - np.minimum(proven, best), 0.0), np.nan)
    return GlobalSolution(activation, gap)


def _vertices(frames: FrameArrays, setup: SigmoidSetup) -> tuple[np.ndarray, np.ndarray]:
    """Every vertex (frames x V x muscles, NaN where infeasible) and its cost (inf where infeasible)."""
    verts, a_slack = vertex_candidates(frames)
    m = frames.shape[1]
    slack, _, lower_mat, upper_mat = vertex_layout(m)
    u, v, g = setup.u, setup.v, setup.shape.value
    # Every muscle but the slack one sits at a bound, whose cost terms are computed once per frame.
    bounds = g(u * frames.lower + v) @ lower_mat + g(u * frames.upper + v) @ upper_mat
    cost = bounds + g(u[:, slack] * a_slack + v[:, slack])
    return verts, np.where(np.isnan(verts[:, :, 0]), np.inf, cost)


def _group_min(n: int, rows: np.ndarray, values: np.ndarray) -> np.ndarray:
    out = np.full(n, np.inf)
    np.minimum.at(out, rows, np.where(np.isfinite(values), values, np.inf))
    return out


def _collect(cand_a: list, cand_cost: list, lower_bounds: list, n: int, m: int, rows: np.ndarray,
             a_rows: np.ndarray, cost_rows: np.ndarray, lb_rows: np.ndarray) -> None:
    """Append per-row candidates to the per-frame candidate lists (padding frames with fewer rows; rows
    of a frame keep their order, the pattern order)."""
    order = np.argsort(rows, kind="stable")
    rows, a_rows, cost_rows, lb_rows = rows[order], a_rows[order], cost_rows[order], lb_rows[order]
    counts = np.bincount(rows, minlength=n)
    width = int(counts.max(initial=0))
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    slot = np.arange(rows.size) - starts[rows]
    a = np.full((n, width, m), np.nan)
    cost = np.full((n, width), np.inf)
    a[rows, slot] = a_rows
    cost[rows, slot] = cost_rows
    cand_a.append(a)
    cand_cost.append(cost)
    lower_bounds.append(_group_min(n, rows, lb_rows))

"""Certified global optima of separable criteria under one moment constraint, vectorised across frames.

Every frame is: minimise ``sum_i f_i(a_i)`` subject to ``sum_i c_i a_i = b`` and ``l <= a <= u``.

* Power-law criteria ``sum a_i^p`` (p > 1, J1 is p = 2) are strictly convex: the KKT conditions give
  ``a_i = clip((lambda c_i / p)^(1/(p-1)), l_i, u_i)``; the multiplier is found exactly by locating the
  breakpoint segment and solving the closed form on it. The certificate is the Lagrangian duality gap.
* Min-max activation is a linear program solved in closed form on its breakpoints.
* Sigmoid criteria ``sum g(y_i)``, ``y_i = u_i a_i + v_i`` with one inflection (Hill-Langmuir, both forms)
  are solved by enumerating every KKT point. A local minimum has at most one free muscle on the concave
  side of the inflection (two would give a direction of negative curvature inside the constraint plane);
  every other muscle is at a bound or a free "responder" on the convex side, where ``g'(y_i) = lambda w_i``
  has the unique solution ``y = phi(lambda w_i)``. Each pattern (responder / lower / upper / concave-free,
  per muscle) is enumerated: vertices exactly; patterns without a concave-free muscle are convex (multiplier
  by safeguarded Newton on the breakpoint segment holding the root, lower bound = Lagrangian dual value);
  patterns with one are solved by branch and bound on that muscle's activation (cells dropped when the
  residual, a nondecreasing plus a nonincreasing part, cannot vanish, or when their chord-relaxed dual
  bound exceeds the best cost; cells cut around the residual's secant root). The certificate is
  ``certified_gap = best - min(lower bounds of everything not ruled out)``.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

# A muscle whose active capacity is below this fraction of its maximum isometric force cannot help:
# its activation is reported as 0 and flagged (model.md: never an arbitrary number).
ZERO_CAPACITY_FRACTION = 1e-9
# Candidates whose costs differ by less than this (relative) are treated as ties.
TIE_TOLERANCE = 1e-12
# Frames whose right-hand side lies within this (relative) distance outside the reachable moment range
# are treated as feasible (rounding); anything further is infeasible.
FEASIBILITY_TOLERANCE = 1e-12


@dataclass(frozen=True)
class FrameArrays:
    """One static-optimisation problem, frames x muscles, with zero-capacity muscles already fixed at 0."""

    coef: np.ndarray  # r A, Nm per unit activation (0 for fixed muscles)
    rhs: np.ndarray  # M - sum r P, Nm
    lower: np.ndarray
    upper: np.ndarray
    active_capacity_N: np.ndarray
    passive_force_N: np.ndarray
    max_isometric_force_N: np.ndarray  # (muscles,)
    fixed: np.ndarray  # bool, zero active capacity

    @property
    def shape(self) -> tuple[int, int]:
        return self.coef.shape  # type: ignore[return-value]

    def take(self, rows: np.ndarray) -> FrameArrays:
        return FrameArrays(self.coef[rows], self.rhs[rows], self.lower[rows], self.upper[rows],
                           self.active_capacity_N[rows], self.passive_force_N[rows],
                           self.max_isometric_force_N, self.fixed[rows])

    def moment_scale(self) -> np.ndarray:
        """A per-frame size of the moments involved, for relative tolerances (Nm)."""
        reach = np.abs(self.coef) * np.maximum(np.abs(self.lower), np.abs(self.upper))
        return np.maximum(np.abs(self.rhs), reach.sum(axis=1)) + 1e-300


@dataclass(frozen=True)
class GlobalSolution:
    activation: np.ndarray  # frames x muscles
    certified_gap: np.ndarray  # per frame, objective - proven lower bound (>= 0)


def moment_range(frames: FrameArrays) -> tuple[np.ndarray, np.ndarray]:
    """The smallest and largest moment the active forces can give in each frame (Nm)."""
    lo = frames.coef * frames.lower
    hi = frames.coef * frames.upper
    return np.minimum(lo, hi).sum(axis=1), np.maximum(lo, hi).sum(axis=1)


def shortfall_Nm(frames: FrameArrays) -> np.ndarray:
    """How far each frame's required moment lies outside the reachable range (0 when feasible)."""
    smin, smax = moment_range(frames)
    short = np.maximum(np.maximum(frames.rhs - smax, smin - frames.rhs), 0.0)
    return np.where(short <= FEASIBILITY_TOLERANCE * frames.moment_scale(), 0.0, short)


def polish_constraint(a: np.ndarray, frames: FrameArrays, slack: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Re-solve one muscle per row from the constraint so that sum c a = b holds to rounding.

    Returns the polished activations and whether the row is feasible (slack stays within its bounds).
    """
    return _polish(a, frames.coef, frames.rhs, frames.lower, frames.upper, frames.moment_scale(), slack)


def _polish(a: np.ndarray, coef: np.ndarray, rhs: np.ndarray, lower: np.ndarray, upper: np.ndarray,
            scale: np.ndarray, slack: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """polish_constraint on plain per-row arrays (scale: the rows' moment_scale)."""
    rows = np.arange(a.shape[0])
    c_s = coef[rows, slack]
    ok = c_s != 0
    a_s = a[rows, slack]
    rest = np.einsum("ij,ij->i", coef, a) - c_s * a_s
    new = np.where(ok, (rhs - rest) / np.where(ok, c_s, 1.0), a_s)
    lo, hi = lower[rows, slack], upper[rows, slack]
    width_tol = 1e-9 * np.maximum(hi - lo, 1e-300) + 1e-13
    inside = (new >= lo - width_tol) & (new <= hi + width_tol)
    out = a.copy()
    out[rows, slack] = np.clip(new, lo, hi)
    residual = np.abs(np.einsum("ij,ij->i", coef, out) - rhs)
    return out, inside & (residual <= 1e-10 * scale)


@functools.lru_cache(maxsize=8)
def _vertex_layout(m: int) -> tuple[np.ndarray, np.ndarray]:
    """The vertices' order: slack muscle s = 0..m-1, then the bound combinations of the others
    (itertools.product order); returns (slack muscle per vertex, which other muscles sit at their upper
    bound)."""
    combos = np.array(list(itertools.product((False, True), repeat=m - 1)), dtype=bool).reshape(2 ** (m - 1), m - 1)
    slack = np.repeat(np.arange(m), combos.shape[0])
    at_upper = np.zeros((slack.size, m), dtype=bool)
    for s in range(m):
        others = [i for i in range(m) if i != s]
        at_upper[s * combos.shape[0]:(s + 1) * combos.shape[0], others] = combos
    slack.setflags(write=False)
    at_upper.setflags(write=False)  # cached: shared by every call
    return slack, at_upper


def vertex_candidates(frames: FrameArrays) -> np.ndarray:
    """Every polygon vertex: all muscles but one at a bound, that one solved from the constraint.

    Returns candidates (frames x V x muscles) with NaN rows where the vertex is not feasible.
    """
    n, m = frames.shape
    slack, at_upper = _vertex_layout(m)
    c, lo, hi = frames.coef, frames.lower, frames.upper
    a = np.where(at_upper[None], hi[:, None, :], lo[:, None, :])
    c_s, lo_s, hi_s = c[:, slack], lo[:, slack], hi[:, slack]
    ok = c_s != 0
    rest = np.einsum("ivj,ij->iv", a, c) - c_s * lo_s
    new = np.where(ok, (frames.rhs[:, None] - rest) / np.where(ok, c_s, 1.0), lo_s)
    width_tol = 1e-9 * np.maximum(hi_s - lo_s, 1e-300) + 1e-13
    inside = (new >= lo_s - width_tol) & (new <= hi_s + width_tol)
    onehot = np.arange(m)[None, :] == slack[:, None]
    a = np.where(onehot[None], np.clip(new, lo_s, hi_s)[:, :, None], a)
    residual = np.abs(np.einsum("ivj,ij->iv", a, c) - frames.rhs[:, None])
    feasible = inside & (residual <= 1e-10 * frames.moment_scale()[:, None])
    return np.where(feasible[:, :, None], a, np.nan)


def choose_best(candidates: np.ndarray, costs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Deterministic tie-break: lowest cost; among costs within TIE_TOLERANCE, smallest sum of squared
    activations; then the first candidate in enumeration order. Returns (activations, cost)."""
    costs = np.where(np.isfinite(costs), costs, np.inf)
    best = costs.min(axis=1)
    near = costs <= best[:, None] + TIE_TOLERANCE * (1.0 + np.abs(best[:, None]))
    pick = np.argmin(costs, axis=1)  # the only near candidate, where there is one
    tied = near.sum(axis=1) > 1
    if tied.any():
        # (Candidates are all-NaN rows or finite ones; NaN rows cost inf and are never near.)
        squares = np.where(near, (candidates * candidates).sum(axis=2), np.inf)
        pick = np.where(tied, np.argmin(squares, axis=1), pick)
    rows = np.arange(candidates.shape[0])
    return candidates[rows, pick], best


# ---------------------------------------------------------------------------------------------------------
# Power-law criteria: sum a^p, p > 1


def _power_response(lam: np.ndarray, coef: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                    p: float) -> np.ndarray:
    mu = np.maximum(lam[..., None] * coef, 0.0)
    return np.clip((mu / p) ** (1.0 / (p - 1.0)), lower, upper)


def solve_power_law(frames: FrameArrays, p: float) -> GlobalSolution:
    """Exact minimiser of sum a^p on every (feasible) frame by KKT breakpoints."""
    n, m = frames.shape
    c, lo, hi = frames.coef, frames.lower, frames.upper
    q = 1.0 / (p - 1.0)
    nz = c != 0
    safe_c = np.where(nz, c, 1.0)
    # The multiplier at which each muscle leaves its lower bound and reaches its upper bound.
    breaks = np.concatenate([np.where(nz, p * lo ** (p - 1.0) / safe_c, 0.0),
                             np.where(nz, p * hi ** (p - 1.0) / safe_c, 0.0)], axis=1)
    breaks = np.sort(breaks, axis=1)
    expand = (slice(None), None, slice(None))
    resp = _power_response(breaks, c[expand], lo[expand], hi[expand], p)
    psi = np.einsum("ikj,ij->ik", resp, c) - frames.rhs[:, None]
    # First breakpoint at or past the root (the last one for frames on the feasibility boundary).
    k = np.where((psi >= 0).any(axis=1), np.argmax(psi >= 0, axis=1), psi.shape[1] - 1)
    rows = np.arange(n)
    exact = psi[rows, k] == 0
    left = breaks[rows, np.maximum(k - 1, 0)]
    right = breaks[rows, k]
    mid = np.where(exact | (k == 0), right, 0.5 * (left + right))
    probe = _power_response(mid, c, lo, hi, p)
    free = (probe > lo) & (probe < hi) & nz & ~exact[:, None]
    rem = frames.rhs - np.sum(np.where(free, 0.0, c * probe), axis=1)
    weight = np.where(free, np.abs(c) ** q, 0.0)
    denom = np.sum(np.abs(c) * weight, axis=1)
    sign = np.sign(mid)
    scale = np.where(denom > 0, sign * rem / np.where(denom > 0, denom, 1.0), 0.0)
    a = np.where(free, weight * scale[:, None], probe)
    a = np.clip(a, lo, hi)
    # Multiplier from any free muscle (for the duality certificate); breakpoint when none is free.
    lam_abs = p * np.abs(scale) ** (p - 1.0)
    lam = np.where(free.any(axis=1), sign * lam_abs, mid)
    slack = np.argmax(np.where(free, np.abs(c), -1.0), axis=1)
    slack = np.where(free.any(axis=1), slack, np.argmax(np.abs(c), axis=1))
    a, _ = polish_constraint(a, frames, slack)
    primal = np.sum(a**p, axis=1)
    dual_resp = _power_response(lam, c, lo, hi, p)
    dual = np.sum(dual_resp**p - lam[:, None] * c * dual_resp, axis=1) + lam * frames.rhs
    return GlobalSolution(a, np.maximum(primal - dual, 0.0))


# ---------------------------------------------------------------------------------------------------------
# Min-max activation: minimise max_i a_i (a linear program)


def _min_level(slope_points: np.ndarray, values: np.ndarray, target: np.ndarray,
               increasing: bool) -> np.ndarray:
    """Smallest t with S(t) >= target (increasing S) or S(t) <= target (decreasing S); S piecewise linear
    with values at sorted slope_points and constant beyond the last point."""
    n, k = values.shape
    hit = values >= target[:, None] if increasing else values <= target[:, None]
    idx = np.argmax(hit, axis=1)
    rows = np.arange(n)
    prev = np.maximum(idx - 1, 0)
    t0, t1 = slope_points[rows, prev], slope_points[rows, idx]
    s0, s1 = values[rows, prev], values[rows, idx]
    denom = s1 - s0
    frac = np.where((idx > 0) & (denom != 0), (target - s0) / np.where(denom != 0, denom, 1.0), 1.0)
    t = np.where(idx > 0, t0 + np.clip(frac, 0.0, 1.0) * (t1 - t0), t1)
    return np.where(hit.any(axis=1), t, np.inf)


def solve_min_max(frames: FrameArrays) -> GlobalSolution:
    """Minimise the largest activation; ties broken by the least sum of squared activations."""
    c, lo, hi = frames.coef, frames.lower, frames.upper
    floor = lo.max(axis=1)
    # Candidate levels: the largest lower bound and every upper bound above it.
    levels = np.sort(np.concatenate([floor[:, None], np.maximum(hi, floor[:, None])], axis=1), axis=1)
    capped = np.minimum(hi[:, None, :], levels[:, :, None])
    capped = np.maximum(capped, lo[:, None, :])
    pos, neg = c > 0, c < 0
    smax = np.sum(np.where(pos[:, None], c[:, None] * capped, np.where(neg[:, None], c[:, None] * lo[:, None], 0)),
                  axis=2)
    smin = np.sum(np.where(neg[:, None], c[:, None] * capped, np.where(pos[:, None], c[:, None] * lo[:, None], 0)),
                  axis=2)
    slack = 1e-13 * frames.moment_scale()
    top = levels[:, -1]
    # A proven lower bound on the optimum (targets relaxed by rounding) and a level that is surely
    # feasible (targets tightened, capped at the largest level for frames on the boundary).
    bound = np.maximum(floor, np.maximum(_min_level(levels, smax, frames.rhs - slack, increasing=True),
                                         _min_level(levels, smin, frames.rhs + slack, increasing=False)))
    t_up = _min_level(levels, smax, frames.rhs + slack, increasing=True)
    t_down = _min_level(levels, smin, frames.rhs - slack, increasing=False)
    level = np.maximum(floor, np.maximum(np.where(np.isinf(t_up), top, t_up),
                                         np.where(np.isinf(t_down), top, t_down)))
    capped_frames = FrameArrays(c, frames.rhs, lo, np.minimum(hi, level[:, None]), frames.active_capacity_N,
                                frames.passive_force_N, frames.max_isometric_force_N, frames.fixed)
    tie_break = solve_power_law(capped_frames, 2.0)
    a = tie_break.activation
    return GlobalSolution(a, np.maximum(a.max(axis=1) - bound, 0.0))


# ---------------------------------------------------------------------------------------------------------
# Sigmoid criteria


@dataclass(frozen=True)
class SigmoidShape:
    """g(y) = y^k / (1 + y^k) (increasing, convex below the inflection) or its mirror 1 / (1 + y^k)
    (decreasing, concave below the inflection), for y >= 0 and k >= 1."""

    k: float
    decreasing: bool

    @property
    def inflection(self) -> float:
        return ((self.k - 1.0) / (self.k + 1.0)) ** (1.0 / self.k) if self.k > 1 else 0.0

    @property
    def convex_below(self) -> bool:
        return not self.decreasing

    def _power(self, y: np.ndarray, e: float) -> np.ndarray:
        # Integer exponents by multiplication: several times faster than the general power.
        if float(e).is_integer() and 0 <= e <= 8:
            if e == 0:
                return np.ones_like(y)
            out = y
            for _ in range(int(e) - 1):
                out = out * y
            return out
        return y**e

    def value(self, y: np.ndarray) -> np.ndarray:
        z = self._power(np.maximum(y, 0.0), self.k)
        return 1.0 / (1.0 + z) if self.decreasing else z / (1.0 + z)

    def d1(self, y: np.ndarray) -> np.ndarray:
        y = np.maximum(y, 0.0)
        y_km1 = self._power(y, self.k - 1.0)
        g = self.k * y_km1 / (1.0 + y_km1 * y) ** 2
        return -g if self.decreasing else g

    def d12(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(d1(y), d2(y)) sharing the powers, for y > 0."""
        y = np.maximum(y, 1e-300)
        y_km2 = self._power(y, self.k - 2.0) if self.k >= 2 else y ** (self.k - 2.0)
        y_km1 = y_km2 * y
        z = y_km1 * y
        one_z = 1.0 + z
        g1 = self.k * y_km1 / (one_z * one_z)
        g2 = self.k * y_km2 * ((self.k - 1.0) - (self.k + 1.0) * z) / (one_z * one_z * one_z)
        return (-g1, -g2) if self.decreasing else (g1, g2)

    def d2(self, y: np.ndarray) -> np.ndarray:
        y = np.maximum(y, 1e-300)
        y_km2 = self._power(y, self.k - 2.0) if self.k >= 2 else y ** (self.k - 2.0)
        z = y_km2 * y * y
        g = self.k * y_km2 * ((self.k - 1.0) - (self.k + 1.0) * z) / (1.0 + z) ** 3
        return -g if self.decreasing else g


class _ConvexSideInverse:
    """y = phi(mu) solving g'(y) = mu on the convex side, where g' increases; clamped at the ends."""

    def __init__(self, shape: SigmoidShape, y_max: float, points: int = 4097) -> None:
        y_i = shape.inflection
        lo, hi = (0.0, y_i) if shape.convex_below else (y_i, max(y_max, y_i) * 1.01 + 1e-12)
        self.shape = shape
        self.y = np.linspace(lo, hi, points)
        self.gp = shape.d1(self.y)
        self.y0, self.dy, self.cells = lo, (hi - lo) / (points - 1), points - 1

    def __call__(self, mu: np.ndarray) -> np.ndarray:
        if self.y[-1] <= self.y[0]:
            return np.full_like(mu, self.y[0])
        # Linear interpolation in the table (g' increases along it), then Newton steps kept inside the
        # table cell that holds the interpolated point, which also holds the root: machine precision away
        # from the inflection.
        y = np.interp(mu, self.gp, self.y)
        y_a = self.y0 + np.minimum(np.maximum(np.floor((y - self.y0) / self.dy), 0), self.cells - 1) * self.dy
        y_b = y_a + self.dy
        np.minimum(y_a, y, out=y_a)
        np.maximum(y_b, y, out=y_b)
        for _ in range(2):
            g1, curv = self.shape.d12(y)
            pos = curv > 0
            step = np.where(pos, (g1 - mu) / np.where(pos, curv, 1.0), 0.0)
            y = np.minimum(np.maximum(y - step, y_a), y_b)
        return y


# Option codes for one muscle in a KKT pattern.
_RESP, _LOW, _UP, _FREE = 0, 1, 2, 3


@functools.lru_cache(maxsize=8)
def _patterns(m: int) -> np.ndarray:
    """Every pattern with at most one concave-free muscle and at least one responder (patterns with all
    muscles but one at bounds are polygon vertices, enumerated exactly elsewhere)."""
    out = []
    for codes in itertools.product((_RESP, _LOW, _UP, _FREE), repeat=m):
        if codes.count(_FREE) > 1 or _RESP not in codes:
            continue
        out.append(codes)
    patterns = np.array(out, dtype=int).reshape(-1, m)
    patterns.setflags(write=False)  # cached: shared by every call
    return patterns


@dataclass
class _SigmoidSetup:
    shape: SigmoidShape
    phi: _ConvexSideInverse
    u: np.ndarray
    v: np.ndarray
    conv_lo: np.ndarray
    conv_hi: np.ndarray
    conc_lo: np.ndarray
    conc_hi: np.ndarray


def solve_sigmoid(frames: FrameArrays, shape: SigmoidShape, u: np.ndarray, v: np.ndarray) -> GlobalSolution:
    """Certified global minimiser of sum g(u a + v) on every (feasible) frame."""
    n, m = frames.shape
    c, lo, hi = frames.coef, frames.lower, frames.upper
    fixed = frames.fixed | (u <= 0)
    scale = frames.moment_scale()
    y_i = shape.inflection
    safe_u = np.where(fixed, 1.0, u)
    a_infl = (y_i - v) / safe_u
    y_lo, y_hi = u * lo + v, u * hi + v
    if shape.convex_below:
        has_conv = ~fixed & (y_lo < y_i)
        conv_lo, conv_hi = lo, np.minimum(hi, a_infl)
        has_conc = ~fixed & (y_hi > y_i)
        conc_lo, conc_hi = np.maximum(lo, a_infl), hi
    else:
        has_conv = ~fixed & (y_hi > y_i)
        conv_lo, conv_hi = np.maximum(lo, a_infl), hi
        has_conc = ~fixed & (y_lo < y_i)
        conc_lo, conc_hi = lo, np.minimum(hi, a_infl)
    conv_lo = np.where(has_conv, conv_lo, lo)
    conv_hi = np.where(has_conv, np.maximum(conv_hi, conv_lo), lo)
    conc_lo = np.where(has_conc, conc_lo, lo)
    conc_hi = np.where(has_conc, np.maximum(conc_hi, conc_lo), lo)
    phi = _ConvexSideInverse(shape, float(np.max(y_hi, initial=y_i)))
    setup = _SigmoidSetup(shape, phi, u, v, conv_lo, conv_hi, conc_lo, conc_hi)

    def cost_terms(a: np.ndarray, uu: np.ndarray, vv: np.ndarray) -> np.ndarray:
        return shape.value(uu * a + vv)

    # Valid options per muscle; bounds already covered by the responder are not repeated.
    valid = np.stack([has_conv,
                      fixed | ~has_conv | (conv_lo > lo),
                      ~fixed & (~has_conv | (conv_hi < hi)),
                      has_conc & (c != 0) & (conc_hi > conc_lo)], axis=2)
    g = lambda a: cost_terms(a, u, v)  # noqa: E731
    lb_option = np.stack([np.minimum(g(conv_lo), g(conv_hi)), g(lo), g(hi),
                          np.minimum(g(conc_lo), g(conc_hi))], axis=2)
    m_lo = np.stack([np.minimum(c * conv_lo, c * conv_hi), c * lo, c * hi,
                     np.minimum(c * conc_lo, c * conc_hi)], axis=2)
    m_hi = np.stack([np.maximum(c * conv_lo, c * conv_hi), c * lo, c * hi,
                     np.maximum(c * conc_lo, c * conc_hi)], axis=2)

    # 1. Vertices: exact points, an upper bound to prune with and the degenerate all-bounds optima.
    verts = vertex_candidates(frames)
    # Every muscle but the slack one sits at a bound, whose cost terms are computed once per frame.
    v_slack, v_upper = _vertex_layout(m)
    v_idx = np.arange(v_slack.size)
    terms = np.where(v_upper[None], cost_terms(hi, u, v)[:, None, :], cost_terms(lo, u, v)[:, None, :])
    a_slack = np.nan_to_num(verts[:, v_idx, v_slack])
    terms[:, v_idx, v_slack] = cost_terms(a_slack, u[:, v_slack], v[:, v_slack])
    vert_cost = np.where(np.isnan(verts[:, :, 0]), np.inf, terms.sum(axis=2))
    upper_bound = vert_cost.min(axis=1)
    cand_a = [verts]
    cand_cost = [vert_cost]
    lower_bounds = [np.where(np.isfinite(vert_cost), vert_cost, np.inf).min(axis=1)]

    patterns = _patterns(m)
    muscles = np.arange(m)
    # Per pattern (frames x patterns): all options valid, least cost, least and largest moment.
    pat_valid = valid[:, 0, patterns[:, 0]]
    pat_lb, pat_mlo, pat_mhi = (x[:, 0, patterns[:, 0]] for x in (lb_option, m_lo, m_hi))
    for i in muscles[1:]:
        pat_valid = pat_valid & valid[:, i, patterns[:, i]]
        pat_lb = pat_lb + lb_option[:, i, patterns[:, i]]
        pat_mlo = pat_mlo + m_lo[:, i, patterns[:, i]]
        pat_mhi = pat_mhi + m_hi[:, i, patterns[:, i]]
    tol_m = 1e-12 * scale[:, None]
    live = (pat_valid & (pat_mlo <= frames.rhs[:, None] + tol_m) & (pat_mhi >= frames.rhs[:, None] - tol_m)
            & (pat_lb <= upper_bound[:, None] + TIE_TOLERANCE * (1 + np.abs(upper_bound[:, None]))))
    has_free = (patterns == _FREE).any(axis=1)

    # 2. Patterns without a concave-free muscle: one multiplier root of a nondecreasing residual.
    rows, pats = np.nonzero(live & ~has_free[None, :])
    if rows.size:
        a_rows, cost_rows, lb_rows = _solve_responder_patterns(frames, setup, rows, patterns[pats], scale)
        _scatter(cand_a, cand_cost, lower_bounds, n, m, rows, a_rows, cost_rows, lb_rows)
        upper_bound = np.minimum(upper_bound, _group_min(n, rows, cost_rows))

    # 3. Patterns with one concave-free muscle: isolate every root by interval bisection on its activation.
    rows, pats = np.nonzero(live & has_free[None, :])
    if rows.size:
        a_rows, cost_rows, lb_rows, cell_rows = _solve_free_patterns(frames, setup, rows, patterns[pats],
                                                                      upper_bound, scale)
        _scatter(cand_a, cand_cost, lower_bounds, n, m, cell_rows, a_rows, cost_rows, lb_rows)

    all_a = np.concatenate(cand_a, axis=1)
    all_cost = np.concatenate(cand_cost, axis=1)
    activation, best = choose_best(all_a, all_cost)
    proven = np.min(np.stack(lower_bounds, axis=1), axis=1)
    return GlobalSolution(activation, np.maximum(best - np.minimum(proven, best), 0.0))


def _group_min(n: int, rows: np.ndarray, values: np.ndarray) -> np.ndarray:
    out = np.full(n, np.inf)
    np.minimum.at(out, rows, np.where(np.isfinite(values), values, np.inf))
    return out


def _scatter(cand_a: list, cand_cost: list, lower_bounds: list, n: int, m: int, rows: np.ndarray,
             a_rows: np.ndarray, cost_rows: np.ndarray, lb_rows: np.ndarray) -> None:
    """Append per-row candidates to the per-frame candidate lists (padding frames with fewer rows)."""
    order = np.argsort(rows, kind="stable")
    rows, a_rows, cost_rows, lb_rows = rows[order], a_rows[order], cost_rows[order], lb_rows[order]
    counts = np.bincount(rows, minlength=n)
    width = int(counts.max(initial=0))
    if width == 0:
        return
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    slot = np.arange(rows.size) - starts[rows]
    a = np.full((n, width, m), np.nan)
    cost = np.full((n, width), np.inf)
    a[rows, slot] = a_rows
    cost[rows, slot] = cost_rows
    cand_a.append(a)
    cand_cost.append(cost)
    lower_bounds.append(_group_min(n, rows, lb_rows))


def _row_view(frames: FrameArrays, setup: _SigmoidSetup, rows: np.ndarray, codes: np.ndarray,
              scale: np.ndarray) -> dict[str, np.ndarray]:
    """Per-(frame, pattern) row arrays, with the pattern's constants precomputed once."""
    d = {"c": frames.coef[rows], "lo": frames.lower[rows], "hi": frames.upper[rows],
         "rhs": frames.rhs[rows], "u": setup.u[rows], "v": setup.v[rows],
         "conv_lo": setup.conv_lo[rows], "conv_hi": setup.conv_hi[rows],
         "conc_lo": setup.conc_lo[rows], "conc_hi": setup.conc_hi[rows], "scale": scale[rows]}
    d["safe_u"] = np.where(d["u"] > 0, d["u"], 1.0)
    d["w"] = d["c"] / d["safe_u"]
    d["is_resp"] = codes == _RESP
    d["fixed_a"] = np.where(codes == _UP, d["hi"], d["lo"])
    return d


def _sel(x: np.ndarray, idx: np.ndarray, full: bool) -> np.ndarray:
    return x if full else x[idx]


def _pattern_activation(setup: _SigmoidSetup, d: dict[str, np.ndarray], lam: np.ndarray,
                        idx: np.ndarray, full: bool = False) -> np.ndarray:
    """Activations of a pattern at multiplier lam for rows idx (concave-free muscles left at their lower
    bound; the caller sets them). Responders: g'(y) = lam c / u on the convex side, clipped to it.
    full: idx is every row in order (no indexing needed)."""
    # Only the responders' entries are computed (the inverse is the expensive part).
    a = _sel(d["fixed_a"], idx, full).copy()
    rr, kk = np.nonzero(_sel(d["is_resp"], idx, full))
    if rr.size:
        at = (rr if full else idx[rr], kk)
        y = setup.phi(lam[rr] * d["w"][at])
        a[rr, kk] = np.minimum(np.maximum((y - d["v"][at]) / d["safe_u"][at], d["conv_lo"][at]), d["conv_hi"][at])
    return a


def _lagrangian_terms(shape: SigmoidShape, a: np.ndarray, lam: np.ndarray, d: dict[str, np.ndarray],
                      idx: np.ndarray) -> np.ndarray:
    """Per-muscle g(u a + v) - lam c a: summed with lam * rhs it is the Lagrangian at (a, lam)."""
    return shape.value(d["u"][idx] * a + d["v"][idx]) - lam[:, None] * d["c"][idx] * a


def _solve_responder_patterns(frames: FrameArrays, setup: _SigmoidSetup, rows: np.ndarray,
                              codes: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Patterns without a concave-free muscle: a convex problem in the responders.

    The multiplier is found by safeguarded Newton on the nondecreasing residual, started on the segment
    between consecutive breakpoints (responders entering or leaving their convex side) that holds the
    root; the certificate is the Lagrangian dual value at the final multiplier, a lower bound on every point
    of the pattern (for any multiplier).
    """
    d = _row_view(frames, setup, rows, codes, scale)
    shape = setup.shape
    c, u, v = d["c"], d["u"], d["v"]
    resp = (codes == _RESP) & (c != 0)
    w = np.where(resp, d["w"], 1.0)
    w2 = w * w
    mu_a = shape.d1(u * d["conv_lo"] + v)
    mu_b = shape.d1(u * d["conv_hi"] + v)
    lam_ends = np.stack([mu_a / w, mu_b / w], axis=2)
    lam_lo = np.where(resp[:, :, None], lam_ends, np.inf).min(axis=(1, 2))
    lam_hi = np.where(resp[:, :, None], lam_ends, -np.inf).max(axis=(1, 2))
    none = ~resp.any(axis=1)
    lam_lo = np.where(none, 0.0, lam_lo)
    lam_hi = np.where(none, 0.0, lam_hi)
    lam_lo = lam_lo - 1e-12 * np.abs(lam_lo)
    lam_hi = lam_hi + 1e-12 * np.abs(lam_hi)
    all_idx = np.arange(rows.size)
    tol = 1e-12 * d["scale"]

    def residual(lam: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # The solver passes sorted subsets of distinct rows, so a full-size idx is every row in order.
        full = idx.size == rows.size
        a = _pattern_activation(setup, d, lam, idx, full)
        f = np.einsum("ij,ij->i", _sel(c, idx, full), a) - _sel(d["rhs"], idx, full)
        interior = _sel(resp, idx, full) & (a > _sel(d["conv_lo"], idx, full)) & (a < _sel(d["conv_hi"], idx, full))
        ii, kk = np.nonzero(interior)
        at = (ii if full else idx[ii], kk)
        curv = shape.d2(u[at] * a[ii, kk] + v[at])
        pos = curv > 0
        slope = np.bincount(ii, weights=np.where(pos, w2[at] / np.where(pos, curv, 1.0), 0.0), minlength=a.shape[0])
        return f, slope, a

    # Responders' activations grow about like lam^(1/(k-1)) where g'(y) ~ k y^(k-1) (small y): Newton
    # runs in that variable.
    power = max(shape.k - 1.0, 1.0) if not shape.decreasing else 1.0
    # The residual at every breakpoint (where a responder leaves or reaches an end of its convex side):
    # between consecutive breakpoints the same responders move and the residual is smooth, so Newton
    # started on the bracketing segment converges in a few steps.
    n_rows = rows.size
    ends = np.where(resp[:, :, None], lam_ends, lam_lo[:, None, None]).reshape(n_rows, -1)
    breaks = np.sort(np.concatenate([lam_lo[:, None], np.clip(ends, lam_lo[:, None], lam_hi[:, None]),
                                     lam_hi[:, None]], axis=1), axis=1)
    n_b = breaks.shape[1]
    # Only the ends of responders of patterns with two or more responders need evaluating. Elsewhere an
    # end is a non-responder's placeholder (lam_lo: residual f_lo) or an end of the single responder, at
    # which it sits at the end of its convex side, as at lam_lo or lam_hi (f_lo at its smaller end, f_hi
    # at its larger one).
    pair = np.where(resp[:, :, None], lam_ends, lam_lo[:, None, None])
    top = np.where(pair[:, :, 1] >= pair[:, :, 0], 1, 0)
    larger = resp[:, :, None] & (np.arange(2)[None, None, :] == top[:, :, None])
    sweep = np.repeat(resp & (resp.sum(axis=1) >= 2)[:, None], 2, axis=1)
    ends_r, ends_k = np.nonzero(sweep)
    lam_e = np.clip(ends[ends_r, ends_k], lam_lo[ends_r], lam_hi[ends_r])
    # At the bracket ends every responder sits at an end of its convex side (the lower one at lam_lo when
    # c > 0), so those residuals need no inverse.
    up_w = d["w"] > 0
    a_lo = np.where(resp, np.where(up_w, d["conv_lo"], d["conv_hi"]), d["fixed_a"])
    a_hi = np.where(resp, np.where(up_w, d["conv_hi"], d["conv_lo"]), d["fixed_a"])
    f_lo = np.einsum("ij,ij->i", c, a_lo) - d["rhs"]
    f_hi = np.einsum("ij,ij->i", c, a_hi) - d["rhs"]
    inner = np.where(larger.reshape(n_rows, -1), f_hi[:, None], f_lo[:, None])
    if ends_r.size:
        inner[ends_r, ends_k], _, _ = residual(lam_e, ends_r)
    order = np.argsort(np.clip(ends, lam_lo[:, None], lam_hi[:, None]), axis=1, kind="stable")
    f_b = np.concatenate([f_lo[:, None], np.take_along_axis(inner, order, axis=1), f_hi[:, None]], axis=1)
    in_range = (f_lo <= tol) & (f_hi >= -tol)
    seg = np.clip(np.argmax(f_b >= 0, axis=1), 1, n_b - 1)
    seg = np.where((f_b >= 0).any(axis=1), seg, n_b - 1)
    lam, a, seen = _safeguarded_newton(residual, breaks[all_idx, seg - 1], breaks[all_idx, seg],
                                       f_b[all_idx, seg - 1], f_b[all_idx, seg], tol, power=power, points=c.shape[1])
    redo = np.nonzero(~seen)[0]
    if redo.size:
        a[redo] = residual(lam[redo], redo)[2]
    interior = resp & (a > d["lo"]) & (a < d["hi"])
    slack = np.argmax(np.where(interior, np.abs(c), -1.0), axis=1)
    polished, feasible = _polish(a, c, d["rhs"], d["lo"], d["hi"], d["scale"], slack)
    ok = in_range & feasible
    cost = np.where(ok, shape.value(u * polished + v).sum(axis=1), np.inf)
    dual = _lagrangian_terms(shape, a, lam, d, all_idx).sum(axis=1) + lam * d["rhs"]
    # The bound holds whenever the pattern can meet the moment, whether or not the polish succeeded.
    lb = np.where(in_range, dual, np.inf)
    return polished, cost, lb


def _safeguarded_newton(fun: Callable, lo: np.ndarray, hi: np.ndarray, f_lo: np.ndarray, f_hi: np.ndarray,
                        tol: np.ndarray, max_iter: int = 100, power: float = 1.0,
                        points: int = 0) -> np.ndarray | tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Root of nondecreasing residuals (f, slope, _) = fun(x, rows) on [lo, hi], stopping at |f| <= tol or a
    bracket of rounding width (relative, or 1e-15 of the initial bracket's largest magnitude).

    The iteration runs in t = sign(x) |x|^(1/power), in which the residual is closer to linear (responders
    grow about like x^(1/power)): Newton steps kept inside the bracket, else the secant of the bracket ends
    (regula falsi), else bisection (geometric while the bracket is one-signed and wide). Only the bracket
    and the stopping rule decide the result, so the safeguards keep it a root whatever the steps do.
    With points = m > 0 it returns (x, fun's third output (rows x m) at x, whether x was evaluated there)
    so that the caller re-evaluates only the rest.
    """
    e = float(power)

    def to_t(x: np.ndarray) -> np.ndarray:
        return x if e == 1.0 else np.sign(x) * np.abs(x) ** (1.0 / e)

    def to_x(t: np.ndarray) -> np.ndarray:
        return t if e == 1.0 else np.sign(t) * np.abs(t) ** e

    x_lo, x_hi = lo, hi
    # Brackets narrower than this are rounding: 1e-15 of the largest multiplier of the initial bracket.
    floor = 1e-15 * np.maximum(np.abs(lo), np.abs(hi)) + 1e-300
    a_t, b_t = to_t(lo), to_t(hi)
    fa, fb = f_lo.copy(), f_hi.copy()
    df = fb - fa
    frac = np.clip(np.where(df > 0, -fa / np.where(df > 0, df, 1.0), 0.5), 0.0, 1.0)
    t = a_t + frac * (b_t - a_t)
    x = np.where(f_lo >= -tol, lo, np.where(f_hi <= tol, hi, np.clip(to_x(t), lo, hi)))
    active = np.nonzero((f_lo < -tol) & (f_hi > tol))[0]
    # points > 0: also keep fun's third output (points columns) where x was evaluated.
    out = np.full((lo.size, max(points, 1)), np.nan)
    seen = np.zeros(lo.size, dtype=bool)
    width = b_t - a_t
    for it in range(max_iter):
        if active.size == 0:
            break
        ta = t[active]
        xa = np.clip(to_x(ta), x_lo[active], x_hi[active])
        f, slope, pts = fun(xa, active)
        if e != 1.0:
            slope = slope * (e * np.abs(ta) ** (e - 1.0))
        neg, pos = f < 0, f > 0
        a = np.where(neg, ta, a_t[active])
        b = np.where(pos, ta, b_t[active])
        f_a = np.where(neg, f, fa[active])
        f_b = np.where(pos, f, fb[active])
        a_t[active], b_t[active], fa[active], fb[active] = a, b, f_a, f_b
        span = b - a
        newton = ta - f / np.where(slope > 0, slope, np.inf)
        # Newton when it stays inside and (three steps out of four) regardless of progress, else when its
        # step at least halves (the Numerical Recipes rtsafe rule).
        good = (slope > 0) & (newton > a) & (newton < b) & ((np.abs(newton - ta) <= 0.5 * width[active])
                                                            | (it % 4 != 3))
        secant = a - f_a * span / np.where(f_b > f_a, f_b - f_a, 1.0)
        use_secant = ~good & (secant > a + 1e-3 * span) & (secant < b - 1e-3 * span) & (it % 3 != 2)
        mag_a, mag_b = np.abs(a), np.abs(b)
        same = (a * b >= 0) & (np.maximum(mag_a, mag_b) > 8 * np.minimum(mag_a, mag_b))
        far = np.maximum(mag_a, mag_b)
        near = np.maximum(np.minimum(mag_a, mag_b), 1e-12 * far)
        geometric = np.sign(a + b) * np.sqrt(near * far)
        bisect = np.where(same, geometric, 0.5 * (a + b))
        t_next = np.where(good, newton, np.where(use_secant, secant, bisect))
        width[active] = np.abs(t_next - ta)
        converged = np.abs(f) <= tol[active]
        t[active] = np.where(converged, ta, t_next)
        x[active] = np.where(converged, xa, np.clip(to_x(t_next), x_lo[active], x_hi[active]))
        if points:
            out[active[converged]] = pts[converged]
            seen[active] = converged
        x_a, x_b = to_x(a), to_x(b)
        done = converged | (x_b - x_a <= 4e-16 * (np.abs(x_a) + np.abs(x_b)) + floor[active])
        active = active[~done]
    return (x, out, seen) if points else x


def _solve_free_patterns(frames: FrameArrays, setup: _SigmoidSetup, rows: np.ndarray, codes: np.ndarray,
                         upper_bound: np.ndarray, scale: np.ndarray, initial_cells: int = 4, gap_tol: float = 1e-11,
                         max_levels: int = 60) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Patterns with one concave-free muscle j, by branch and bound on its activation t.

    A cell [ta, tb] is dropped when the residual bounds (nondecreasing + nonincreasing parts) exclude a
    KKT point, or when its lower bound exceeds the best cost. The lower bound is the Lagrangian dual of the
    cell with g_j replaced by its chord (g_j is concave there), at the multiplier of the cell's evaluation
    point (valid for any multiplier; tight to second order near the KKT point). The evaluation point is the
    secant root of H(t) = |c_j| t + s Q(t) when H changes sign over the cell (else the midpoint); cells
    that are not settled are cut into [ta, tl], [tl, tr], [tr, tb] around it (tr - tl = width / 64), whose
    union is the cell, so the partition, and hence the certificate, stays complete whatever the cuts.
    The root is then usually in the small middle cell, settled at once (bound within gap_tol of the best).
    """
    d = _row_view(frames, setup, rows, codes, scale)
    shape = setup.shape
    n_rows, m = codes.shape
    j = np.argmax(codes == _FREE, axis=1)
    r = np.arange(n_rows)
    c_j, u_j, v_j = d["c"][r, j], d["u"][r, j], d["v"][r, j]
    sgn = np.sign(c_j)
    eps = 1e-13 * d["scale"]
    frame_of = rows
    best = upper_bound.copy()
    best_cost = np.full(n_rows, np.inf)
    best_a = np.full((n_rows, m), np.nan)
    row_lb = np.full(n_rows, np.inf)

    def evaluate(t: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Signed residual part s*Q(t) (nonincreasing in t), the multiplier and the activations at t."""
        lam = u_j[idx] * shape.d1(u_j[idx] * t + v_j[idx]) / c_j[idx]
        a = _pattern_activation(setup, d, lam, idx)
        a[np.arange(idx.size), j[idx]] = t
        q = np.einsum("ij,ij->i", d["c"][idx], a) - c_j[idx] * t - d["rhs"][idx]
        return sgn[idx] * q, lam, a

    t0, t1 = d["conc_lo"][r, j], d["conc_hi"][r, j]
    grid = t0[:, None] + (t1 - t0)[:, None] * np.linspace(0.0, 1.0, initial_cells + 1)[None, :]
    sq, _, _ = evaluate(grid.ravel(), np.repeat(r, initial_cells + 1))
    sq = sq.reshape(n_rows, initial_cells + 1)
    cell = np.repeat(r, initial_cells)
    ta, tb = grid[:, :-1].ravel(), grid[:, 1:].ravel()
    qa, qb = sq[:, :-1].ravel(), sq[:, 1:].ravel()
    u_rhs = d["rhs"]
    for _level in range(max_levels):
        cj = np.abs(c_j[cell])
        possible = (cj * ta + qb <= eps[cell]) & (cj * tb + qa >= -eps[cell])
        cell, ta, tb, qa, qb = (x[possible] for x in (cell, ta, tb, qa, qb))
        if cell.size == 0:
            break
        cj = cj[possible]
        # Evaluation point: where the secant of H(t) = |c_j| t + s Q(t) (zero exactly at the pattern's
        # KKT points) crosses zero when H changes sign over the cell, else the midpoint. Kept off the ends.
        width = tb - ta
        ha, hb = cj * ta + qa, cj * tb + qb
        bracket = (ha * hb <= 0) & (ha != hb)
        frac = np.where(bracket, ha / np.where(bracket, ha - hb, 1.0), 0.5)
        tm = ta + np.clip(frac, 1.0 / 64, 63.0 / 64) * width
        qm, lam, a = evaluate(tm, cell)
        jj = j[cell]
        k = np.arange(cell.size)
        terms = _lagrangian_terms(shape, a, lam, d, cell)
        terms[k, jj] = 0.0
        base = terms.sum(axis=1) + lam * u_rhs[cell]
        lam_c = lam * c_j[cell]
        g_a = shape.value(u_j[cell] * ta + v_j[cell]) - lam_c * ta
        g_b = shape.value(u_j[cell] * tb + v_j[cell]) - lam_c * tb
        lb = base + np.minimum(g_a, g_b)
        # Candidates only from cells that may hold a point within the tie tolerance of the best (the
        # others' points all cost more, and the best only decreases).
        pre = best[frame_of[cell]]
        hope = np.nonzero(lb <= pre + TIE_TOLERANCE * (1 + np.abs(pre)))[0]
        if hope.size:
            ch = cell[hope]
            cand, ok = _polish(a[hope], d["c"][ch], u_rhs[ch], d["lo"][ch], d["hi"][ch], d["scale"][ch], jj[hope])
            cost = np.where(ok, shape.value(d["u"][ch] * cand + d["v"][ch]).sum(axis=1), np.inf)
            better = cost < best_cost[ch]
            order = np.lexsort((cost, ch))
            first = order[np.r_[True, ch[order][1:] != ch[order][:-1]]]
            upd = first[better[first]]
            best_cost[ch[upd]] = cost[upd]
            best_a[ch[upd]] = cand[upd]
            np.minimum.at(best, frame_of[ch], cost)
        bound = best[frame_of[cell]]
        tie = TIE_TOLERANCE * (1 + np.abs(bound))
        useless = lb > bound + tie
        converged = ~useless & (lb >= bound - gap_tol)
        last = _level == max_levels - 1
        retire = converged | (last & ~useless)
        np.minimum.at(row_lb, cell[retire], lb[retire])
        split = ~useless & ~retire
        # Cells without a sign change of H are bisected at tm; cells with one are cut into three around
        # the secant point, [ta, tl], [tl, tr], [tr, tb] with tr - tl = width / 64: the root is usually in
        # the small middle cell, whose bound (same multiplier, chord over [tl, tr]) is settled at once.
        bis = split & ~bracket
        sec = np.nonzero(split & bracket)[0]
        new = [(cell[bis], ta[bis], tm[bis], qa[bis], qm[bis]), (cell[bis], tm[bis], tb[bis], qm[bis], qb[bis])]
        if sec.size:
            sc = cell[sec]
            half = width[sec] / 128
            tl, tr = tm[sec] - half, tm[sec] + half
            q2, _, _ = evaluate(np.concatenate([tl, tr]), np.concatenate([sc, sc]))
            ql, qr = q2[:sec.size], q2[sec.size:]
            new += [(sc, ta[sec], tl, qa[sec], ql), (sc, tr, tb[sec], qr, qb[sec])]
            lam_s = lam_c[sec]
            lb_mid = base[sec] + np.minimum(shape.value(u_j[sc] * tl + v_j[sc]) - lam_s * tl,
                                            shape.value(u_j[sc] * tr + v_j[sc]) - lam_s * tr)
            cj_s = cj[sec]
            root = (cj_s * tl + qr <= eps[sc]) & (cj_s * tr + ql >= -eps[sc])
            bound_s = bound[sec]
            keep = root & (lb_mid <= bound_s + tie[sec])
            done = keep & (lb_mid >= bound_s - gap_tol)
            np.minimum.at(row_lb, sc[done], lb_mid[done])
            mid = keep & ~done
            new.append((sc[mid], tl[mid], tr[mid], ql[mid], qr[mid]))
        cell, ta, tb, qa, qb = (np.concatenate(parts) for parts in zip(*new, strict=True))
    return best_a, best_cost, row_lb, rows

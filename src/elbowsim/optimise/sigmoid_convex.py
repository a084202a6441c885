"""Patterns without a concave-free muscle: a convex problem in their responders, solved by its multiplier.

The residual ``sum c a(lambda) - b`` is nondecreasing in the multiplier and smooth between breakpoints
(where a responder reaches an end of its convex segment). The breakpoint segment holding the root is
found from the residuals at the breakpoints; safeguarded Newton runs on it. The pattern's lower bound is
the Lagrangian dual value at the final multiplier (a lower bound for any multiplier).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from elbowsim.optimise.power_law import polish_rows
from elbowsim.optimise.sigmoid_patterns import (
    PatternRows,
    SigmoidSetup,
    lagrangian_terms,
    pattern_activation,
    take_rows,
)

Residual = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


def _residual_function(setup: SigmoidSetup, d: PatternRows, resp: np.ndarray) -> Residual:
    """(residual, its slope in lambda, activations) at multipliers lam of the rows idx."""
    w2 = np.where(resp, d.w, 1.0) ** 2
    n_rows = d.c.shape[0]

    def residual(lam: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # The callers pass sorted subsets of distinct rows, so a full-size idx is every row in order.
        full = idx.size == n_rows
        a = pattern_activation(setup, d, lam, idx, full)
        f = np.einsum("ij,ij->i", take_rows(d.c, idx, full), a) - take_rows(d.rhs, idx, full)
        interior = take_rows(resp, idx, full) & (a > take_rows(d.conv_lo, idx, full)) & (a < take_rows(d.conv_hi, idx, full))
        ii, kk = np.nonzero(interior)
        at = (ii if full else idx[ii], kk)
        curv = setup.shape.d2(d.u[at] * a[ii, kk] + d.v[at])
        pos = curv > 0
        slope = np.bincount(ii, weights=np.where(pos, w2[at] / np.where(pos, curv, 1.0), 0.0),
                            minlength=a.shape[0])
        return f, slope, a

    return residual


def _root_segment(setup: SigmoidSetup, d: PatternRows, resp: np.ndarray, residual: Residual,
                  tol: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per row: whether the residual can vanish, and the breakpoint segment (ends and residuals) that
    holds its root."""
    shape = setup.shape
    w = np.where(resp, d.w, 1.0)
    lam_ends = np.stack([shape.d1(d.u * d.conv_lo + d.v) / w, shape.d1(d.u * d.conv_hi + d.v) / w], axis=2)
    none = ~resp.any(axis=1)
    lam_lo = np.where(none, 0.0, np.where(resp[:, :, None], lam_ends, np.inf).min(axis=(1, 2)))
    lam_hi = np.where(none, 0.0, np.where(resp[:, :, None], lam_ends, -np.inf).max(axis=(1, 2)))
    lam_lo = lam_lo - 1e-12 * np.abs(lam_lo)
    lam_hi = lam_hi + 1e-12 * np.abs(lam_hi)
    n_rows = resp.shape[0]
    pair = np.where(resp[:, :, None], lam_ends, lam_lo[:, None, None])
    ends = np.clip(pair.reshape(n_rows, -1), lam_lo[:, None], lam_hi[:, None])
    breaks = np.sort(np.concatenate([lam_lo[:, None], ends, lam_hi[:, None]], axis=1), axis=1)
    # At the bracket ends every responder sits at an end of its convex segment (the lower one at lam_lo
    # when c > 0), so those residuals need no inverse.
    up_w = d.w > 0
    f_lo = np.einsum("ij,ij->i", d.c, np.where(resp, np.where(up_w, d.conv_lo, d.conv_hi), d.fixed_a)) - d.rhs
    f_hi = np.einsum("ij,ij->i", d.c, np.where(resp, np.where(up_w, d.conv_hi, d.conv_lo), d.fixed_a)) - d.rhs
    # Only the ends of responders of patterns with two or more responders need evaluating: elsewhere an
    # end is a non-responder's placeholder (lam_lo: residual f_lo) or an end of the single responder,
    # where it sits at an end of its segment as at lam_lo or lam_hi.
    top = np.where(pair[:, :, 1] >= pair[:, :, 0], 1, 0)
    larger = resp[:, :, None] & (np.arange(2)[None, None, :] == top[:, :, None])
    inner = np.where(larger.reshape(n_rows, -1), f_hi[:, None], f_lo[:, None])
    ends_r, ends_k = np.nonzero(np.repeat(resp & (resp.sum(axis=1) >= 2)[:, None], 2, axis=1))
    if ends_r.size:
        inner[ends_r, ends_k] = residual(ends[ends_r, ends_k], ends_r)[0]
    order = np.argsort(ends, axis=1, kind="stable")
    f_b = np.concatenate([f_lo[:, None], np.take_along_axis(inner, order, axis=1), f_hi[:, None]], axis=1)
    n_b = breaks.shape[1]
    seg = np.clip(np.argmax(f_b >= 0, axis=1), 1, n_b - 1)
    seg = np.where((f_b >= 0).any(axis=1), seg, n_b - 1)
    r = np.arange(n_rows)
    in_range = (f_lo <= tol) & (f_hi >= -tol)
    return in_range, breaks[r, seg - 1], breaks[r, seg], f_b[r, seg - 1], f_b[r, seg]


def solve_responder_patterns(setup: SigmoidSetup, d: PatternRows) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every row's pattern point (polished onto the constraint), its cost (inf when infeasible) and the
    pattern's lower bound (inf when it cannot meet the moment)."""
    shape = setup.shape
    resp = d.is_resp & (d.c != 0)
    tol = 1e-12 * d.scale
    residual = _residual_function(setup, d, resp)
    in_range, seg_lo, seg_hi, f_lo, f_hi = _root_segment(setup, d, resp, residual, tol)
    # Responders' activations grow about like lam^(1/(k-1)) where g'(y) ~ k y^(k-1) (small y): Newton
    # runs in that variable.
    power = max(shape.k - 1.0, 1.0) if not shape.decreasing else 1.0
    lam, a, seen = safeguarded_newton(residual, seg_lo, seg_hi, f_lo, f_hi, tol, power=power, points=d.c.shape[1])
    redo = np.nonzero(~seen)[0]
    if redo.size:
        a[redo] = residual(lam[redo], redo)[2]
    interior = resp & (a > d.lo) & (a < d.hi)
    slack = np.argmax(np.where(interior, np.abs(d.c), -1.0), axis=1)
    polished, feasible = polish_rows(a, d.c, d.rhs, d.lo, d.hi, d.scale, slack)
    cost = np.where(in_range & feasible, shape.value(d.u * polished + d.v).sum(axis=1), np.inf)
    all_rows = np.arange(d.c.shape[0])
    dual = lagrangian_terms(shape, a, lam, d, all_rows).sum(axis=1) + lam * d.rhs
    # The bound holds whenever the pattern can meet the moment, whether or not the polish succeeded.
    return polished, cost, np.where(in_range, dual, np.inf)


def _bracket_step(t: np.ndarray, f: np.ndarray, slope: np.ndarray, a: np.ndarray, b: np.ndarray,
                  f_a: np.ndarray, f_b: np.ndarray, width: np.ndarray, it: int) -> np.ndarray:
    """The next iterate inside the bracket [a, b]: Newton when it stays inside and (three steps out of
    four) regardless of progress, else when its step at least halves (the Numerical Recipes rtsafe rule);
    else the secant of the bracket ends (regula falsi); else bisection (geometric while the bracket is
    one-signed and wide)."""
    span = b - a
    newton = t - f / np.where(slope > 0, slope, np.inf)
    good = (slope > 0) & (newton > a) & (newton < b) & ((np.abs(newton - t) <= 0.5 * width) | (it % 4 != 3))
    secant = a - f_a * span / np.where(f_b > f_a, f_b - f_a, 1.0)
    use_secant = ~good & (secant > a + 1e-3 * span) & (secant < b - 1e-3 * span) & (it % 3 != 2)
    mag_a, mag_b = np.abs(a), np.abs(b)
    far = np.maximum(mag_a, mag_b)
    same = (a * b >= 0) & (far > 8 * np.minimum(mag_a, mag_b))
    geometric = np.copysign(np.sqrt(np.maximum(np.minimum(mag_a, mag_b), 1e-12 * far) * far), a + b)
    return np.where(good, newton, np.where(use_secant, secant, np.where(same, geometric, 0.5 * (a + b))))


def safeguarded_newton(fun: Residual, lo: np.ndarray, hi: np.ndarray, f_lo: np.ndarray, f_hi: np.ndarray,
                       tol: np.ndarray, power: float = 1.0, points: int = 1,
                       max_iter: int = 100) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Root of nondecreasing residuals (f, slope, points) = fun(x, rows) on [lo, hi], stopping at
    |f| <= tol or a bracket of rounding width (relative, or 1e-15 of the initial bracket's magnitude).

    The iteration runs in t = sign(x) |x|^(1/power), in which the residual is closer to linear. Only the
    bracket and the stopping rule decide the result, so the safeguards keep it a root whatever the steps
    do. Returns (x, fun's third output (rows x points) where x was evaluated, whether it was).
    """
    e = float(power)

    def to_t(x: np.ndarray) -> np.ndarray:
        return x if e == 1.0 else np.sign(x) * np.abs(x) ** (1.0 / e)

    def to_x(t: np.ndarray) -> np.ndarray:
        return t if e == 1.0 else np.sign(t) * np.abs(t) ** e

    floor = 1e-15 * np.maximum(np.abs(lo), np.abs(hi)) + 1e-300
    a_t, b_t = to_t(lo), to_t(hi)
    fa, fb = f_lo.copy(), f_hi.copy()
    df = fb - fa
    t = a_t + np.clip(np.where(df > 0, -fa / np.where(df > 0, df, 1.0), 0.5), 0.0, 1.0) * (b_t - a_t)
    x = np.where(f_lo >= -tol, lo, np.where(f_hi <= tol, hi, np.clip(to_x(t), lo, hi)))
    active = np.nonzero((f_lo < -tol) & (f_hi > tol))[0]
    out = np.full((lo.size, points), np.nan)
    seen = np.zeros(lo.size, dtype=bool)
    width = b_t - a_t
    for it in range(max_iter):
        if active.size == 0:
            break
        ta = t[active]
        xa = np.clip(to_x(ta), lo[active], hi[active])
        f, slope, pts = fun(xa, active)
        if e != 1.0:
            slope = slope * (e * np.abs(ta) ** (e - 1.0))
        neg, pos = f < 0, f > 0
        a, b = np.where(neg, ta, a_t[active]), np.where(pos, ta, b_t[active])
        f_a, f_b = np.where(neg, f, fa[active]), np.where(pos, f, fb[active])
        a_t[active], b_t[active], fa[active], fb[active] = a, b, f_a, f_b
        t_next = _bracket_step(ta, f, slope, a, b, f_a, f_b, width[active], it)
        width[active] = np.abs(t_next - ta)
        converged = np.abs(f) <= tol[active]
        t[active] = np.where(converged, ta, t_next)
        x[active] = np.where(converged, xa, np.clip(to_x(t_next), lo[active], hi[active]))
        out[active[converged]] = pts[converged]
        seen[active] = converged
        x_a, x_b = to_x(a), to_x(b)
        done = converged | (x_b - x_a <= 4e-16 * (np.abs(x_a) + np.abs(x_b)) + floor[active])
        active = active[~done]
    return x, out, seen

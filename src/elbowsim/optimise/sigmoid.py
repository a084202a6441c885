"""Certified global optima of sigmoid criteria (Hill-Langmuir, both forms), one compiled loop over frames.

Every frame is: minimise ``sum_i g(y_i)``, ``y_i = u_i a_i + v_i``, subject to ``sum_i c_i a_i = b`` and
``l <= a <= u``, where g has one inflection y* (convex on one side, concave on the other).

Every KKT point is enumerated. A local minimum has at most one free muscle on the concave side of the
inflection (two would give a direction of negative curvature inside the constraint plane); every other
muscle is at a bound or a "responder" on its convex segment, where ``g'(y_i) = lambda w_i`` (w = c / u) has
the unique solution ``y = phi(lambda w_i)``, clipped to the segment. Each pattern (responder / lower / upper
/ concave-free, per muscle) is a region of the feasible set, and together they hold every candidate optimum:

* vertices (all muscles but one at a bound) are evaluated exactly;
* patterns without a concave-free muscle are convex: the multiplier is the root of a nondecreasing
  residual (safeguarded Newton on the breakpoint segment holding it); the pattern's lower bound is the
  Lagrangian dual value at that multiplier (valid for any multiplier);
* patterns with one concave-free muscle j are solved by branch and bound on its activation t: a cell is
  dropped when the residual (a nondecreasing plus a nonincreasing part) cannot vanish in it, or when its
  lower bound (the Lagrangian dual with g_j replaced by its chord, which lies below the concave g_j)
  exceeds the best cost; unsettled cells are cut around the residual's secant root.

The certificate is ``certified_gap = best - min(lower bounds of every region not ruled out)``. Patterns
whose cheapest options or reachable moments already rule them out are skipped before any work.

The loop is compiled with numba (cached on disk after the first call): per frame only one or two patterns
survive the cheap tests, so interpreted array passes over every frame and pattern cost far more than the
arithmetic. Floating-point semantics are IEEE (no fast-math), so results do not depend on the CPU.
"""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np
from numba import njit

from elbowsim.optimise.criteria import SigmoidShape
from elbowsim.optimise.power_law import FrameArrays, GlobalSolution

# Candidates whose costs differ by less than TIE_TOLERANCE (1 + |best cost|) are ties. Defined here, with
# every other constant the kernel reads: numba compiles globals in as constants and its cache checks only
# this file, so a constant imported from elsewhere could go stale in a filled cache.
TIE_TOLERANCE = 1e-12
# Option codes for one muscle in a KKT pattern.
_RESP, _LOW, _UP, _FREE = 0, 1, 2, 3
# Branch and bound on the concave-free muscle: initial cells, the gap at which a cell is settled, the
# deepest refinement and the largest number of open cells (a cell left open is settled at its bound, so
# the certificate stays honest whatever these are).
_INITIAL_CELLS = 4
_GAP_TOL = 1e-11
_MAX_LEVELS = 60
_STACK = 512
# Points of the table that starts the convex-side inverse phi (then Newton steps inside its cell: two,
# or up to _PHI_MAX_STEPS where g'' nearly vanishes).
_PHI_POINTS = 4097
_PHI_MAX_STEPS = 60


@functools.lru_cache(maxsize=8)
def _patterns(m: int) -> np.ndarray:
    """Every pattern with at most one concave-free muscle and at least one responder (patterns with all
    muscles but one at bounds are polygon vertices, enumerated exactly): those without a concave-free
    muscle first, each set in itertools.product order; the last column is the concave-free muscle or -1."""
    out = [codes for codes in itertools.product((_RESP, _LOW, _UP, _FREE), repeat=m)
           if codes.count(_FREE) <= 1 and _RESP in codes]
    out.sort(key=lambda codes: _FREE in codes)  # stable: product order within each set
    patterns = np.array([(*codes, codes.index(_FREE) if _FREE in codes else -1) for codes in out],
                        dtype=np.int64).reshape(-1, m + 1)
    patterns.setflags(write=False)  # cached: shared by every call
    return patterns


@functools.lru_cache(maxsize=32)
def _phi_table(shape: SigmoidShape, t_lo: float, t_hi: float) -> np.ndarray:
    """Rows: y on [t_lo, t_hi] (the convex side), g'(y), and per equal step of g' the last cell whose g' is
    at most the step's start (where phi's search begins). Cached: the corrected form's table depends on the
    shape only."""
    table_y = np.linspace(t_lo, t_hi, _PHI_POINTS)
    table_gp = shape.d1(table_y)
    steps = np.linspace(table_gp[0], table_gp[-1], _PHI_POINTS)
    first_cell = np.clip(np.searchsorted(table_gp, steps, side="right") - 1, 0, _PHI_POINTS - 2)
    tab = np.vstack([table_y, table_gp, first_cell.astype(np.float64)])
    tab.setflags(write=False)
    return tab


def solve_sigmoid(frames: FrameArrays, shape: SigmoidShape, u: np.ndarray, v: np.ndarray) -> GlobalSolution:
    """Certified global minimiser of sum g(u a + v) on every (feasible) frame.

    Ties between candidates within TIE_TOLERANCE (1 + |best|) of the best cost go to the least sum of squared
    activations, then to the first in enumeration order (vertices, patterns without, patterns with a
    concave-free muscle). Frames where nothing meets the moment get NaN activations.
    """
    n, m = frames.shape
    fixed = frames.fixed | (u <= 0)
    y_i = shape.inflection
    y_hi = u * frames.upper + v
    # The table of g' on the convex side, over every argument that can occur.
    if shape.convex_below:
        t_lo, t_hi = 0.0, y_i
    else:
        t_lo, t_hi = y_i, max(float(np.max(y_hi, initial=y_i)), y_i) * 1.01 + 1e-12
    tab = _phi_table(shape, float(t_lo), float(t_hi))
    ik = shape.integer_k
    activation = np.full((n, m), np.nan)
    gap = np.full(n, np.nan)
    _solve_frames(np.ascontiguousarray(frames.coef, dtype=np.float64), np.ascontiguousarray(frames.rhs),
                  np.ascontiguousarray(frames.lower), np.ascontiguousarray(frames.upper),
                  np.ascontiguousarray(u, dtype=np.float64), np.ascontiguousarray(v, dtype=np.float64),
                  np.ascontiguousarray(fixed), frames.moment_scale(), _patterns(m),
                  float(shape.k), ik, bool(shape.decreasing), float(y_i), tab, activation, gap)
    return GlobalSolution(activation, gap)


# ---------------------------------------------------------------------------------------------------------
# Compiled kernel. Per-muscle working columns of one frame:
_C, _LO, _HI, _U, _V, _W, _CL, _CH, _KL, _KH, _NCOL = range(11)
# The helpers never allocate, so they are compiled without numba's reference counting: with it, the atomic
# count updates on every call that passes an array took about a third of the run time.
_helper = njit(cache=True, _nrt=False)


@_helper
def _ipow(y: float, e: float, ie: int) -> float:
    if ie < 0:
        return y**e
    out = 1.0
    for _ in range(ie):
        out *= y
    return out


@_helper
def _g(y: float, k: float, ik: int, dec: bool) -> float:
    z = _ipow(max(y, 0.0), k, ik)
    return 1.0 / (1.0 + z) if dec else z / (1.0 + z)


@_helper
def _d1(y: float, k: float, ik: int, dec: bool) -> float:
    y = max(y, 0.0)
    y_km1 = _ipow(y, k - 1.0, ik - 1 if ik >= 1 else -1)
    den = 1.0 + y_km1 * y
    g = k * y_km1 / (den * den)
    return -g if dec else g


@_helper
def _d12(y: float, k: float, ik: int, dec: bool) -> tuple[float, float]:
    """(g'(y), g''(y)) sharing the powers, for y > 0."""
    y = max(y, 1e-300)
    y_km2 = _ipow(y, k - 2.0, ik - 2 if ik >= 2 else -1)
    y_km1 = y_km2 * y
    z = y_km1 * y
    one_z = 1.0 + z
    g1 = k * y_km1 / (one_z * one_z)
    g2 = k * y_km2 * ((k - 1.0) - (k + 1.0) * z) / (one_z * one_z * one_z)
    return (-g1, -g2) if dec else (g1, g2)


@_helper
def _phi(mu: float, tab: np.ndarray, k: float, ik: int, dec: bool) -> float:
    """y solving g'(y) = mu on the convex side (g' increases there), clamped at its ends: linear
    interpolation in the table (rows y, g'(y) and, per equal step of g', the first cell to search), then
    Newton steps kept inside the table cell that holds the root."""
    last = tab.shape[1] - 1
    y0, y_end, g0, g_end = tab[0, 0], tab[0, last], tab[1, 0], tab[1, last]
    if mu != mu:
        return math.nan  # never reached (frames with NaN are refused before), but no table index from NaN
    if y_end <= y0:
        return y0
    if mu <= g0:
        y = y0
    elif mu >= g_end:
        y = y_end
    else:
        # The cell with g'[lo] <= mu < g'[hi]: its bucket of g' narrows the search to a cell or two.
        bucket = min(int((mu - g0) / (g_end - g0) * last), last - 1)
        lo, hi = int(tab[2, bucket]), min(int(tab[2, bucket + 1]) + 1, last)
        while lo > 0 and tab[1, lo] > mu:
            lo -= 1
        while hi < last and tab[1, hi] <= mu:
            hi += 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if tab[1, mid] <= mu:
                lo = mid
            else:
                hi = mid
        y = tab[0, lo] + (mu - tab[1, lo]) * (tab[0, lo + 1] - tab[0, lo]) / (tab[1, lo + 1] - tab[1, lo])
    dy = (y_end - y0) / last
    cell = min(max(math.floor((y - y0) / dy), 0.0), last - 1.0)
    y_a = y0 + cell * dy
    y_b = y_a + dy
    y_a = min(y_a, y)
    y_b = max(y_b, y)
    # Two steps reach rounding level from the table's start except where g'' nearly vanishes (next to the
    # inflection, or next to 0 for non-integer k): there Newton converges slowly and keeps going.
    for it in range(_PHI_MAX_STEPS):
        g1, curv = _d12(y, k, ik, dec)
        step = (g1 - mu) / curv if curv > 0 else 0.0
        y_next = min(max(y - step, y_a), y_b)
        moved = abs(y_next - y)
        y = y_next
        if it >= 1 and moved <= 1e-9 * dy:
            break
    return y


@_helper
def _activation(lam: float, codes: np.ndarray, mus: np.ndarray, tab: np.ndarray, k: float,
                ik: int, dec: bool, out: np.ndarray) -> None:
    """A pattern's activations at multiplier lam (a concave-free muscle is left at its lower bound)."""
    for i in range(codes.size):
        code = codes[i]
        if code == _RESP:
            y = _phi(lam * mus[i, _W], tab, k, ik, dec)
            out[i] = min(max((y - mus[i, _V]) / mus[i, _U], mus[i, _CL]), mus[i, _CH])
        elif code == _UP:
            out[i] = mus[i, _HI]
        else:
            out[i] = mus[i, _LO]


@_helper
def _residual(lam: float, codes: np.ndarray, mus: np.ndarray, rhs: float, tab: np.ndarray,
              k: float, ik: int, dec: bool, a: np.ndarray) -> tuple[float, float]:
    """(sum c a(lam) - rhs, its slope in lam) of a pattern without a concave-free muscle; a is filled."""
    _activation(lam, codes, mus, tab, k, ik, dec, a)
    f = -rhs
    slope = 0.0
    for i in range(codes.size):
        f += mus[i, _C] * a[i]
        if codes[i] == _RESP and mus[i, _C] != 0 and mus[i, _CL] < a[i] < mus[i, _CH]:
            w = mus[i, _W]
            curv = _d12(mus[i, _U] * a[i] + mus[i, _V], k, ik, dec)[1]
            if curv > 0:
                slope += w * w / curv
    return f, slope


@_helper
def _polish(a: np.ndarray, mus: np.ndarray, rhs: float, scale: float, slack: int, out: np.ndarray) -> bool:
    """Re-solve the slack muscle from the constraint so that sum c a = rhs holds to rounding; whether the
    result is feasible (slack within its bounds, residual at rounding level)."""
    m = a.size
    c_s = mus[slack, _C]
    rest = 0.0
    for i in range(m):
        out[i] = a[i]
        if i != slack:
            rest += mus[i, _C] * a[i]
    lo, hi = mus[slack, _LO], mus[slack, _HI]
    new = (rhs - rest) / c_s if c_s != 0 else a[slack]
    width_tol = 1e-9 * max(hi - lo, 1e-300) + 1e-13
    inside = lo - width_tol <= new <= hi + width_tol
    out[slack] = min(max(new, lo), hi)
    residual = -rhs
    for i in range(m):
        residual += mus[i, _C] * out[i]
    return inside and abs(residual) <= 1e-10 * scale


@_helper
def _cost(a: np.ndarray, mus: np.ndarray, k: float, ik: int, dec: bool) -> float:
    total = 0.0
    for i in range(a.size):
        total += _g(mus[i, _U] * a[i] + mus[i, _V], k, ik, dec)
    return total


@_helper
def _lagrangian(a: np.ndarray, lam: float, mus: np.ndarray, rhs: float, skip: int, k: float, ik: int,
                dec: bool) -> float:
    """sum over muscles (but skip) of g(u a + v) - lam c a, plus lam rhs."""
    total = lam * rhs
    for i in range(a.size):
        if i != skip:
            total += _g(mus[i, _U] * a[i] + mus[i, _V], k, ik, dec) - lam * mus[i, _C] * a[i]
    return total


@_helper
def _root_segment(codes: np.ndarray, mus: np.ndarray, rhs: float, lam_lo: float, lam_hi: float, f_lo: float,
                  f_hi: float, tab: np.ndarray, k: float, ik: int, dec: bool, a: np.ndarray,
                  breaks: np.ndarray) -> tuple[float, float, float, float]:
    """The segment between consecutive breakpoints (a responder reaching an end of its convex segment)
    that holds the residual's root: between breakpoints the same responders move and it is smooth."""
    nb = 0
    breaks[nb] = lam_lo
    nb += 1
    for i in range(codes.size):
        if codes[i] == _RESP and mus[i, _C] != 0:
            for end in (_CL, _CH):
                mu = _d1(mus[i, _U] * mus[i, end] + mus[i, _V], k, ik, dec)
                breaks[nb] = min(max(mu / mus[i, _W], lam_lo), lam_hi)
                nb += 1
    breaks[nb] = lam_hi
    nb += 1
    # Insertion sort: a handful of values.
    for i in range(1, nb):
        x = breaks[i]
        j = i - 1
        while j >= 0 and breaks[j] > x:
            breaks[j + 1] = breaks[j]
            j -= 1
        breaks[j + 1] = x
    # Bisection over the breakpoints (the residual is nondecreasing): the first one where it is >= 0,
    # the last one counting as such.
    lo, hi = 0, nb - 1
    f_a, f_b = f_lo, f_hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        f_mid = _residual(breaks[mid], codes, mus, rhs, tab, k, ik, dec, a)[0]
        if f_mid >= 0:
            hi, f_b = mid, f_mid
        else:
            lo, f_a = mid, f_mid
    return breaks[lo], breaks[hi], f_a, f_b


@_helper
def _to_t(x: float, e: float) -> float:
    return x if e == 1.0 else math.copysign(abs(x) ** (1.0 / e), x)


@_helper
def _to_x(t: float, e: float) -> float:
    return t if e == 1.0 else math.copysign(abs(t) ** e, t)


@_helper
def _multiplier(codes: np.ndarray, mus: np.ndarray, rhs: float, lo: float, hi: float, f_lo: float, f_hi: float,
                tol: float, power: float, tab: np.ndarray, k: float, ik: int, dec: bool,
                a: np.ndarray) -> float:
    """Root of the nondecreasing residual on [lo, hi], stopping at |f| <= tol or a bracket of rounding
    width; a holds the activations at the returned multiplier.

    The iteration runs in t = sign(x) |x|^(1/power), in which the residual is closer to linear (responders
    grow about like x^(1/power)): Newton steps kept inside the bracket, else the secant of the bracket ends
    (regula falsi), else bisection (geometric while the bracket is one-signed and wide). Only the bracket
    and the stopping rule decide the result, so the safeguards keep it a root whatever the steps do.
    """
    e = power
    if f_lo >= -tol:
        _activation(lo, codes, mus, tab, k, ik, dec, a)
        return lo
    if f_hi <= tol:
        _activation(hi, codes, mus, tab, k, ik, dec, a)
        return hi
    floor = 1e-15 * max(abs(lo), abs(hi)) + 1e-300
    a_t, b_t = _to_t(lo, e), _to_t(hi, e)
    fa, fb = f_lo, f_hi
    frac = min(max(-fa / (fb - fa), 0.0), 1.0) if fb > fa else 0.5
    t = a_t + frac * (b_t - a_t)
    width = b_t - a_t
    for it in range(100):
        x = min(max(_to_x(t, e), lo), hi)
        f, slope = _residual(x, codes, mus, rhs, tab, k, ik, dec, a)
        if abs(f) <= tol:
            return x
        if e != 1.0:
            slope *= e * abs(t) ** (e - 1.0)
        if f < 0:
            a_t, fa = t, f
        elif f > 0:
            b_t, fb = t, f
        span = b_t - a_t
        newton = t - f / slope if slope > 0 else t
        good = slope > 0 and a_t < newton < b_t and (abs(newton - t) <= 0.5 * width or it % 4 != 3)
        secant = a_t - fa * span / (fb - fa if fb > fa else 1.0)
        use_secant = (not good) and a_t + 1e-3 * span < secant < b_t - 1e-3 * span and it % 3 != 2
        if good:
            t_next = newton
        elif use_secant:
            t_next = secant
        else:
            mag_a, mag_b = abs(a_t), abs(b_t)
            far = max(mag_a, mag_b)
            if a_t * b_t >= 0 and far > 8 * min(mag_a, mag_b):
                t_next = math.copysign(math.sqrt(max(min(mag_a, mag_b), 1e-12 * far) * far), a_t + b_t)
            else:
                t_next = 0.5 * (a_t + b_t)
        width = abs(t_next - t)
        t = t_next
        x_a, x_b = _to_x(a_t, e), _to_x(b_t, e)
        if x_b - x_a <= 4e-16 * (abs(x_a) + abs(x_b)) + floor:
            break
    x = min(max(_to_x(t, e), lo), hi)
    _activation(x, codes, mus, tab, k, ik, dec, a)
    return x


@_helper
def _responder_pattern(codes: np.ndarray, mus: np.ndarray, rhs: float, scale: float, tab: np.ndarray,
                       k: float, ik: int, dec: bool, a: np.ndarray, out: np.ndarray,
                       breaks: np.ndarray) -> tuple[float, float]:
    """A pattern without a concave-free muscle (a convex problem in its responders): (cost of the point
    written to out, or inf; lower bound on the pattern, or inf when it cannot meet the moment)."""
    m = codes.size
    lam_lo, lam_hi = math.inf, -math.inf
    f_lo, f_hi = -rhs, -rhs
    for i in range(m):
        c = mus[i, _C]
        if codes[i] == _RESP and c != 0:
            for end in (_CL, _CH):
                lam = _d1(mus[i, _U] * mus[i, end] + mus[i, _V], k, ik, dec) / mus[i, _W]
                lam_lo, lam_hi = min(lam_lo, lam), max(lam_hi, lam)
            # At the bracket ends every responder sits at an end of its convex segment.
            low, high = (mus[i, _CL], mus[i, _CH]) if mus[i, _W] > 0 else (mus[i, _CH], mus[i, _CL])
            f_lo += c * low
            f_hi += c * high
        else:
            fixed_a = mus[i, _HI] if codes[i] == _UP else mus[i, _LO]
            f_lo += c * fixed_a
            f_hi += c * fixed_a
    if lam_lo > lam_hi:
        lam_lo = lam_hi = 0.0
    lam_lo -= 1e-12 * abs(lam_lo)
    lam_hi += 1e-12 * abs(lam_hi)
    tol = 1e-12 * scale
    if not (f_lo <= tol and f_hi >= -tol):
        return math.inf, math.inf
    seg_lo, seg_hi, fs_lo, fs_hi = _root_segment(codes, mus, rhs, lam_lo, lam_hi, f_lo, f_hi, tab, k, ik,
                                                 dec, a, breaks)
    # Responders' activations grow about like lam^(1/(k-1)) where g'(y) ~ k y^(k-1) (small y).
    power = max(k - 1.0, 1.0) if not dec else 1.0
    lam = _multiplier(codes, mus, rhs, seg_lo, seg_hi, fs_lo, fs_hi, tol, power, tab, k, ik, dec, a)
    slack, best_c = 0, -1.0
    for i in range(m):
        if (codes[i] == _RESP and mus[i, _C] != 0 and mus[i, _LO] < a[i] < mus[i, _HI]
                and abs(mus[i, _C]) > best_c):
            slack, best_c = i, abs(mus[i, _C])
    ok = _polish(a, mus, rhs, scale, slack, out)
    cost = _cost(out, mus, k, ik, dec) if ok else math.inf
    return cost, _lagrangian(a, lam, mus, rhs, -1, k, ik, dec)


@_helper
def _free_eval(t: float, j: int, codes: np.ndarray, mus: np.ndarray, rhs: float, sgn: float, tab: np.ndarray,
               k: float, ik: int, dec: bool, a: np.ndarray) -> tuple[float, float]:
    """At activation t of the concave-free muscle j: (sign(c_j) times the residual without j's moment, which
    is nonincreasing in t; the multiplier from j's stationarity); a is filled."""
    lam = mus[j, _U] * _d1(mus[j, _U] * t + mus[j, _V], k, ik, dec) / mus[j, _C]
    _activation(lam, codes, mus, tab, k, ik, dec, a)
    a[j] = t
    q = -rhs
    for i in range(codes.size):
        if i != j:
            q += mus[i, _C] * a[i]
    return sgn * q, lam


@_helper
def _free_pattern(codes: np.ndarray, j: int, mus: np.ndarray, rhs: float, scale: float, best: float,
                  tab: np.ndarray, k: float, ik: int, dec: bool, a: np.ndarray,
                  cand: np.ndarray, out: np.ndarray, stack: np.ndarray) -> tuple[float, float, float]:
    """A pattern with concave-free muscle j, by branch and bound on its activation t.

    A cell's lower bound is the Lagrangian dual with g_j replaced by its chord (g_j is concave there) at the
    multiplier of the cell's evaluation point (valid for any multiplier; tight to second order near the KKT
    point). The evaluation point is the secant root of H(t) = |c_j| t + s Q(t) when H changes sign over
    the cell (else the midpoint); unsettled cells are cut into [ta, tl], [tl, tr], [tr, tb] around it
    (tr - tl = width / 64), whose union is the cell, so the partition and the certificate stay complete.
    Returns (cost of the best point, written to out, or inf; lower bound on the pattern or inf; the frame's
    best cost updated).
    """
    c_j, u_j, v_j = mus[j, _C], mus[j, _U], mus[j, _V]
    cj = abs(c_j)
    sgn = 1.0 if c_j > 0 else -1.0
    eps = 1e-13 * scale
    t0, t1 = mus[j, _KL], mus[j, _KH]
    best_cost = math.inf
    pattern_lb = math.inf
    top = 0
    q_prev, t_prev = 0.0, t0
    for g in range(_INITIAL_CELLS + 1):
        t = t0 + (t1 - t0) * (g / _INITIAL_CELLS)
        q = _free_eval(t, j, codes, mus, rhs, sgn, tab, k, ik, dec, a)[0]
        if g > 0:
            stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3], stack[top, 4] = t_prev, t, q_prev, q, 0.0
            top += 1
        t_prev, q_prev = t, q
    while top > 0:
        top -= 1
        ta, tb, qa, qb, depth = stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3], stack[top, 4]
        if not (cj * ta + qb <= eps and cj * tb + qa >= -eps):
            continue  # H cannot vanish here: no KKT point of this pattern
        width = tb - ta
        ha, hb = cj * ta + qa, cj * tb + qb
        bracket = ha * hb <= 0 and ha != hb
        frac = ha / (ha - hb) if bracket else 0.5
        tm = ta + min(max(frac, 1.0 / 64), 63.0 / 64) * width
        qm, lam = _free_eval(tm, j, codes, mus, rhs, sgn, tab, k, ik, dec, a)
        base = _lagrangian(a, lam, mus, rhs, j, k, ik, dec)
        lam_c = lam * c_j
        lb = base + min(_g(u_j * ta + v_j, k, ik, dec) - lam_c * ta, _g(u_j * tb + v_j, k, ik, dec) - lam_c * tb)
        # A candidate only from a cell that may hold a point within the tie tolerance of the best.
        if lb <= best + TIE_TOLERANCE * (1 + abs(best)):
            if _polish(a, mus, rhs, scale, j, cand):
                cost = _cost(cand, mus, k, ik, dec)
                if cost < best_cost:
                    best_cost = cost
                    for i in range(cand.size):
                        out[i] = cand[i]
                best = min(best, cost)
        tie = TIE_TOLERANCE * (1 + abs(best))
        if lb > best + tie:
            continue  # everything here costs more than the best
        if lb >= best - _GAP_TOL or depth >= _MAX_LEVELS - 1 or top + 3 > stack.shape[0]:
            pattern_lb = min(pattern_lb, lb)  # settled (or refined as far as allowed) at its bound
            continue
        if not bracket:
            stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3], stack[top, 4] = ta, tm, qa, qm, depth + 1
            stack[top + 1, 0], stack[top + 1, 1], stack[top + 1, 2], stack[top + 1, 3] = tm, tb, qm, qb
            stack[top + 1, 4] = depth + 1
            top += 2
            continue
        # The root is usually in the small middle cell, settled at once with the same multiplier.
        half = width / 128
        tl, tr = tm - half, tm + half
        ql = _free_eval(tl, j, codes, mus, rhs, sgn, tab, k, ik, dec, a)[0]
        qr = _free_eval(tr, j, codes, mus, rhs, sgn, tab, k, ik, dec, a)[0]
        stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3], stack[top, 4] = ta, tl, qa, ql, depth + 1
        stack[top + 1, 0], stack[top + 1, 1], stack[top + 1, 2], stack[top + 1, 3] = tr, tb, qr, qb
        stack[top + 1, 4] = depth + 1
        top += 2
        lb_mid = base + min(_g(u_j * tl + v_j, k, ik, dec) - lam_c * tl, _g(u_j * tr + v_j, k, ik, dec) - lam_c * tr)
        if cj * tl + qr <= eps and cj * tr + ql >= -eps and lb_mid <= best + tie:
            if lb_mid >= best - _GAP_TOL:
                pattern_lb = min(pattern_lb, lb_mid)
            else:
                stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3], stack[top, 4] = tl, tr, ql, qr, depth + 1
                top += 1
    return best_cost, pattern_lb, best


@_helper
def _frame_setup(f: int, coef: np.ndarray, lower: np.ndarray, upper: np.ndarray, u: np.ndarray, v: np.ndarray,
                 fixed: np.ndarray, k: float, ik: int, dec: bool, y_i: float, mus: np.ndarray, valid: np.ndarray,
                 lb_opt: np.ndarray, m_lo: np.ndarray, m_hi: np.ndarray) -> None:
    """Per muscle: convex and concave segments, which options are valid, each option's least cost and
    moment range."""
    for i in range(coef.shape[1]):
        c, lo, hi, uu, vv = coef[f, i], lower[f, i], upper[f, i], u[f, i], v[f, i]
        fx = fixed[f, i]
        safe_u = 1.0 if fx else uu
        a_infl = (y_i - vv) / safe_u
        y_lo, y_hi = uu * lo + vv, uu * hi + vv
        if not dec:
            has_conv = (not fx) and y_lo < y_i
            cl, ch = lo, min(hi, a_infl)
            has_conc = (not fx) and y_hi > y_i
            kl, kh = max(lo, a_infl), hi
        else:
            has_conv = (not fx) and y_hi > y_i
            cl, ch = max(lo, a_infl), hi
            has_conc = (not fx) and y_lo < y_i
            kl, kh = lo, min(hi, a_infl)
        if has_conv:
            ch = max(ch, cl)
        else:
            cl = ch = lo
        if has_conc:
            kh = max(kh, kl)
        else:
            kl = kh = lo
        mus[i, _C], mus[i, _LO], mus[i, _HI], mus[i, _U], mus[i, _V] = c, lo, hi, safe_u, vv
        mus[i, _W] = c / safe_u
        mus[i, _CL], mus[i, _CH], mus[i, _KL], mus[i, _KH] = cl, ch, kl, kh
        valid[i, _RESP] = has_conv
        valid[i, _LOW] = fx or (not has_conv) or cl > lo
        valid[i, _UP] = (not fx) and ((not has_conv) or ch < hi)
        valid[i, _FREE] = has_conc and c != 0 and kh > kl
        g_lo, g_hi = _g(y_lo, k, ik, dec), _g(y_hi, k, ik, dec)
        lb_opt[i, _RESP] = min(_g(uu * cl + vv, k, ik, dec), _g(uu * ch + vv, k, ik, dec))
        lb_opt[i, _LOW], lb_opt[i, _UP] = g_lo, g_hi
        lb_opt[i, _FREE] = min(_g(uu * kl + vv, k, ik, dec), _g(uu * kh + vv, k, ik, dec))
        m_lo[i, _RESP], m_hi[i, _RESP] = min(c * cl, c * ch), max(c * cl, c * ch)
        m_lo[i, _LOW] = m_hi[i, _LOW] = c * lo
        m_lo[i, _UP] = m_hi[i, _UP] = c * hi
        m_lo[i, _FREE], m_hi[i, _FREE] = min(c * kl, c * kh), max(c * kl, c * kh)


@njit(cache=True)
def _solve_frames(coef: np.ndarray, rhs: np.ndarray, lower: np.ndarray, upper: np.ndarray, u: np.ndarray,
                  v: np.ndarray, fixed: np.ndarray, scale: np.ndarray, patterns: np.ndarray, k: float, ik: int,
                  dec: bool, y_i: float, tab: np.ndarray, activation: np.ndarray,
                  gap: np.ndarray) -> None:
    n, m = coef.shape
    n_pat = patterns.shape[0]
    n_vert = m * 2 ** (m - 1)
    mus = np.empty((m, _NCOL))
    valid = np.empty((m, 4), dtype=np.bool_)
    lb_opt, m_lo, m_hi = np.empty((m, 4)), np.empty((m, 4)), np.empty((m, 4))
    cand_a = np.empty((n_vert + n_pat, m))
    cand_cost = np.empty(n_vert + n_pat)
    a, work, point = np.empty(m), np.empty(m), np.empty(m)
    breaks = np.empty(2 * m + 2)
    codes = np.empty(m, dtype=np.int64)
    stack = np.empty((_STACK, 5))
    for f in range(n):
        _frame_setup(f, coef, lower, upper, u, v, fixed, k, ik, dec, y_i, mus, valid, lb_opt, m_lo, m_hi)
        b, sc = rhs[f], scale[f]
        n_cand = 0
        best = math.inf
        proven = math.inf
        # 1. Vertices: every muscle but the slack one at a bound (other muscles in order, the first one's
        #    bound varying slowest), the slack one solved from the constraint.
        for s in range(m):
            for combo in range(2 ** (m - 1)):
                q = 0
                for i in range(m):
                    if i == s:
                        a[i] = mus[i, _LO]
                    else:
                        a[i] = mus[i, _HI] if (combo >> (m - 2 - q)) & 1 else mus[i, _LO]
                        q += 1
                if _polish(a, mus, b, sc, s, work):
                    cost = _cost(work, mus, k, ik, dec)
                    for i in range(m):
                        cand_a[n_cand, i] = work[i]
                    cand_cost[n_cand] = cost
                    n_cand += 1
                    best = min(best, cost)
                    proven = min(proven, cost)
        # 2. Patterns without, then with, a concave-free muscle (the first set tightens the best cost that
        #    prunes the second). Every pattern needs a responder.
        any_resp = False
        for i in range(m):
            any_resp = any_resp or valid[i, _RESP]
        tol_m = 1e-12 * sc
        for p in range(n_pat if any_resp else 0):
            ok = True
            least, low, high = 0.0, 0.0, 0.0
            for i in range(m):
                o = patterns[p, i]
                if not valid[i, o]:
                    ok = False
                    break
                least += lb_opt[i, o]
                low += m_lo[i, o]
                high += m_hi[i, o]
            if not ok or low > b + tol_m or high < b - tol_m or least > best + TIE_TOLERANCE * (1 + abs(best)):
                continue
            for i in range(m):
                codes[i] = patterns[p, i]
            j = patterns[p, m]
            if j < 0:
                cost, lb = _responder_pattern(codes, mus, b, sc, tab, k, ik, dec, a, point, breaks)
                best = min(best, cost)
            else:
                cost, lb, best = _free_pattern(codes, j, mus, b, sc, best, tab, k, ik, dec, a, work, point, stack)
            proven = min(proven, lb)
            if cost < math.inf:
                for i in range(m):
                    cand_a[n_cand, i] = point[i]
                cand_cost[n_cand] = cost
                n_cand += 1
        # 3. The best candidate; ties within the tolerance go to the least sum of squares, then the first.
        if n_cand == 0 or best == math.inf:
            continue
        near = best + TIE_TOLERANCE * (1.0 + abs(best))
        pick, pick_sq = -1, math.inf
        for r in range(n_cand):
            if cand_cost[r] <= near:
                sq = 0.0
                for i in range(m):
                    sq += cand_a[r, i] * cand_a[r, i]
                if sq < pick_sq:
                    pick, pick_sq = r, sq
        for i in range(m):
            activation[f, i] = cand_a[pick, i]
        gap[f] = max(best - min(proven, best), 0.0)

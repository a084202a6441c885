"""phi, the inverse of g' on the convex side of a sigmoid shape: y with g'(y) = mu (g' increases there).

A table of g' on the convex side starts it (linear interpolation), then Newton steps kept inside the
table cell that holds the interpolated point, which also holds the root: two steps reach rounding level
except where g'' nearly vanishes (next to the inflection, or next to 0 for non-integer k); there Newton
converges slowly and keeps going until a step moves y by less than 1e-9 of a cell (or by no less than the
step before: rounding noise, where g'' is too small for that resolution). In the cells next to
the inflection, where g' is flat (g'' = 0 at the inflection), the start is the root of the quadratic
model of g' there instead, and next to 0 (corrected form, k > 1) the root of g' ~ k y^(k-1): from these
Newton needs a few steps rather than tens.
"""

from __future__ import annotations

import functools

import numpy as np

from elbowsim.optimise.shapes import SigmoidShape

PHI_POINTS = 4097
PHI_MAX_STEPS = 60
# Cells next to the inflection started from the quadratic model of g' (where g'' is small).
FLAT_CELLS = 16


def convex_side(shape: SigmoidShape, y_max: float) -> tuple[float, float]:
    """The interval of arguments y on the convex side that can occur when no argument exceeds y_max."""
    y_i = shape.inflection
    if shape.convex_below:
        return 0.0, float(y_i)
    return float(y_i), float(max(y_max, y_i) * 1.01 + 1e-12)


@functools.lru_cache(maxsize=32)
def phi_table(shape: SigmoidShape, t_lo: float, t_hi: float) -> np.ndarray:
    """Rows: y on [t_lo, t_hi] (the convex side) and g'(y). Cached: the corrected form's table depends on
    the shape only."""
    table_y = np.linspace(t_lo, t_hi, PHI_POINTS)
    tab = np.vstack([table_y, shape.d1(table_y)])
    tab.setflags(write=False)
    return tab


def phi(mu: np.ndarray, tab: np.ndarray, shape: SigmoidShape) -> np.ndarray:
    """y solving g'(y) = mu on the convex side, clamped at the table's ends (NaN for NaN)."""
    table_y, table_gp = tab
    y0, y_end = table_y[0], table_y[-1]
    given = np.asarray(mu, dtype=float)
    if y_end <= y0:
        return np.where(np.isnan(given), np.nan, y0)
    mu = given.ravel()
    last = table_y.size - 1
    y = np.interp(mu, table_gp, table_y)
    dy = (y_end - y0) / last
    cell = np.clip(np.floor((y - y0) / dy), 0.0, last - 1.0)
    y_a = y0 + cell * dy
    flat = cell < FLAT_CELLS if shape.decreasing else cell >= last - FLAT_CELLS
    y = _near_inflection(y, mu, flat, y_a, dy, shape)
    if not shape.decreasing and shape.k > 1:
        # Next to 0, g'(y) = k y^(k-1) (1 + O(y^k)): its root is the start.
        low = np.nonzero(cell < FLAT_CELLS)[0]
        y[low] = np.clip((np.maximum(mu[low], 0.0) / shape.k) ** (1.0 / (shape.k - 1.0)), y_a[low], y_a[low] + dy)
    y_b = np.maximum(y_a + dy, y)
    y_a = np.minimum(y_a, y)
    moved = np.zeros_like(y)
    for _ in range(2):
        y, moved = _newton_step(y, mu, y_a, y_b, shape)
    slow = np.nonzero(moved > 1e-9 * dy)[0]
    last_move = moved[slow]
    for _ in range(PHI_MAX_STEPS - 2):
        if slow.size == 0:
            break
        y_s, moved_s = _newton_step(y[slow], mu[slow], y_a[slow], y_b[slow], shape)
        y[slow] = y_s
        # A step no shorter than the one before is rounding noise (g'' tiny next to the inflection).
        going = (moved_s > 1e-9 * dy) & (moved_s < last_move)
        slow, last_move = slow[going], moved_s[going]
    return y.reshape(given.shape)


@functools.lru_cache(maxsize=32)
def _third_derivative_at_inflection(shape: SigmoidShape) -> float:
    """g'''(y*), by a central difference of g'' (it only places a starting point)."""
    y_i = shape.inflection
    h = 1e-4 * y_i
    return float((shape.d2(np.array([y_i + h])) - shape.d2(np.array([y_i - h])))[0] / (2 * h))


def _near_inflection(y: np.ndarray, mu: np.ndarray, flat: np.ndarray, y_a: np.ndarray, dy: float,
                     shape: SigmoidShape) -> np.ndarray:
    """The start y, moved in the cells next to the inflection (flat) to the root of the quadratic model
    g'(y*) + g'''(y*) (y - y*)^2 / 2 = mu, kept inside its cell (which holds the root)."""
    y_i = shape.inflection
    near = np.nonzero(flat)[0]
    if near.size == 0 or y_i <= 0:
        return y
    g3 = _third_derivative_at_inflection(shape)
    if not g3 != 0:
        return y
    g1_i = float(shape.d1(np.array([y_i]))[0])
    side = 1.0 if shape.decreasing else -1.0
    guess = y_i + side * np.sqrt(np.maximum(2.0 * (mu[near] - g1_i) / g3, 0.0))
    y = y.copy()
    y[near] = np.clip(guess, y_a[near], y_a[near] + dy)
    return y


def _newton_step(y: np.ndarray, mu: np.ndarray, y_a: np.ndarray, y_b: np.ndarray,
                 shape: SigmoidShape) -> tuple[np.ndarray, np.ndarray]:
    """One Newton step on g'(y) = mu kept inside [y_a, y_b]: (new y, how far it moved)."""
    g1, curv = shape.d12(y)
    pos = curv > 0
    step = np.where(pos, (g1 - mu) / np.where(pos, curv, 1.0), 0.0)
    y_next = np.minimum(np.maximum(y - step, y_a), y_b)
    return y_next, np.abs(y_next - y)

"""KKT patterns of the sigmoid criteria and what every pattern solver shares.

A pattern gives each muscle one option: a "responder" on its convex segment (``g'(y) = lambda c / u``,
``y = phi(lambda c / u)`` clipped to the segment), its lower or upper bound, or (at most one muscle)
free on its concave segment. Per frame and muscle the setup holds both segments, which options are valid,
each option's least cost and its range of moments; a pattern's sums of these rule it out cheaply.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

import numpy as np

from elbowsim.optimise.power_law import FrameArrays
from elbowsim.optimise.shapes import SigmoidShape
from elbowsim.optimise.sigmoid_inverse import convex_side, phi, phi_table

# Option codes for one muscle in a KKT pattern.
RESP, LOW, UP, FREE = 0, 1, 2, 3


@functools.lru_cache(maxsize=8)
def patterns(m: int) -> np.ndarray:
    """Every pattern with at most one concave-free muscle and at least one responder (patterns with all
    muscles but one at bounds are polygon vertices, enumerated exactly): those without a concave-free
    muscle first, each set in itertools.product order."""
    out = [codes for codes in itertools.product((RESP, LOW, UP, FREE), repeat=m)
           if codes.count(FREE) <= 1 and RESP in codes]
    out.sort(key=lambda codes: FREE in codes)  # stable: product order within each set
    table = np.array(out, dtype=np.int64).reshape(-1, m)
    table.setflags(write=False)  # cached: shared by every call
    return table


@dataclass(frozen=True)
class SigmoidSetup:
    """Per frame and muscle (frames x muscles; option tables frames x muscles x 4, by option code)."""

    shape: SigmoidShape
    tab: np.ndarray  # phi's table
    u: np.ndarray  # 1 for fixed muscles (their activation is 0)
    v: np.ndarray
    conv_lo: np.ndarray
    conv_hi: np.ndarray
    conc_lo: np.ndarray
    conc_hi: np.ndarray
    valid: np.ndarray
    least_cost: np.ndarray
    moment_lo: np.ndarray
    moment_hi: np.ndarray


def _segments(frames: FrameArrays, shape: SigmoidShape, u: np.ndarray, v: np.ndarray,
              fixed: np.ndarray) -> tuple[np.ndarray, ...]:
    """(has a convex side, its activation range, has a concave side, its range) per frame and muscle."""
    lo, hi = frames.lower, frames.upper
    y_i = shape.inflection
    a_infl = (y_i - v) / np.where(fixed, 1.0, u)
    y_lo, y_hi = u * lo + v, u * hi + v
    if shape.convex_below:
        has_conv, conv_lo, conv_hi = ~fixed & (y_lo < y_i), lo, np.minimum(hi, a_infl)
        has_conc, conc_lo, conc_hi = ~fixed & (y_hi > y_i), np.maximum(lo, a_infl), hi
    else:
        has_conv, conv_lo, conv_hi = ~fixed & (y_hi > y_i), np.maximum(lo, a_infl), hi
        has_conc, conc_lo, conc_hi = ~fixed & (y_lo < y_i), lo, np.minimum(hi, a_infl)
    conv_lo = np.where(has_conv, conv_lo, lo)
    conv_hi = np.where(has_conv, np.maximum(conv_hi, conv_lo), lo)
    conc_lo = np.where(has_conc, conc_lo, lo)
    conc_hi = np.where(has_conc, np.maximum(conc_hi, conc_lo), lo)
    return has_conv, conv_lo, conv_hi, has_conc, conc_lo, conc_hi


def sigmoid_setup(frames: FrameArrays, shape: SigmoidShape, u: np.ndarray, v: np.ndarray) -> SigmoidSetup:
    """Segments and option tables of every frame and muscle (u, v: the argument y = u a + v)."""
    c, lo, hi = frames.coef, frames.lower, frames.upper
    fixed = frames.fixed | (u <= 0)
    has_conv, conv_lo, conv_hi, has_conc, conc_lo, conc_hi = _segments(frames, shape, u, v, fixed)
    # Bounds already covered by the responder's segment are not repeated as options.
    valid = np.stack([has_conv, fixed | ~has_conv | (conv_lo > lo), ~fixed & (~has_conv | (conv_hi < hi)),
                      has_conc & (c != 0) & (conc_hi > conc_lo)], axis=2)

    def g(a: np.ndarray) -> np.ndarray:
        return shape.value(u * a + v)

    least = np.stack([np.minimum(g(conv_lo), g(conv_hi)), g(lo), g(hi), np.minimum(g(conc_lo), g(conc_hi))],
                     axis=2)
    moment_lo = np.stack([np.minimum(c * conv_lo, c * conv_hi), c * lo, c * hi,
                          np.minimum(c * conc_lo, c * conc_hi)], axis=2)
    moment_hi = np.stack([np.maximum(c * conv_lo, c * conv_hi), c * lo, c * hi,
                          np.maximum(c * conc_lo, c * conc_hi)], axis=2)
    tab = phi_table(shape, *convex_side(shape, float(np.max(u * hi + v, initial=shape.inflection))))
    return SigmoidSetup(shape, tab, np.where(fixed, 1.0, u), v, conv_lo, conv_hi, conc_lo, conc_hi,
                        valid, least, moment_lo, moment_hi)


@functools.lru_cache(maxsize=8)
def _option_matrix(m: int) -> np.ndarray:
    """(muscle, option) x pattern: 1 where the pattern gives that muscle that option."""
    codes = patterns(m)
    onehot = np.zeros((m, 4, codes.shape[0]))
    for i in range(m):
        onehot[i, codes[:, i], np.arange(codes.shape[0])] = 1.0
    onehot = onehot.reshape(4 * m, -1)
    onehot.setflags(write=False)
    return onehot


def pattern_sums(setup: SigmoidSetup) -> tuple[np.ndarray, ...]:
    """Per frame and pattern (frames x patterns, in patterns(m) order): every option valid, least cost,
    least and largest moment (sums over the muscles of their option's values: matrix products)."""
    n, m, _ = setup.valid.shape
    onehot = _option_matrix(m)

    def total(x: np.ndarray) -> np.ndarray:
        return x.reshape(n, 4 * m) @ onehot

    return (total((~setup.valid).astype(float)) == 0, total(setup.least_cost), total(setup.moment_lo),
            total(setup.moment_hi))


@dataclass(frozen=True)
class PatternRows:
    """One row per (frame, pattern) to solve: the frame's arrays and the pattern's constants."""

    frame: np.ndarray  # the frame of each row
    codes: np.ndarray
    c: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    rhs: np.ndarray
    scale: np.ndarray
    u: np.ndarray
    v: np.ndarray
    w: np.ndarray  # c / u
    conv_lo: np.ndarray
    conv_hi: np.ndarray
    conc_lo: np.ndarray
    conc_hi: np.ndarray
    is_resp: np.ndarray
    fixed_a: np.ndarray  # the activation of non-responders (lower bound for the concave-free one)


def pattern_rows(frames: FrameArrays, setup: SigmoidSetup, rows: np.ndarray, codes: np.ndarray,
                 scale: np.ndarray) -> PatternRows:
    c, lo, hi, u = frames.coef[rows], frames.lower[rows], frames.upper[rows], setup.u[rows]
    return PatternRows(rows, codes, c, lo, hi, frames.rhs[rows], scale[rows], u, setup.v[rows], c / u,
                       setup.conv_lo[rows], setup.conv_hi[rows], setup.conc_lo[rows], setup.conc_hi[rows],
                       codes == RESP, np.where(codes == UP, hi, lo))


def take_rows(x: np.ndarray, idx: np.ndarray, full: bool) -> np.ndarray:
    """x[idx], or x itself when idx is every row in order (full)."""
    return x if full else x[idx]


def pattern_activation(setup: SigmoidSetup, d: PatternRows, lam: np.ndarray, idx: np.ndarray,
                       full: bool = False) -> np.ndarray:
    """Activations of rows idx at multipliers lam (a concave-free muscle is left at its lower bound; the
    caller sets it). full: idx is every row in order (no indexing needed)."""
    a = take_rows(d.fixed_a, idx, full).copy()
    rr, kk = np.nonzero(take_rows(d.is_resp, idx, full))
    if rr.size:  # only the responders' entries: the inverse is the expensive part
        at = (rr if full else idx[rr], kk)
        y = phi(lam[rr] * d.w[at], setup.tab, setup.shape)
        a[rr, kk] = np.minimum(np.maximum((y - d.v[at]) / d.u[at], d.conv_lo[at]), d.conv_hi[at])
    return a


def lagrangian_terms(shape: SigmoidShape, a: np.ndarray, lam: np.ndarray, d: PatternRows,
                     idx: np.ndarray) -> np.ndarray:
    """Per muscle g(u a + v) - lam c a: summed, plus lam rhs, the Lagrangian at (a, lam)."""
    return shape.value(d.u[idx] * a + d.v[idx]) - lam[:, None] * d.c[idx] * a

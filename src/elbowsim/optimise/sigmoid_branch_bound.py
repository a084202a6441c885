"""Patterns with one concave-free muscle j: branch and bound on its activation t, all rows at once.

At activation t of j, j's stationarity gives the multiplier ``lambda = u_j g'(u_j t + v_j) / c_j``, the
responders follow, and the pattern's KKT points are the roots of ``H(t) = |c_j| t + s Q(t)`` (s = sign
c_j, Q the residual without j's moment, nonincreasing in t). A cell [ta, tb] is dropped when H cannot
vanish in it (its nondecreasing and nonincreasing parts are bounded by the ends), or when its lower bound
exceeds the best cost. The lower bound is the Lagrangian dual with g_j replaced by its chord (g_j is
concave there) at the multiplier of the cell's evaluation point (valid for any multiplier; tight to
second order near the KKT point). The evaluation point is the secant root of H when H changes sign over
the cell (else the midpoint); unsettled cells are cut into [ta, tl], [tl, tr], [tr, tb] around it
(tr - tl = width / 64), whose union is the cell, so the partition and the certificate stay complete
whatever the cuts. The root is then usually in the small middle cell, settled at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from elbowsim.optimise.power_law import polish_rows
from elbowsim.optimise.sigmoid_patterns import (
    FREE,
    PatternRows,
    SigmoidSetup,
    lagrangian_terms,
    pattern_activation,
)
from elbowsim.optimise.vertices import TIE_TOLERANCE

INITIAL_CELLS = 4
# A cell whose bound is within GAP_TOL of the best cost is settled; a cell MAX_LEVELS deep is settled at
# its own bound (the certificate stays honest, and may then exceed GAP_TOL).
GAP_TOL = 1e-11
MAX_LEVELS = 60


@dataclass
class _Search:
    """The rows' constants and the running results (per row: best point and cost, pattern bound; per
    frame: the best cost so far, which prunes every row of the frame)."""

    setup: SigmoidSetup
    d: PatternRows
    j: np.ndarray
    c_j: np.ndarray
    u_j: np.ndarray
    v_j: np.ndarray
    sgn: np.ndarray
    eps: np.ndarray
    best: np.ndarray
    best_cost: np.ndarray
    best_a: np.ndarray
    row_lb: np.ndarray

    def evaluate(self, t: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """s Q(t) (nonincreasing in t), the multiplier and the activations at t, for rows idx."""
        u_j = self.u_j[idx]
        lam = u_j * self.setup.shape.d1(u_j * t + self.v_j[idx]) / self.c_j[idx]
        a = pattern_activation(self.setup, self.d, lam, idx)
        rows = np.arange(idx.size)
        a[rows, self.j[idx]] = 0.0
        q = np.einsum("ij,ij->i", self.d.c[idx], a) - self.d.rhs[idx]
        a[rows, self.j[idx]] = t
        return self.sgn[idx] * q, lam, a

    def chord_terms(self, cell: np.ndarray, lam_c: np.ndarray, ta: np.ndarray, tb: np.ndarray) -> np.ndarray:
        """The least of g_j - lam c_j t at the ends of [ta, tb] (the chord's least value over the cell)."""
        g = self.setup.shape.value
        u_j, v_j = self.u_j[cell], self.v_j[cell]
        return np.minimum(g(u_j * ta + v_j) - lam_c * ta, g(u_j * tb + v_j) - lam_c * tb)

    def offer(self, cell: np.ndarray, a: np.ndarray) -> None:
        """Polish candidate points of rows cell (muscle j solved from the moment) and keep each row's best."""
        d = self.d
        cand, ok = polish_rows(a, d.c[cell], d.rhs[cell], d.lo[cell], d.hi[cell], d.scale[cell], self.j[cell])
        cost = np.where(ok, self.setup.shape.value(d.u[cell] * cand + d.v[cell]).sum(axis=1), np.inf)
        better = cost < self.best_cost[cell]
        order = np.lexsort((cost, cell))
        first = order[np.r_[True, cell[order][1:] != cell[order][:-1]]]
        upd = first[better[first]]
        self.best_cost[cell[upd]] = cost[upd]
        self.best_a[cell[upd]] = cand[upd]
        np.minimum.at(self.best, d.frame[cell], cost)


def _start(setup: SigmoidSetup, d: PatternRows, upper_bound: np.ndarray) -> _Search:
    n_rows, m = d.codes.shape
    j = np.argmax(d.codes == FREE, axis=1)
    r = np.arange(n_rows)
    c_j = d.c[r, j]
    return _Search(setup, d, j, c_j, d.u[r, j], d.v[r, j], np.sign(c_j), 1e-13 * d.scale, upper_bound.copy(),
                   np.full(n_rows, np.inf), np.full((n_rows, m), np.nan), np.full(n_rows, np.inf))


def solve_free_patterns(setup: SigmoidSetup, d: PatternRows,
                        upper_bound: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every row's best point (NaN when none), its cost (inf) and the pattern's lower bound (inf when
    ruled out); upper_bound: the best cost known per frame (frames, indexed by d.frame)."""
    s = _start(setup, d, upper_bound)
    n_rows = d.codes.shape[0]
    r = np.arange(n_rows)
    t0, t1 = d.conc_lo[r, s.j], d.conc_hi[r, s.j]
    grid = t0[:, None] + (t1 - t0)[:, None] * np.linspace(0.0, 1.0, INITIAL_CELLS + 1)[None, :]
    sq = s.evaluate(grid.ravel(), np.repeat(r, INITIAL_CELLS + 1))[0].reshape(n_rows, INITIAL_CELLS + 1)
    cells = (np.repeat(r, INITIAL_CELLS), grid[:, :-1].ravel(), grid[:, 1:].ravel(), sq[:, :-1].ravel(),
             sq[:, 1:].ravel())
    for level in range(MAX_LEVELS):
        cells = _refine(s, *cells, last=level == MAX_LEVELS - 1)
        if cells[0].size == 0:
            break
    return s.best_a, s.best_cost, s.row_lb


def _refine(s: _Search, cell: np.ndarray, ta: np.ndarray, tb: np.ndarray, qa: np.ndarray, qb: np.ndarray,
            last: bool) -> tuple[np.ndarray, ...]:
    """One level: bound every open cell, offer candidates, settle or drop cells, cut the rest."""
    cj = np.abs(s.c_j[cell])
    possible = (cj * ta + qb <= s.eps[cell]) & (cj * tb + qa >= -s.eps[cell])
    cell, ta, tb, qa, qb, cj = (x[possible] for x in (cell, ta, tb, qa, qb, cj))
    if cell.size == 0:
        return cell, ta, tb, qa, qb
    width = tb - ta
    ha, hb = cj * ta + qa, cj * tb + qb
    bracket = (ha * hb <= 0) & (ha != hb)
    frac = np.where(bracket, ha / np.where(bracket, ha - hb, 1.0), 0.5)
    tm = ta + np.clip(frac, 1.0 / 64, 63.0 / 64) * width
    qm, lam, a = s.evaluate(tm, cell)
    terms = lagrangian_terms(s.setup.shape, a, lam, s.d, cell)
    terms[np.arange(cell.size), s.j[cell]] = 0.0
    base = terms.sum(axis=1) + lam * s.d.rhs[cell]
    lam_c = lam * s.c_j[cell]
    lb = base + s.chord_terms(cell, lam_c, ta, tb)
    # Candidates only from cells that may hold a point within the tie tolerance of the best (the others'
    # points all cost more, and the best only decreases).
    pre = s.best[s.d.frame[cell]]
    hope = np.nonzero(lb <= pre + TIE_TOLERANCE * (1 + np.abs(pre)))[0]
    if hope.size:
        s.offer(cell[hope], a[hope])
    bound = s.best[s.d.frame[cell]]
    tie = TIE_TOLERANCE * (1 + np.abs(bound))
    useless = lb > bound + tie
    retire = ~useless & ((lb >= bound - GAP_TOL) | last)
    np.minimum.at(s.row_lb, cell[retire], lb[retire])
    split = ~useless & ~retire
    bis = split & ~bracket
    new = [(cell[bis], ta[bis], tm[bis], qa[bis], qm[bis]), (cell[bis], tm[bis], tb[bis], qm[bis], qb[bis])]
    sec = np.nonzero(split & bracket)[0]
    if sec.size:
        new += _cut_around_root(s, cell[sec], ta[sec], tb[sec], qa[sec], qb[sec], tm[sec], base[sec],
                                lam_c[sec], cj[sec], bound[sec], tie[sec])
    return tuple(np.concatenate(parts) for parts in zip(*new, strict=True))


def _cut_around_root(s: _Search, sc: np.ndarray, ta: np.ndarray, tb: np.ndarray, qa: np.ndarray, qb: np.ndarray,
                     tm: np.ndarray, base: np.ndarray, lam_c: np.ndarray, cj: np.ndarray, bound: np.ndarray,
                     tie: np.ndarray) -> list[tuple[np.ndarray, ...]]:
    """Cells with a sign change of H cut into three around the secant point tm; the small middle cell
    [tl, tr] is bounded at once with the same multiplier (settled, dropped or kept open)."""
    half = (tb - ta) / 128
    tl, tr = tm - half, tm + half
    q2 = s.evaluate(np.concatenate([tl, tr]), np.concatenate([sc, sc]))[0]
    ql, qr = q2[:sc.size], q2[sc.size:]
    lb_mid = base + s.chord_terms(sc, lam_c, tl, tr)
    root = (cj * tl + qr <= s.eps[sc]) & (cj * tr + ql >= -s.eps[sc])
    keep = root & (lb_mid <= bound + tie)
    done = keep & (lb_mid >= bound - GAP_TOL)
    np.minimum.at(s.row_lb, sc[done], lb_mid[done])
    mid = keep & ~done
    return [(sc, ta, tl, qa, ql), (sc, tr, tb, qr, qb), (sc[mid], tl[mid], tr[mid], ql[mid], qr[mid])]

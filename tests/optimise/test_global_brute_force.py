"""The global solver against an independent brute force on random 2- and 3-muscle frames.

The brute force searches the constraint plane itself: every choice of the muscle solved from the moment
equation, a dense grid over the others (the polygon's interior), a dense 1-D grid along every edge (one
muscle at a bound) and every vertex, each grid then zoomed in around its best point. Every point it
evaluates is feasible, so its best cost is an upper bound on the true optimum: the global optimum must
not exceed it (beyond 1e-9), and the certified lower bound (cost - certified_gap) must not exceed it
either.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from elbowsim.optimise.criteria import criterion_from_config
from elbowsim.optimise.problem import Problem
from elbowsim.optimise.solve import solve
from tests.optimise.frames import F0, random_problem

CRITERIA = [{"name": "sum_squared_activation"}, {"name": "activation_power", "p": 3},
            {"name": "min_max_activation"},
            *({"name": "hill_langmuir", "k": k, "form": form} for form in ("corrected", "as_printed")
              for k in (1, 2, 3, 4)),
            # k as a parameter (the inverse optimisation fits it): non-integer, and below 1 (concave everywhere).
            {"name": "hill_langmuir", "k": 0.5}, {"name": "hill_langmuir", "k": 2.5},
            {"name": "hill_langmuir", "k": 1.7, "form": "as_printed"}]
GRID, EDGE, ZOOM, ZOOM_LEVELS = 121, 1201, 21, 8
TOL = 1e-9


def cost_function(entry: dict, active: np.ndarray, passive: np.ndarray):
    """The criterion written out from its definition (model.md), for points a (K x muscles) of one frame."""
    name = entry["name"]
    if name == "sum_squared_activation":
        return lambda a: np.sum(a**2, axis=1)
    if name == "activation_power":
        return lambda a: np.sum(a ** entry["p"], axis=1)
    if name == "min_max_activation":
        return lambda a: np.max(a, axis=1)
    k = entry["k"]

    def hill(a: np.ndarray) -> np.ndarray:
        x = (active * a + passive) / F0[: a.shape[1]]
        if entry.get("form") == "as_printed":
            return np.sum(1.0 / (1.0 + (0.5 * x) ** k), axis=1)
        return np.sum((2 * x) ** k / (1.0 + (2 * x) ** k), axis=1)

    return hill


def _search(cost, c: np.ndarray, b: float, lo: np.ndarray, hi: np.ndarray, solved: int, free: list[int],
            fixed: dict[int, float]) -> float:
    """Least cost over a grid of the free muscles (others fixed, `solved` from the moment), zoomed in
    around the best point; inf when no grid point is feasible."""
    box_lo, box_hi = lo[free].astype(float), hi[free].astype(float)
    best = np.inf
    points = GRID if len(free) == 2 else EDGE
    for _ in range(ZOOM_LEVELS + 1):
        axes = [np.linspace(box_lo[d], box_hi[d], points) for d in range(len(free))]
        mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(free))  # product order
        a = np.zeros((mesh.shape[0], c.size))
        a[:, free] = mesh
        for i, value in fixed.items():
            a[:, i] = value
        a[:, solved] = (b - a @ c + a[:, solved] * c[solved]) / c[solved]
        ok = (a[:, solved] >= lo[solved]) & (a[:, solved] <= hi[solved])
        if not ok.any():
            return best
        costs = np.where(ok, cost(np.clip(a, lo, hi)), np.inf)
        pick = int(np.argmin(costs))
        best = min(best, float(costs[pick]))
        step = (box_hi - box_lo) / (points - 1)
        box_lo = np.maximum(mesh[pick] - 2 * step, lo[free])
        box_hi = np.minimum(mesh[pick] + 2 * step, hi[free])
        points = ZOOM
    return best


def brute_force(cost, c: np.ndarray, b: float, lo: np.ndarray, hi: np.ndarray) -> float:
    """Least cost found over the polygon {c a = b, lo <= a <= hi} of one frame (inf: none found)."""
    m = c.size
    best = np.inf
    for solved in np.nonzero(c != 0)[0]:
        others = [i for i in range(m) if i != solved]
        for n_fixed in range(len(others) + 1):  # interior, then edges, then vertices
            for at in itertools.combinations(others, n_fixed):
                free = [i for i in others if i not in at]
                for bounds in itertools.product((0, 1), repeat=n_fixed):
                    fixed = {i: (lo, hi)[side][i] for i, side in zip(at, bounds, strict=True)}
                    if free:
                        best = min(best, _search(cost, c, b, lo, hi, int(solved), free, fixed))
                        continue
                    a = np.array([[fixed.get(i, 0.0) for i in range(m)]])
                    a[0, solved] = (b - a[0] @ c + a[0, solved] * c[solved]) / c[solved]
                    if lo[solved] - 1e-12 <= a[0, solved] <= hi[solved] + 1e-12:
                        best = min(best, float(cost(np.clip(a, lo, hi))[0]))
    return best


@pytest.fixture(scope="module", params=[2, 3], ids=["2 muscles", "3 muscles"])
def frames(request: pytest.FixtureRequest) -> Problem:
    return random_problem(20261216 + request.param, 60, request.param, beyond_fraction=0.0)


@pytest.mark.parametrize("entry", CRITERIA, ids=lambda e: criterion_from_config(e).label)
def test_global_optimum_and_certificate_against_brute_force(entry: dict, frames: Problem) -> None:
    prob = frames
    table = solve(prob, criterion_from_config(entry))
    per_frame = table.drop_duplicates("time_s")
    objective = per_frame["objective"].to_numpy()
    gap = per_frame["certified_gap"].to_numpy()
    fixed = prob.active_capacity_N <= 1e-9 * prob.max_isometric_force_N
    compared = 0
    for f in range(prob.n_frames):
        lo = np.zeros(prob.n_muscles)
        hi = np.where(fixed[f], 0.0, 1.0)
        c = np.where(fixed[f], 0.0, prob.coef[f])
        cost = cost_function(entry, prob.active_capacity_N[f], prob.passive_force_N[f])
        brute = brute_force(cost, c, float(prob.rhs[f]), lo, hi)
        if not np.isfinite(brute):
            continue
        compared += 1
        assert objective[f] <= brute + TOL, (f, objective[f], brute)
        # Honest certificate: the proven lower bound is below every feasible point's cost.
        assert objective[f] - gap[f] <= brute + TOL, (f, objective[f], gap[f], brute)
        assert 0 <= gap[f] <= 1e-9
    assert compared >= 0.9 * prob.n_frames

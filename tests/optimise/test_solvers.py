"""Solvers against an independent dense-grid oracle, cvxpy, closed forms and SLSQP."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest

from elbowsim.optimise.criteria import criterion_from_config
from elbowsim.optimise.problem import Problem
from elbowsim.optimise.solve import COLUMNS, solve, solve_all
from tests.optimise.frames import F0, random_problem

CRITERIA = [
    {"name": "sum_squared_activation"},
    {"name": "activation_power", "p": 3},
    {"name": "min_max_activation"},
    {"name": "hill_langmuir", "k": 1},
    {"name": "hill_langmuir", "k": 2},
    {"name": "hill_langmuir", "k": 3},
    {"name": "hill_langmuir", "k": 4},
    {"name": "hill_langmuir", "k": 3, "form": "as_printed"},
    {"name": "hill_langmuir", "k": 2, "half_saturation": 0.3, "force": "active"},
]


def oracle_cost(entry: dict, a: np.ndarray, prob: Problem, rows: np.ndarray) -> np.ndarray:
    """The criteria written out from their definitions (model.md), for candidates a (frames x K x m)."""
    name = entry["name"]
    if name == "sum_squared_activation":
        return np.sum(a**2, axis=2)
    if name == "activation_power":
        return np.sum(a ** entry["p"], axis=2)
    if name == "min_max_activation":
        return np.max(a, axis=2)
    k, h = entry["k"], entry.get("half_saturation", 0.5)
    active = prob.active_capacity_N[rows][:, None, :]
    passive = prob.passive_force_N[rows][:, None, :] if entry.get("force", "total") == "total" else 0.0
    x = (active * a + passive) / prob.max_isometric_force_N
    if entry.get("form", "corrected") == "as_printed":
        return np.sum(1.0 / (1.0 + (h * x) ** k), axis=2)
    return np.sum((x / h) ** k / (1.0 + (x / h) ** k), axis=2)


def oracle(entry: dict, prob: Problem, rows: np.ndarray, n_grid: int = 35, n_edge: int = 601) -> np.ndarray:
    """Dense-grid brute force: the best feasible point over a grid of the polygon (every muscle in turn
    solved from the moment equation) and a fine grid along each of its edges. inf when none is feasible."""
    c = (prob.moment_arm_m * prob.active_capacity_N)[rows]
    b = prob.required_moment_Nm[rows] - np.sum(prob.moment_arm_m * prob.passive_force_N, axis=1)[rows]
    n, m = c.shape
    best = np.full(n, np.inf)

    def consider(others: list[int], s: int, values: np.ndarray) -> None:
        a = np.zeros((n, values.shape[1], m))
        a[:, :, others] = values
        with np.errstate(divide="ignore", invalid="ignore"):
            a[:, :, s] = (b[:, None] - np.einsum("nkj,nj->nk", values, c[:, others])) / c[:, s, None]
        ok = np.isfinite(a[:, :, s]) & (a[:, :, s] >= 0) & (a[:, :, s] <= 1)
        cost = oracle_cost(entry, np.clip(np.nan_to_num(a), 0, 1), prob, rows)
        np.minimum(best, np.where(ok, cost, np.inf).min(axis=1), out=best)

    grid, edge = np.linspace(0, 1, n_grid), np.linspace(0, 1, n_edge)
    for s in range(m):
        others = [i for i in range(m) if i != s]
        mesh = np.stack(np.meshgrid(*[grid] * len(others), indexing="ij"), axis=-1).reshape(-1, len(others))
        consider(others, s, np.broadcast_to(mesh, (n, *mesh.shape)))
        for fixed, bound in itertools.product(range(len(others)), (0.0, 1.0)):
            values = np.empty((n, n_edge, len(others)))
            values[:] = edge[None, :, None]
            values[:, :, fixed] = bound
            consider(others, s, values)
    return best


@pytest.fixture(scope="module")
def random_frames() -> Problem:
    return random_problem(20261213, 1200)


def frame_view(table: pd.DataFrame, prob: Problem, column: str) -> np.ndarray:
    return table[column].to_numpy().reshape(prob.n_frames, prob.n_muscles)


@pytest.mark.parametrize("entry", CRITERIA, ids=lambda e: criterion_from_config(e).label)
def test_global_meets_constraints_and_beats_grid_oracle(entry: dict, random_frames: Problem) -> None:
    prob = random_frames
    table = solve(prob, criterion_from_config(entry))
    assert list(table.columns) == COLUMNS
    a = frame_view(table, prob, "activation")
    forces = frame_view(table, prob, "force_N")
    objective = frame_view(table, prob, "objective")[:, 0]
    status = frame_view(table, prob, "status")
    rows = np.arange(prob.n_frames)
    best = oracle(entry, prob, rows)
    feasible = np.isfinite(best)
    # Infeasible exactly where no grid point (nor any other point) meets the moment.
    c = prob.coef
    reach_hi, reach_lo = np.maximum(c, 0).sum(axis=1), np.minimum(c, 0).sum(axis=1)
    truly_infeasible = (prob.rhs > reach_hi) | (prob.rhs < reach_lo)
    assert np.array_equal(status[:, 0] == "infeasible", truly_infeasible)
    assert not np.any(feasible & truly_infeasible)
    assert np.all(np.isnan(a[truly_infeasible])) and np.all(np.isnan(objective[truly_infeasible]))
    ok = ~truly_infeasible
    assert ok.sum() >= 1000
    assert np.all((a[ok] >= 0) & (a[ok] <= 1))
    moment = np.sum(prob.moment_arm_m * forces, axis=1)
    scale = np.maximum(np.abs(prob.required_moment_Nm), np.sum(np.abs(prob.moment_arm_m * forces), axis=1))
    assert np.all(np.abs(moment[ok] - prob.required_moment_Nm[ok]) <= 1e-9 * scale[ok])
    # The objective column is the criterion's value, recomputed here from its definition.
    np.testing.assert_allclose(objective[ok], oracle_cost(entry, a[ok][:, None, :], prob, rows[ok])[:, 0],
                               rtol=1e-12, atol=1e-14)
    assert np.all(objective[feasible] <= best[feasible] + 1e-9)
    gap = frame_view(table, prob, "certified_gap")[:, 0]
    assert np.all((gap[ok] >= 0) & (gap[ok] <= 1e-9))
    zero = prob.active_capacity_N <= 0
    assert np.all(a[zero & ok[:, None]] == 0)
    assert np.all(status[zero & ok[:, None]] == "zero_capacity")
    assert np.all(status[~zero & ok[:, None]] == "optimal")


def test_infeasible_frames_detected_exactly_with_shortfall() -> None:
    base = random_problem(7, 6)
    c = base.coef
    reach = np.maximum(c, 0).sum(axis=1)
    excess = np.array([1e-6, 1e-3, 1.0, -1e-9, -1e-3, 0.0]) * np.maximum(reach, 1.0)
    passive_moment = np.sum(base.moment_arm_m * base.passive_force_N, axis=1)
    prob = Problem(base.time_s, base.muscles, base.moment_arm_m, base.active_capacity_N, base.passive_force_N,
                   base.max_isometric_force_N, reach + excess + passive_moment)
    table = solve(prob, criterion_from_config({"name": "hill_langmuir", "k": 3}))
    status = frame_view(table, prob, "status")[:, 0]
    assert list(status[:3]) == ["infeasible"] * 3
    assert "infeasible" not in set(status[3:])
    shortfalls = [entry["shortfall_Nm"] for entry in table.attrs["infeasible"]]
    np.testing.assert_allclose(shortfalls, excess[:3], rtol=1e-6)
    a = frame_view(table, prob, "activation")
    assert np.all(np.isnan(a[:3])) and np.all(np.isfinite(a[3:]))
    # At the reachable limit the only feasible point is the vertex: agonists at 1, antagonists at 0.
    at_limit = np.where(c[5] > 0, 1.0, 0.0)
    np.testing.assert_allclose(a[5][c[5] != 0], at_limit[c[5] != 0], atol=1e-9)


def test_k1_solutions_lie_on_polygon_vertices(random_frames: Problem) -> None:
    prob = random_frames
    a = frame_view(solve(prob, criterion_from_config({"name": "hill_langmuir", "k": 1})), prob, "activation")
    ok = np.all(np.isfinite(a), axis=1)
    movable = prob.coef != 0
    strictly_inside = (a > 1e-9) & (a < 1 - 1e-9) & movable
    # A vertex of {sum c a = b, 0 <= a <= 1} has at most one coordinate strictly between its bounds.
    assert np.all(strictly_inside[ok].sum(axis=1) <= 1)


@pytest.mark.parametrize("entry", [{"name": "sum_squared_activation"}, {"name": "activation_power", "p": 3},
                                   {"name": "min_max_activation"}], ids=lambda e: e["name"])
def test_convex_criteria_agree_with_cvxpy_method(entry: dict) -> None:
    prob = random_problem(11, 300)
    crit = criterion_from_config(entry)
    ours = solve(prob, crit)
    theirs = solve(prob, crit, "cvxpy", solver="CLARABEL")
    info = theirs.attrs["solvers"]["cvxpy"]
    assert info["solver"] == "CLARABEL" and info["solver_version"] != "unknown"
    ok = (ours["status"] != "infeasible").to_numpy()
    assert np.array_equal(ok, (theirs["status"] != "infeasible").to_numpy())
    np.testing.assert_allclose(ours.loc[ok, "objective"], theirs.loc[ok, "objective"], atol=1e-6)


def test_sum_squared_activations_agree_with_tight_cvxpy() -> None:
    import cvxpy as cp

    prob = random_problem(12, 300)
    table = solve(prob, criterion_from_config({"name": "sum_squared_activation"}))
    a = frame_view(table, prob, "activation")
    ok = np.all(np.isfinite(a), axis=1)
    c = np.where(prob.active_capacity_N > 0, prob.coef, 0.0)[ok]
    x = cp.Variable(c.shape)
    zero = (prob.active_capacity_N <= 0)[ok]
    cp.Problem(cp.Minimize(cp.sum_squares(x)),
               [cp.sum(cp.multiply(c, x), axis=1) == prob.rhs[ok], x >= 0, x <= 1 - zero]).solve(
        solver="CLARABEL", tol_gap_abs=1e-14, tol_gap_rel=1e-14, tol_feas=1e-14)
    np.testing.assert_allclose(a[ok], x.value, atol=1e-6)


def test_sum_squared_closed_form_without_bounds() -> None:
    # With no bound active, the minimiser of sum a^2 on c.a = b is a = b c / |c|^2.
    rng = np.random.default_rng(3)
    r = rng.uniform(0.01, 0.05, (50, 3))
    active = rng.uniform(500, 1500, (50, 3))
    rhs = rng.uniform(0.1, 2.0, 50)
    prob = Problem(np.arange(50.0), ("a", "b", "c"), r, active, np.zeros((50, 3)), F0[:3], rhs)
    a = frame_view(solve(prob, criterion_from_config({"name": "sum_squared_activation"})), prob, "activation")
    c = r * active
    np.testing.assert_allclose(a, rhs[:, None] * c / np.sum(c**2, axis=1, keepdims=True), rtol=1e-12)


def test_tie_break_is_deterministic_and_documented() -> None:
    # Two identical muscles under the concave k = 1 cost: both single-muscle vertices cost the same; the
    # documented rule (least sum of squares, then enumeration order) gives the load to the first one.
    prob = Problem(np.array([0.0]), ("first", "second"), np.array([[0.03, 0.03]]), np.array([[800.0, 800.0]]),
                   np.zeros((1, 2)), np.array([1000.0, 1000.0]), np.array([6.0]))
    a = solve(prob, criterion_from_config({"name": "hill_langmuir", "k": 1}))["activation"].to_numpy()
    np.testing.assert_allclose(a, [0.25, 0.0], atol=1e-12)
    # min-max: every split of the load with max a = t* is optimal; the least-squares one splits evenly.
    prob3 = Problem(np.array([0.0]), ("a", "b", "c"), np.array([[0.02, 0.04, -0.03]]),
                    np.array([[1000.0, 500.0, 900.0]]), np.zeros((1, 3)), F0[:3], np.array([10.0]))
    b = solve(prob3, criterion_from_config({"name": "min_max_activation"}))["activation"].to_numpy()
    np.testing.assert_allclose(b, [0.25, 0.25, 0.0], atol=1e-12)


@pytest.mark.parametrize(("entry", "idle"), [({"name": "hill_langmuir", "k": 3}, 0.0),
                                             ({"name": "hill_langmuir", "k": 3, "form": "as_printed"}, 1.0),
                                             ({"name": "hill_langmuir", "k": 1}, 0.0),
                                             ({"name": "sum_squared_activation"}, 0.0),
                                             ({"name": "min_max_activation"}, 0.0)])
def test_frames_without_leverage_or_capacity(entry: dict, idle: float) -> None:
    # Frame 0: the second muscle has capacity but no moment arm, so its activation only changes the cost:
    # it sits where its own term is least (0 for an increasing cost, 1 for the printed, decreasing one)
    # and the first muscle carries the whole moment. Frames 1-2: no muscle has active capacity; the
    # required moment is the passive one (feasible, every row zero_capacity) or not (infeasible).
    r = np.array([[0.03, 0.0], [0.03, 0.02], [0.03, 0.02]])
    active = np.array([[800.0, 600.0], [0.0, 0.0], [0.0, 0.0]])
    passive = np.array([[0.0, 50.0], [100.0, 40.0], [100.0, 40.0]])
    moment = np.array([6.0, 0.03 * 100.0 + 0.02 * 40.0, 5.0])
    prob = Problem(np.arange(3.0), ("loaded", "idle"), r, active, passive, np.array([1000.0, 1000.0]), moment)
    table = solve(prob, criterion_from_config(entry))
    a = frame_view(table, prob, "activation")
    status = frame_view(table, prob, "status")
    np.testing.assert_allclose(a[0], [6.0 / (0.03 * 800.0), idle], atol=1e-12)
    assert list(status[0]) == ["optimal", "optimal"]
    np.testing.assert_array_equal(a[1], [0.0, 0.0])
    assert list(status[1]) == ["zero_capacity", "zero_capacity"]
    assert np.all(np.isnan(a[2])) and list(status[2]) == ["infeasible", "infeasible"]
    gap = frame_view(table, prob, "certified_gap")[:, 0]
    assert np.all(gap[:2] <= 1e-12)


def test_any_number_of_muscles() -> None:
    one = Problem(np.array([0.0, 1.0]), ("biceps",), np.array([[0.04], [0.04]]), np.array([[1000.0], [1000.0]]),
                  np.array([[10.0], [0.0]]), np.array([1059.9]), np.array([2.0, -1.0]))
    table = solve(one, criterion_from_config({"name": "hill_langmuir", "k": 4}))
    np.testing.assert_allclose(table["activation"].iloc[0], (2.0 - 0.4) / 40.0, rtol=1e-12)
    assert table["status"].iloc[1] == "infeasible"
    four = random_problem(5, 150, m=4)
    rows = np.arange(four.n_frames)
    for entry in ({"name": "hill_langmuir", "k": 4}, {"name": "sum_squared_activation"}):
        objective = frame_view(solve(four, criterion_from_config(entry)), four, "objective")[:, 0]
        best = oracle(entry, four, rows, n_grid=21, n_edge=201)
        feasible = np.isfinite(best)
        assert np.all(objective[feasible] <= best[feasible] + 1e-9)


@pytest.mark.parametrize("k", [3, 4])
def test_global_never_worse_than_slsqp(k: int, record_property) -> None:
    prob = random_problem(17, 150)
    crit = criterion_from_config({"name": "hill_langmuir", "k": k})
    ours = frame_view(solve(prob, crit), prob, "objective")[:, 0]
    slsqp = solve(prob, crit, "slsqp", start=0.1)
    theirs = frame_view(slsqp, prob, "objective")[:, 0]
    # Frame status: zero_capacity rows carry only the muscle's flag, so look at every row.
    status = frame_view(slsqp, prob, "status")
    failed = (status == "slsqp_failed").any(axis=1)
    usable = np.isfinite(ours) & ~failed
    assert np.all(np.isin(status[usable], ["local_optimum", "zero_capacity"]))
    assert np.all(ours[usable] <= theirs[usable] + 1e-9)
    worse = int(np.sum(theirs[usable] > ours[usable] + 1e-9))
    record_property(f"slsqp_strictly_worse_frames_k{k}", worse)
    print(f"\nhill_langmuir_k{k}: SLSQP (start 0.1) strictly worse than global on {worse} of {usable.sum()} "
          f"random frames; {failed.sum()} SLSQP failures")


def test_options_and_methods_are_validated() -> None:
    prob = random_problem(1, 5)
    crit = criterion_from_config({"name": "hill_langmuir", "k": 2})
    with pytest.raises(ValueError, match="not convex"):
        solve(prob, crit, "cvxpy")
    with pytest.raises(ValueError, match=r"solvers\.slsqp\.starts"):
        solve(prob, crit, "slsqp", starts=0.1)
    with pytest.raises(ValueError, match="unknown method 'newton'"):
        solve(prob, crit, "newton")
    table = solve_all(prob, [crit, criterion_from_config({"name": "sum_squared_activation"})],
                      ["global", "cvxpy"], cvxpy={"solver": "CLARABEL"})
    assert set(zip(table["criterion"], table["method"], strict=True)) == {
        ("hill_langmuir_k2", "global"), ("sum_squared_activation", "global"), ("sum_squared_activation", "cvxpy")}
    assert table.attrs["skipped"][0]["criterion"] == "hill_langmuir_k2"
    assert len(table) == 3 * prob.n_frames * prob.n_muscles


def test_tabulated_forces_and_moments() -> None:
    prob = random_problem(2, 40)
    table = solve(prob, criterion_from_config({"name": "sum_squared_activation"}))
    a = frame_view(table, prob, "activation")
    force = prob.active_capacity_N * a + prob.passive_force_N
    np.testing.assert_allclose(frame_view(table, prob, "force_N"), force)
    np.testing.assert_allclose(frame_view(table, prob, "normalised_force"), force / prob.max_isometric_force_N)
    np.testing.assert_allclose(frame_view(table, prob, "moment_Nm"), force * prob.moment_arm_m)
    assert list(table["muscle"][:3]) == list(prob.muscles)
    assert np.all(table["time_s"].to_numpy().reshape(-1, 3) == prob.time_s[:, None])

"""Muscle rows from per-head results (activation: per_head)."""

import numpy as np
import pandas as pd

from elbowsim.optimise.criteria import criterion_from_config
from elbowsim.optimise.heads import with_muscle_rows
from elbowsim.optimise.problem import Problem
from elbowsim.optimise.solve import solve


def test_muscle_rows_are_force_weighted_and_sum_the_heads():
    n = 5
    f0 = np.array([600.0, 400.0, 300.0])
    r = np.tile([0.03, 0.03, -0.02], (n, 1))
    active = np.tile(f0 * [0.9, 0.7, 1.0], (n, 1))
    passive = np.tile([30.0, 5.0, 0.0], (n, 1))
    moment = np.array([2.0, 5.0, 8.0, 400.0, 0.5])  # frame 3 is beyond reach
    problem = Problem(np.arange(n) * 0.1, ("h1", "h2", "t"), r, active, passive, f0, moment,
                      owners=("biceps", "biceps", "triceps"))
    heads = solve(problem, criterion_from_config({"name": "sum_squared_activation"}))
    table = with_muscle_rows(heads, problem)
    assert list(table.columns) == list(heads.columns)
    assert list(table["muscle"].iloc[:5]) == ["h1", "h2", "t", "biceps", "triceps"]
    h = heads.pivot(index="time_s", columns="muscle", values="activation")
    m = table[table["muscle"].isin(["biceps", "triceps"])].pivot(index="time_s", columns="muscle",
                                                                   values="activation")
    np.testing.assert_allclose(m["biceps"], (600 * h["h1"] + 400 * h["h2"]) / 1000)
    np.testing.assert_allclose(m["triceps"], h["t"])
    moment_rows = table[table["muscle"].isin(["biceps", "triceps"])].groupby("time_s")["moment_Nm"].sum(min_count=1)
    ok = np.isfinite(moment_rows.to_numpy())
    np.testing.assert_allclose(moment_rows.to_numpy()[ok], moment[ok], atol=1e-6)
    assert not ok[3] and ok.sum() == 4
    status = table.set_index(["time_s", "muscle"])["status"]
    t3 = problem.time_s[3]
    assert status[(t3, "biceps")] == "infeasible" and status[(0.0, "biceps")] == "optimal"
    force = table.set_index(["time_s", "muscle"])["force_N"]
    assert force[(0.0, "biceps")] == pd.Series([force[(0.0, "h1")], force[(0.0, "h2")]]).sum()


def test_shared_problem_is_unchanged():
    problem = Problem(np.zeros(1), ("a",), np.array([[0.03]]), np.array([[500.0]]), np.zeros((1, 1)),
                      np.array([500.0]), np.array([1.0]))
    table = solve(problem, criterion_from_config({"name": "sum_squared_activation"}))
    assert with_muscle_rows(table, problem) is table

"""The paper's claims on the default model (cohort mean 72 kg, 1.792 m), solved to certified optima."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from elbowsim.model import frames as model
from elbowsim.model.settings import ModelSettings
from elbowsim.optimise.criteria import criterion_from_config
from elbowsim.optimise.problem import Problem
from elbowsim.optimise.solve import solve_all

PAPER_CRITERIA = ["sum_squared_activation"] + [f"hill_langmuir_k{k}" for k in range(1, 5)]


@pytest.fixture(scope="module")
def default_solution() -> tuple[pd.DataFrame, pd.Series]:
    config = yaml.safe_load((Path(__file__).resolve().parents[2] / "config" / "config.yaml").read_text())
    frames = model.compute_frames(ModelSettings.from_config(config["model"]), 72.0, 1.792)
    problem = Problem.from_frames(frames, muscles=["biceps", "brachioradialis", "triceps"])
    criteria = [criterion_from_config(e) for e in [{"name": "sum_squared_activation"},
                                                     *({"name": "hill_langmuir", "k": k} for k in range(1, 5))]]
    table = solve_all(problem, criteria, ["global"])
    angle = frames.groupby("time_s")["angle_deg"].first()
    return table, angle


def activation(table: pd.DataFrame, muscle: str) -> pd.DataFrame:
    rows = table[table["muscle"] == muscle]
    return rows.pivot(index="time_s", columns="criterion", values="activation")[PAPER_CRITERIA]


def test_every_frame_is_certified(default_solution) -> None:
    table, _ = default_solution
    assert set(table["status"]) <= {"optimal", "zero_capacity"}
    assert table["certified_gap"].max() <= 1e-9


def test_k1_keeps_brachioradialis_silent_and_biceps_highest(default_solution) -> None:
    table, _ = default_solution
    brachioradialis = activation(table, "brachioradialis")
    assert np.all(brachioradialis["hill_langmuir_k1"].abs() <= 1e-12)
    biceps = activation(table, "biceps")
    others = biceps.drop(columns="hill_langmuir_k1")
    assert np.all(biceps["hill_langmuir_k1"].to_numpy()[:, None] >= others.to_numpy() - 1e-9)
    # Not vacuous: brachioradialis does work under the other criteria.
    assert brachioradialis.drop(columns="hill_langmuir_k1").max().min() > 0.01


def test_k4_shares_most_around_mid_flexion(default_solution) -> None:
    table, angle = default_solution
    mid = angle[(angle >= 55) & (angle <= 75)].index
    assert len(mid) >= 10  # flexion and extension passes
    biceps = activation(table, "biceps").loc[mid]
    brachioradialis = activation(table, "brachioradialis").loc[mid]
    others = [c for c in PAPER_CRITERIA if c != "hill_langmuir_k4"]
    assert np.all(biceps["hill_langmuir_k4"].to_numpy()[:, None] < biceps[others].to_numpy())
    assert np.all(brachioradialis["hill_langmuir_k4"].to_numpy()[:, None] > brachioradialis[others].to_numpy())


@pytest.mark.parametrize("k", [3, 4])
def test_global_never_worse_than_paper_slsqp(default_solution, k: int, record_property) -> None:
    from elbowsim.optimise.solve import frame_arrays, solve

    table, _ = default_solution
    config = yaml.safe_load((Path(__file__).resolve().parents[2] / "config" / "config.yaml").read_text())
    frames = model.compute_frames(ModelSettings.from_config(config["model"]), 72.0, 1.792)
    problem = Problem.from_frames(frames, muscles=["biceps", "brachioradialis", "triceps"])
    slsqp = solve(problem, criterion_from_config({"name": "hill_langmuir", "k": k}), "slsqp", start=0.1)
    ours = table[table["criterion"] == f"hill_langmuir_k{k}"].drop_duplicates("time_s")["objective"].to_numpy()
    per_frame = slsqp.drop_duplicates("time_s")
    theirs = per_frame["objective"].to_numpy()
    failed = (slsqp["status"] == "slsqp_failed").to_numpy().reshape(problem.n_frames, -1).any(axis=1)
    converged = ~failed
    assert frame_arrays(problem).shape[0] == len(ours) == len(theirs)
    assert np.all(ours[converged] <= theirs[converged] + 1e-9)
    worse = int(np.sum(theirs[converged] > ours[converged] + 1e-9))
    record_property(f"default_model_slsqp_strictly_worse_frames_k{k}", worse)
    print(f"\ndefault model, hill_langmuir_k{k}: SLSQP (start 0.1) strictly worse than global on {worse} of "
          f"{len(ours)} frames; {int((~converged).sum())} SLSQP failures")

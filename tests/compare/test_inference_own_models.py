"""Participants with a model of their own (here a weight in the hand) are fitted to it, never to the cohort's."""

from __future__ import annotations

import dataclasses
from functools import lru_cache

import numpy as np
import pandas as pd
import pytest
import yaml

from elbowsim.compare.ceiling import CeilingModel
from elbowsim.compare.inference import build_curves, inference_stage, model_predictions, solve_grid
from elbowsim.compare.inverse import Curves, fit_sums
from elbowsim.compare.out_of_condition import curves_from_tables, predictions_table
from elbowsim.model.frames import compute_frames
from elbowsim.model.settings import ModelSettings
from elbowsim.optimise.criteria import SumSquaredActivation
from elbowsim.optimise.problem import Problem
from elbowsim.optimise.solve import solve
from tests.compare.helpers import MUSCLES, T
from tests.compare.inference_helpers import periodic_later

SETTINGS = {"k_grid": {"start": 2.0, "stop": 4.0, "step": 0.5}, "delay_s": {"lower": 0.01, "upper": 0.1, "step": 0.01},
            "confidence_level": 0.95, "bootstrap_resamples": 100, "seed": 1,
            "ceiling": {"scale": {"lower": 0.5, "upper": 2.0}}}
KS = (2.0, 2.5, 3.0, 3.5, 4.0)
LOADED = "P02"  # holds 5 kg in the hand; the others hold nothing
GAINS = {"P01": 0.9, "P02": 1.1, "P03": 1.0}


@lru_cache(maxsize=2)
def model(hand_load_kg: float) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """(frames, J1 activations, grid activations) of the default model with this hand load."""
    config = yaml.safe_load(open("config/config.yaml"))
    settings = ModelSettings.from_config(config["model"])
    settings = dataclasses.replace(settings, anthropometrics=dataclasses.replace(settings.anthropometrics,
                                                                                 hand_load_kg=hand_load_kg))
    frames = compute_frames(settings, 72.0, 1.792)
    j1 = solve(Problem.from_frames(frames, muscles=list(MUSCLES)), SumSquaredActivation())
    grid, _ = solve_grid(frames, MUSCLES, "shared", KS)
    return frames, j1, grid


def k3(hand_load_kg: float) -> np.ndarray:
    frames, j1, grid = model(hand_load_kg)
    labels, _, predicted = model_predictions(j1, grid, frames, MUSCLES, 0.05)
    return np.nan_to_num(predicted[labels.index("hill_langmuir_k3")])


@pytest.fixture(scope="module")
def runs():
    rng = np.random.default_rng(5)
    rows = []
    for pid, gain in GAINS.items():
        a = k3(5.0 if pid == LOADED else 0.0)
        e = gain * periodic_later(a, 0.05) + rng.normal(0.0, 0.003, a.shape)
        rows += [{"participant": pid, "time_s": t, "muscle": m, "mean": e[i, j]}
                 for i, t in enumerate(T) for j, m in enumerate(MUSCLES)]
    summary = pd.DataFrame(rows)
    frames, j1, _ = model(0.0)
    own_frames, own_j1, _ = model(5.0)
    common = {"settings": SETTINGS, "muscles": MUSCLES, "min_capacity_fraction": 0.05,
              "repeated_measures": "friedman", "alpha": 0.05}
    with_own = inference_stage(j1, frames, summary, own_models={LOADED: (own_frames, own_j1)}, **common)
    without = inference_stage(j1, frames, summary, **common)
    return with_own, without, summary


def test_the_loaded_participant_is_fitted_to_their_own_model(runs):
    with_own, without, _ = runs
    fit, fit_cohort_model = (r["fit"].set_index("participant") for r in (with_own, without))
    # Their EMG came from their own model at k = 3: fitted to it, k and the delay are found and the
    # residual is the noise's; fitted to the unloaded cohort model, the fit is several times worse.
    assert abs(fit.loc[LOADED, "k_hat"] - 3.0) <= 0.25 and abs(fit.loc[LOADED, "delay_s"] - 0.05) <= 0.006
    assert fit.loc[LOADED, "rmse"] < 0.006
    assert fit_cohort_model.loc[LOADED, "rmse"] > 3 * fit.loc[LOADED, "rmse"]
    # The others are on the cohort model either way.
    for pid in ("P01", "P03"):
        assert fit.loc[pid, "rmse"] == pytest.approx(fit_cohort_model.loc[pid, "rmse"], rel=1e-12)
    grid = with_own["grid_solver"]
    assert set(grid["model"]) == {"cohort", f"participant {LOADED}"} and (grid["status"] == "certified").all()
    # Held out, the loaded participant is predicted by their own model too.
    held = with_own["out_of_sample"]
    loaded_j1 = held[(held["participant"] == LOADED) & (held["criterion"] == "fitted_k")]
    held_cohort = without["out_of_sample"]
    loaded_cohort = held_cohort[(held_cohort["participant"] == LOADED) & (held_cohort["criterion"] == "fitted_k")]
    assert loaded_j1["rmse"].mean() < loaded_cohort["rmse"].mean()


def test_the_ceiling_of_the_loaded_participant_produces_their_own_moment(runs):
    with_own, _, summary = runs
    frames, j1, grid = model(0.0)
    own_frames, own_j1, own_grid = model(5.0)
    curves = build_curves(j1, grid, summary, frames, MUSCLES, 0.05, own={LOADED: (own_j1, own_grid, own_frames)})
    people = list(curves.participants)
    ceiling = CeilingModel(curves, [own_frames if p == LOADED else frames for p in people], MUSCLES, "shared")
    i = people.index(LOADED)
    a, _ = ceiling.solve(np.array([i, 0]), np.ones(3), np.full(3, 0.05))
    own, cohort = ceiling.models[i], ceiling.models[0]
    ok = np.isfinite(a[0]).all(axis=1) & np.isfinite(a[1]).all(axis=1)
    assert ok.sum() > 150
    np.testing.assert_allclose((a[0][ok] * own.coef[ok]).sum(axis=1), own.rhs[ok], atol=1e-8)
    np.testing.assert_allclose((a[1][ok] * cohort.coef[ok]).sum(axis=1), cohort.rhs[ok], atol=1e-8)
    assert np.max(np.abs(own.rhs - cohort.rhs)) > 1.0  # 5 kg in the hand: a different moment to produce
    assert set(with_own["ceiling"]["participant"]) == set(GAINS)


def test_per_participant_curves_on_one_model_equal_the_shared_curves_and_the_table_round_trips(runs):
    with_own, _, summary = runs
    curves, configured = curves_from_tables(with_own["predictions"], summary, "test")
    assert curves.per_participant and curves.predicted.shape[0] == len(GAINS)
    back = predictions_table(curves, configured)
    pd.testing.assert_frame_equal(back, with_own["predictions"], check_dtype=False)
    # Everyone on the cohort model, as four-dimensional curves: the same sums as the shared curves.
    shared = dataclasses.replace(curves, predicted=curves.predicted[0])
    stacked = Curves(shared.time_s, shared.muscles, shared.labels, shared.k,
                     np.repeat(shared.predicted[None], len(GAINS), axis=0), shared.participants, shared.emg)
    delays = np.array([0.02, 0.05])
    a, b = fit_sums(shared, delays), fit_sums(stacked, delays)
    for name in ("see", "sea", "saa", "n"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))

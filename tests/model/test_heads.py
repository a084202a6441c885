"""Muscle heads: the frames table per head, the shared and per-head problems, and their moment balance."""

import copy
from pathlib import Path

import numpy as np
import pytest

from elbowsim.config import ConfigError, validate_config
from elbowsim.model.frames import compute_frames
from elbowsim.model.settings import ModelSettings
from elbowsim.optimise.criteria import criterion_from_config
from elbowsim.optimise.problem import Problem
from elbowsim.optimise.solve import solve
from tests.model.paper_model import paper_config

REPO = Path(__file__).resolve().parents[2]
MASS, HEIGHT = 72.0, 1.792
# Holzbaur et al. (2005) biceps heads as in OpenSim's arm26 (F0, L0, L_ts, pennation, L_mt at 0 deg).
BICEPS_HEADS = {
    "BIClong": {"max_isometric_force_N": 624.3, "optimal_fibre_length_m": 0.1157,
                "tendon_slack_length_m": 0.2723, "pennation_deg": 0.0, "mt_length_at_0_m": 0.4246},
    "BICshort": {"max_isometric_force_N": 435.56, "optimal_fibre_length_m": 0.1321,
                 "tendon_slack_length_m": 0.1923, "pennation_deg": 0.0, "mt_length_at_0_m": 0.3417},
}


@pytest.fixture(scope="module")
def config():
    return paper_config()  # heads built over the paper's lumped Pigeon muscles


def with_heads(config, heads):
    out = copy.deepcopy(config)
    biceps = out["model"]["muscles"]["biceps"]
    for key in ("max_isometric_force_N", "optimal_fibre_length_m", "tendon_slack_length_m", "pennation_deg"):
        biceps.pop(key)
    biceps["heads"] = copy.deepcopy(heads)
    return out


def frames_of(config):
    model = validate_config(config, base_dir=REPO)["model"]
    return model, compute_frames(ModelSettings.from_config(model), MASS, HEIGHT)


def test_identical_heads_give_the_lumped_problem(config):
    """Two heads with the lumped biceps' fibres and half its F0 each are the lumped muscle, exactly."""
    b = config["model"]["muscles"]["biceps"]
    half = {k: b[k] for k in ("optimal_fibre_length_m", "tendon_slack_length_m", "pennation_deg")}
    half["max_isometric_force_N"] = b["max_isometric_force_N"] / 2
    _, lumped = frames_of(config)
    _, split = frames_of(with_heads(config, {"b1": half, "b2": half}))
    assert len(split) == len(lumped) + 201
    one, two = Problem.from_frames(lumped), Problem.from_frames(split)
    assert one.muscles == two.muscles == ("biceps", "brachioradialis", "triceps")
    np.testing.assert_allclose(two.coef, one.coef, rtol=1e-12)
    np.testing.assert_allclose(two.rhs, one.rhs, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(two.max_isometric_force_N, one.max_isometric_force_N, rtol=1e-12)
    # Per head, J1 splits the lumped activation evenly between the identical heads.
    j1 = criterion_from_config({"name": "sum_squared_activation"})
    lumped_a = solve(one, j1).pivot(index="time_s", columns="muscle", values="activation")
    per_head = solve(Problem.from_frames(split, activation="per_head"), j1).pivot(
        index="time_s", columns="muscle", values="activation")
    np.testing.assert_allclose(per_head["b1"], per_head["b2"], atol=1e-9)
    # The shared solution, each head at the muscle's activation, is feasible per head: it cannot cost less.
    shared_cost = 2 * lumped_a["biceps"] ** 2 + lumped_a["brachioradialis"] ** 2 + lumped_a["triceps"] ** 2
    own_cost = (per_head**2).sum(axis=1)
    assert np.all(own_cost <= shared_cost + 1e-9) and np.any(own_cost < shared_cost - 1e-6)


def test_holzbaur_heads_per_frame_and_balance(config):
    model, frames = frames_of(with_heads(config, BICEPS_HEADS))
    first = frames[frames["time_s"] == 0.0]
    assert list(first["head"]) == ["BIClong", "BICshort", "brachioradialis", "triceps"]
    assert list(first["muscle"]) == ["biceps", "biceps", "brachioradialis", "triceps"]
    # Each head's stretch from its own L_mt(0), L_ts and L0: the short head is far less stretched.
    long_, short = first.set_index("head").loc[["BIClong", "BICshort"], "fibre_length_norm"]
    assert long_ == pytest.approx((0.4246 - 0.2723) / 0.1157, rel=1e-9)
    assert short == pytest.approx((0.3417 - 0.1923) / 0.1321, rel=1e-9)
    assert short < long_ - 0.1
    shared = Problem.from_frames(frames)
    heads = Problem.from_frames(frames, activation="per_head")
    assert heads.muscles == ("BIClong", "BICshort", "brachioradialis", "triceps")
    np.testing.assert_allclose(shared.coef[:, 0], heads.coef[:, 0] + heads.coef[:, 1], rtol=1e-12)
    np.testing.assert_allclose(shared.rhs, heads.rhs, rtol=1e-12)
    j1 = criterion_from_config({"name": "sum_squared_activation"})
    for problem in (shared, heads):
        table = solve(problem, j1)
        a = table.pivot(index="time_s", columns="muscle", values="activation")[list(problem.muscles)].to_numpy()
        np.testing.assert_allclose(np.sum(problem.coef * a, axis=1), problem.rhs, atol=1e-6)
        assert set(table["status"]) <= {"optimal", "zero_capacity"}  # BRD past fLa = 0


def test_per_head_unknowns_differ_from_shared(config):
    """Per head, J1 loads the short head (shorter, nearer L0, so more capacity) more than the long head."""
    _, frames = frames_of(with_heads(config, BICEPS_HEADS))
    j1 = criterion_from_config({"name": "sum_squared_activation"})
    a = solve(Problem.from_frames(frames, activation="per_head"), j1).pivot(
        index="time_s", columns="muscle", values="activation")
    assert (a["BICshort"] - a["BIClong"]).abs().max() > 1e-3


def test_head_config_errors(config):
    broken = with_heads(config, BICEPS_HEADS)
    del broken["model"]["muscles"]["biceps"]["heads"]["BICshort"]["optimal_fibre_length_m"]
    with pytest.raises(ConfigError, match="model.muscles.biceps.heads.BICshort.optimal_fibre_length_m: missing"):
        validate_config(broken, base_dir=REPO)
    clash = with_heads(config, {"triceps": BICEPS_HEADS["BIClong"]})
    with pytest.raises(ConfigError, match="model.muscles.triceps: head name 'triceps' is also used by biceps"):
        validate_config(clash, base_dir=REPO)
    lumped = copy.deepcopy(config)
    del lumped["model"]["muscles"]["biceps"]["max_isometric_force_N"]
    with pytest.raises(ConfigError, match="model.muscles.biceps.max_isometric_force_N: missing"):
        validate_config(lumped, base_dir=REPO)

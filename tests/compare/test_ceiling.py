"""The EMG-informed ceiling: the per-frame convex problem against SciPy and its KKT conditions, and the
calibration on a known answer (EMG made from moment-consistent activations)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

from elbowsim.compare.ceiling import CeilingModel, calibrate, ceiling_tables, emg_assisted
from elbowsim.compare.inverse import Curves
from tests.compare.helpers import MUSCLES
from tests.compare.inference_helpers import DELAYS, model_curves, periodic_later
from tests.optimise.frames import random_problem


def _frames(seed: int, n: int):
    prob = random_problem(seed, n, 3, beyond_fraction=0.0)
    fixed = prob.active_capacity_N <= 1e-9 * prob.max_isometric_force_N
    coef = np.where(fixed, 0.0, prob.coef)
    lower, upper = np.zeros_like(coef), np.where(fixed, 0.0, 1.0)
    target = np.random.default_rng(seed).uniform(-0.3, 1.3, coef.shape)
    return coef, prob.rhs, lower, upper, target


def test_emg_assisted_equals_scipy_on_random_frames():
    coef, rhs, lower, upper, target = _frames(7, 80)
    a = emg_assisted(coef, rhs, lower, upper, target)
    for f in range(len(rhs)):
        c, t, b = coef[f], target[f], rhs[f]
        res = minimize(lambda x, t=t: np.sum((x - t) ** 2), np.clip(t, lower[f], upper[f]),
                       jac=lambda x, t=t: 2 * (x - t), method="SLSQP", bounds=list(zip(lower[f], upper[f], strict=True)),
                       constraints=[{"type": "eq", "fun": lambda x, c=c, b=b: c @ x - b, "jac": lambda x, c=c: c}],
                       options={"ftol": 1e-14, "maxiter": 500})
        ours = np.sum((a[f] - target[f]) ** 2)
        theirs = np.sum((res.x - target[f]) ** 2)
        assert np.isfinite(a[f]).all()
        assert ours <= theirs + 1e-9, (f, ours, theirs)
        assert np.allclose(a[f], res.x, atol=1e-5), (f, a[f], res.x)


def test_emg_assisted_meets_the_kkt_conditions():
    coef, rhs, lower, upper, target = _frames(8, 400)
    a = emg_assisted(coef, rhs, lower, upper, target)
    assert np.all(np.abs((a * coef).sum(axis=1) - rhs) <= 1e-9 * (np.abs(coef).sum(axis=1) + np.abs(rhs)))
    assert np.all((a >= lower) & (a <= upper))
    # Stationarity: a - target = lambda c on the free muscles; at a bound the sign of the gradient agrees.
    for f in range(len(rhs)):
        free = (a[f] > lower[f] + 1e-9) & (a[f] < upper[f] - 1e-9) & (coef[f] != 0)
        if not free.any():
            continue
        lam = ((a[f] - target[f])[free] / coef[f][free])
        assert np.ptp(lam) <= 1e-7 * (1 + np.abs(lam).max())
        grad = a[f] - target[f] - lam[0] * coef[f]  # gradient of the Lagrangian
        at_lo, at_hi = (a[f] <= lower[f] + 1e-9) & (coef[f] != 0), (a[f] >= upper[f] - 1e-9) & (coef[f] != 0)
        assert np.all(grad[at_lo & ~at_hi] >= -1e-7) and np.all(grad[at_hi & ~at_lo] <= 1e-7)


def test_an_out_of_reach_moment_gives_nan():
    coef = np.array([[1.0, 2.0]])
    a = emg_assisted(coef, np.array([3.5]), np.zeros((1, 2)), np.ones((1, 2)), np.zeros((1, 2)))
    assert np.isnan(a).all()


def known_answer_emg():
    """EMG = a_J1(t + delay) / scale per muscle: the moment-consistent activations the ceiling should find."""
    frames, j1, grid, _ = model_curves()
    import pandas as pd

    from elbowsim.compare.inference import build_curves

    t = np.linspace(0, 2, 201)
    dummy = pd.DataFrame({"participant": "X", "time_s": np.repeat(t, 3), "muscle": list(MUSCLES) * 201, "mean": 0.0})
    base = build_curves(j1, grid, dummy, frames, MUSCLES, 0.05)
    model = CeilingModel(base, frames, MUSCLES, "shared")
    prob = model.models[0]
    a = np.nan_to_num(emg_assisted(prob.coef, prob.rhs, prob.lower, prob.upper,
                                   np.tile([0.2, 0.15, 0.0], (len(t), 1))))
    scale, delay = np.array([0.8, 1.4, 1.0]), np.array([0.03, 0.06, 0.05])
    gains = [1.0, 1.0, 1.0, 1.0]  # exactly moment-consistent: the ceiling's error is 0 at the truth
    emg = np.array([np.stack([g * periodic_later(a, delay[j])[:, j] / scale[j] for j in range(3)], axis=1)
                    for g in gains])
    curves = Curves(base.time_s, base.muscles, base.labels, base.k, base.predicted,
                    tuple(f"P{i}" for i in range(len(gains))), emg)
    return curves, frames, scale, delay


@pytest.fixture(scope="module")
def known():
    return known_answer_emg()


def test_calibration_recovers_scales_and_delays(known):
    curves, frames, scale, delay = known
    model = CeilingModel(curves, frames, MUSCLES, "shared")
    everyone = np.arange(4)
    s, d = calibrate(model, everyone, (0.5, 2.0), (0.01, 0.1), DELAYS)
    truth = model.loss(everyone, scale, delay)
    assert truth < 1e-5 < model.loss(everyone, scale * 1.2, delay)
    # As good a fit as the truth's (the delays of the small muscles are weakly determined: a 10 ms shift of
    # brachioradialis changes the error by a third), the scales within 5 %, the biceps's delay within 5 ms.
    assert model.loss(everyone, s, d) <= 1.5 * truth
    assert np.allclose(s, scale, rtol=0.05), s
    assert abs(d[0] - delay[0]) <= 0.005 + 1e-9 and np.all(np.abs(d - delay) <= 0.025), d


def test_ceiling_on_moment_consistent_emg_is_near_zero(known):
    curves, frames, *_ = known
    table, summary = ceiling_tables(curves, frames, MUSCLES, "shared", {"scale": {"lower": 0.5, "upper": 2.0}},
                                    DELAYS)
    assert set(summary["muscle"]) == set(MUSCLES)
    assert table["has_emg"].all() and not table["scale_at_bound"].any()
    tight, _ = ceiling_tables(curves, frames, MUSCLES, "shared", {"scale": {"lower": 1.5, "upper": 2.0}}, DELAYS)
    assert tight.loc[tight["muscle"] == "biceps", "scale_at_bound"].all()  # truth 0.8: below the bounds
    # Calibrated on the other half of the participants, reported on this one.
    assert table["rmse"].max() < 2e-3, table


def test_a_muscle_without_emg_gets_no_error_row_and_target_zero(known):
    curves, frames, *_ = known
    emg = curves.emg.copy()
    emg[:, :, 2] = np.nan  # no triceps EMG (as in the real cohort)
    curves = Curves(curves.time_s, curves.muscles, curves.labels, curves.k, curves.predicted, curves.participants,
                    emg)
    table, _ = ceiling_tables(curves, frames, MUSCLES, "shared", {"scale": {"lower": 0.5, "upper": 2.0}}, DELAYS)
    triceps = table[table["muscle"] == "triceps"]
    assert not triceps["has_emg"].any() and triceps["rmse"].isna().all()
    assert (triceps["scale"] == 1.0).all()  # not calibrated: nothing to calibrate it on

"""The criteria registry: configuration entries, labels, errors and the cost functions themselves."""

from __future__ import annotations

import numpy as np
import pytest

from elbowsim.optimise.criteria import (
    CRITERIA,
    Criterion,
    SigmoidShape,
    criterion_from_config,
)
from elbowsim.optimise.power_law import FrameArrays
from elbowsim.optimise.sigmoid_inverse import phi, phi_table


def one_frame(active: list[float], passive: list[float], f0: list[float]) -> FrameArrays:
    m = len(active)
    return FrameArrays(coef=np.ones((1, m)), rhs=np.array([0.0]), lower=np.zeros((1, m)), upper=np.ones((1, m)),
                       active_capacity_N=np.array([active]), passive_force_N=np.array([passive]),
                       max_isometric_force_N=np.array(f0), fixed=np.zeros((1, m), dtype=bool))


@pytest.mark.parametrize(("entry", "label"), [
    ({"name": "sum_squared_activation"}, "sum_squared_activation"),
    ({"name": "hill_langmuir", "k": 1, "half_saturation": 0.5, "force": "total", "form": "corrected"},
     "hill_langmuir_k1"),
    ({"name": "hill_langmuir", "k": 4}, "hill_langmuir_k4"),
    ({"name": "hill_langmuir", "k": 2, "half_saturation": 0.4, "force": "active", "form": "as_printed"},
     "hill_langmuir_k2_h0.4_active_as_printed"),
    ({"name": "hill_langmuir", "k": 2.5}, "hill_langmuir_k2.5"),
    ({"name": "activation_power", "p": 3}, "activation_power_p3"),
    ({"name": "min_max_activation"}, "min_max_activation"),
])
def test_labels(entry: dict, label: str) -> None:
    assert criterion_from_config(entry).label == label


def test_config_draft_entries_all_build() -> None:
    from pathlib import Path

    import yaml

    config = yaml.safe_load((Path(__file__).resolve().parents[2] / "config" / "config.yaml").read_text())
    labels = [criterion_from_config(e).label for e in config["criteria"]]
    assert labels == ["sum_squared_activation"] + [f"hill_langmuir_k{k}" for k in range(1, 5)]


def test_hill_langmuir_values_from_the_definition() -> None:
    # x = F / F0 = (A a + P) / F0; G_k(x) = (2x)^k / (1 + (2x)^k) at half-saturation 0.5.
    frame = one_frame([500.0, 1000.0], [100.0, 0.0], [1000.0, 2000.0])
    a = np.array([[0.5, 0.25]])
    x = np.array([0.35, 0.125])
    for k in (1, 2, 3, 4):
        crit = criterion_from_config({"name": "hill_langmuir", "k": k})
        expected = np.sum((2 * x) ** k / (1 + (2 * x) ** k))
        np.testing.assert_allclose(crit.objective(a, frame), [expected], rtol=1e-14)
    printed = criterion_from_config({"name": "hill_langmuir", "k": 3, "form": "as_printed"})
    np.testing.assert_allclose(printed.objective(a, frame), [np.sum(1 / (1 + (x / 2) ** 3))], rtol=1e-14)
    active_only = criterion_from_config({"name": "hill_langmuir", "k": 2, "force": "active",
                                         "half_saturation": 0.4})
    xa = np.array([0.25, 0.125]) / 0.4
    np.testing.assert_allclose(active_only.objective(a, frame), [np.sum(xa**2 / (1 + xa**2))], rtol=1e-14)


@pytest.mark.parametrize("entry", [{"name": "hill_langmuir", "k": 3}, {"name": "hill_langmuir", "k": 1},
                                   {"name": "hill_langmuir", "k": 2, "form": "as_printed", "force": "active"},
                                   {"name": "activation_power", "p": 2.5}, {"name": "sum_squared_activation"}],
                         ids=str)
def test_gradients_match_finite_differences(entry: dict) -> None:
    frame = one_frame([500.0, 1000.0, 300.0], [100.0, 0.0, 40.0], [1000.0, 2000.0, 800.0])
    crit = criterion_from_config(entry)
    a = np.array([[0.3, 0.6, 0.05]])
    step = 1e-6
    numeric = [(crit.objective(a + step * e, frame) - crit.objective(a - step * e, frame))[0] / (2 * step)
               for e in np.eye(3)]
    np.testing.assert_allclose(crit.gradient(a, frame)[0], numeric, rtol=1e-6, atol=1e-9)


def test_sigmoid_inflection_and_curvature() -> None:
    # Issue: the sigmoid's inflection in x is 0.5 ((k-1)/(k+1))^(1/k), i.e. y = 2x at ((k-1)/(k+1))^(1/k).
    for k in (2, 3, 4):
        shape = SigmoidShape(k, decreasing=False)
        y_i = ((k - 1) / (k + 1)) ** (1 / k)
        assert shape.inflection == pytest.approx(y_i, rel=1e-15)
        assert shape.d2(np.array([0.9 * y_i]))[0] > 0 > shape.d2(np.array([1.1 * y_i]))[0]
        y = np.array([0.3, 0.8, 1.4])
        h = 1e-5
        np.testing.assert_allclose(shape.d1(y), (shape.value(y + h) - shape.value(y - h)) / (2 * h), rtol=1e-8)
        np.testing.assert_allclose(shape.d2(y), (shape.d1(y + h) - shape.d1(y - h)) / (2 * h), rtol=1e-6)


@pytest.mark.parametrize(("k", "decreasing"), [(2.0, False), (3.0, False), (4.0, False), (2.5, False),
                                              (2.0, True), (4.0, True)])
def test_inverse_slope_on_the_convex_side_matches_root_finding(k: float, decreasing: bool) -> None:
    # phi (table lookup + Newton steps) against SciPy's brentq on g'(y) = mu, over the
    # whole convex side (many values near the inflection, where g'' vanishes, and near its other end, where
    # it vanishes too for the corrected form) and beyond its ends (clamped).
    from scipy.optimize import brentq

    shape = SigmoidShape(k, decreasing=decreasing)
    y_i = shape.inflection
    lo, hi = (0.0, y_i) if not decreasing else (y_i, 6.0)
    tab = phi_table(shape, lo, hi)

    def slope(y: float) -> float:
        return float(shape.d1(np.array([y]))[0])

    rng = np.random.default_rng(3)
    ys = np.concatenate([rng.uniform(lo, hi, 300), y_i + (hi - lo) * 10.0 ** -rng.uniform(2, 8, 100) * (
        -1 if not decreasing else 1), lo + (hi - lo) * 10.0 ** -rng.uniform(2, 6, 50)])
    for y in ys:
        mu = slope(y)
        expected = brentq(lambda t, mu=mu: slope(t) - mu, lo, hi, xtol=1e-15, rtol=1e-15)
        got = phi(np.array([mu]), tab, shape)[0]
        # Near the inflection g' is flat, so y is fixed by mu only to about sqrt(rounding).
        tol = 1e-12 + 1e-7 * float(abs(y - y_i) < 1e-3 * (hi - lo))
        assert abs(got - expected) <= tol * max(1.0, abs(expected)), (y, got, expected)
    assert phi(np.array([slope(lo) - 1.0]), tab, shape)[0] == lo
    assert phi(np.array([slope(hi) + 1.0]), tab, shape)[0] == hi
    # Vectorised: the same values as one call per point, NaN passed through.
    mus = np.array([slope(y) for y in ys[:50]] + [np.nan])
    one_by_one = [phi(np.array([mu]), tab, shape)[0] for mu in mus]
    np.testing.assert_array_equal(phi(mus, tab, shape), one_by_one)


def test_convexity_flags() -> None:
    assert criterion_from_config({"name": "sum_squared_activation"}).convex
    assert criterion_from_config({"name": "min_max_activation"}).convex
    assert not criterion_from_config({"name": "hill_langmuir", "k": 1}).convex
    assert criterion_from_config({"name": "hill_langmuir", "k": 1, "form": "as_printed"}).convex
    assert not criterion_from_config({"name": "hill_langmuir", "k": 2, "form": "as_printed"}).convex


def test_a_registered_criterion_is_picked_up_by_name() -> None:
    from elbowsim.optimise.criteria import ActivationPower, register_criterion

    @register_criterion
    class QuarticActivation(ActivationPower):
        name = "test_quartic_activation"
        parameters = ()

        def __init__(self) -> None:
            super().__init__(4.0)

        @classmethod
        def from_entry(cls, entry: dict, where: str) -> Criterion:
            return cls()

    try:
        crit = criterion_from_config({"name": "test_quartic_activation"})
        assert isinstance(crit, Criterion) and crit.label == "activation_power_p4"
        with pytest.raises(ValueError, match="registered twice"):
            register_criterion(QuarticActivation)
    finally:
        del CRITERIA["test_quartic_activation"]

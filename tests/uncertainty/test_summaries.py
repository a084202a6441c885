"""Quantiles over the draws and the claims' robustness against direct computations and hand counts."""

import numpy as np
import pandas as pd
import pytest

from elbowsim.uncertainty.summaries import activation_quantiles, claims_robustness, metrics_summary


def test_quantiles_equal_a_direct_computation_and_skip_undetermined_draws():
    rng = np.random.default_rng(3)
    times = np.array([0.0, 0.01, 0.02])
    rows = []
    values = {}
    for draw in range(7):
        for m in ("biceps", "triceps"):
            for t in times:
                v = float(rng.uniform())
                if draw == 2 and m == "triceps" and t == 0.01:
                    v = np.nan  # undetermined in this draw
                values[(m, t, draw)] = v
                rows.append({"draw": draw, "criterion": "sum_squared_activation", "muscle": m, "time_s": t,
                             "activation": v})
    out = activation_quantiles(pd.DataFrame(rows))
    assert list(out.columns) == ["criterion", "muscle", "time_s", "n_draws", "q05", "q25", "median", "q75", "q95"]
    assert list(out["muscle"]) == ["biceps"] * 3 + ["triceps"] * 3
    for rec in out.itertuples():
        direct = np.array([values[(rec.muscle, rec.time_s, d)] for d in range(7)])
        direct = direct[np.isfinite(direct)]
        assert rec.n_draws == len(direct)
        # Type 7 quantiles by hand: position (n - 1) p between the order statistics.
        s = np.sort(direct)
        for p, got in ((0.05, rec.q05), (0.25, rec.q25), (0.5, rec.median), (0.75, rec.q75), (0.95, rec.q95)):
            h = (len(s) - 1) * p
            lo = int(np.floor(h))
            expected = s[lo] + (h - lo) * (s[min(lo + 1, len(s) - 1)] - s[lo])
            assert got == pytest.approx(expected)
    assert out.loc[(out["muscle"] == "triceps") & (out["time_s"] == 0.01), "n_draws"].item() == 6


def test_robustness_fractions_are_the_hand_counts():
    holds = {"C1": [True, False, False, True, None], "C2": [True] * 5, "C3": [None] * 5,
             "C4": [False, False, True, False, False]}
    claims = pd.DataFrame([{"draw": d, "claim": c, "holds": h[d], "value": ""} for c, h in holds.items()
                           for d in range(5)])
    nominal = pd.DataFrame({"claim": ["C1", "C2", "C3", "C4"], "holds": [True, True, pd.NA, False]})
    out = claims_robustness(claims, nominal).set_index("claim")
    assert out.loc["C1", ["n_draws", "n_testable", "n_holds"]].tolist() == [5, 4, 2]
    assert out.loc["C1", "fraction_holds"] == 0.5
    assert out.loc["C2", "fraction_holds"] == 1.0
    assert out.loc["C3", "n_testable"] == 0 and np.isnan(out.loc["C3", "fraction_holds"])
    assert out.loc["C4", "fraction_holds"] == pytest.approx(0.2)
    assert out.loc["C4", "nominal_holds"] == False  # noqa: E712


def test_metrics_summary_quantiles_and_nominal():
    metrics = pd.DataFrame({"draw": range(5), "criterion": "j", "muscle": "biceps",
                            "rmse": [0.1, 0.2, 0.3, 0.4, 0.5], "pearson_r": [0.9, 0.8, np.nan, 0.7, 0.6]})
    nominal = pd.DataFrame({"level": ["cohort", "participant"], "method": "global", "criterion": "j",
                            "muscle": "biceps", "rmse": [0.25, 9.0], "pearson_r": [0.75, 9.0]})
    out = metrics_summary(metrics, nominal).set_index("metric")
    assert out.loc["rmse", "median"] == pytest.approx(0.3) and out.loc["rmse", "q05"] == pytest.approx(0.12)
    assert out.loc["pearson_r", "n_draws"] == 4 and out.loc["pearson_r", "median"] == pytest.approx(0.75)
    assert out.loc["rmse", "nominal"] == 0.25

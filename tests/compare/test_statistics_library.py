"""The library calls that replaced hand-written statistics give the hand formulas' numbers (within 1e-12)
on data shaped like the demo's, and the closed forms where one exists; Holm's correction, written out in the
module (statsmodels' runs a full garbage collection on every call), gives statsmodels' numbers.

Each ``hand_*`` function below is the formula the comparison module used before it called SciPy and
statsmodels, written out again here so the test does not depend on the code it checks.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from elbowsim.compare.metrics import compare_curves
from elbowsim.compare.statistics import criteria_tests, holm_adjust, pearson_test
from elbowsim.compare.tables import J1
from tests.compare.helpers import HILL, T, bump

CRITERIA = [J1, *HILL]


def hand_holm(p: np.ndarray) -> np.ndarray:
    """Holm's step-down: sort, multiply the i-th smallest by (m - i), running maximum, cap at 1."""
    out = np.full(p.shape, np.nan)
    idx = np.flatnonzero(np.isfinite(p))
    running = 0.0
    for rank, i in enumerate(idx[np.argsort(p[idx], kind="stable")]):
        running = max(running, min(1.0, (len(idx) - rank) * p[i]))
        out[i] = running
    return out


def hand_pearson_p(r: float, n: int) -> float:
    """Two-sided p of H0 rho = 0 from t = r sqrt((n - 2) / (1 - r^2)) with n - 2 df."""
    t = r * np.sqrt((n - 2) / (1.0 - r * r))
    return float(2.0 * stats.t.sf(abs(t), n - 2))


def hand_fisher_ci(r: float, n: int) -> tuple[float, float]:
    z, half = np.arctanh(r), stats.norm.ppf(0.975) / np.sqrt(n - 3)
    return float(np.tanh(z - half)), float(np.tanh(z + half))


def demo_like_curves(seed: int = 11) -> list[tuple[np.ndarray, np.ndarray]]:
    """(prediction, EMG) pairs on the 201-frame grid with the demo's range of correlations (r from about
    -0.3 to 0.8, p from ~0.05 down to ~1e-40) and one with 27 undetermined (NaN) frames, as brachioradialis."""
    rng = np.random.default_rng(seed)
    pairs = []
    for scale, noise, shift in ((0.1, 0.06, 0.6), (0.1, 0.02, 0.0), (0.05, 0.03, 0.3), (0.02, 0.01, 0.9),
                                (0.1, 0.2, 0.0)):
        p = scale * bump(T)
        o = scale * bump(T, 1.0 + shift) + rng.normal(0, noise, T.size)
        pairs.append((p, o))
    p, o = 0.08 * bump(T, 0.8), 0.08 * bump(T, 0.85) + rng.normal(0, 0.01, T.size)
    p[90:117] = np.nan
    pairs.append((p, o))
    return pairs


def test_pearson_p_and_fisher_ci_equal_the_hand_formulas_on_demo_like_curves():
    ps = []
    for p, o in demo_like_curves():
        out = compare_curves(p, o, T, delay_s=0.05, lag_search_s=0.15, onset_threshold=0.5)
        ok = np.isfinite(p) & np.isfinite(o)
        r, n = out["pearson_r"], int(ok.sum())
        assert n == out["n_samples"]
        assert out["p_value"] == pytest.approx(hand_pearson_p(r, n), rel=1e-12, abs=0)
        low, high = hand_fisher_ci(r, n)
        assert out["r_ci_low"] == pytest.approx(low, rel=0, abs=1e-12)
        assert out["r_ci_high"] == pytest.approx(high, rel=0, abs=1e-12)
        ps.append(out["p_value"])
    assert max(ps) > 0.01 and min(ps) < 1e-30  # the demo's range of p is covered


@pytest.mark.parametrize("seed", range(4))
def test_pearson_p_has_the_closed_forms_of_three_and_four_samples(seed):
    # With n - 2 = 1 df t is Cauchy: p = 1 - (2/pi) arcsin|r|; with 2 df p = 1 - |r|.
    rng = np.random.default_rng(seed)
    x, y = rng.normal(size=4), rng.normal(size=4)
    r4 = stats.pearsonr(x, y).statistic
    p4, low4, high4 = pearson_test(x, y)
    assert p4 == pytest.approx(1.0 - abs(r4), rel=1e-12, abs=1e-15)
    assert (low4, high4) == pytest.approx(hand_fisher_ci(r4, 4), rel=0, abs=1e-12)
    r3 = stats.pearsonr(x[:3], y[:3]).statistic
    p3, low3, high3 = pearson_test(x[:3], y[:3])
    assert p3 == pytest.approx(1.0 - 2.0 / np.pi * np.arcsin(abs(r3)), rel=1e-12, abs=1e-15)
    assert np.isnan(low3) and np.isnan(high3)  # no CI below four samples
    out = compare_curves(x, y, np.arange(4) * 0.01, delay_s=0.0, lag_search_s=0.0, onset_threshold=0.5)
    assert out["p_value"] == pytest.approx(1.0 - abs(out["pearson_r"]), rel=1e-12, abs=1e-15)


def demo_like_metrics(n: int = 15, seed: int = 8) -> pd.DataFrame:
    """Participant rows as the demo writes them: 15 participants, J1 and k = 1..4, three muscles; the
    triceps identical under every criterion (as on the demo) and brachioradialis r undefined at k = 1."""
    rng = np.random.default_rng(seed)
    rows = []
    for muscle in ("biceps", "brachioradialis", "triceps"):
        for i in range(n):
            offset, r_offset = rng.normal(0, 0.02), rng.normal(0, 0.1)
            for j, criterion in enumerate(CRITERIA):
                same = muscle == "triceps"
                rows.append({"level": "participant", "participant": f"P{i:02d}", "muscle": muscle,
                             "criterion": criterion, "method": "global",
                             "rmse": 0.1 + offset + (0.0 if same else 0.001 * j + rng.normal(0, 0.0008)),
                             "pearson_r": (np.nan if muscle == "brachioradialis" and j == 1 else
                                           0.3 + r_offset + (0.0 if same else 0.02 * j + rng.normal(0, 0.01)))})
    return pd.DataFrame(rows)


def statsmodels_holm(p: np.ndarray) -> np.ndarray:
    """statsmodels' Holm on the finite entries, NaN elsewhere."""
    from statsmodels.stats.multitest import multipletests

    out = np.full(p.shape, np.nan)
    finite = np.isfinite(p)
    if finite.any():
        out[finite] = multipletests(p[finite], method="holm")[1]
    return out


def test_holm_equals_statsmodels_and_the_hand_step_down_on_demo_like_p_values_and_by_hand():
    out = criteria_tests(demo_like_metrics(), method="friedman")
    pairs = out[out["test"] == "wilcoxon"]
    assert (pairs["p_value"] == 1.0).any() and (pairs["p_value"] < 1e-3).any()  # ties at 1 and small p
    for _, block in pairs.groupby(["muscle", "metric"]):
        p = block["p_value"].to_numpy(dtype=float)
        assert np.max(np.abs(block["p_holm"].to_numpy() - statsmodels_holm(p))) <= 1e-15
        assert np.max(np.abs(holm_adjust(p) - hand_holm(p))) <= 1e-12
    # By hand (m = 4, NaN not counted): 0.005 * 4 = 0.02, 0.01 * 3 = 0.03, 0.03 * 2 = 0.06, max(0.04, 0.06).
    p = np.array([0.01, 0.04, 0.03, np.nan, 0.005])
    assert holm_adjust(p)[[0, 1, 2, 4]] == pytest.approx([0.03, 0.06, 0.06, 0.02], rel=1e-15)
    assert np.isnan(holm_adjust(p)[3])
    assert holm_adjust([]).shape == (0,) and np.isnan(holm_adjust([np.nan, np.nan])).all()


@pytest.mark.parametrize("seed", range(10))  # statsmodels collects garbage on each call: 0.1 s
def test_holm_equals_statsmodels_with_ties_zeros_ones_and_nan(seed):
    rng = np.random.default_rng(seed)
    m = int(rng.integers(1, 30))
    p = rng.choice([rng.uniform(0, 1), *rng.uniform(0, 0.2, 3), *rng.uniform(0, 1, m)], size=m)  # ties
    p[rng.random(m) < 0.1] = 0.0
    p[rng.random(m) < 0.1] = 1.0
    p[rng.random(m) < 0.15] = np.nan
    mine, theirs = holm_adjust(p), statsmodels_holm(p)
    assert np.array_equal(np.isnan(mine), np.isnan(p))
    assert np.max(np.abs(mine - theirs), initial=0.0, where=np.isfinite(p)) <= 1e-15


def hand_mixedlm(wide: pd.DataFrame) -> dict[str, float]:
    """metric ~ criterion with hand-built treatment dummies (first criterion the reference) and a random
    intercept per participant, ML fits; the likelihood ratio against metric ~ 1."""
    import statsmodels.api as sm

    long = wide.stack().rename("value").reset_index()
    endog = long["value"].to_numpy(dtype=float)
    groups = long["participant"].astype(str).to_numpy()
    dummies = np.column_stack([(long["criterion"] == c).to_numpy(dtype=float) for c in wide.columns[1:]])
    full = sm.MixedLM(endog, np.column_stack([np.ones(len(long)), dummies]), groups=groups).fit(reml=False)
    null = sm.MixedLM(endog, np.ones((len(long), 1)), groups=groups).fit(reml=False)
    out = {"lr": max(0.0, 2.0 * (full.llf - null.llf))}
    for j, c in enumerate(wide.columns[1:], start=1):
        out[f"estimate {c}"] = float(full.params[j])
        out[f"z {c}"] = float(full.params[j] / full.bse[j])
        out[f"p {c}"] = float(full.pvalues[j])
    return out


def test_mixed_model_by_formula_equals_hand_built_dummies_on_demo_like_data():
    metrics = demo_like_metrics()
    out = criteria_tests(metrics, method="mixedlm", metric_columns=("rmse",))
    block = out[out["muscle"] == "biceps"]
    wide = metrics[metrics["muscle"] == "biceps"].pivot(index="participant", columns="criterion",
                                                        values="rmse")[CRITERIA]
    hand = hand_mixedlm(wide)
    lrt = block[block["test"] == "mixedlm_lrt"].iloc[0]
    assert lrt["statistic"] == pytest.approx(hand["lr"], rel=1e-12, abs=1e-12)
    assert lrt["p_value"] == pytest.approx(stats.chi2.sf(hand["lr"], 4), rel=1e-12, abs=1e-300)
    coefs = block[block["test"] == "mixedlm"].set_index("criterion_b")
    assert list(coefs.index) == HILL and set(coefs["criterion_a"]) == {J1}
    for c in HILL:
        assert coefs.loc[c, "estimate"] == pytest.approx(hand[f"estimate {c}"], rel=0, abs=1e-12)
        assert coefs.loc[c, "statistic"] == pytest.approx(hand[f"z {c}"], rel=1e-12, abs=1e-12)
        assert coefs.loc[c, "p_value"] == pytest.approx(hand[f"p {c}"], rel=1e-12, abs=1e-300)
        # Closed form: balanced, complete data with a random intercept, GLS = OLS, so the fixed effect
        # is the mean difference from the reference criterion.
        assert coefs.loc[c, "estimate"] == pytest.approx((wide[c] - wide[J1]).mean(), rel=0, abs=1e-12)

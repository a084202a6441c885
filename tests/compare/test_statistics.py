"""Repeated-measures tests and Holm's correction against SciPy/statsmodels and by hand."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from elbowsim.compare.statistics import criteria_tests, holm_adjust
from elbowsim.compare.tables import J1
from tests.compare.helpers import HILL, participant_metrics


def test_friedman_and_pairwise_wilcoxon_with_holm_match_scipy():
    metrics = participant_metrics()
    out = criteria_tests(metrics, method="friedman", alpha=0.05)
    block = out[(out["muscle"] == "biceps") & (out["metric"] == "rmse")]
    wide = metrics[metrics["level"] == "participant"].query("muscle == 'biceps'").pivot(
        index="participant", columns="criterion", values="rmse")
    ref = stats.friedmanchisquare(wide[J1], wide[HILL[0]], wide[HILL[3]])
    omnibus = block[block["test"] == "friedman"].iloc[0]
    assert omnibus["statistic"] == pytest.approx(ref.statistic, rel=1e-12)
    assert omnibus["p_value"] == pytest.approx(ref.pvalue, rel=1e-12)
    assert omnibus["df"] == 2 and omnibus["n_participants"] == 8
    pairs = block[block["test"] == "wilcoxon"]
    assert len(pairs) == 3
    raw = []
    for _, row in pairs.iterrows():
        w = stats.wilcoxon(wide[row["criterion_b"]], wide[row["criterion_a"]])
        assert row["p_value"] == pytest.approx(w.pvalue, rel=1e-12)
        assert row["estimate"] == pytest.approx(np.median(wide[row["criterion_b"]] - wide[row["criterion_a"]]))
        raw.append(w.pvalue)
    order = np.argsort(raw)
    holm = np.empty(3)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (3 - rank) * raw[i]))
        holm[i] = running
    assert pairs["p_holm"].to_numpy() == pytest.approx(holm)
    assert (pairs["significant"] == (pairs["p_holm"] < 0.05)).all()
    # RMSE rises by 0.01 per criterion in every participant: the omnibus test must see it.
    assert omnibus["significant"]



def test_two_criteria_give_a_single_wilcoxon_comparison():
    metrics = participant_metrics()
    metrics = metrics[metrics["criterion"] != HILL[3]]
    out = criteria_tests(metrics, method="friedman", metric_columns=("rmse",))
    block = out[out["muscle"] == "biceps"]
    assert np.isnan(block[block["test"] == "friedman"]["p_value"].iloc[0])
    pair = block[block["test"] == "wilcoxon"].iloc[0]
    wide = metrics[metrics["level"] == "participant"].query("muscle == 'biceps'").pivot(
        index="participant", columns="criterion", values="rmse")
    assert pair["p_holm"] == pytest.approx(stats.wilcoxon(wide[HILL[0]], wide[J1]).pvalue)



def test_friedman_with_incomplete_participant_uses_complete_cases():
    metrics = participant_metrics()
    drop = (metrics["participant"] == "P3") & (metrics["criterion"] == HILL[0]) & (metrics["muscle"] == "biceps")
    metrics.loc[drop, "rmse"] = np.nan
    out = criteria_tests(metrics, method="friedman")
    omnibus = out[(out["muscle"] == "biceps") & (out["metric"] == "rmse") & (out["test"] == "friedman")].iloc[0]
    assert omnibus["n_participants"] == 7



def test_criterion_undefined_for_everyone_is_left_out_not_every_participant():
    metrics = participant_metrics()
    metrics.loc[metrics["criterion"] == HILL[0], "pearson_r"] = np.nan  # e.g. a silent muscle at k = 1
    out = criteria_tests(metrics, method="friedman", metric_columns=("pearson_r",))
    block = out[out["muscle"] == "biceps"]
    assert block["n_participants"].eq(8).all()
    assert (block["test"] == "wilcoxon").sum() == 1
    assert block["note"].str.contains("left out .*hill_langmuir_k1").all()



def test_mixedlm_fixed_effects_equal_mean_differences_in_a_balanced_design():
    metrics = participant_metrics(n=10)
    out = criteria_tests(metrics, method="mixedlm", metric_columns=("rmse",), alpha=0.05)
    block = out[out["muscle"] == "triceps"]
    wide = metrics[metrics["level"] == "participant"].query("muscle == 'triceps'").pivot(
        index="participant", columns="criterion", values="rmse")
    coefs = block[block["test"] == "mixedlm"].set_index("criterion_b")
    assert set(coefs["criterion_a"]) == {J1}
    for criterion in (HILL[0], HILL[3]):
        # Balanced, complete data with a random intercept: GLS = OLS, the coefficient is the mean difference.
        assert coefs.loc[criterion, "estimate"] == pytest.approx((wide[criterion] - wide[J1]).mean(), abs=1e-6)
    lrt = block[block["test"] == "mixedlm_lrt"].iloc[0]
    assert lrt["df"] == 2 and lrt["significant"]
    assert coefs["p_holm"].to_numpy() == pytest.approx(holm_adjust(coefs["p_value"].to_numpy()))



def test_criteria_tests_refuses_unknown_method_and_cohort_only_tables():
    metrics = participant_metrics()
    with pytest.raises(ValueError, match="comparison.repeated_measures"):
        criteria_tests(metrics, method="anova")
    with pytest.raises(ValueError, match="no level == 'participant' rows"):
        criteria_tests(metrics[metrics["level"] == "cohort"], method="friedman")


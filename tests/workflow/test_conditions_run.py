"""Conditions end to end, in the shared cohorts run (tests/pipelines.py): the synthetic cohort 'loads' has
two conditions of the same recordings, light (0 kg) and heavy (2.27 kg), each run as a cohort of its own
with its model, and the page report/loads/conditions.html compares them within participants."""

from __future__ import annotations

import pandas as pd
import pytest

from tests.pipelines import LOAD_KG, LOADS

pytestmark = pytest.mark.slow


def test_each_condition_has_its_own_report_model_claims_and_prediction_against_its_emg(cohorts_run):
    work = cohorts_run.work
    assert not [p for p in cohorts_run.failed_outputs() if f"/{LOADS}" in p]
    claims = {}
    for condition, kg in LOAD_KG.items():
        r = work / f"results/{LOADS}@{condition}"
        assert f"hand load {kg:g} kg" in (work / f"report/{LOADS}@{condition}/index.html").read_text()
        assert (r / "figures/fig5_prediction_vs_emg.png").exists()
        claims[condition] = pd.read_csv(r / "comparison/claims.csv").set_index("claim")
    # The heavier load needs more flexor activity: the claims' numbers are each condition's own.
    assert claims["light"].loc["C2", "value"] != claims["heavy"].loc["C2", "value"]
    versus = pd.read_csv(work / f"results/{LOADS}/conditions/predictions.csv")
    k4 = versus[(versus["criterion"] == "hill_langmuir_k4") & (versus["muscle"] == "biceps")].set_index("condition")
    assert k4.loc["heavy", "predicted_cycle_mean"] > 1.5 * k4.loc["light", "predicted_cycle_mean"]
    # The same recordings in both conditions: the same EMG beside two predictions.
    assert k4.loc["heavy", "emg_cycle_mean"] == pytest.approx(k4.loc["light", "emg_cycle_mean"], rel=1e-9)


def test_each_conditions_uncertainty_draws_perturb_its_own_model(cohorts_run):
    """The uncertainty stage of a condition perturbs the condition's model (its hand load), not the
    configured one: the draws of the heavy condition need more biceps than those of the light one."""
    work = cohorts_run.work
    median = {}
    for condition in LOAD_KG:
        results = work / f"results/{LOADS}@{condition}/uncertainty"
        draws = pd.read_csv(results / "chunks/0/activations.csv")
        k4 = draws[(draws["criterion"] == "hill_langmuir_k4") & (draws["muscle"] == "biceps")]
        # Chunk 0 holds its share of the propagation draws (the design deals them to the chunks in turn).
        design = pd.read_csv(results / "design.csv")
        assert len(k4) == ((design["chunk"] == 0) & (design["design"] == "propagation")).sum() >= 8
        median[condition] = k4.drop(columns=["draw", "criterion", "muscle"]).mean(axis=1).median()
    # The nominal predictions differ by more than 1.5x (the test above); so do the draws' medians.
    assert median["heavy"] > 1.5 * median["light"], median


def test_the_conditions_are_compared_within_participants_on_their_page(cohorts_run):
    work = cohorts_run.work
    tests = pd.read_csv(work / f"results/{LOADS}/conditions/tests.csv")
    wilcoxon = tests[tests["test"] == "wilcoxon"].set_index(["muscle", "quantity"])
    assert set(wilcoxon["n_participants"]) == {3}
    # Same EMG in both conditions: identical in every participant; the RMSE against it differs with the model.
    assert wilcoxon.loc[("biceps", "emg_cycle_mean"), "note"] == "identical in every participant"
    assert wilcoxon.loc[("biceps", "rmse:hill_langmuir_k4"), "estimate"] != 0
    page = (work / f"report/{LOADS}/conditions.html").read_text()
    assert all(f"../{LOADS}@{c}/index.html" in page for c in LOAD_KG)
    assert "Between conditions, within participants" in page and "data:image/png;base64," in page

"""Muscles without EMG (not in the cohort's channel_map, or not recorded for some participants): the
model still predicts every muscle, the comparison covers the muscles with EMG, and a claim that needs a
missing muscle's EMG is "not testable: no <muscle> EMG" instead of an error."""

from __future__ import annotations

import numpy as np
import pandas as pd

from elbowsim.compare.claim_checks import emg_participant_counts
from elbowsim.compare.claims import muscles_with_emg, paper_claims
from elbowsim.compare.metrics import comparison_metrics
from elbowsim.compare.statistics import criteria_tests
from tests.compare.helpers import EMG_MEANS, SETTINGS, activation_table, claims_curves, emg_tables


def _without(muscle: str) -> dict[str, np.ndarray]:
    return {m: v for m, v in EMG_MEANS.items() if m != muscle}


def _claims(acts: pd.DataFrame, summary: pd.DataFrame, cohort: pd.DataFrame) -> pd.DataFrame:
    metrics = comparison_metrics(acts, summary, cohort, **SETTINGS)
    return paper_claims(acts, cohort, metrics[metrics["level"] == "cohort"]).set_index("claim")


def test_a_cohort_without_triceps_emg_reports_c4_not_testable_and_keeps_the_other_claims():
    # Before: C4 raised "metrics table lacks cohort rows for criterion 'hill_langmuir_k4' ... 'triceps'"
    # when the metrics had no triceps rows although the EMG summary listed triceps.
    acts = activation_table(claims_curves())
    full = _claims(acts, *emg_tables(EMG_MEANS, n_participants=3))
    summary, cohort = emg_tables(_without("triceps"), n_participants=3)
    metrics = comparison_metrics(acts, summary, cohort, **SETTINGS)
    assert set(metrics["muscle"]) == {"biceps", "brachioradialis"}
    assert set(acts["muscle"]) == {"biceps", "brachioradialis", "triceps"}  # the model still predicts it
    out = paper_claims(acts, cohort, metrics[metrics["level"] == "cohort"]).set_index("claim")
    assert pd.isna(out.loc["C4", "holds"])
    assert out.loc["C4", "value"].startswith("not testable: no triceps EMG")
    assert out.loc[["C1", "C2", "C3"], "value"].tolist() == full.loc[["C1", "C2", "C3"], "value"].tolist()
    assert out.loc[["C1", "C2", "C3"], "holds"].tolist() == [True, True, True]


def test_metrics_without_a_muscle_that_the_cohort_summary_has_make_c4_not_testable_not_an_error():
    acts = activation_table(claims_curves())
    summary, cohort = emg_tables(EMG_MEANS, n_participants=3)
    metrics = comparison_metrics(acts, summary, cohort, **SETTINGS)
    cohort_rows = metrics[(metrics["level"] == "cohort") & (metrics["muscle"] != "triceps")]
    out = paper_claims(acts, cohort, cohort_rows).set_index("claim")
    assert out.loc["C4", "value"].startswith("not testable: no triceps EMG")


def test_c2_and_c3_are_about_the_model_and_stay_testable_without_brachioradialis_emg():
    acts = activation_table(claims_curves())
    out = _claims(acts, *emg_tables(_without("brachioradialis"), n_participants=3))
    assert out.loc[["C1", "C2", "C3"], "holds"].tolist() == [True, True, True]
    assert out.loc["C4", "value"].startswith("not testable: no brachioradialis EMG")


def test_a_muscle_that_is_not_modelled_is_named_with_the_key_to_set():
    curves = {c: {m: a for m, a in per.items() if m != "brachioradialis"} for c, per in claims_curves().items()}
    acts = activation_table(curves)
    out = _claims(acts, *emg_tables(EMG_MEANS, n_participants=3))
    for claim in ("C2", "C3", "C4"):
        assert out.loc[claim, "value"] == ("not testable: brachioradialis not modelled; add it to "
                                           "model.active_muscles")
    assert out.loc["C1", "holds"]


def _partial_coverage() -> tuple[pd.DataFrame, pd.DataFrame]:
    """Three participants; P00 has no triceps rows (not recorded for that participant)."""
    summary, _ = emg_tables(EMG_MEANS, n_participants=3, noise=0.01)
    summary = summary[~((summary["participant"] == "P00") & (summary["muscle"] == "triceps"))]
    g = summary.groupby(["time_s", "muscle"], as_index=False)
    cohort = g.agg(mean=("mean", "mean"), sd=("mean", "std"), n_participants=("participant", "nunique"))
    return summary, cohort


def test_a_muscle_recorded_for_some_participants_is_compared_over_those_with_n_per_muscle():
    acts = activation_table(claims_curves())
    summary, cohort = _partial_coverage()
    metrics = comparison_metrics(acts, summary, cohort, **SETTINGS)
    part = metrics[metrics["level"] == "participant"]
    per_muscle = part.groupby("muscle")["participant"].nunique().to_dict()
    assert per_muscle == {"biceps": 3, "brachioradialis": 3, "triceps": 2}
    assert "P00" not in set(part.loc[part["muscle"] == "triceps", "participant"])
    assert emg_participant_counts(cohort) == {"biceps": 3, "brachioradialis": 3, "triceps": 2}
    tests = criteria_tests(metrics)
    friedman = tests[(tests["test"] == "friedman") & (tests["metric"] == "rmse")].set_index("muscle")
    assert friedman["n_participants"].to_dict() == {"biceps": 3, "brachioradialis": 3, "triceps": 2}
    c4 = paper_claims(acts, cohort, metrics[metrics["level"] == "cohort"]).set_index("claim").loc["C4"]
    assert not pd.isna(c4["holds"])
    assert c4["value"].endswith("EMG of biceps n = 3, brachioradialis n = 3, triceps n = 2")
    # The cohort-mean triceps curve is the mean of the two participants who have it.
    two = summary[summary["muscle"] == "triceps"].groupby("time_s")["mean"].mean().to_numpy()
    assert np.allclose(cohort[cohort["muscle"] == "triceps"].sort_values("time_s")["mean"], two)


def test_muscles_with_emg_ignores_all_nan_curves_and_metrics_of_another_method():
    _, cohort = emg_tables(EMG_MEANS, n_participants=2)
    cohort = cohort.assign(mean=cohort["mean"].where(cohort["muscle"] != "triceps"))
    assert muscles_with_emg(cohort) == ["biceps", "brachioradialis"]
    metrics = pd.DataFrame({"level": "cohort", "muscle": ["biceps"], "method": "slsqp"})
    assert muscles_with_emg(cohort, metrics, "global") == ["biceps", "brachioradialis"]
    assert muscles_with_emg(cohort, metrics, "slsqp") == ["biceps"]


def test_an_all_nan_emg_curve_gives_no_metric_rows_instead_of_nan_ones():
    acts = activation_table(claims_curves())
    summary, cohort = emg_tables(EMG_MEANS, n_participants=3)
    unrecorded = (summary["participant"] == "P01") & (summary["muscle"] == "triceps")
    summary.loc[unrecorded, "mean"] = np.nan
    metrics = comparison_metrics(acts, summary, cohort, **SETTINGS)
    part = metrics[metrics["level"] == "participant"]
    assert sorted(part.loc[part["muscle"] == "triceps", "participant"].unique()) == ["P00", "P02"]
    assert part["rmse"].notna().all()

"""The inference stage on the bundled REAL cohort (the shared ``real_run``): the cohorts are read from the
scenario's configuration (one cohort per grip, or one cohort with a condition per grip), never by name."""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd
import pytest
import yaml
from bs4 import BeautifulSoup

from tests.pipelines import REAL_SCENARIO

pytestmark = pytest.mark.slow


def real_cohorts(work: Path) -> list[str]:
    """The cohorts the scenario runs: each of its run_cohorts, or that cohort's condition cohorts."""
    names = yaml.safe_load((work / REAL_SCENARIO).read_text())["run_cohorts"]
    out = []
    for name in names:
        conditions = sorted(p.name for p in (work / "results").glob(f"{name}@*") if p.is_dir())
        out += conditions or [name]
    return out


def test_every_real_cohort_has_its_inference_tables_and_report_section(real_run):
    work = real_run.work
    cohorts = real_cohorts(work)
    assert len(cohorts) == 2  # one per grip
    for cohort in cohorts:
        r = work / "results" / cohort / "inference"
        grid = pd.read_csv(r / "grid_solver.csv")
        assert (grid["status"] == "certified").all()
        fit = pd.read_csv(r / "fit.csv").set_index("participant")
        assert len(fit) == 7 and 0.5 <= fit.loc["all", "k_hat"] <= 6.0  # six participants and the cohort
        held = pd.read_csv(r / "out_of_sample.csv")
        # Biceps and brachioradialis recorded, no triceps: held-out rows for the two flexors only.
        assert set(held["muscle"]) == {"biceps", "brachioradialis"}
        assert held.groupby(["muscle", "criterion"])["participant"].nunique().eq(6).all()
        ceiling = pd.read_csv(r / "ceiling_summary.csv").set_index("muscle")
        assert not ceiling.loc["triceps", "has_emg"] and ceiling.loc[["biceps", "brachioradialis"], "has_emg"].all()
        text = re.sub(r"\s+", " ", BeautifulSoup((work / "report" / cohort / "index.html").read_text(),
                                                   "html.parser").get_text(" "))
        assert "Which criterion explains the EMG" in text and "Out of sample" in text
        assert "triceps not recorded: its target is 0" in text


def test_the_real_grips_are_each_predicted_from_the_other(real_run):
    """Leave one condition out on the two-grip cohort: every grip predicted from the delays, k and each
    participant's gain fitted on the other grip, and shown on the cohort's conditions page."""
    work = real_run.work
    names = yaml.safe_load((work / REAL_SCENARIO).read_text())["run_cohorts"]
    with_conditions = [n for n in names if (work / "results" / n / "conditions").is_dir()]
    assert with_conditions, "the real scenario runs no cohort with conditions"
    for name in with_conditions:
        grips = sorted(p.name.split("@", 1)[1] for p in (work / "results").glob(f"{name}@*"))
        held = pd.read_csv(work / "results" / name / "conditions" / "out_of_condition.csv")
        assert sorted(held["condition"].unique()) == grips
        for grip in grips:
            part = held[held["condition"] == grip]
            assert set(part["fitted_on"]) == {" ".join(g for g in grips if g != grip)}
            # The same six participants in both grips: every gain is the participant's own, from the other grip.
            assert set(part["gain_from"]) == {"own other conditions"}
            assert part.groupby(["muscle", "criterion"])["participant"].nunique().eq(6).all()
            assert set(part["muscle"]) == {"biceps", "brachioradialis"}
        fitted = held[held["criterion"] == "fitted_k"]
        assert fitted["k"].between(0.5, 6.0).all() and fitted["delay_s"].between(0.01, 0.1).all()
        summary = pd.read_csv(work / "results" / name / "conditions" / "out_of_condition_summary.csv")
        assert (summary.groupby(["condition", "muscle"])["rmse_rank"].min() == 1).all()
        page = re.sub(r"\s+", " ", BeautifulSoup((work / "report" / name / "conditions.html").read_text(),
                                                  "html.parser").get_text(" "))
        assert "Each condition predicted from the others" in page and "fitted k" in page

"""Per-participant set-up from the participants sheet: overrides, and the anthropometrics a model uses
(measured, or assumed by the cohort's anthropometrics_fallback), with the refusals."""

from pathlib import Path

import numpy as np
import pytest

from elbowsim.io.participants import (
    CONFIGURED,
    MEASURED,
    MISSING,
    Overrides,
    anthropometrics_table,
    cohort_mean_source,
    cohort_model_anthropometrics,
    events_path,
    participant_overrides,
    resolved_anthropometrics,
)
from elbowsim.io.sheets import SheetError, read_participants

KEY = "cohorts.c.anthropometrics_fallback"
SHEET = ("participant,age_years,sex,height_m,mass_kg,dominant_arm,muscles,segmentation,events_file,hand_load_kg,"
         "n_cycles\n"
         "P01,30,f,1.70,60,right,,,,,\n"
         "P02,NA,,NA,,left,biceps;brachioradialis,envelope,ev/P02.csv,2,8\n"
         "P03,40,m,1.80,90,right,,,,,\n")


@pytest.fixture
def people(tmp_path):
    path = tmp_path / "participants.csv"
    path.write_text(SHEET)
    return read_participants(path)


def test_overrides_are_read_and_empty_cells_mean_the_cohort_value(people):
    assert participant_overrides(people, "P01") == Overrides()
    assert participant_overrides(people, "P02") == Overrides(muscles=("biceps", "brachioradialis"),
                                                             segmentation="envelope", events_file="ev/P02.csv",
                                                             hand_load_kg=2.0, n_cycles=8)
    own = participant_overrides(people, "P02")
    assert Overrides.from_dict(own.as_dict()) == own and own.as_dict()["muscles"] == ["biceps", "brachioradialis"]
    assert Overrides.from_dict(Overrides().as_dict()) == Overrides()
    assert events_path("ev/P02.csv", Path("/data/raw")) == Path("/data/raw/ev/P02.csv")
    assert events_path("/elsewhere/e.csv", Path("/data/raw")) == Path("/elsewhere/e.csv")


def test_measured_values_are_used_as_they_are(people):
    table, problems = anthropometrics_table(people, None, sheet="p.csv", key=KEY)
    assert problems == []  # nobody's own model needs P02's values
    row = table.set_index("participant").loc["P01"]
    assert (row["height_m"], row["height_source"], row["mass_kg"], row["mass_source"]) == (1.70, MEASURED, 60.0,
                                                                                              MEASURED)
    p02 = table.set_index("participant").loc["P02"]
    assert np.isnan(p02["height_m"]) and p02["height_source"] == MISSING


def test_cohort_mean_fallback_is_the_mean_of_the_measured_only(people):
    table = resolved_anthropometrics(people, {"height_m": "cohort_mean", "mass_kg": "cohort_mean"}, sheet="p.csv",
                                     key=KEY, needed=["P02"])
    p02 = table.set_index("participant").loc["P02"]
    assert p02["height_m"] == pytest.approx((1.70 + 1.80) / 2) and p02["mass_kg"] == pytest.approx(75.0)
    assert p02["height_source"] == p02["mass_source"] == cohort_mean_source(2) == "assumed: cohort mean of 2 measured"


def test_a_configured_fallback_value_is_used_and_labelled(people):
    table = resolved_anthropometrics(people, {"height_m": 1.75, "mass_kg": 70}, sheet="p.csv", key=KEY,
                                     needed=["P02"])
    p02 = table.set_index("participant").loc["P02"]
    assert (p02["height_m"], p02["height_source"], p02["mass_kg"], p02["mass_source"]) == (1.75, CONFIGURED, 70.0,
                                                                                              CONFIGURED)
    assert CONFIGURED == "assumed: configured value"


def test_a_missing_value_a_model_needs_is_refused_naming_line_column_and_key(people):
    with pytest.raises(SheetError) as info:
        resolved_anthropometrics(people, None, sheet="p.csv", key=KEY, needed=["P02"])
    text = str(info.value)
    assert ("p.csv line 3, column 'height_m': participant P02 has no height_m and its own model needs it; fill the "
            f"cell, or set {KEY}.height_m to cohort_mean or a value") in text
    assert "p.csv line 3, column 'mass_kg'" in text
    # A fallback for the height alone still leaves the mass refused.
    with pytest.raises(SheetError, match="column 'mass_kg'"):
        resolved_anthropometrics(people, {"height_m": "cohort_mean"}, sheet="p.csv", key=KEY, needed=["P02"])


def test_cohort_mean_with_nothing_measured_is_refused(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text("participant,height_m,mass_kg\nP01,,60\nP02,NA,70\n")
    people = read_participants(path)
    with pytest.raises(SheetError, match=f"no participant has a measured height_m to average; give {KEY}.height_m "
                                         "a number instead of cohort_mean"):
        resolved_anthropometrics(people, {"height_m": "cohort_mean"}, sheet="p.csv", key=KEY)


def test_the_cohort_model_averages_the_measured_values_only(people):
    table = resolved_anthropometrics(people, {"height_m": 2.4, "mass_kg": 250}, sheet="p.csv", key=KEY)
    used = cohort_model_anthropometrics(table, sheet="p.csv", key=KEY)
    # P02's assumed 2.4 m and 250 kg must not move the cohort's model.
    assert used["height_m"] == pytest.approx(1.75) and used["mass_kg"] == pytest.approx(75.0)
    assert used["n_measured_height_m"] == 2 and used["height_m_source"] == "mean of 2 measured"


def test_the_cohort_model_with_nothing_measured_takes_the_configured_value_or_refuses(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text("participant,height_m,mass_kg\nP01,,60\nP02,NA,80\n")
    people = read_participants(path)
    table = resolved_anthropometrics(people, {"height_m": 1.72}, sheet="p.csv", key=KEY)
    used = cohort_model_anthropometrics(table, sheet="p.csv", key=KEY)
    assert used["height_m"] == 1.72 and used["height_m_source"] == CONFIGURED and used["mass_kg"] == 70.0
    with pytest.raises(SheetError, match=f"the cohort-mean model has none; fill the column or set {KEY}.height_m"):
        cohort_model_anthropometrics(resolved_anthropometrics(people, None, sheet="p.csv", key=KEY), sheet="p.csv",
                                     key=KEY)


def test_a_participants_own_model_takes_its_resolved_values_and_sources(people):
    from elbowsim.io.participants import participant_model_anthropometrics

    table = resolved_anthropometrics(people, {"height_m": 1.75, "mass_kg": 70}, sheet="p.csv", key=KEY,
                                     needed=["P02"])
    own = participant_model_anthropometrics(table, "P02")
    assert own == {"n_participants": 1, "height_m": 1.75, "height_m_source": CONFIGURED, "n_measured_height_m": 0,
                   "mass_kg": 70.0, "mass_kg_source": CONFIGURED, "n_measured_mass_kg": 0}
    measured = participant_model_anthropometrics(table, "P01")
    assert measured["height_m_source"] == MEASURED and measured["n_measured_height_m"] == 1

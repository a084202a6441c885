"""The cohort's set-up tables: muscle coverage (who has EMG of which muscle) and the segmentation rows, and
a participant's own settings from the participants sheet."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from elbowsim.emg.settings import ChannelRef, EmgSettings
from elbowsim.emg.setup import muscle_coverage, recorded_muscles, segmentation_table, usable_muscles
from elbowsim.io.participants import Overrides
from elbowsim.io.sheets import read_participants

MAP = {"biceps": ChannelRef("A", "EMG_CH1_24BIT"), "brachioradialis": ChannelRef("A", "EMG_CH2_24BIT"),
       "triceps": ChannelRef("B", "EMG_CH1_24BIT")}
SETTINGS = EmgSettings(sampling_rate_hz=256.0, channel_map=MAP, segmentation="motion",
                       motion_channel=ChannelRef("A", "Accel_LN_X"))


def test_for_participant_applies_every_override_and_keeps_the_rest():
    own = SETTINGS.for_participant(Overrides(muscles=("triceps", "biceps"), segmentation="events",
                                             events_file="ev/P02.csv", n_cycles=7), Path("/lab/raw"))
    assert own.muscles == ("biceps", "triceps")  # the channel map's order
    assert (own.segmentation, own.events_file, own.n_cycles) == ("events", "/lab/raw/ev/P02.csv", 7)
    assert own.motion_channel == SETTINGS.motion_channel and own.cycle_period_s == SETTINGS.cycle_period_s
    assert SETTINGS.for_participant(Overrides(), Path("/x")) == SETTINGS
    with pytest.raises(ValueError, match=r"\['anconeus'\] are not in cohorts.<cohort>.channel_map"):
        SETTINGS.for_participant(Overrides(muscles=("anconeus",)), Path("/x"))


def test_muscle_coverage_counts_recorded_and_usable_and_names_who_lacks_it(tmp_path):
    sheet = tmp_path / "p.csv"
    sheet.write_text("participant,muscles\nP01,\nP02,biceps;brachioradialis\nP03,\nP04,\n")
    people = read_participants(sheet)
    recorded = recorded_muscles(SETTINGS, people, ["P01", "P02", "P03", "P04"], tmp_path)
    assert recorded["P02"] == ("biceps", "brachioradialis") and recorded["P01"] == tuple(MAP)
    usable = {"P01": ("biceps", "brachioradialis", "triceps"), "P02": ("biceps", "brachioradialis"),
              "P03": ("biceps", "brachioradialis"),  # its triceps channel was flat: no finite mean
              "P04": None}  # unusable
    table = muscle_coverage(["biceps", "brachioradialis", "triceps", "brachialis"], recorded, usable)
    rows = table.set_index("muscle")
    assert rows.loc["triceps"].tolist() == [3, 1, "P02;P03"]
    assert rows.loc["biceps"].tolist() == [4, 3, ""]
    assert rows.loc["brachialis"].tolist() == [0, 0, "P01;P02;P03"]  # in the model, in no channel map


def test_usable_muscles_are_those_with_a_finite_mean():
    summary = pd.DataFrame({"participant": "P01", "muscle": ["biceps"] * 2 + ["triceps"] * 2,
                            "mean": [0.1, 0.2, np.nan, np.nan]})
    assert usable_muscles(summary) == ("biceps",)
    assert usable_muscles(summary.iloc[:0]) == ()


def test_a_participant_refused_before_its_cycles_gets_a_row_without_a_period():
    done = pd.DataFrame([{"participant": "P01", "trial": "FlexExt", "method": "motion", "period_s": 1.97,
                          "period_source": "estimated", "estimated_period_s": 1.97, "periodicity_score": 0.9,
                          "configured_period_s": 2.0, "n_cycles_expected": 10, "n_cycles_found": 10}])
    empty = done.iloc[:0]
    table = segmentation_table([done, empty], [{"participant": "P01"}, {"participant": "P02"}],
                               {"P01": SETTINGS, "P02": SETTINGS.for_participant(Overrides(n_cycles=8), Path("."))})
    assert table["participant"].tolist() == ["P01", "P02"]
    p02 = table.iloc[1]
    assert p02["period_source"] == "none" and np.isnan(p02["period_s"]) and p02["n_cycles_expected"] == 8
    assert p02["n_cycles_found"] == 0 and p02["method"] == "motion"

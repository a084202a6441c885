"""Unusable participants are recorded with their reason and left out of the aggregates, never silently."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from elbowsim.emg import chain, cycles, participant, trial
from elbowsim.emg.cohort import (
    TABLE_NAMES,
    ParticipantOutcome,
    concat_usable,
    exclusions_table,
    in_means,
    process_participant_outcome,
    qc_summary,
    write_status,
)
from elbowsim.emg.participant import TABLE_COLUMNS
from elbowsim.emg.settings import EmgSettings
from elbowsim.emg.status import read_status, unusable_message
from elbowsim.io import recording, timebase
from elbowsim.io.sheets import read_trials

ROOT = Path(__file__).resolve().parents[2]
HOSTILE = ROOT / "data" / "raw" / "demo-hostile"


def test_exclusions_list_unusable_and_unlisted_participants():
    statuses = [{"participant": "A", "usable": True, "reason": ""},
                {"participant": "B", "usable": False, "reason": "no MVC trial for triceps"}]
    sheet = pd.DataFrame({"participant": ["A", "B", "C"]})
    table = exclusions_table(statuses, sheet, processed=["A", "B"])
    assert table.to_dict("records") == [
        {"participant": "B", "reason": "no MVC trial for triceps"},
        {"participant": "C", "reason": "no trials listed in the trials sheet"},
    ]


def test_qc_summary_lists_each_exclusion_with_its_reason():
    qc = pd.DataFrame({"participant": ["A", "C"], "muscle": ["biceps", "biceps"], "problems": ["", "clipping"]})
    exclusions = pd.DataFrame({"participant": ["B"], "reason": ["no MVC trial for triceps"]})
    table = qc_summary(qc, exclusions)
    assert table["participant"].tolist() == ["A", "B", "C"]
    assert table["excluded"].tolist() == [False, True, False]
    assert table.loc[1, "problems"] == "EXCLUDED from the cohort results: no MVC trial for triceps"


def test_concat_usable_drops_unusable_and_refuses_an_empty_cohort():
    a = pd.DataFrame({"participant": ["A"], "x": [1.0]})
    b = pd.DataFrame({"participant": ["B"], "x": [2.0]})
    ok, bad = {"usable": True}, {"usable": False}
    assert concat_usable([a, b], [ok, bad])["participant"].tolist() == ["A"]
    with pytest.raises(ValueError, match="no participant of this cohort has usable EMG"):
        concat_usable([a, b], [bad, bad])


def test_status_round_trip(tmp_path):
    outcome = ParticipantOutcome("P01", False, {}, reason="broken", warnings=["w"])
    write_status(outcome, tmp_path / "s.json")
    assert read_status(tmp_path / "s.json") == {"participant": "P01", "usable": False, "reason": "broken",
                                                "warnings": ["w"], "left_out": ""}
    assert unusable_message(read_status(tmp_path / "s.json"), "lab") == (
        "participant P01 of cohort lab is unusable and was excluded from the cohort results: broken")
    write_status(ParticipantOutcome("P02", True, {}), tmp_path / "ok.json")
    assert unusable_message(read_status(tmp_path / "ok.json"), "lab") is None


def test_the_status_module_imports_neither_numpy_nor_pandas():
    """The per-participant check job reads only the status file: it need not pay for numpy and pandas."""
    import subprocess
    import sys

    code = "import sys, elbowsim.emg.status; print(sorted({'numpy', 'pandas'} & set(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_a_participant_left_out_by_the_policy_is_listed_and_kept_out_of_the_tables():
    a = pd.DataFrame({"participant": ["A"], "x": [1.0]})
    b = pd.DataFrame({"participant": ["B"], "x": [2.0]})
    statuses = [{"participant": "A", "usable": True, "reason": "", "left_out": ""},
                {"participant": "B", "usable": True, "reason": "", "left_out": "channels look swapped"}]
    assert [in_means(s) for s in statuses] == [True, False]
    assert concat_usable([a, b], statuses)["participant"].tolist() == ["A"]
    people = pd.DataFrame({"participant": ["A", "B"]})
    assert exclusions_table(statuses, people, ["A", "B"]).to_dict("records") == [
        {"participant": "B", "reason": "channels look swapped"}]
    assert in_means({"usable": True})  # a status written before the key existed


@pytest.mark.skipif(not HOSTILE.exists(), reason="the hostile demo cohort is not in this checkout")
def test_missing_mvc_trial_makes_the_participant_unusable_with_the_reason():
    config = yaml.safe_load((ROOT / "config/scenarios/hostile.yaml").read_text())["cohorts"]["demo-hostile"]
    emg = yaml.safe_load((ROOT / "config/config.yaml").read_text())["emg"]
    settings = EmgSettings.from_config(emg, config, cohort_name="demo-hostile")
    trials = read_trials(HOSTILE / "trials.csv", HOSTILE)
    model_time = np.linspace(0, 2, 201)
    outcome = process_participant_outcome("H05", trials[trials["participant"] == "H05"], HOSTILE, settings,
                                          model_time)
    assert not outcome.usable
    assert "H05" in outcome.reason and "triceps" in outcome.reason
    assert all(list(outcome.tables[name].columns) == list(TABLE_COLUMNS[name]) for name in TABLE_NAMES)
    assert all(len(t) == 0 for t in outcome.tables.values())
    good = process_participant_outcome("H01", trials[trials["participant"] == "H01"], HOSTILE, settings,
                                       model_time)
    assert good.usable and len(good.tables["summary"]) == 201 * 3


def _hostile_h01():
    config = yaml.safe_load((ROOT / "config/scenarios/hostile.yaml").read_text())["cohorts"]["demo-hostile"]
    emg = yaml.safe_load((ROOT / "config/config.yaml").read_text())["emg"]
    settings = EmgSettings.from_config(emg, config, cohort_name="demo-hostile")
    trials = read_trials(HOSTILE / "trials.csv", HOSTILE)
    return trials[trials["participant"] == "H01"], settings, np.linspace(0, 2, 201)


@pytest.mark.skipif(not HOSTILE.exists(), reason="the hostile demo cohort is not in this checkout")
def test_a_damaged_export_makes_the_participant_unusable_naming_the_file(tmp_path):
    rows, settings, model_time = _hostile_h01()
    for file in rows["file"]:
        target = tmp_path / file
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes((HOSTILE / file).read_bytes())
    damaged = tmp_path / rows["file"].iloc[-1]
    damaged.write_bytes(b"this is not a Shimmer export\n")
    outcome = process_participant_outcome("H01", rows, tmp_path, settings, model_time)
    assert not outcome.usable
    assert str(damaged) in outcome.reason and "no Shimmer header" in outcome.reason


@pytest.mark.skipif(not HOSTILE.exists(), reason="the hostile demo cohort is not in this checkout")
@pytest.mark.parametrize("error", [recording.ShimmerFormatError, timebase.TimebaseError,
                                   trial.TrialAssemblyError, cycles.SegmentationError, participant.EmgDataError,
                                   chain.SignalError])
def test_each_data_error_makes_the_participant_unusable(monkeypatch, error):
    rows, settings, model_time = _hostile_h01()

    def broken(*args, **kwargs):
        raise error("the signal cannot be used")

    monkeypatch.setattr(chain, "filtered", broken)
    outcome = process_participant_outcome("H01", rows, HOSTILE, settings, model_time)
    assert not outcome.usable
    assert outcome.reason.startswith("participant H01, trial MVC-biceps: the signal cannot be used")


@pytest.mark.skipif(not HOSTILE.exists(), reason="the hostile demo cohort is not in this checkout")
@pytest.mark.parametrize("error", [KeyError, TypeError, ValueError, IndexError])
def test_a_bug_fails_loudly_instead_of_marking_the_participant_unusable(monkeypatch, error):
    rows, settings, model_time = _hostile_h01()

    def buggy(*args, **kwargs):
        raise error("a programming error")

    monkeypatch.setattr(chain, "envelope_from_filtered", buggy)
    with pytest.raises(error, match="a programming error") as raised:
        process_participant_outcome("H01", rows, HOSTILE, settings, model_time)
    assert raised.type is error  # not re-wrapped with participant context as if it were bad data
    assert raised.traceback[-1].name == "buggy"

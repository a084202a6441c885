"""What would fail a job is refused before any job: the sheets, the configuration and the exports'
header lines, checked once (``elbowsim.preflight``, ``elbowsim.config``, ``elbowsim.io.sheets``)."""

from __future__ import annotations

import copy
import re

import pandas as pd
import pytest

from elbowsim.config import ConfigError, validate_config
from elbowsim.io.sheets import SheetError, read_participants, read_trials
from elbowsim.preflight import PreflightError, _channels, header_channels, preflight
from tests.hostile.corpus import TASK_A, copy_cohort, demo_config, read_rows, write_rows


def _preflight(cohort, **block_changes):
    config = demo_config()
    config["cohorts"] = {"h": {**cohort.block, **block_changes}}
    preflight(config, {"h": cohort.sheets()}, ["h"])


def _trials(cohort):
    return pd.read_csv(cohort.trials_csv, dtype=str, keep_default_na=False)


def test_the_demo_copy_passes(tmp_path):
    _preflight(copy_cohort(tmp_path / "raw", ("P01", "P02")))


def test_a_channel_absent_from_the_exports_is_refused_naming_every_file(tmp_path):
    cohort = copy_cohort(tmp_path / "raw")
    channel_map = copy.deepcopy(cohort.block["channel_map"])
    channel_map["biceps"]["channel"] = "EMG_CH3_24BIT"
    with pytest.raises(PreflightError) as info:
        _preflight(cohort, channel_map=channel_map)
    text = str(info.value)
    assert text.startswith("the run was refused before any job; fix these:")
    # The task file of unit A and the biceps MVC file of unit A; not the other MVC files.
    assert text.count("no channel(s) ['EMG_CH3_24BIT'] in its header") == 2
    assert str(cohort.export(TASK_A)) in text


def test_an_unknown_unit_is_refused_with_its_line(tmp_path):
    cohort = copy_cohort(tmp_path / "raw")
    trials = _trials(cohort)
    trials.loc[7, "unit"] = "C"
    trials.to_csv(cohort.trials_csv, index=False)
    with pytest.raises(PreflightError) as info:
        _preflight(cohort)
    text = str(info.value)
    assert f"{cohort.trials_csv} line 9: unit 'C' is not a unit of cohorts.h.channel_map (units: ['A', 'B'])" in text
    assert "task trial FlexExt: no file for unit 'B'" in text


def test_a_missing_mvc_trial_is_refused_naming_participant_and_muscle(tmp_path):
    cohort = copy_cohort(tmp_path / "raw", ("P01", "P02"))
    trials = _trials(cohort)
    trials = trials[~((trials["participant"] == "P02") & (trials["muscle"] == "triceps"))]
    trials.to_csv(cohort.trials_csv, index=False)
    with pytest.raises(PreflightError) as info:
        _preflight(cohort)
    problems = str(info.value).split("\n  - ")[1:]
    assert problems == [f"cohort 'h': {cohort.trials_csv}: participant P02: no MVC trial of triceps for unit 'B' (a "
                        "row with kind 'mvc', muscle 'triceps', unit 'B'); record it, or remove the participant's "
                        "rows to leave it out"]


def test_events_segmentation_needs_the_events_file_and_rows_for_every_task(tmp_path):
    cohort = copy_cohort(tmp_path / "raw", ("P01", "P02"))
    missing = tmp_path / "events.csv"
    with pytest.raises(PreflightError, match=r"events_file: .*events\.csv: events file not found"):
        _preflight(cohort, segmentation="events", events_file=str(missing))
    missing.write_text("participant,trial,cycle,start_s\n" + "".join(f"P01,FlexExt,{k},{2.0 * k}\n" for k in range(1, 11)))
    with pytest.raises(PreflightError) as info:
        _preflight(cohort, segmentation="events", events_file=str(missing))
    assert "no events for participant P02, trial FlexExt" in str(info.value)
    assert "P01" not in str(info.value).split("\n  - ", 1)[1]


def test_an_empty_cohort_is_refused_before_any_job(tmp_path):
    cohort = copy_cohort(tmp_path / "raw")
    cohort.trials_csv.write_text("participant,trial,kind,muscle,unit,file\n")
    with pytest.raises(PreflightError, match=r"cohorts\.h: no participant of .* has a row in .*; the cohort is empty"):
        _preflight(cohort)


def test_uncal_exports_without_a_gain_are_refused(tmp_path):
    cohort = copy_cohort(tmp_path / "raw")
    path = cohort.export(TASK_A)
    header, rows = read_rows(path)
    header[1] = header[1].replace("EMG_CH1_24BIT_CAL", "EMG_CH1_24BIT_UNCAL")
    write_rows(path, header, rows)
    with pytest.raises(PreflightError, match=r"ExG channel\(s\) \['EMG_CH1_24BIT'\] are UNCAL .* no gain"):
        _preflight(cohort, gain=None)


def test_a_damaged_header_is_refused_and_headers_are_read_once(tmp_path):
    cohort = copy_cohort(tmp_path / "raw")
    _channels.cache_clear()
    _preflight(cohort)
    reads = _channels.cache_info().misses
    _preflight(cohort)
    assert _channels.cache_info().misses == reads and _channels.cache_info().hits >= reads
    path = cohort.export(TASK_A)
    path.write_bytes(path.read_bytes()[:20])  # a gzip stream cut inside its header
    with pytest.raises(PreflightError, match=re.escape(f"{path}: the gzip stream is damaged")):
        _preflight(cohort)
    other = cohort.export(TASK_A.replace("8F3A", "C27D"))
    names = [n for n in read_rows(other)[0][1].split("\t") if n and "Timestamp" not in n]
    assert header_channels(other) == {n.removeprefix("Shimmer_C27D_").removesuffix("_CAL"): True for n in names}


# --- the sheets ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize(("column", "value", "allowed"), [
    ("mass_kg", "-77", "got -77.0; allowed: a number >= 20 and <= 300"),
    ("mass_kg", "0", "got 0.0; allowed: a number >= 20 and <= 300"),
    ("mass_kg", "771", "got 771.0; allowed: a number >= 20 and <= 300"),
    ("height_m", "170", "got 170.0; allowed: a number >= 1.0 and <= 2.5"),
    ("age_years", "130", "got 130.0; allowed: a number >= 0 and <= 120"),
    ("participant", "P.01", "got 'P.01'; allowed: a string matching the pattern ^[A-Za-z0-9_-]+$"),
    ("participant", "P 01", "got 'P 01'; allowed: a string matching the pattern ^[A-Za-z0-9_-]+$"),
    ("participant", "P\u00e901", "got 'P\u00e901'; allowed: a string matching the pattern ^[A-Za-z0-9_-]+$"),
])
def test_a_bad_participant_value_is_refused_naming_file_line_column_value_allowed(tmp_path, column, value, allowed):
    cohort = copy_cohort(tmp_path / "raw", ("P01", "P02"))
    people = pd.read_csv(cohort.participants_csv, dtype=str)
    people.loc[1, column] = value
    people.to_csv(cohort.participants_csv, index=False)
    with pytest.raises(SheetError) as info:
        read_participants(cohort.participants_csv)
    assert str(info.value) == f"{cohort.participants_csv}: fix these cells:\n  - line 3, column '{column}': {allowed}" + (
        f" ({_description(column)})" if _description(column) else "")


def _description(column):
    from elbowsim.io.schema import load_schema
    from elbowsim.io.sheets import PARTICIPANTS_SCHEMA

    return load_schema(PARTICIPANTS_SCHEMA)["properties"][column].get("description", "")


def test_a_duplicated_trials_row_is_refused_with_both_lines(tmp_path):
    cohort = copy_cohort(tmp_path / "raw")
    trials = _trials(cohort)
    pd.concat([trials, trials.iloc[[6]]]).to_csv(cohort.trials_csv, index=False)
    with pytest.raises(SheetError) as info:
        read_trials(cohort.trials_csv, cohort.raw_dir)
    assert str(info.value) == (f"{cohort.trials_csv}: fix these cells:\n  - line 10, columns ['participant', 'trial', "
                               "'unit']: participant 'P01', trial 'FlexExt', unit 'A' repeats line 8; allowed: one file "
                               "per unit and trial")


# --- the configuration --------------------------------------------------------------------------------------

def test_a_model_cycle_longer_than_the_emg_cycle_is_refused():
    config = demo_config()
    config["model"]["motion"]["duration_s"] = 3.0
    with pytest.raises(ConfigError, match=r"config key model\.motion\.duration_s: 3 s differs from "
                                          r"emg\.cycle_period_s \(2 s\)"):
        validate_config(config)


def test_a_duplicated_criterion_is_refused():
    config = demo_config()
    config["criteria"].append({"name": "hill_langmuir", "k": 2})
    with pytest.raises(ConfigError, match=r"config key criteria\[5\]: .* repeats criteria\[2\] \(both are "
                                          r"'hill_langmuir_k2'\); remove one"):
        validate_config(config)


def test_quality_policy_keys_are_checked_and_defaulted():
    config = demo_config()
    assert config["emg"]["quality"] == {"max_filled_fraction": 0.02, "clip_run_samples": 3, "exclude_flat": True}
    config["emg"]["quality"] = {"max_filled_fraction": 1.5}
    with pytest.raises(ConfigError, match=r"emg\.quality\.max_filled_fraction: got 1\.5; allowed: a number >= 0 "
                                          r"and <= 1"):
        validate_config(config)

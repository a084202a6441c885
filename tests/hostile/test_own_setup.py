"""A participant set up differently from its cohort (participants sheet overrides), through the EMG stage on
copies of demo exports: its own events file, a recorded subset of the muscles, its own cycle count."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from elbowsim.emg.cohort import process_participant_outcome
from elbowsim.emg.settings import EmgSettings
from elbowsim.io.participants import participant_overrides
from elbowsim.io.sheets import read_participants, read_trials
from tests.hostile.corpus import COLUMNS_A, TASK_A, copy_cohort, demo_config, edit_rows, set_column


def _run(cohort, pid):
    """The participant's EMG stage with its own settings, as the workflow's job builds them."""
    config = demo_config()
    settings = EmgSettings.from_config(config["emg"], cohort.block, cohort_name="h")
    own = settings.for_participant(participant_overrides(read_participants(cohort.participants_csv), pid),
                                   cohort.raw_dir)
    trials = read_trials(cohort.trials_csv, cohort.raw_dir).query("participant == @pid")
    tau = np.linspace(0.0, config["model"]["motion"]["duration_s"], config["model"]["n_frames"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return process_participant_outcome(pid, trials, cohort.raw_dir, own, tau)


def _edit_people(cohort, **columns):
    people = pd.read_csv(cohort.participants_csv, dtype=str, keep_default_na=False)
    for column, value in columns.items():
        people[column] = value
    people.to_csv(cohort.participants_csv, index=False)


def test_own_events_file_is_read_from_raw_dir_and_cuts_the_trial(tmp_path):
    cohort = copy_cohort(tmp_path / "raw", ("P01",))
    motion = _run(cohort, "P01")
    assert motion.usable and motion.tables["segmentation"]["period_source"].tolist() == ["estimated"]
    period = 1.98  # any regular grid inside the recording: the period must come from this file
    (cohort.raw_dir / "events").mkdir()
    pd.DataFrame([("P01", "FlexExt", k + 1, 2.0 + k * period) for k in range(10)],
                 columns=["participant", "trial", "cycle", "start_s"]).to_csv(cohort.raw_dir / "events" / "P01.csv",
                                                                               index=False)
    _edit_people(cohort, segmentation="events", events_file="events/P01.csv")
    events = _run(cohort, "P01")
    assert events.usable, events.reason
    row = events.tables["segmentation"].iloc[0]
    assert (row["method"], row["period_source"], row["n_cycles_found"]) == ("events", "events", 10)
    assert abs(row["period_s"] - period) < 1e-9


def test_a_subset_of_muscles_has_rows_for_those_only(tmp_path):
    cohort = copy_cohort(tmp_path / "raw", ("P01",))
    trials = pd.read_csv(cohort.trials_csv, dtype=str, keep_default_na=False)
    # Triceps not recorded: no triceps MVC trial, no unit B file in the task trial.
    trials = trials[~((trials["muscle"] == "triceps") | ((trials["kind"] == "task") & (trials["unit"] == "B")))]
    trials.to_csv(cohort.trials_csv, index=False)
    _edit_people(cohort, muscles="biceps;brachioradialis")
    out = _run(cohort, "P01")
    assert out.usable, out.reason
    for name in ("summary", "cycles", "mvc", "qc"):
        assert set(out.tables[name]["muscle"]) == {"biceps", "brachioradialis"}, name
    assert out.tables["summary"]["mean"].notna().all()


def test_an_own_cycle_count_is_used(tmp_path):
    cohort = copy_cohort(tmp_path / "raw", ("P01",))
    _edit_people(cohort, n_cycles="8")
    out = _run(cohort, "P01")
    # The recording holds 10 repetitions: more than this participant's 8 is refused, naming where to fix it.
    assert not out.usable
    assert "10 repetitions found, emg.n_cycles expects 8; set emg.n_cycles (or the participant's n_cycles)" in out.reason


def test_a_held_arm_is_refused_as_no_repeating_pattern_not_as_a_cut_file(tmp_path):
    # The task file's accelerometer as if the arm were held still at 90 deg (a sustained contraction).
    cohort = copy_cohort(tmp_path / "raw", ("P01",))
    rng = np.random.default_rng(5)

    def held(rows):
        return set_column(rows, COLUMNS_A["accel_x"], -0.3 + 0.05 * rng.standard_normal(len(rows)))
    edit_rows(cohort.export(TASK_A), held)
    out = _run(cohort, "P01")
    assert not out.usable
    assert "participant P01, trial FlexExt: accelerometer channel: no repeating pattern" in out.reason
    assert "cut short" not in out.reason

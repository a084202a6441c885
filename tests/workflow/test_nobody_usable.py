"""With --keep-going and every participant excluded, the exclusions and QC tables are still written (by a
job of their own) and the failing cohort step's message points to them.

The shared cohorts run's ``nobody`` cohort (tests/pipelines.py): two synthetic participants whose unit-A
task export each has a non-numeric cell in the middle (the header passes the pre-flight; the EMG job finds
the cell and marks the participant unusable)."""

from __future__ import annotations

import pandas as pd
import pytest

from tests.pipelines import NOBODY

pytestmark = pytest.mark.slow


def test_every_participant_excluded_still_writes_the_exclusions_and_qc_tables(cohorts_run):
    work = cohorts_run.work
    assert cohorts_run.proc.returncode != 0
    log = (work / f"logs/{NOBODY}/emg/cohort.log").read_text()
    message = " ".join(log.split())
    assert f"no participant of cohort {NOBODY} has usable EMG" in message
    assert (f"See the exclusions table results/{NOBODY}/emg/exclusions.csv and the QC table "
            f"results/{NOBODY}/emg/qc.csv") in message
    assert "P01:" in message and "non-numeric cell 'abc'" in message
    exclusions = pd.read_csv(work / f"results/{NOBODY}/emg/exclusions.csv")
    assert exclusions["participant"].tolist() == ["P01", "P02"]
    assert exclusions["reason"].str.contains("non-numeric cell 'abc'").all()
    qc = pd.read_csv(work / f"results/{NOBODY}/emg/qc.csv")
    excluded = qc[qc["excluded"].astype(str) == "True"]
    assert excluded["participant"].tolist() == ["P01", "P02"]
    assert excluded["problems"].str.startswith("EXCLUDED from the cohort results: ").all()
    assert not (work / f"results/{NOBODY}/emg/summary.csv").exists()
    # The failing step's own message, as Snakemake shows it, names the tables too.
    output = " ".join((cohorts_run.proc.stdout + cohorts_run.proc.stderr).split())
    assert f"results/{NOBODY}/emg/exclusions.csv" in output
    # Each participant's own check (emg_participant_usable) fails with the reason, in the output and its log.
    for participant in ("P01", "P02"):
        reason = f"participant {participant} of cohort {NOBODY} is unusable and was excluded from the cohort results: "
        assert reason in output and "non-numeric cell 'abc'" in output.split(reason, 1)[1][:300]
        assert reason in (work / f"logs/{NOBODY}/emg/{participant}.usable.log").read_text()
    # Nothing else failed: every failed job is this cohort's.
    failed = cohorts_run.failed_outputs()
    assert failed and all(f"/{NOBODY}/" in path for path in failed), failed

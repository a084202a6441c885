"""Cohorts are configuration: a second cohort runs with no code change; a hostile one names its problems."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from tests.workflow_helpers import copy_repo, snakemake

pytestmark = pytest.mark.slow
ELBOWSIM = str(Path(sys.executable).parent / "elbowsim")

MINI_BLOCK = """
run_cohorts: [mini]
cohorts:
  mini:
    description: "SYNTHETIC two-participant cohort added by a test"
    synthetic: true
    raw_dir: data/raw/mini
    participants: data/raw/mini/participants.csv
    trials: data/raw/mini/trials.csv
    sampling_rate_hz: 256
    gain: 12
    channel_map:
      biceps: {unit: A, channel: EMG_CH1_24BIT}
      brachioradialis: {unit: A, channel: EMG_CH2_24BIT}
      triceps: {unit: B, channel: EMG_CH1_24BIT}
    motion_channel: {unit: A, channel: Accel_LN_X}
    segmentation: envelope
    mvc_method: peak
methods: [global]
"""


def test_a_second_cohort_is_a_folder_two_sheets_and_one_config_block(tmp_path):
    work = copy_repo(tmp_path / "repo")
    subprocess.run([ELBOWSIM, "simulate-demo", "--out", "data/raw/mini", "--participants", "P01,P02",
                    "--seed", "11"], cwd=work, check=True, capture_output=True)
    (work / "config" / "mini.yaml").write_text(MINI_BLOCK)
    snakemake(work, "--cores", "2", "--configfile", "config/mini.yaml")
    summary = pd.read_csv(work / "results/mini/emg/summary.csv")
    assert sorted(summary["participant"].unique()) == ["P01", "P02"]
    assert set(pd.read_csv(work / "results/mini/optimisation/activations.csv")["method"]) == {"global"}
    html = (work / "report/mini/index.html").read_text()
    assert "SYNTHETIC" in html and "mini" in html
    assert not (work / "results/demo").exists()  # run_cohorts limited the run to the new cohort


def test_hostile_cohort_names_each_problem_and_processes_everyone_else(tmp_path):
    work = copy_repo(tmp_path / "repo")
    proc = snakemake(work, "--cores", "2", "--keep-going", "--configfile", "config/scenarios/hostile.yaml",
                     check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0  # one participant is unusable: the run says so
    assert "participant H05 of cohort demo-hostile is unusable" in out
    assert "triceps" in out
    r = work / "results/demo-hostile"
    exclusions = pd.read_csv(r / "emg/exclusions.csv")
    assert exclusions["participant"].tolist() == ["H05"]
    summary = pd.read_csv(r / "emg/summary.csv")
    assert sorted(summary["participant"].unique()) == ["H01", "H02", "H03", "H04"]
    qc = pd.read_csv(r / "emg/qc.csv")
    excluded = qc[qc["excluded"]]
    assert excluded["participant"].tolist() == ["H05"] and "triceps" in excluded["problems"].iloc[0]
    problems = " ".join(qc["problems"].fillna("").astype(str)).lower()
    for word in ("truncated", "disconnected", "clipping"):
        assert word in problems
    html = (work / "report/demo-hostile/index.html").read_text()
    assert "H05" in html  # the report lists the exclusion and its reason
    planted = pd.read_csv(work / "data/raw/demo-hostile/planted_problems.csv")
    assert set(planted["participant"]) <= set(qc["participant"]) | {"H05"}

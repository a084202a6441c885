"""participants_per_emg_job: how the EMG stage is cut into jobs (dry runs; no SLURM needed).

The cluster tests (test_cluster.py, test_failures.py) check that a batch's results are byte-identical to
one job per participant and that a cancelled batch is rerun.
"""

from __future__ import annotations

import re

import pandas as pd
import pytest

from tests.workflow_helpers import ROOT, copy_repo, planned_jobs, snakemake

pytestmark = pytest.mark.slow

DEMO = pd.read_csv(ROOT / "data/raw/demo/participants.csv")["participant"].tolist()


@pytest.fixture(scope="module")
def repo(tmp_path_factory):
    return copy_repo(tmp_path_factory.mktemp("batches") / "repo")


def test_default_is_one_emg_job_per_participant(repo):
    jobs = planned_jobs(repo)
    assert jobs["emg_participant"] == len(DEMO)
    assert not any(rule.startswith("emg_participants_") for rule in jobs)


def test_batches_cover_every_participant_once_in_sheet_order(repo):
    size = 4
    jobs = planned_jobs(repo, "--config", f"participants_per_emg_job={size}")
    assert "emg_participant" not in jobs
    batches = [DEMO[i:i + size] for i in range(0, len(DEMO), size)]
    expected = {f"emg_participants_demo_{b[0]}_{b[-1]}": 1 for b in batches}
    assert {rule: n for rule, n in jobs.items() if rule.startswith("emg_participants_")} == expected
    # Every participant still has its own usability check.
    assert jobs["emg_participant_usable"] == len(DEMO)


def test_a_batch_writes_exactly_its_participants_files(repo):
    proc = snakemake(repo, "-n", "--config", "participants_per_emg_job=4")
    block = proc.stdout.split(f"rule emg_participants_demo_{DEMO[4]}_{DEMO[7]}:", 1)[1].split("\n\n", 1)[0]
    output = re.search(r"output: (.+)", block).group(1).split(", ")
    participants = {path.split("/")[-2] for path in output}
    assert participants == set(DEMO[4:8])
    assert len(output) == 4 * 7  # envelopes, cycles, summary, mvc, qc, status, segmentation


@pytest.mark.parametrize("value", ["0", "two"])
def test_a_bad_value_is_refused_naming_the_key(repo, value):
    proc = snakemake(repo, "-n", "--config", f"participants_per_emg_job={value}", check=False)
    assert proc.returncode != 0
    assert "participants_per_emg_job" in proc.stdout + proc.stderr

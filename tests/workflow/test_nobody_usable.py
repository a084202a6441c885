"""With --keep-going and every participant excluded, the exclusions and QC tables are still written (by a
job of their own) and the failing cohort step's message points to them."""

from __future__ import annotations

import gzip
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from tests.workflow.test_cohorts import MINI_BLOCK
from tests.workflow_helpers import copy_repo, snakemake

pytestmark = pytest.mark.slow
ELBOWSIM = str(Path(sys.executable).parent / "elbowsim")


def _corrupt_task_export(raw: Path, participant: str) -> str:
    """Put a non-numeric cell in the middle of the participant's unit-A task export: its header passes
    the pre-flight, the EMG job finds the cell and marks the participant unusable."""
    path = next((raw / participant).glob("*FlexExt*/*8F3A*.csv.gz"))
    lines = gzip.decompress(path.read_bytes()).decode("ascii").split("\r\n")
    cells = lines[500].split("\t")
    cells[1] = "abc"
    lines[500] = "\t".join(cells)
    path.write_bytes(gzip.compress("\r\n".join(lines).encode("ascii"), mtime=0))
    return cells[1]


def test_every_participant_excluded_still_writes_the_exclusions_and_qc_tables(tmp_path):
    work = copy_repo(tmp_path / "repo", uncertainty="off")
    raw = work / "data/raw/mini"
    subprocess.run([ELBOWSIM, "simulate-demo", "--out", "data/raw/mini", "--participants", "P01,P02",
                    "--seed", "11"], cwd=work, check=True, capture_output=True)
    for participant in ("P01", "P02"):
        _corrupt_task_export(raw, participant)
    (work / "config" / "mini.yaml").write_text(MINI_BLOCK)
    proc = snakemake(work, "results/mini/emg/summary.csv", "--cores", "1", "--keep-going",
                     "--configfile", "config/mini.yaml", check=False)
    assert proc.returncode != 0
    log = (work / "logs/mini/emg/cohort.log").read_text()
    message = " ".join(log.split())
    assert "no participant of cohort mini has usable EMG" in message
    assert "See the exclusions table results/mini/emg/exclusions.csv and the QC table " \
           "results/mini/emg/qc.csv" in message
    assert "P01:" in message and "non-numeric cell 'abc'" in message
    exclusions = pd.read_csv(work / "results/mini/emg/exclusions.csv")
    assert exclusions["participant"].tolist() == ["P01", "P02"]
    assert exclusions["reason"].str.contains("non-numeric cell 'abc'").all()
    qc = pd.read_csv(work / "results/mini/emg/qc.csv")
    excluded = qc[qc["excluded"].astype(str) == "True"]
    assert excluded["participant"].tolist() == ["P01", "P02"]
    assert excluded["problems"].str.startswith("EXCLUDED from the cohort results: ").all()
    assert not (work / "results/mini/emg/summary.csv").exists()
    # The failing step's own message, as Snakemake shows it, names the tables too.
    assert "results/mini/emg/exclusions.csv" in " ".join((proc.stdout + proc.stderr).split())

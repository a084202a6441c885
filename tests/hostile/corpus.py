"""Damaged copies of the demo cohort, made by the tests in tmp_path (the demo data stay untouched).

An export is edited as rows of cells (header lines kept apart), so each damage is one line of code and
the clean copy is the reference for the damaged one.
"""

from __future__ import annotations

import copy
import gzip
import shutil
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from elbowsim.config import validate_config
from elbowsim.emg.cohort import ParticipantOutcome, process_participant_outcome
from elbowsim.emg.settings import EmgSettings
from elbowsim.io.sheets import read_participants, read_trials

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "data" / "raw" / "demo"
HEADER_LINES = 3  # Consensys: sep line, names, units
# P01's task trial, unit A (biceps CH1, brachioradialis CH2, the motion channel) and unit B (triceps CH1).
TASK_A = "P01/2026-03-02_11.31.55_FlexExt_SD_Session1/FlexExt_Session1_Shimmer_8F3A_Calibrated_SD.csv.gz"
TASK_B = "P01/2026-03-02_11.31.55_FlexExt_SD_Session1/FlexExt_Session1_Shimmer_C27D_Calibrated_SD.csv.gz"
COLUMNS_A = {"timestamp": 0, "accel_x": 1, "biceps": 4, "brachioradialis": 5}


def demo_config() -> dict:
    with open(ROOT / "config" / "config.yaml") as fh:
        return validate_config(yaml.safe_load(fh))


@dataclass
class Cohort:
    """A copy of some demo participants: raw folder, sheets and the cohort's config block."""

    raw_dir: Path
    block: dict

    @property
    def participants_csv(self) -> Path:
        return self.raw_dir / "participants.csv"

    @property
    def trials_csv(self) -> Path:
        return self.raw_dir / "trials.csv"

    def sheets(self) -> tuple[pd.DataFrame, pd.DataFrame]:
        people = read_participants(self.participants_csv)
        return people, read_trials(self.trials_csv, self.raw_dir, people)

    def export(self, relative: str) -> Path:
        return self.raw_dir / relative


def copy_cohort(dest: Path, participants: tuple[str, ...] = ("P01",)) -> Cohort:
    dest.mkdir(parents=True, exist_ok=True)
    for pid in participants:
        shutil.copytree(DEMO / pid, dest / pid)
    people = pd.read_csv(DEMO / "participants.csv", dtype=str)
    trials = pd.read_csv(DEMO / "trials.csv", dtype=str, keep_default_na=False)
    people[people["participant"].isin(participants)].to_csv(dest / "participants.csv", index=False)
    trials[trials["participant"].isin(participants)].to_csv(dest / "trials.csv", index=False)
    block = copy.deepcopy(demo_config()["cohorts"]["demo"])
    block.update(raw_dir=str(dest), participants=str(dest / "participants.csv"), trials=str(dest / "trials.csv"))
    return Cohort(dest, block)


def read_rows(path: Path) -> tuple[list[str], list[list[str]]]:
    """(header lines, data rows as cells) of a CRLF, tab-delimited export (gzip or not)."""
    raw = path.read_bytes()
    text = (gzip.decompress(raw) if raw[:2] == b"\x1f\x8b" else raw).decode()
    lines = text.split("\r\n")
    if lines[-1] == "":
        lines = lines[:-1]
    return lines[:HEADER_LINES], [line.split("\t") for line in lines[HEADER_LINES:]]


def write_rows(path: Path, header: list[str], rows: list[list[str]], *, newline: str = "\r\n",
               final_newline: bool = True) -> None:
    text = newline.join(header + ["\t".join(r) for r in rows]) + (newline if final_newline else "")
    data = text.encode()
    path.write_bytes(gzip.compress(data, mtime=0) if path.name.endswith(".gz") else data)


def edit_rows(path: Path, damage: Callable[[list[list[str]]], list[list[str]]]) -> None:
    header, rows = read_rows(path)
    write_rows(path, header, damage(rows))


def column(rows: list[list[str]], index: int) -> np.ndarray:
    return np.array([float(r[index]) for r in rows])


def set_column(rows: list[list[str]], index: int, values: np.ndarray) -> list[list[str]]:
    for row, value in zip(rows, values, strict=True):
        row[index] = repr(float(value))
    return rows


def outcome(cohort: Cohort, pid: str = "P01", **block_changes: object) -> ParticipantOutcome:
    """The EMG stage of one participant, as the workflow's job runs it (warnings recorded, not raised)."""
    config = demo_config()
    block = {**cohort.block, **block_changes}
    settings = EmgSettings.from_config(config["emg"], block, cohort_name="hostile")
    trials = read_trials(cohort.trials_csv, cohort.raw_dir).query("participant == @pid")
    model_time_s = np.linspace(0.0, config["model"]["motion"]["duration_s"], config["model"]["n_frames"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return process_participant_outcome(pid, trials, cohort.raw_dir, settings, model_time_s)


def task_qc(result: ParticipantOutcome, muscle: str) -> pd.Series:
    qc = result.tables["qc"]
    return qc[(qc["kind"] == "task") & (qc["muscle"] == muscle)].iloc[0]


def summary_of(result: ParticipantOutcome, muscle: str) -> pd.DataFrame:
    summary = result.tables["summary"]
    return summary[summary["muscle"] == muscle].reset_index(drop=True)

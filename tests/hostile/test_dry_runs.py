"""Through the workflow: each damaged input is refused by `snakemake -n` (before the DAG, so before any
job), with the message naming the place and the fix, never a MissingInputException. One repository copy
and one dry run (a few seconds) per case."""

from __future__ import annotations

import os

import pandas as pd
import pytest
import yaml

from tests.hostile.corpus import TASK_A, copy_cohort
from tests.workflow_helpers import copy_repo, snakemake

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def repo(tmp_path_factory):
    return copy_repo(tmp_path_factory.mktemp("dry") / "repo", uncertainty="off")


def _dry_run(repo, tmp_path, damage, **config_changes):
    cohort = copy_cohort(tmp_path / "raw", ("P01", "P02"))
    damage(cohort)
    block = {**cohort.block, **config_changes.pop("block", {})}
    configfile = tmp_path / "h.yaml"
    configfile.write_text(yaml.safe_dump({"run_cohorts": ["h"], "cohorts": {"h": block}, **config_changes}))
    proc = snakemake(repo, "-n", "--configfile", str(configfile), check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "MissingInputException" not in out and "Traceback" not in out
    assert not (repo / "results" / "h").exists()
    return cohort, " ".join(out.split())  # line breaks of the terminal output do not matter


def _edit(sheet, change):
    def damage(cohort):
        path = getattr(cohort, sheet)
        table = pd.read_csv(path, dtype=str, keep_default_na=False)
        change(table).to_csv(path, index=False)
    return damage


def test_clean_copy_dry_runs(repo, tmp_path):
    cohort = copy_cohort(tmp_path / "raw", ("P01", "P02"))
    configfile = tmp_path / "h.yaml"
    configfile.write_text(yaml.safe_dump({"run_cohorts": ["h"], "cohorts": {"h": cohort.block}}))
    assert snakemake(repo, "-n", "--configfile", str(configfile)).returncode == 0


def test_negative_body_mass(repo, tmp_path):
    cohort, out = _dry_run(repo, tmp_path, _edit("participants_csv", lambda t: t.assign(
        mass_kg=t["mass_kg"].where(t["participant"] != "P02", "-77"))))
    assert (f"{cohort.participants_csv}: fix these cells: - line 3, column 'mass_kg': got -77.0; allowed: a number "
            ">= 20 and <= 300") in out


def test_participant_id_with_a_dot(repo, tmp_path):
    def dotted(cohort):
        for sheet in (cohort.participants_csv, cohort.trials_csv):
            sheet.write_text(sheet.read_text().replace("P02,", "P.02,"))

    cohort, out = _dry_run(repo, tmp_path, dotted)
    assert (f"{cohort.participants_csv}: fix these cells: - line 3, column 'participant': got 'P.02'; allowed: a "
            "string matching the pattern ^[A-Za-z0-9_-]+$") in out


def test_duplicated_trials_row(repo, tmp_path):
    cohort, out = _dry_run(repo, tmp_path, _edit("trials_csv", lambda t: pd.concat([t, t.iloc[[0]]])))
    assert "line 18, columns ['participant', 'trial', 'unit']: participant 'P01', trial 'MVC-biceps', unit 'A' " \
           "repeats line 2" in out


def test_model_duration_against_the_cycle_period(repo, tmp_path):
    _, out = _dry_run(repo, tmp_path, lambda cohort: None, model={"motion": {"duration_s": 3.0}})
    assert "config key model.motion.duration_s: 3 s differs from emg.cycle_period_s (2 s)" in out


def test_channel_absent_from_the_exports(repo, tmp_path):
    channel_map = {"biceps": {"unit": "A", "channel": "EMG_CH1_24BIT"},
                   "brachioradialis": {"unit": "A", "channel": "EMG_CH2_24BIT"},
                   "triceps": {"unit": "B", "channel": "EMG_CH1_16BIT"}}
    _, out = _dry_run(repo, tmp_path, lambda cohort: None, block={"channel_map": channel_map})
    assert "the run was refused before any job" in out
    assert out.count("no channel(s) ['EMG_CH1_16BIT'] in its header") == 4  # task and triceps MVC, P01 and P02


def test_missing_mvc_trial(repo, tmp_path):
    _, out = _dry_run(repo, tmp_path, _edit("trials_csv", lambda t: t[~((t["participant"] == "P01")
                                                                        & (t["trial"] == "MVC-biceps"))]))
    assert "participant P01: no MVC trial of biceps for unit 'A'" in out


def test_empty_cohort(repo, tmp_path):
    _, out = _dry_run(repo, tmp_path, _edit("trials_csv", lambda t: t.iloc[0:0]))
    assert "the cohort is empty" in out


def test_unknown_unit(repo, tmp_path):
    cohort, out = _dry_run(repo, tmp_path, _edit("trials_csv", lambda t: t.assign(
        unit=t["unit"].where(t.index != 7, "C"))))
    assert f"{cohort.trials_csv} line 9: unit 'C' is not a unit of cohorts.h.channel_map (units: ['A', 'B'])" in out


def test_missing_events_file(repo, tmp_path):
    _, out = _dry_run(repo, tmp_path, lambda cohort: None,
                      block={"segmentation": "events", "events_file": str(tmp_path / "events.csv")})
    assert f"cohorts.h.events_file: {tmp_path / 'events.csv'}: events file not found" in out


def test_duplicated_criterion(repo, tmp_path):
    criteria = [{"name": "sum_squared_activation"}, {"name": "hill_langmuir", "k": 1},
                {"name": "hill_langmuir", "k": 1.0, "half_saturation": 0.5}]
    _, out = _dry_run(repo, tmp_path, lambda cohort: None, criteria=criteria)
    assert "config key criteria[2]:" in out and "repeats criteria[1] (both are 'hill_langmuir_k1'); remove one" in out


# --- raw data anywhere, and only the cohorts being run -----------------------------------------------------

def _symlinked_cohort(repo, tmp_path):
    """The raw folder outside the repository, reached by a relative path through a symlinked folder; one
    participant's folder and one export are symlinks themselves."""
    cohort = copy_cohort(tmp_path / "store" / "raw", ("P01", "P02"))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (cohort.raw_dir / "P02").rename(elsewhere / "P02")
    (cohort.raw_dir / "P02").symlink_to(elsewhere / "P02", target_is_directory=True)
    export = cohort.export(TASK_A)
    export.rename(elsewhere / export.name)
    export.symlink_to(elsewhere / export.name)
    link = tmp_path / "lab-data"
    link.symlink_to(cohort.raw_dir, target_is_directory=True)
    relative = os.path.relpath(link, repo)
    block = {**cohort.block, "raw_dir": relative, "participants": f"{relative}/participants.csv",
             "trials": f"{relative}/trials.csv"}
    return cohort, block


def test_raw_dir_outside_the_repository_through_symlinks_runs_the_emg_stage(repo, tmp_path):
    cohort, block = _symlinked_cohort(repo, tmp_path)  # its own cohort name: the dry runs expect no results/h
    before = {p: p.read_bytes() for p in cohort.raw_dir.rglob("*") if p.is_file()}
    configfile = tmp_path / "h.yaml"
    configfile.write_text(yaml.safe_dump({"run_cohorts": ["linked"], "cohorts": {"linked": block}}))
    snakemake(repo, "results/linked/emg/segmentation.csv", "results/linked/emg/summary.csv", "--cores", "1",
              "--configfile", str(configfile))
    segmentation = pd.read_csv(repo / "results" / "linked" / "emg" / "segmentation.csv")
    assert segmentation["participant"].tolist() == ["P01", "P02"] and (segmentation["n_cycles_found"] == 10).all()
    summary = pd.read_csv(repo / "results" / "linked" / "emg" / "summary.csv")
    assert set(summary["participant"]) == {"P01", "P02"} and summary["mean"].notna().all()
    assert {p: p.read_bytes() for p in cohort.raw_dir.rglob("*") if p.is_file()} == before  # raw data untouched


def test_another_cohorts_broken_sheets_do_not_block_the_run(repo, tmp_path):
    cohort = copy_cohort(tmp_path / "raw", ("P01",))
    broken = copy_cohort(tmp_path / "other", ("P02",))
    broken.participants_csv.write_text("participant,mass_kg\nP02,-77\n")
    other = {**broken.block, "raw_dir": str(tmp_path / "nowhere"), "sampling_rate_hz": 100}
    configfile = tmp_path / "h.yaml"
    configfile.write_text(yaml.safe_dump({"run_cohorts": ["h"], "cohorts": {"h": cohort.block, "other": other}}))
    assert snakemake(repo, "-n", "--configfile", str(configfile)).returncode == 0
    configfile.write_text(yaml.safe_dump({"run_cohorts": ["h", "other"],
                                          "cohorts": {"h": cohort.block, "other": other}}))
    out = " ".join((lambda p: p.stdout + p.stderr)(snakemake(repo, "-n", "--configfile", str(configfile),
                                                             check=False)).split())
    assert "config key cohorts.other.raw_dir" in out and "Traceback" not in out


def test_unknown_anthropometrics_for_an_own_model_are_refused(repo, tmp_path):
    def unknown(cohort):
        people = pd.read_csv(cohort.participants_csv, dtype=str, keep_default_na=False)
        people.loc[1, "height_m"] = "NA"
        people["hand_load_kg"] = ["", "1.5"]
        people.to_csv(cohort.participants_csv, index=False)
    cohort, out = _dry_run(repo, tmp_path, unknown)
    assert (f"{cohort.participants_csv} line 3, column 'height_m': participant P02 has no height_m and its own "
            "model needs it; fill the cell, or set cohorts.h.anthropometrics_fallback.height_m to cohort_mean or a "
            "value") in out

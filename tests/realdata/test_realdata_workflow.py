"""The pipeline on a cohort shaped like real recordings (tests/realdata/cohort.py), end to end to the reports.

Two cohorts on the same raw folder, which lies outside the repository copy: ``realdata`` (three muscles; R02
without triceps, R03 UNCAL, R04 without height and mass, R05 cut by events in a symlinked folder, R01 by its
motion channel) and ``realdata-flexors`` (a channel_map without triceps, reached through a symlink to the
whole raw folder, given as a relative path). They are built in the
suite's shared cohorts run (tests/pipelines.py); each test below checks one promise of issue 12 against
what the generator knows.
"""

from __future__ import annotations

import hashlib
import html
import re
from dataclasses import dataclass
from html.parser import HTMLParser
from pathlib import Path
from subprocess import CompletedProcess

import numpy as np
import pandas as pd
import pytest
import yaml

from elbowsim.config import load_config_files, merged_config
from tests.hostile.refusals import refusal
from tests.realdata import cohort as rd
from tests.realdata.signals import circular_centroid_s, circular_distance_s

pytestmark = pytest.mark.slow
MAIN, FLEXORS = "realdata", "realdata-flexors"
FLEXORS_RAW = "../lab/flexors"  # relative to the repository copy (the working directory)


@dataclass
class Run:
    work: Path
    cohort: rd.Cohort
    proc: CompletedProcess
    digests_before: dict[str, str]
    failed: list[str]  # outputs of the shared run's failed jobs (its nobody-usable cohort's, by design)

    def results(self, cohort: str, table: str) -> pd.DataFrame:
        return pd.read_csv(self.work / "results" / cohort / table)

    def html(self, cohort: str) -> str:
        path = self.work / "report" / cohort / "index.html"
        if not path.exists():
            pytest.fail(f"no report for {cohort}: the run failed ({self.proc.returncode}):\n{self.proc.stderr[-3000:]}")
        return path.read_text()


@pytest.fixture(scope="module")
def run(cohorts_run) -> Run:
    return Run(cohorts_run.work, cohorts_run.realdata, cohorts_run.proc, cohorts_run.realdata_digests,
               cohorts_run.failed_outputs())


class _Rows(HTMLParser):
    """The text of every table row's cells."""

    def __init__(self) -> None:
        super().__init__()
        self.rows: list[list[str]] = []
        self._cell: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        if tag == "tr":
            self.rows.append([])
        elif tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None and self.rows:
            self.rows[-1].append(" ".join("".join(self._cell).split()))
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def table_rows(page: str) -> list[list[str]]:
    parser = _Rows()
    parser.feed(page)
    return parser.rows


def rows_with(page: str, *words: str) -> list[list[str]]:
    return [r for r in table_rows(page) if all(any(w in cell for cell in r) for w in words)]


def text(page: str) -> str:
    return " ".join(html.unescape(re.sub(r"<[^>]+>", " ", page)).split())


def test_both_cohorts_run_to_a_report(run):
    mine = [p for p in run.failed if f"/{MAIN}/" in p or f"/{FLEXORS}/" in p]
    assert not mine, f"{mine}\n{run.proc.stdout[-3000:]}\n{run.proc.stderr[-6000:]}"
    for cohort in (MAIN, FLEXORS):
        assert (run.work / "report" / cohort / "index.html").stat().st_size > 0


def test_raw_files_are_byte_unchanged_and_nothing_was_written_beside_them(run):
    assert rd.file_digests(run.cohort.lab) == run.digests_before


def test_the_coverage_table_says_who_has_which_muscle(run):
    main = run.results(MAIN, "emg/muscle_coverage.csv").set_index("muscle")
    assert main.loc["biceps", "n_participants_recorded"] == 5 and main.loc["brachioradialis", "n_participants_usable"] == 5
    assert main.loc["triceps", "n_participants_recorded"] == 4 and main.loc["triceps", "n_participants_usable"] == 4
    assert str(main.loc["triceps", "participants_without"]) == "R02"
    flexors = run.results(FLEXORS, "emg/muscle_coverage.csv").set_index("muscle")
    assert flexors.loc["triceps", "n_participants_recorded"] == 0 and flexors.loc["triceps", "n_participants_usable"] == 0
    assert flexors.loc["biceps", "n_participants_usable"] == 3
    assert rows_with(run.html(MAIN), "triceps", "R02"), "the report's coverage table does not show R02 without triceps"
    assert [r for r in rows_with(run.html(FLEXORS), "triceps") if "0" in r], "no coverage row with triceps at 0"


def test_a_muscle_missing_for_one_participant_is_left_out_of_its_means_only(run):
    summary = run.results(MAIN, "emg/summary.csv")
    assert summary[(summary["participant"] == "R02") & (summary["muscle"] == "triceps")].empty
    r02 = set(summary.loc[summary["participant"] == "R02", "muscle"])
    assert r02 == {"biceps", "brachioradialis"}, f"R02's summary muscles: {sorted(r02)} (excluded?)"
    mvc = run.results(MAIN, "emg/mvc.csv")
    assert set(mvc.loc[mvc["participant"] == "R02", "muscle"]) == {"biceps", "brachioradialis"}, mvc
    cohort = run.results(MAIN, "emg/cohort_summary.csv").groupby("muscle")["n_participants"].max()
    assert cohort["triceps"] == 4 and cohort["biceps"] == 5, cohort.to_dict()
    predicted = set(run.results(MAIN, "optimisation/activations.csv")["muscle"])
    assert predicted == set(rd.MUSCLES)  # the model still predicts every muscle


def test_a_claim_needing_a_muscle_nobody_recorded_is_not_testable_and_says_why(run):
    claims = run.results(FLEXORS, "comparison/claims.csv").set_index("claim")
    assert str(claims.loc["C4", "value"]).startswith("not testable: no triceps EMG")
    assert pd.isna(claims.loc["C4", "holds"])
    for claim in ("C1", "C2", "C3"):
        assert not str(claims.loc[claim, "value"]).startswith("not testable"), claims.loc[claim, "value"]
    assert "not testable: no triceps EMG" in text(run.html(FLEXORS))
    predicted = set(run.results(FLEXORS, "optimisation/activations.csv")["muscle"])
    assert predicted == set(rd.MUSCLES)
    main = run.results(MAIN, "comparison/claims.csv").set_index("claim")
    assert not str(main.loc["C4", "value"]).startswith("not testable")  # four participants have triceps


def test_unknown_height_and_mass_take_the_configured_fallback_and_the_report_says_assumed(run):
    heights, masses = rd.MEASURED_HEIGHTS, rd.MEASURED_MASSES
    main = run.results(MAIN, "emg/anthropometrics.csv").set_index("participant")
    assert main.loc["R04", "height_m"] == pytest.approx(np.mean(list(heights.values())), abs=1e-9)
    assert main.loc["R04", "height_source"] == "assumed: cohort mean of 4 measured"
    assert main.loc["R04", "mass_kg"] == pytest.approx(75.0) and main.loc["R04", "mass_source"] == "assumed: configured value"
    for pid, height in heights.items():
        assert main.loc[pid, "height_m"] == pytest.approx(height) and main.loc[pid, "height_source"] == "measured"
        assert main.loc[pid, "mass_kg"] == pytest.approx(masses[pid]) and main.loc[pid, "mass_source"] == "measured"
    flexors = run.results(FLEXORS, "emg/anthropometrics.csv").set_index("participant")
    assert flexors.loc["R04", "height_m"] == pytest.approx(1.75)
    assert flexors.loc["R04", "height_source"] == "assumed: configured value"
    assert flexors.loc["R04", "mass_kg"] == pytest.approx(np.mean([masses["R01"], masses["R02"]]))
    assert flexors.loc["R04", "mass_source"] == "assumed: cohort mean of 2 measured"
    for cohort in (MAIN, FLEXORS):
        page = run.html(cohort)
        assert rows_with(page, "R04", "assumed"), f"{cohort}: the report does not print R04's values as assumed"
        assert not rows_with(page, "R01", "assumed"), f"{cohort}: R01's measured values printed as assumed"
    # the cohort-mean model averages the measured values only: an assumed value never moves the mean
    model = pd.read_json(run.work / "results" / MAIN / "model" / "anthropometrics.json", typ="series")
    assert model["body_mass_kg"] == pytest.approx(np.mean(list(masses.values())))
    assert model["height_m"] == pytest.approx(np.mean(list(heights.values())))
    model = pd.read_json(run.work / "results" / FLEXORS / "model" / "anthropometrics.json", typ="series")
    assert model["body_mass_kg"] == pytest.approx(np.mean([masses["R01"], masses["R02"]]))
    assert model["height_m"] == pytest.approx(np.mean([heights["R01"], heights["R02"]]))


def test_periods_are_estimated_from_the_data_and_the_events_participant_uses_its_events(run):
    truth = run.cohort.truth
    for cohort, people in ((MAIN, [p.pid for p in rd.PEOPLE]), (FLEXORS, list(rd.FLEXORS_PEOPLE))):
        seg = run.results(cohort, "emg/segmentation.csv").set_index("participant")
        assert sorted(seg.index) == sorted(people)
        for pid in people:
            expected = {"R01": "motion", "R05": "events"}.get(pid, "envelope")
            assert seg.loc[pid, "method"] == expected, (cohort, pid)
            period = float(seg.loc[pid, "period_s"])
            if pid == "R05":
                assert seg.loc[pid, "period_source"] == "events"
                assert period == pytest.approx(truth[pid].mean_period_s, abs=0.005)  # from the events' intervals
            else:
                assert seg.loc[pid, "period_source"] == "estimated", (cohort, pid)
                # the pace is 1.96-1.975 s: the configured 2.0 s would be off by 25 ms or more
                assert abs(period - truth[pid].mean_period_s) < 0.02, (cohort, pid, period, truth[pid].mean_period_s)
        page = run.html(cohort)
        assert rows_with(page, "R02", "estimated"), f"{cohort}: the report does not print R02's estimated period"


# How far each method may put the cycles off the recorded movement (the mean over cycles, s): events are
# exact, motion finds each flexion, envelope has no timing reference inside a cycle (docs/emg.md gives a
# 90th percentile of 0.2 s for its single boundaries).
CUT_TOLERANCE_S = {"events": 0.03, "motion": 0.1, "envelope": 0.2}


def test_cycles_are_cut_where_the_movement_is(run):
    """Each participant's biceps mean cycle is centred where the recorded bursts are (a cut a third of a cycle
    late, as the configured 2.0 s period cut the issue's recording, moves it by 0.6 s or more)."""
    for cohort, people in ((MAIN, [p.pid for p in rd.PEOPLE]), (FLEXORS, list(rd.FLEXORS_PEOPLE))):
        summary = run.results(cohort, "emg/summary.csv")
        biceps = summary[summary["muscle"] == "biceps"]
        for pid in people:
            curve = biceps[biceps["participant"] == pid].sort_values("time_s")
            t, y = curve["time_s"].to_numpy(float)[:-1], curve["mean"].to_numpy(float)[:-1]
            centroid = circular_centroid_s(t, y)
            error = circular_distance_s(centroid, run.cohort.truth[pid].biceps_centroid_s)
            method = {"R01": "motion", "R05": "events"}.get(pid, "envelope")
            assert error < CUT_TOLERANCE_S[method], (cohort, pid, centroid, run.cohort.truth[pid].biceps_centroid_s)
            expected_cycles = 6 if pid == "R04" else rd.N_CYCLES
            assert int(curve["n_cycles"].max()) == expected_cycles, (cohort, pid)


def test_uncal_exports_are_converted_with_the_cohort_gain(run):
    mvc = run.results(MAIN, "emg/mvc.csv")
    ratios = {(r.participant, r.muscle): r.mvc_envelope_mV / run.cohort.truth[r.participant].mvc_rms_mV[r.muscle]
              for r in mvc.itertuples()}
    assert all(0.8 < v < 1.45 for v in ratios.values()), ratios
    calibrated = np.median([v for (pid, _), v in ratios.items() if pid != "R03"])
    for muscle in rd.MUSCLES:
        assert 0.8 < ratios[("R03", muscle)] / calibrated < 1.25, (muscle, ratios)
    assert 'data-key="cohort.gain">6<' in run.html(MAIN)  # the gain is printed where it was used
    assert 'data-key="cohort.gain"' not in run.html(FLEXORS)  # every flexors export is CAL


def test_provenance_lists_the_raw_paths_as_given_with_their_checksums(run):
    for cohort, raw_dir in ((MAIN, str(run.cohort.raw_dir)), (FLEXORS, FLEXORS_RAW)):
        listed = {r[0]: r[1] for r in table_rows(run.html(cohort)) if len(r) == 2}
        trials = pd.read_csv(run.work / "data" / "sheets" / cohort / "trials.csv")
        files = [str(Path(raw_dir) / f) for f in trials["file"]]
        if cohort == MAIN:
            files.append(str(Path(raw_dir) / "R05" / "FlexExt_events.csv"))
        for given in files:
            assert given in listed, f"{cohort}: {given} is not in the provenance table"
            expected = hashlib.sha256((run.work / given).read_bytes()).hexdigest()  # read as given
            assert listed[given] == expected, given


def test_the_report_text_fits_the_data(run):
    for cohort in (MAIN, FLEXORS):
        page = text(run.html(cohort))
        for wrong in ("RuntimeWarning", "Traceback", "ExG gain None", " 1 participants", "is not in the subpath"):
            assert wrong not in page, f"{cohort}: {wrong!r} in the report"
        assert "SYNTHETIC" not in page  # the cohorts are configured as not synthetic
        # an unescaped placeholder is an invisible tag in a browser
        assert "<name>" not in run.html(cohort), f"{cohort}: an unescaped <name> in the report"


def test_a_participants_own_hand_load_is_modelled_and_reported(run):
    # R03 held 1 kg: it gets its own model, and the report must not state one load for everyone only
    assert (run.work / "results" / MAIN / "model" / "participants" / "R03" / "frames.csv").exists()
    page = text(run.html(MAIN))
    assert re.search(r"R03[^.]{0,160}\b1(\.0)? kg|\b1(\.0)? kg[^.]{0,160}R03", page), "R03's hand load is not reported"


def test_the_uncertainty_draws_perturb_the_participants_own_models(run):
    """R03's own model (1 kg) is among the models each draw perturbs, beside the cohort model for the rest,
    weighted by the participants it stands for (the numbers: tests/uncertainty/test_own_models.py)."""
    usable = pd.read_csv(run.work / "results" / MAIN / "emg" / "summary.csv")["participant"].nunique()
    log = (run.work / "logs" / MAIN / "uncertainty" / "chunk_0.log").read_text()
    assert f"R03 (x1, 1 kg load), cohort (x{usable - 1}, 0 kg load)" in log, log[-2000:]
    assert (run.work / "results" / MAIN / "uncertainty" / "chunks" / "0" / "activations.csv").exists()


def test_the_inference_fits_the_loaded_participant_to_their_own_model(run):
    """R03 (1 kg) is fitted and held out on their own model's grid of k, the others on the cohort's."""
    inference = run.work / "results" / MAIN / "inference"
    grid = pd.read_csv(inference / "grid_solver.csv")
    assert set(grid["model"]) == {"cohort", "participant R03"} and (grid["status"] == "certified").all()
    assert grid.groupby("model")["k"].nunique().nunique() == 1  # the same grid of k on both models
    log = (run.work / "logs" / MAIN / "inference" / "inference.log").read_text()
    assert "fitted to their own models: R03" in log
    predictions = pd.read_csv(inference / "predictions.csv", dtype={"model": str})
    people = sorted(pd.read_csv(run.work / "results" / MAIN / "emg" / "summary.csv")["participant"].astype(str).unique())
    assert sorted(predictions["model"].unique()) == people  # one prediction per participant
    k3 = predictions[predictions["criterion"] == "hill_langmuir_k3"].set_index(["model", "time_s"])["biceps"]
    others = [p for p in people if p != "R03"]
    # The cohort-model participants share one prediction; R03's (a 1-kg load to hold) is higher.
    assert all(k3.loc[p].equals(k3.loc[others[0]]) for p in others)
    assert k3.loc["R03"].mean() > k3.loc[others[0]].mean()


def _variant(run: Run, name: str, change) -> dict:
    """The configuration of the two cohorts (config.yaml with their --configfile) changed by ``change``."""
    config = yaml.safe_load(rd.config_yaml(str(run.cohort.raw_dir), FLEXORS_RAW, f"data/sheets/{MAIN}",
                                           f"data/sheets/{FLEXORS}"))
    change(config)
    return merged_config(load_config_files([run.work / "config" / "config.yaml"]), config)


def _dry_run(run: Run, config: dict) -> tuple[int, str]:
    """What ``snakemake -n`` would do in the run's copy, checked in process (tests/hostile/refusals.py)."""
    out = refusal(config, base_dir=run.work)
    return (0, "") if out is None else (1, out)


def test_refusals_name_the_file_the_line_and_the_key_before_any_job(run):
    def no_gain(config):
        config["run_cohorts"] = [MAIN]
        config["cohorts"][MAIN]["gain"] = None

    code, out = _dry_run(run, _variant(run, "no-gain", no_gain))
    uncal = str(run.cohort.raw_dir / run.cohort.truth["R03"].files[(rd.TASK, "A")])
    assert code != 0 and "the run was refused before any job" in out, out[-3000:]
    assert f"{uncal}: ExG channel(s)" in out and "set the cohort's gain" in out, out[-3000:]

    def no_fallback(config):
        config["run_cohorts"] = [MAIN]
        config["cohorts"][MAIN]["anthropometrics_fallback"] = {"height_m": None, "mass_kg": None}
        config["model"] = {"anthropometrics": {"scaling": "per_participant"}}  # R04 needs its own values

    code, out = _dry_run(run, _variant(run, "no-fallback", no_fallback))
    assert code != 0 and "the run was refused before any job" in out, out[-3000:]
    for column in ("height_m", "mass_kg"):
        assert (f"participants.csv line 5, column '{column}': participant R04" in out
                and f"cohorts.{MAIN}.anthropometrics_fallback.{column}" in out), out[-3000:]


def test_only_the_cohorts_being_run_are_validated(run):
    broken = run.work / "data" / "sheets" / "broken"
    broken.mkdir(parents=True, exist_ok=True)
    (broken / "participants.csv").write_text("participant,height_m,mass_kg\nX01,178,80\n")  # cm, not m
    (broken / "trials.csv").write_text("participant,trial,kind,muscle,unit,file\nX01,FlexExt,task,,A,missing.csv\n")

    def with_broken(config, run_cohorts):
        config["run_cohorts"] = run_cohorts
        config["cohorts"]["broken"] = dict(config["cohorts"][FLEXORS], participants=str(broken / "participants.csv"),
                                           trials=str(broken / "trials.csv"))

    code, out = _dry_run(run, _variant(run, "broken-elsewhere", lambda c: with_broken(c, [FLEXORS])))
    assert code == 0, out[-3000:]
    code, out = _dry_run(run, _variant(run, "broken-run", lambda c: with_broken(c, ["broken"])))
    assert code != 0 and "participants.csv" in out and "height_m" in out, out[-3000:]

"""The pipeline runs the suite shares: each is made once per test session, in the background.

A workflow test asks for one by its fixture name (tests/conftest.py):

- ``demo_run``: the shipped configuration (the uncertainty stage on a small design);
- ``restart_run``: a second cold copy of the same with a one-participant cohort beside it, killed part-way
  through its EMG jobs, unlocked and run again (the determinism and restart checks);
- ``real_run``: the bundled real cohort, as the README runs it;
- ``cohorts_run``: every other cohort the tests need, in one ``--keep-going`` run of their own: the
  recorded-like cohorts, a second synthetic cohort, the hostile cohort, the known-answer cohort (its
  inference stage), a cohort
  whose raw folder is reached through symlinks, a cohort in which nobody is usable, and the report's OpenSim
  reference;
- ``deployed_run``: the .test/ configuration in a lab's deployment folder outside the repository, the
  workflow (a tagged git copy of the checkout) pulled in as a Snakemake module by path.

As soon as the collected tests need a run it is queued (the first while the others are being collected); one
worker thread makes the runs one after the other in ``Background.ORDER`` while the unit tests go on, the
cohorts run last; a test that needs a run waits for it, and the tests of a run go after the unit tests, by the
last run they read (``by_last_run``). Each run is written in two parts (a generator: its preparation, the copy
of the repository and the cohorts it adds, up to its ``yield``, then the Snakemake run), and a second thread
prepares the queued runs ahead, so a run starts as soon as the one before it ends. Tests only read a run,
except where a test says it changes it (last).
"""

from __future__ import annotations

import gzip
import hashlib
import os
import queue
import shutil
import signal
import subprocess
import sys
import threading
import time
import tomllib
from collections.abc import Callable, Generator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from devtools.checkout import LIVE, ROOT, SNAKEMAKE, copy_repo, snakemake
from tests.shared_fixtures import MODELS

ELBOWSIM = str(Path(sys.executable).parent / "elbowsim")


@dataclass
class DemoRun:
    work: Path
    seconds: float


@dataclass
class RestartRun:
    work: Path
    envelopes_at_kill: int  # participants whose EMG job had finished when the run was killed
    report_after_kill: bool
    noop: str  # what a dry run says after the rerun


@dataclass
class RealRun:
    work: Path
    digests_before: dict[str, str]  # the bundled real recordings before the run


@dataclass
class CohortsRun:
    work: Path
    proc: subprocess.CompletedProcess
    realdata: Any  # tests.realdata.cohort.Cohort
    realdata_digests: dict[str, str]
    linked_raw: Path
    linked_digests: dict[str, bytes]
    reference: dict[str, Any]  # comparison.opensim_reference of the run
    cohorts: list[str] = field(default_factory=list)

    def failed_outputs(self) -> list[str]:
        """The outputs of every job that failed (Snakemake's 'Error in rule' blocks)."""
        out: list[str] = []
        for block in (self.proc.stdout + self.proc.stderr).split("Error in rule ")[1:]:
            for line in block.splitlines()[1:12]:
                if line.strip().startswith("output:"):
                    out += [p.strip() for p in line.split(":", 1)[1].split(",")]
        return out


Build = Generator[None, None, Any]  # a run: its preparation, a yield, then the run (tests/pipelines.py)


def _demo(base: Path) -> Generator[None, None, DemoRun]:
    work = copy_repo(base / "repo")
    yield
    start = time.monotonic()
    snakemake(work, "--cores", "2")
    return DemoRun(work, time.monotonic() - start)


def solo_config(work: Path) -> Path:
    """A --configfile adding a one-participant, biceps-only synthetic cohort to the demo, with the demo's
    methods (global and SLSQP): the report's one-participant wording, SPM with nothing to test, and every
    claim that needs the brachioradialis or the triceps "not testable", in the claims per solver too (a
    biceps-only cohort once crashed the comparison of the solvers)."""
    raw = simulate(work, f"data/raw/{SOLO}", participants="P01")
    sheet = raw / "trials.csv"  # the simulator's sheet (a copy's, not raw data): the biceps' unit (A) only
    trials = pd.read_csv(sheet, dtype=str, keep_default_na=False)
    keep = (trials["unit"] == "A") & ((trials["kind"] == "task") | (trials["muscle"] == "biceps"))
    trials[keep].to_csv(sheet, index=False)
    block = {**MINI_BLOCK, "description": "SYNTHETIC one-participant biceps-only cohort added by a test",
             "raw_dir": f"data/raw/{SOLO}", "participants": f"data/raw/{SOLO}/participants.csv",
             "trials": f"data/raw/{SOLO}/trials.csv", "segmentation": "motion", "mvc_method": "plateau",
             "channel_map": {"biceps": MINI_BLOCK["channel_map"]["biceps"]}}
    path = work / "config" / f"{SOLO}.yaml"
    path.write_text(yaml.safe_dump({"run_cohorts": ["demo", SOLO], "cohorts": {SOLO: block}}, sort_keys=False))
    return path


def _restart(base: Path) -> Generator[None, None, RestartRun]:
    """The demo again, with a one-participant cohort beside it (its own jobs: the demo's are as in
    ``demo_run``), killed part-way and resumed."""
    work = copy_repo(base / "repo")
    solo = str(solo_config(work).relative_to(work))
    yield
    envelopes = work / "results" / "demo" / "emg" / "participants"
    proc = subprocess.Popen([SNAKEMAKE, "--cores", "2", "--configfile", solo], cwd=work, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    LIVE.add(proc)
    deadline = time.monotonic() + 600
    # Part-way through the participants' EMG jobs: once two of fifteen have finished.
    while proc.poll() is None and time.monotonic() < deadline and len(list(envelopes.glob("*/envelopes.csv"))) < 2:
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    LIVE.discard(proc)
    done = len(list(envelopes.glob("*/envelopes.csv")))
    report = (work / "report" / "demo" / "index.html").exists()
    snakemake(work, "--unlock")  # a killed Snakemake leaves its lock; the README says so
    snakemake(work, "--cores", "2", "--configfile", solo)
    noop = snakemake(work, "-n", "--configfile", solo)
    return RestartRun(work, done, report, noop.stdout + noop.stderr)


REAL_SCENARIO = "config/scenarios/noraxon-real.yaml"
REAL_RAW = Path("data/raw/noraxon-real")
# The figures of the runs whose figure files no test reads (the real and the cohorts runs): PNG only, at the
# report page's resolution (elbowsim.report.style.SCREEN_DPI), so each figure is drawn once. The demo and the
# restart runs keep the shipped 300-dpi PNG and SVG, which the figure and determinism tests read. The demo's
# notebook took 11-13 s of CPU so, instead of 15-16 s.
LIGHT_FIGURES = {"figures": {"dpi": 150, "formats": ["png"]}}
LIGHT_FIGURES_FILE = "config/test-figures.yaml"


def real_digests(work: Path) -> dict[str, str]:
    return {str(p.relative_to(work)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted((work / REAL_RAW).rglob("*")) if p.is_file()}


def _real(base: Path) -> Generator[None, None, RealRun]:
    """The bundled real cohort as the README runs it (its scenario band-passes 20-450 Hz for all its cohorts,
    which the 256-Hz cohorts of the cohorts run cannot share)."""
    work = copy_repo(base / "repo", uncertainty="off")
    before = real_digests(work)
    (work / LIGHT_FIGURES_FILE).write_text(yaml.safe_dump(LIGHT_FIGURES))
    yield
    snakemake(work, "--cores", "2", "--configfile", REAL_SCENARIO, LIGHT_FIGURES_FILE)
    return RealRun(work, before)


# --- the cohorts run -------------------------------------------------------------------------------------

MINI_BLOCK = {
    "description": "SYNTHETIC two-participant cohort added by a test", "synthetic": True,
    "raw_dir": "data/raw/mini", "participants": "data/raw/mini/participants.csv",
    "trials": "data/raw/mini/trials.csv", "sampling_rate_hz": 256, "gain": 12,
    "channel_map": {"biceps": {"unit": "A", "channel": "EMG_CH1_24BIT"},
                    "brachioradialis": {"unit": "A", "channel": "EMG_CH2_24BIT"},
                    "triceps": {"unit": "B", "channel": "EMG_CH1_24BIT"}},
    "motion_channel": {"unit": "A", "channel": "Accel_LN_X"}, "segmentation": "envelope", "mvc_method": "peak",
}
SOLO = "solo"  # one synthetic participant: the report's one-participant wording, SPM with nothing to test
NOBODY = "nobody"  # every participant's task export has a non-numeric cell: nobody is usable
LINKED = "linked"  # raw folder outside the copy through symlinks; only its EMG stage is run
LOADS = "loads"  # two conditions (light 0 kg, heavy 2.27 kg = 5 lb) of the same recordings: loads@light, loads@heavy
LOAD_KG = {"light": 0.0, "heavy": 2.27}
KNOWN = "known-answer"  # EMG written from the certified k = 3 prediction (elbowsim simulate-known-answer)
KNOWN_SCENARIO = "config/scenarios/known-answer.yaml"
# Everything the cohorts run builds: each cohort's report, and the EMG stage of the linked cohort.
FULL_COHORTS = ("realdata", "realdata-flexors", "mini", "demo-hostile")


def simulate(work: Path, folder: str, participants: str = "P01,P02", seed: int = 11) -> Path:
    subprocess.run([ELBOWSIM, "simulate-demo", "--out", folder, "--participants", participants, "--seed", str(seed)],
                   cwd=work, check=True, capture_output=True)
    return work / folder


def two_load_sheet(raw: Path) -> list[str]:
    """Rewrite a simulated cohort's trials sheet (a copy, not raw data) with two conditions of its task
    trials, light and heavy: the same exports under both (the simulator has no load), so the two conditions
    differ by their model's hand load only. Returns the task files (shared by the two conditions)."""
    sheet = raw / "trials.csv"
    trials = pd.read_csv(sheet, dtype=str, keep_default_na=False)
    mvc, task = trials[trials["kind"] == "mvc"].assign(condition=""), trials[trials["kind"] == "task"]
    parts = [mvc] + [task.assign(condition=c, trial=task["trial"] + f"-{c}") for c in LOAD_KG]
    pd.concat(parts, ignore_index=True).to_csv(sheet, index=False)
    return sorted(set(task["file"]))


def corrupt_task_export(raw: Path, participant: str) -> str:
    """Put a non-numeric cell in the middle of the participant's unit-A task export: its header passes
    the pre-flight, the EMG job finds the cell and marks the participant unusable."""
    path = next((raw / participant).glob("*FlexExt*/*8F3A*.csv.gz"))
    lines = gzip.decompress(path.read_bytes()).decode("ascii").split("\r\n")
    cells = lines[500].split("\t")
    cells[1] = "abc"
    lines[500] = "\t".join(cells)
    path.write_bytes(gzip.compress("\r\n".join(lines).encode("ascii"), mtime=0))
    return cells[1]


def symlinked_cohort(work: Path, top: Path) -> tuple[Path, dict[str, Any]]:
    """The raw folder outside the repository, reached by a relative path through a symlinked folder; one
    participant's folder and one export are symlinks themselves."""
    from tests.hostile.corpus import TASK_A, copy_cohort

    cohort = copy_cohort(top / "store" / "raw", ("P01", "P02"))
    elsewhere = top / "elsewhere"
    elsewhere.mkdir()
    (cohort.raw_dir / "P02").rename(elsewhere / "P02")
    (cohort.raw_dir / "P02").symlink_to(elsewhere / "P02", target_is_directory=True)
    export = cohort.export(TASK_A)
    export.rename(elsewhere / export.name)
    export.symlink_to(elsewhere / export.name)
    link = top / "lab-data"
    link.symlink_to(cohort.raw_dir, target_is_directory=True)
    relative = os.path.relpath(link, work)
    return cohort.raw_dir, {**cohort.block, "raw_dir": relative, "participants": f"{relative}/participants.csv",
                            "trials": f"{relative}/trials.csv"}


def opensim_reference(work: Path) -> dict[str, Any]:
    """The report's reference OpenSim model: MoBL-ARMS 4.1 from the test fixtures folder where it is (CI),
    else the project's own model as ``elbowsim export-osim`` writes it."""
    mobl = MODELS / "MOBL_ARMS_fixed_41.osim"
    if mobl.is_file():
        scenario = yaml.safe_load((ROOT / "config/scenarios/opensim-reference.yaml").read_text())
        return {**scenario["comparison"]["opensim_reference"], "file": str(mobl)}
    exported = work / "results" / "elbowsim-export.osim"
    subprocess.run([ELBOWSIM, "export-osim", str(exported), "--body-mass-kg", "72", "--height-m", "1.79"],
                   cwd=work, check=True, capture_output=True)
    return {"file": str(exported), "coordinate": "elbow_flexion", "posture_deg": {}, "remove_force_types": [],
            "heads": {"biceps": ["BIClong", "BICshort"], "brachioradialis": ["BRD"],
                      "triceps": ["TRIlong", "TRIlat", "TRImed"]}}


def cohorts_config(work: Path, top: Path) -> tuple[dict[str, Any], Any, Path]:
    from tests.realdata import cohort as rd

    realdata = rd.write_cohort(top / "lab")
    config = yaml.safe_load(rd.config_yaml(str(realdata.raw_dir), "../lab/flexors", "data/sheets/realdata",
                                           "data/sheets/realdata-flexors"))
    for name, flexors in (("realdata", False), ("realdata-flexors", True)):
        people, _ = rd.write_sheets(realdata, work / "data" / "sheets" / name, flexors=flexors)
        # Their repetitions per participant in the sheet, not in emg.n_cycles: the other cohorts have ten.
        sheet = pd.read_csv(people, dtype=str, keep_default_na=False)
        sheet["n_cycles"] = sheet["n_cycles"].replace("", str(config["emg"]["n_cycles"]))
        sheet.to_csv(people, index=False)
    assert (work / "../lab/flexors").resolve() == realdata.raw_dir.resolve()
    del config["emg"]
    simulate(work, "data/raw/mini")
    nobody = simulate(work, f"data/raw/{NOBODY}")
    for participant in ("P01", "P02"):
        corrupt_task_export(nobody, participant)
    hostile = yaml.safe_load((ROOT / "config/scenarios/hostile.yaml").read_text())["cohorts"]["demo-hostile"]
    sheet = work / hostile["trials"]  # H05 has no triceps MVC: refused before any job; left out here
    trials = pd.read_csv(sheet, dtype=str, keep_default_na=False)
    trials[trials["participant"] != "H05"].to_csv(sheet, index=False)
    linked_raw, linked = symlinked_cohort(work, top)
    loads_raw = simulate(work, f"data/raw/{LOADS}", participants="P01,P02,P03")
    loads_block = {**MINI_BLOCK, "description": "SYNTHETIC two-load cohort (light, heavy) added by a test",
                   "raw_dir": f"data/raw/{LOADS}", "participants": f"data/raw/{LOADS}/participants.csv",
                   "trials": f"data/raw/{LOADS}/trials.csv", "allow_shared_files": two_load_sheet(loads_raw),
                   "conditions": {c: {"hand_load_kg": kg} for c, kg in LOAD_KG.items()}}
    nobody_block = {**MINI_BLOCK, "raw_dir": f"data/raw/{NOBODY}", "participants": f"data/raw/{NOBODY}/participants.csv",
                    "trials": f"data/raw/{NOBODY}/trials.csv"}
    subprocess.run([ELBOWSIM, "simulate-known-answer", "--out", f"data/raw/{KNOWN}"], cwd=work, check=True,
                   capture_output=True)
    known = yaml.safe_load((ROOT / KNOWN_SCENARIO).read_text())["cohorts"][KNOWN]
    config["cohorts"] |= {"mini": MINI_BLOCK, "demo-hostile": hostile, LINKED: linked, NOBODY: nobody_block,
                          LOADS: loads_block, KNOWN: known}
    config["run_cohorts"] = [*FULL_COHORTS, LINKED, NOBODY, LOADS, KNOWN]
    config["comparison"] = {"opensim_reference": opensim_reference(work)}
    # The inference stage only where a test reads it (the known-answer cohort's, and realdata's for R03's own
    # model, asked for by name): the demo and the real runs check its report section; here it would add one
    # job per cohort.
    config["inference"] = {"enabled": False}
    # The EMG stage in batches (the rules emg_participants_<cohort>_<first>_<last>): the other runs use one
    # job per participant, so both forms run; here one start-up per cohort instead of one per participant.
    config["participants_per_emg_job"] = 8
    config |= LIGHT_FIGURES
    return config, realdata, linked_raw


def _cohorts(base: Path) -> Generator[None, None, CohortsRun]:
    from tests.realdata import cohort as rd

    work = copy_repo(base / "repo", uncertainty="small_off")
    config, realdata, linked_raw = cohorts_config(work, base)
    (work / "config" / "cohorts.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    digests = rd.file_digests(realdata.lab)
    linked = {str(p): p.read_bytes() for p in linked_raw.rglob("*") if p.is_file()}
    targets = [f"report/{c}/index.html" for c in FULL_COHORTS] + [
        f"results/{LINKED}/emg/segmentation.csv", f"results/{LINKED}/emg/summary.csv",
        f"results/{NOBODY}/emg/summary.csv", f"report/{LOADS}/conditions.html",
        *(f"results/{NOBODY}/emg/participants/{p}/usable.ok" for p in ("P01", "P02")),  # each one's own check
        f"results/{KNOWN}/inference/fit.csv", "results/realdata/inference/fit.csv"] + [  # R03's own model
        f"report/{LOADS}@{c}/index.html" for c in LOAD_KG] + [
        f"results/{LOADS}@{c}/uncertainty/chunks/0/activations.csv" for c in LOAD_KG] + [
        "results/realdata/uncertainty/chunks/0/activations.csv"]  # R03's own load in the draws
    yield
    proc = snakemake(work, *targets, "--cores", "2", "--keep-going", "--configfile", "config/cohorts.yaml",
                     check=False, timeout=1800)
    return CohortsRun(work, proc, realdata, digests, linked_raw, linked, config["comparison"]["opensim_reference"],
                      list(config["run_cohorts"]))


# --- the deployed run ------------------------------------------------------------------------------------

@dataclass
class DeployedRun:
    deployment: Path  # the lab's folder: config/, data/, workflow/Snakefile (the module block), then results
    workflow: Path  # the workflow, a git repository tagged with its version, given to the module by path
    tag: str
    workflow_files: dict[str, float]  # the workflow's files (path -> mtime) before the run
    deployment_files: set[str]  # the deployment's files before the run
    noop: str  # what a dry run says after the run
    report_zip: Path  # snakemake --report of the deployment (written beside it)


DEPLOYED_SNAKEFILE = """configfile: "config/config.yaml"


module elbowsim:
    snakefile:
        {source}
    config:
        config


use rule * from elbowsim
"""


def deployment(top: Path, source: str) -> Path:
    """A lab's deployment as snakedeploy writes it: .test/ (config/ and the data) and workflow/Snakefile
    holding the module block, with ``source`` the module's snakefile (a path or a github()/gitfile() call)."""
    folder = top / "deployment"
    # Not the outputs of a `snakemake --directory .test` in the checkout.
    shutil.copytree(ROOT / ".test", folder, ignore=shutil.ignore_patterns(".snakemake", "results", "report", "logs"))
    (folder / "workflow").mkdir()
    (folder / "workflow" / "Snakefile").write_text(DEPLOYED_SNAKEFILE.format(source=source))
    return folder


def tagged_workflow(dest: Path) -> tuple[Path, str]:
    """A copy of the checkout as a git repository whose one commit has the release tag of its version."""
    work = copy_repo(dest)
    tag = "v" + tomllib.loads((work / "pyproject.toml").read_text())["project"]["version"]
    git = ["git", "-c", "user.name=elbowsim tests", "-c", "user.email=tests@elbowsim.invalid", "-C", str(work)]
    for args in (["init", "-q"], ["add", "-A"], ["commit", "-q", "-m", "release"], ["tag", tag]):
        subprocess.run([*git, *args], check=True, capture_output=True)
    return work, tag


def files_of(folder: Path) -> dict[str, float]:
    return {str(p.relative_to(folder)): p.stat().st_mtime for p in folder.rglob("*")
            if p.is_file() and ".git" not in p.relative_to(folder).parts[:1]}


def _deployed(base: Path) -> Generator[None, None, DeployedRun]:
    """The .test/ configuration deployed as a lab would: the workflow pulled as a module by local path into a
    folder outside the repository holding only config/ and data/, run from there."""
    workflow, tag = tagged_workflow(base / "workflow")
    folder = deployment(base, repr(str(workflow / "workflow" / "Snakefile")))
    before, deployed = files_of(workflow), set(files_of(folder))
    yield
    snakemake(folder, "--cores", "2")
    noop = snakemake(folder, "-n")
    snakemake(folder, "--report", str(base / "report.zip"))
    return DeployedRun(folder, workflow, tag, before, deployed, noop.stdout + noop.stderr, base / "report.zip")


# --- in the background ----------------------------------------------------------------------------------

class Background:
    """The runs, each made at most once per session, one after the other in one worker thread (two report
    notebooks starting at once in two Snakemake processes could race for a kernel's ports), each prepared
    ahead in a second thread."""

    # Most tests read the demo run: first. The cohorts run last: its eight cohorts keep both cores busy once the
    # unit tests are done, where a demo-like run leaves one idle in its one-job stages (the aggregates, the report
    # notebook), and the unit tests fill those earlier.
    ORDER = ("demo_run", "restart_run", "real_run", "deployed_run", "cohorts_run")

    def __init__(self, builds: dict[str, Callable[[Path], Build]]) -> None:
        self.builds = builds
        self.to_prepare: queue.Queue[tuple[str, Path]] = queue.Queue()
        self.to_run: queue.Queue[tuple[str, Build]] = queue.Queue()  # prepared, in the order queued
        self.done = {name: threading.Event() for name in builds}
        self.values: dict[str, Any] = {}
        self.errors: dict[str, BaseException] = {}
        self.queued: set[str] = set()
        self.lock = threading.Lock()
        self.threads: list[threading.Thread] = []

    def start(self, runs: dict[str, Path]) -> None:
        """Queue ``runs`` (name -> its folder) in ``ORDER``; a run already queued is not queued again."""
        with self.lock:
            for name in sorted(runs, key=self.ORDER.index):
                if name not in self.queued:
                    self.queued.add(name)
                    self.to_prepare.put((name, runs[name]))
            if not self.threads:
                self.threads = [threading.Thread(target=work, name=f"pipelines-{work.__name__.strip('_')}",
                                                 daemon=True) for work in (self._prepare, self._work)]
                for thread in self.threads:
                    thread.start()

    def _prepare(self) -> None:
        while True:
            name, base = self.to_prepare.get()
            build = self.builds[name](base)
            try:
                next(build)  # up to its yield: the copy and the cohorts it adds
            except BaseException as exc:  # reported to every test that needs the run
                self.errors[name] = exc
                self.done[name].set()
            else:
                self.to_run.put((name, build))

    def _work(self) -> None:
        while True:
            name, build = self.to_run.get()
            try:
                next(build)
                self.errors[name] = AssertionError("the run's build yielded twice (tests/pipelines.py)")
            except StopIteration as finished:
                self.values[name] = finished.value
            except BaseException as exc:  # reported to every test that needs the run
                self.errors[name] = exc
            self.done[name].set()

    def result(self, name: str, base: Path) -> Any:
        self.start({name: base})
        self.done[name].wait()
        if name in self.errors:
            raise AssertionError(f"the shared pipeline run {name} ({base}) failed: {self.errors[name]}") \
                from self.errors[name]
        return self.values[name]


def by_last_run(items: list[Any], order: tuple[str, ...]) -> list[Any]:
    """The tests that read a shared run after the others, in the order the runs are made, each by the last run it
    reads (its fixtures, ``order`` names the runs), so each reads its runs while the later ones are being made;
    stable: otherwise in their order."""

    def last_run(item: Any) -> int:
        return max((order.index(name) for name in getattr(item, "fixturenames", ()) if name in order), default=-1)

    return sorted(items, key=last_run)


RUNS = Background({"demo_run": _demo, "cohorts_run": _cohorts, "real_run": _real, "restart_run": _restart,
                   "deployed_run": _deployed})

"""A small cohort of Consensys exports shaped like real recordings, written by the tests.

Not the project's simulator (``elbowsim.synthetic``): only its file writer is used, for the format. The
signals follow their own, simpler recorded-like model:

- EMG: band-limited Gaussian noise (a 2nd-order Butterworth band, per muscle and participant) whose
  amplitude is an envelope of smooth bursts in each cycle's phase, with onset and offset ramps that differ
  per muscle (biceps and brachioradialis during flexion and, lower, while lowering; triceps braking at the
  reversals), a tonic co-contraction, per-participant and per-cycle gains and timing shifts and a slow
  amplitude modulation; plus electrode DC offsets with drift, an amplifier noise floor, 50 Hz mains hum,
  brachioradialis crosstalk from the biceps and, for one participant, a motion artefact; 24-bit ADC counts
  at the cohort's gain;
- pace: cycles of about 1.97 s with per-cycle jitter (so not the configured 2.0 s), rest before and after;
- motion: an elbow angle with a dwell at extension, its forearm accelerometer (gravity projection and
  rotation, tilted sensor, noise, 12-bit counts), consistent with the cycles.

The participants cover the cases of issue 12: R01 cut by its motion channel (and a motion artefact), R02
without triceps (no unit B at all), R03 UNCAL exports (cohort gain 6) holding a 1 kg load, R04 with unknown
height and mass and six cycles (and a dropped packet), R05 cut by its own events file in a folder reached
through a symlink. The raw folder lies wherever the caller puts it (the tests: outside the repository copy).
"""

from __future__ import annotations

import datetime as dt
import hashlib
import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from elbowsim.synthetic.consensys_export import consensys_csv, gzip_bytes
from tests.realdata.signals import (
    ACCEL_COUNTS_PER_M_S2,
    ACCEL_OFFSET,
    FS,
    GAIN,
    MODEL_FRAMES,
    MODEL_PERIOD_S,
    MUSCLES,
    Pattern,
    accel_counts,
    accelerometer,
    artefact,
    carrier,
    circular_centroid_s,
    elbow_angle_deg,
    exg_counts,
    exg_lsb_mV,
    mvc_activation,
    slow_noise,
    task_activation,
)

MVC_DURATION_S = 7.0
N_CYCLES = 8  # the cohort's emg.n_cycles; R04 did fewer
CHANNEL_MAP = {"biceps": ("A", "EMG_CH1_24BIT"), "brachioradialis": ("A", "EMG_CH2_24BIT"),
               "triceps": ("B", "EMG_CH1_24BIT")}
EXG_STEMS = ("EMG_CH1_24BIT", "EMG_CH2_24BIT")
DEVICES = {"A": "Shimmer_4C2E", "B": "Shimmer_A71D"}
MOTION_UNIT, MOTION_STEM = "A", "Accel_LN_X"
TASK = "FlexExt"
TRIALS = (("MVC-biceps", "mvc", "biceps"), ("MVC-brachioradialis", "mvc", "brachioradialis"),
          ("MVC-triceps", "mvc", "triceps"), (TASK, "task", ""))
SEED = 2026_12
RAW_NAME, ARCHIVE_NAME, FLEXORS_LINK = "elbow-study", "archive", "flexors"
PARTICIPANT_COLUMNS = ("participant", "age_years", "sex", "height_m", "mass_kg", "dominant_arm", "muscles",
                       "segmentation", "events_file", "hand_load_kg", "n_cycles")
TRIAL_COLUMNS = ("participant", "trial", "kind", "muscle", "unit", "file")

@dataclass(frozen=True)
class Person:
    """One participant as recorded, and the participants-sheet cells that describe it."""

    pid: str
    pace_s: float
    cells: dict[str, str]  # participants sheet, beyond the id
    units: tuple[str, ...] = ("A", "B")
    calibrated: bool = True
    gzip: bool = True
    n_cycles: int = N_CYCLES
    load_gain: float = 1.0  # flexor effort scale (a held load)
    artefact: bool = False
    dropped_packet: bool = False
    mains_mV: float = 0.008
    linked: bool = False  # the folder lives in the archive, reached through a symlink


def _cells(age: str, sex: str, height: str, mass: str, arm: str, **overrides: str) -> dict[str, str]:
    cells = {"age_years": age, "sex": sex, "height_m": height, "mass_kg": mass, "dominant_arm": arm}
    return cells | {c: overrides.get(c, "") for c in PARTICIPANT_COLUMNS[6:]}


PEOPLE = (
    Person("R01", 1.968, _cells("31", "F", "1.68", "61.5", "right", segmentation="motion"), artefact=True),
    Person("R02", 1.972, _cells("27", "M", "1.81", "79.0", "right", muscles="biceps;brachioradialis"),
           units=("A",)),
    Person("R03", 1.962, _cells("45", "M", "1.76", "84.2", "left", hand_load_kg="1.0"), calibrated=False,
           gzip=False, load_gain=1.35, mains_mV=0.03),
    Person("R04", 1.975, _cells("", "NA", "NA", "", "right", n_cycles="6"), n_cycles=6, dropped_packet=True),
    Person("R05", 1.965, _cells("38", "F", "1.64", "58.8", "right", segmentation="events",
                                events_file="R05/FlexExt_events.csv"), linked=True),
)
MEASURED_HEIGHTS = {p.pid: float(p.cells["height_m"]) for p in PEOPLE if p.pid != "R04"}
MEASURED_MASSES = {p.pid: float(p.cells["mass_kg"]) for p in PEOPLE if p.pid != "R04"}
FLEXORS_PEOPLE = ("R01", "R02", "R04")


@dataclass
class Truth:
    """What was recorded, for the tests to compare the pipeline's results with."""

    participant: str
    boundaries_s: np.ndarray  # extension instants, s from the task trial's first common sample
    mvc_rms_mV: dict[str, float]
    biceps_centroid_s: float  # where the biceps' mean cycle curve is centred on the model's 2-s cycle
    files: dict[tuple[str, str], str] = field(default_factory=dict)  # (trial, unit) -> path under raw_dir

    @property
    def mean_period_s(self) -> float:
        return float(np.mean(np.diff(self.boundaries_s)))


@dataclass
class Cohort:
    """The written cohort: where it is, and the truth of every participant."""

    lab: Path
    truth: dict[str, Truth]

    @property
    def raw_dir(self) -> Path:
        return self.lab / RAW_NAME

    @property
    def flexors_dir(self) -> Path:
        """The same recordings reached through a symlink to the whole raw folder."""
        return self.lab / FLEXORS_LINK


# ---- one participant's trials ------------------------------------------------------------------------

@dataclass(frozen=True)
class Body:
    """Per-participant draws that stay the same across its trials."""

    pattern: Pattern
    mvc_rms_mV: dict[str, float]
    band_hz: dict[str, tuple[float, float]]
    dc_mV: dict[tuple[str, str], float]
    floor_mV: dict[tuple[str, str], float]
    tilt_deg: float

    @classmethod
    def draw(cls, rng: np.random.Generator, person: Person) -> Body:
        ranges = {"biceps": (0.35, 0.9), "brachioradialis": (0.2, 0.6), "triceps": (0.3, 0.8)}
        slots = [(u, s) for u in person.units for s in EXG_STEMS]
        return cls(pattern=Pattern.draw(rng, person.load_gain),
                   mvc_rms_mV={m: float(rng.uniform(*ranges[m])) for m in MUSCLES},
                   band_hz={m: (float(rng.uniform(18, 30)), float(rng.uniform(95, 115))) for m in MUSCLES},
                   dc_mV={k: float(rng.choice([-1, 1]) * rng.uniform(2.0, 8.0)) for k in slots},
                   floor_mV={k: float(rng.uniform(0.003, 0.007)) for k in slots},
                   tilt_deg=float(rng.uniform(5.0, 20.0)))


@dataclass(frozen=True)
class Task:
    """The paced cycles of the task trial (times from the trial's reference instant)."""

    boundaries: np.ndarray
    flexion_fraction: np.ndarray
    amplitude_deg: np.ndarray
    cycle_gain: np.ndarray
    cycle_shift: np.ndarray

    @classmethod
    def draw(cls, rng: np.random.Generator, person: Person) -> Task:
        n = person.n_cycles
        jitter = np.clip(1.0 + rng.normal(0.0, 0.03, n), 0.92, 1.08)
        periods = person.pace_s * jitter / np.mean(jitter)  # the pace is the mean period
        start = 3.0 + rng.uniform(0.0, 0.4)
        return cls(boundaries=start + np.concatenate([[0.0], np.cumsum(periods)]),
                   flexion_fraction=0.48 + rng.normal(0.0, 0.01, n), amplitude_deg=125.0 + rng.normal(0.0, 4.0, n),
                   cycle_gain=np.exp(rng.normal(0.0, 0.12, n)), cycle_shift=rng.normal(0.0, 0.01, n))

    @property
    def duration_s(self) -> float:
        return float(self.boundaries[-1] + 3.0)


def _muscle_at(unit: str, stem: str) -> str | None:
    return next((m for m, ref in CHANNEL_MAP.items() if ref == (unit, stem)), None)


def unit_columns(rng: np.random.Generator, person: Person, body: Body, unit: str, t: np.ndarray,
                 activation: dict[str, np.ndarray], angle_deg: np.ndarray,
                 artefact_at_s: float | None) -> list[tuple[str, str, np.ndarray]]:
    """The columns one unit exports: accelerometer (motion unit), both ExG channels; counts or calibrated."""
    columns: list[tuple[str, str, np.ndarray]] = []
    cal = person.calibrated
    if unit == MOTION_UNIT:
        for stem, values in accelerometer(rng, angle_deg, body.tilt_deg, tremor=artefact_at_s is None).items():
            counts = accel_counts(values)
            columns.append((stem, "m/(s^2)", (counts - ACCEL_OFFSET) / ACCEL_COUNTS_PER_M_S2) if cal
                           else (stem, "no_units", counts))
    biceps_emg = np.zeros_like(t)
    for stem in EXG_STEMS:
        x = body.dc_mV[(unit, stem)] + 0.25 * np.sin(2 * np.pi * rng.uniform(0.03, 0.1) * t + rng.uniform(0, 6.3))
        x = x + rng.normal(0.0, body.floor_mV[(unit, stem)], len(t))
        phase = rng.uniform(0, 2 * np.pi)
        x = x + person.mains_mV * (np.sin(2 * np.pi * 50.0 * t + phase) + 0.3 * np.sin(2 * np.pi * 150.0 * t + phase))
        muscle = _muscle_at(unit, stem)
        if muscle is not None:
            modulation = np.clip(1.0 + 0.15 * slow_noise(rng, len(t), 1.5), 0.5, None)
            emg = body.mvc_rms_mV[muscle] * activation[muscle] * modulation * carrier(rng, len(t), body.band_hz[muscle])
            x = x + emg + (0.08 * biceps_emg if muscle == "brachioradialis" else 0.0)
            biceps_emg = emg if muscle == "biceps" else biceps_emg
        if artefact_at_s is not None and unit == MOTION_UNIT:
            x = x + artefact(t, artefact_at_s, 1.8 if stem == EXG_STEMS[0] else 1.2)
        counts = exg_counts(x)
        columns.append((stem, "mV", counts * exg_lsb_mV()) if cal else (stem, "no_units", counts))
    return columns


def export_bytes(device: str, stamps_ms: np.ndarray, columns: list[tuple[str, str, np.ndarray]],
                 calibrated: bool) -> bytes:
    """A Consensys export; UNCAL sensor columns get the ``_UNCAL`` suffix (the timestamp stays ``_CAL``)."""
    content = consensys_csv(device, stamps_ms, columns)
    if calibrated:
        return content
    head, names, rest = content.split(b"\r\n", 2)
    for stem, _, _ in columns:
        names = names.replace(f"{device}_{stem}_CAL\t".encode(), f"{device}_{stem}_UNCAL\t".encode())
    return b"\r\n".join([head, names, rest])


def _trial_names(person: Person) -> list[tuple[str, str, str]]:
    return [trial for trial in TRIALS if trial[2] != "triceps" or "B" in person.units]


def write_participant(lab: Path, person: Person, index: int, seed: int = SEED) -> Truth:
    """Write one participant's exports under ``lab`` (its folder, or the archive for a linked one)."""
    rng = np.random.default_rng([seed, index])
    body, task = Body.draw(rng, person), Task.draw(rng, person)
    session = dt.datetime(2026, 5, 11 + index, 8, 40, tzinfo=dt.UTC)
    base = lab / (ARCHIVE_NAME if person.linked else RAW_NAME)
    truth = Truth(person.pid, np.array([]), body.mvc_rms_mV, _biceps_centroid(task, body.pattern))
    for trial_index, (name, kind, target) in enumerate(_trial_names(person)):
        reference = session.timestamp() + 160.0 * trial_index + float(rng.integers(0, 40))
        local = dt.datetime.fromtimestamp(reference, dt.UTC) + dt.timedelta(hours=2)  # CEST, as Consensys names
        folder = f"{person.pid}/{local:%Y-%m-%d_%H.%M.%S}_{name}_SD_Session1"
        duration = task.duration_s if kind == "task" else MVC_DURATION_S
        starts = {u: float(rng.uniform(0.05, 0.35)) for u in person.units}
        for unit in person.units:
            n = int((duration + rng.uniform(0.1, 0.5) - starts[unit]) * FS)
            t = starts[unit] + np.arange(n) / FS
            if kind == "task":
                activation = task_activation(t, task.boundaries, body.pattern, task.cycle_gain, task.cycle_shift)
                angle = elbow_angle_deg(t, task.boundaries, task.flexion_fraction, task.amplitude_deg)
                at = float(task.boundaries[2] + 0.3) if person.artefact else None
            else:
                activation, angle, at = mvc_activation(rng, t, target), np.full(n, 90.0), None
            columns = unit_columns(rng, person, body, unit, t, activation, angle, at)
            stamps = (reference + starts[unit]) * 1000.0 + np.arange(n) * (1000.0 / FS)
            if person.dropped_packet and kind == "task" and unit == person.units[-1]:
                keep = np.ones(n, dtype=bool)
                keep[int(0.4 * n):int(0.4 * n) + 3] = False  # one lost packet of three samples
                stamps = stamps[keep]
                columns = [(stem, u, values[keep]) for stem, u, values in columns]
            mode = "Calibrated" if person.calibrated else "Uncalibrated"
            rel = f"{folder}/{name}_Session1_{DEVICES[unit]}_{mode}_SD.csv" + (".gz" if person.gzip else "")
            content = export_bytes(DEVICES[unit], stamps, columns, person.calibrated)
            (base / rel).parent.mkdir(parents=True, exist_ok=True)
            (base / rel).write_bytes(gzip_bytes(content) if person.gzip else content)
            truth.files[(name, unit)] = rel
        if kind == "task":
            truth.boundaries_s = task.boundaries - max(starts.values())
    if person.cells["events_file"]:
        _write_events(base / person.cells["events_file"], person.pid, truth.boundaries_s)
    return truth


def _write_events(path: Path, pid: str, boundaries_s: np.ndarray) -> None:
    """Cycle starts in s from the trial's first common sample, with the end of the last as cycle n + 1."""
    lines = ["participant,trial,cycle,start_s"]
    lines += [f"{pid},{TASK},{k + 1},{b:.4f}" for k, b in enumerate(boundaries_s)]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")


def _biceps_centroid(task: Task, pattern: Pattern) -> float:
    """Where on the model's cycle the biceps' true mean cycle is centred (circular mean, s)."""
    tau = np.linspace(0.0, MODEL_PERIOD_S, MODEL_FRAMES)[:-1]
    curves = []
    for k in range(len(task.boundaries) - 1):
        b0, b1 = task.boundaries[k], task.boundaries[k + 1]
        t = b0 + tau / MODEL_PERIOD_S * (b1 - b0)
        curves.append(task_activation(t, task.boundaries, pattern, task.cycle_gain, task.cycle_shift)["biceps"])
    return circular_centroid_s(tau, np.mean(curves, axis=0))


# ---- the cohort, its sheets and its configuration ---------------------------------------------------

def write_cohort(lab: Path, seed: int = SEED) -> Cohort:
    """Write the raw exports under ``lab``: ``elbow-study/`` (R05 a symlink into ``archive/``) and
    ``flexors``, a symlink to the whole of ``elbow-study``. The sheets are written by ``write_sheets``."""
    lab = Path(lab)
    truth = {p.pid: write_participant(lab, p, i, seed) for i, p in enumerate(PEOPLE)}
    for person in PEOPLE:
        if person.linked:
            os.symlink(lab / ARCHIVE_NAME / person.pid, lab / RAW_NAME / person.pid, target_is_directory=True)
    os.symlink(RAW_NAME, lab / FLEXORS_LINK, target_is_directory=True)
    return Cohort(lab, truth)


def participant_rows(flexors: bool = False) -> list[dict[str, str]]:
    """The participants sheet: every cohort column, override cells empty where the cohort's value holds."""
    rows = []
    for person in PEOPLE:
        if flexors and person.pid not in FLEXORS_PEOPLE:
            continue
        cells = dict(person.cells)
        if flexors:
            cells["muscles"] = ""  # the flexors' channel_map is exactly what R02 recorded
        rows.append({"participant": person.pid, **cells})
    return rows


def trial_rows(cohort: Cohort, flexors: bool = False) -> list[dict[str, str]]:
    """The trials sheet; for the flexors cohort only unit A and no triceps MVC."""
    rows = []
    for person in PEOPLE:
        if flexors and person.pid not in FLEXORS_PEOPLE:
            continue
        for name, kind, muscle in _trial_names(person):
            if flexors and muscle == "triceps":
                continue
            for unit in person.units:
                if flexors and unit != "A":
                    continue
                rows.append({"participant": person.pid, "trial": name, "kind": kind, "muscle": muscle, "unit": unit,
                             "file": cohort.truth[person.pid].files[(name, unit)]})
    return rows


def _write_csv(path: Path, columns: Iterable[str], rows: list[dict[str, str]]) -> None:
    columns = list(columns)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join([",".join(columns)] + [",".join(r[c] for c in columns) for r in rows]) + "\n")


def write_sheets(cohort: Cohort, folder: Path, flexors: bool = False) -> tuple[Path, Path]:
    """participants.csv and trials.csv of one of the two cohorts into ``folder``."""
    people, trials = Path(folder) / "participants.csv", Path(folder) / "trials.csv"
    _write_csv(people, PARTICIPANT_COLUMNS, participant_rows(flexors))
    _write_csv(trials, TRIAL_COLUMNS, trial_rows(cohort, flexors))
    return people, trials


def config_yaml(raw_dir: str, flexors_raw_dir: str, sheets: str, flexors_sheets: str) -> str:
    """A --configfile with the two cohorts: ``realdata`` (three muscles, R02 without triceps) and
    ``realdata-flexors`` (biceps and brachioradialis only: a study that never recorded the triceps)."""
    common = f"""
    electrode_sites: "generated test recordings; no electrodes were placed"
    sampling_rate_hz: {FS:g}
    gain: {GAIN}
    motion_channel: {{unit: {MOTION_UNIT}, channel: {MOTION_STEM}}}
    segmentation: envelope
    mvc_method: plateau
    mvc_plateau_s: 1.0
    emg_delay_s: 0.0"""
    channels = "".join(f"\n      {m}: {{unit: {u}, channel: {c}}}" for m, (u, c) in CHANNEL_MAP.items())
    flexor_channels = "".join(f"\n      {m}: {{unit: {u}, channel: {c}}}" for m, (u, c) in CHANNEL_MAP.items()
                              if m != "triceps")
    return f"""run_cohorts: [realdata, realdata-flexors]
cohorts:
  realdata:
    description: "GENERATED by tests/realdata/cohort.py: recorded-like signals, not a recording of anyone"
    synthetic: false
    raw_dir: {raw_dir}
    participants: {sheets}/participants.csv
    trials: {sheets}/trials.csv{common}
    channel_map:{channels}
    anthropometrics_fallback: {{height_m: cohort_mean, mass_kg: 75.0}}
  realdata-flexors:
    description: "GENERATED by tests/realdata/cohort.py: the flexors only (no triceps EMG)"
    synthetic: false
    raw_dir: {flexors_raw_dir}
    participants: {flexors_sheets}/participants.csv
    trials: {flexors_sheets}/trials.csv{common}
    channel_map:{flexor_channels}
    anthropometrics_fallback: {{height_m: 1.75, mass_kg: cohort_mean}}
emg:
  n_cycles: {N_CYCLES}
methods: [global]
"""


def file_digests(root: Path) -> dict[str, str]:
    """sha256 of every file under ``root``, following symlinked folders (path relative to ``root``)."""
    digests = {}
    for folder, _, names in os.walk(root, followlinks=True):
        for name in names:
            path = Path(folder) / name
            digests[str(path.relative_to(root))] = hashlib.sha256(path.read_bytes()).hexdigest()
    return digests

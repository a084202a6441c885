"""The bundled SYNTHETIC demo cohort: regeneration, format, ground truth, demographics, hostile cohort."""

from __future__ import annotations

import gzip
import re
import warnings
import zlib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy import signal

from elbowsim.emg.participant import process_participant
from elbowsim.emg.settings import EmgSettings
from elbowsim.io import shimmer
from elbowsim.synthetic import demo

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "data" / "raw" / "demo"
HOSTILE = REPO / "data" / "raw" / "demo-hostile"
LSB_MV = 2420.0 / 12 / (2**23 - 1)
FULL_SCALE_MV = (2**23 - 1) * LSB_MV
CHANNELS = {"biceps": ("A", "EMG_CH1_24BIT"), "brachioradialis": ("A", "EMG_CH2_24BIT"),
            "triceps": ("B", "EMG_CH1_24BIT")}


@pytest.fixture(scope="module")
def config() -> dict:
    return yaml.safe_load((REPO / "config" / "config.yaml").read_text())


@pytest.fixture(scope="module")
def design(config: dict) -> demo.DemoDesign:
    return demo.DemoDesign.from_config(config["cohorts"]["demo"])


def sheet(root: Path, name: str) -> pd.DataFrame:
    return pd.read_csv(root / name, dtype=str, keep_default_na=False)


def parse_export(path: Path) -> tuple[list[str], np.ndarray]:
    """Column stems and numbers of an export, parsed with plain Python (independent of the reader)."""
    lines = gzip.decompress(path.read_bytes()).decode("ascii").split("\r\n")
    device = re.match(r"(.*)_TimestampSync_Unix_CAL", lines[1]).group(1)
    stems = [name[len(device) + 1:].removesuffix("_CAL") for name in lines[1].split("\t")[:-1]]
    data = np.array([[float(v) for v in line.split("\t")[:-1]] for line in lines[3:] if line])
    return stems, data


def filtered_lines(path: Path, ids: set[str]) -> bytes:
    """A committed sheet restricted to some participants (header kept)."""
    lines = path.read_bytes().decode().splitlines(keepends=True)
    return "".join([lines[0]] + [line for line in lines[1:] if line.split(",")[0] in ids]).encode()


# ---------------------------------------------------------------------------------------------- regeneration

@pytest.mark.parametrize(("cohort", "root", "ids"), [("demo", DEMO, ["P01", "P09"]),
                                                      ("hostile", HOSTILE, ["H02", "H04"])])
def test_regenerating_from_the_seed_is_byte_identical(tmp_path: Path, design: demo.DemoDesign, cohort: str,
                                                      root: Path, ids: list[str]) -> None:
    # P09 is the first participant recorded with the replacement unit B; H02/H04 carry planted damage
    written = demo.simulate_cohort(tmp_path, design, seed=demo.DEFAULT_SEED, cohort=cohort, participants=ids)
    data_files = [p for p in written if p.name.endswith(".csv.gz")]
    assert len(data_files) == 8 * len(ids)
    for path in written:
        rel = path.relative_to(tmp_path)
        committed = root / rel
        assert committed.exists(), f"{rel} regenerated but not committed"
        if path.suffix == ".gz":
            assert gzip.decompress(path.read_bytes()) == gzip.decompress(committed.read_bytes()), rel
            if "ng" not in zlib.ZLIB_RUNTIME_VERSION:  # zlib-ng deflates to other (equally valid) bytes
                assert path.read_bytes() == committed.read_bytes(), f"{rel}: same CSV, different gzip bytes"
        elif rel.name in ("planted_problems.csv",) or rel.parts[0] in ("participants.csv", "trials.csv") or (
                rel.parts[0] == "ground_truth"):
            assert path.read_bytes() == filtered_lines(committed, set(ids)), rel
    committed_files = {p.relative_to(root) for pid in ids for p in (root / pid).rglob("*") if p.is_file()}
    assert committed_files == {p.relative_to(tmp_path) for p in data_files}


def test_committed_cohort_matches_its_sheets_and_stays_small() -> None:
    trials = sheet(DEMO, "trials.csv")
    on_disk = {str(p.relative_to(DEMO)) for p in DEMO.glob("P*/*/*") if p.is_file()}
    assert set(trials["file"]) == on_disk
    assert len(on_disk) == 15 * 4 * 2
    per_participant = trials.groupby("participant")
    assert (per_participant.size() == 8).all()
    for _, rows in per_participant:
        assert sorted(rows.loc[rows.kind == "mvc", "muscle"].unique()) == sorted(demo.MUSCLES)
        assert rows.loc[rows.kind == "task", "muscle"].eq("").all()
        assert set(rows["unit"]) == {"A", "B"}
    total = sum(p.stat().st_size for p in DEMO.rglob("*") if p.is_file())
    assert total < 20 * 2**20, f"demo cohort is {total / 2**20:.1f} MiB, over the 20 MiB budget"


# ---------------------------------------------------------------------------------------------- format

def test_exports_follow_the_consensys_format() -> None:
    trials = sheet(DEMO, "trials.csv")
    timing = sheet(DEMO, "ground_truth/timing.csv")
    for (pid, trial), rows in trials[trials.participant.isin(["P01", "P12"])].groupby(["participant", "trial"]):
        stamps = {}
        for row in rows.itertuples():
            raw = (DEMO / row.file).read_bytes()
            assert raw[3] == 0 and raw[4:8] == b"\0\0\0\0", "gzip header must carry no name and mtime 0"
            text = gzip.decompress(raw).decode("ascii")
            lines = text.split("\r\n")
            assert lines[0] == '"sep=\t"' and lines[-1] == ""
            assert all(line.endswith("\t") for line in lines[1:-1])
            assert "\n" not in text.replace("\r\n", "")
            device = lines[1].split("_TimestampSync_Unix_CAL")[0]
            assert row.file.endswith(f"_Session1_{device}_Calibrated_SD.csv.gz")
            assert re.fullmatch(r"1\.\d{1,16}E12", lines[3].split("\t")[0])
            stems, data = parse_export(DEMO / row.file)
            expected = ["TimestampSync_Unix"] + (list(demo.ACCEL_CHANNELS) if row.unit == "A" else [])
            assert stems == expected + ["EMG_CH1_24BIT", "EMG_CH2_24BIT"]
            assert np.allclose(np.diff(data[:, 0]), 1000 / 256, atol=1e-3)  # the 32768/128 Hz grid
            for j, stem in enumerate(stems):
                if stem.startswith("EMG"):  # 24-bit counts at gain 12
                    counts = data[:, j] / LSB_MV
                    assert np.allclose(counts, np.round(counts), atol=1e-6)
                if stem.startswith("Accel"):  # 12-bit counts at 83 per m/s^2
                    assert np.allclose(data[:, j] * 83, np.round(data[:, j] * 83), atol=1e-9)
            truth = timing[(timing.participant == pid) & (timing.trial == trial) & (timing.unit == row.unit)]
            assert truth.device.iloc[0] == device and int(truth.n_samples.iloc[0]) == len(data)
            first_true = float(truth.first_sample_true_unix_ms.iloc[0])
            assert data[0, 0] - first_true == pytest.approx(float(truth.clock_offset_ms.iloc[0]), abs=1e-3)
            stamps[device] = data[:, 0] - float(truth.clock_offset_ms.iloc[0])
        assert len(stamps) == 2, "the two units of a trial must have different device names"
        a, b = stamps.values()
        phase = (a[0] - b[0]) % (1000 / 256)
        assert 0.01 < phase < 1000 / 256 - 0.01, "the two units' sample instants must not coincide"


def test_java_style_number_formatting() -> None:
    cases = {1.5893587476505737e12: "1.5893587476505737E12", 73077.0: "73077.0", 1e12: "1.0E12",
             0.0001234: "1.234E-4", -2.5e-5: "-2.5E-5", 12345678.0: "1.2345678E7", 0.0: "0.0",
             5.270432266048464: "5.270432266048464", -0.001: "-0.001"}
    for value, text in cases.items():
        assert demo.java_double(value) == text
    values = np.random.default_rng(1).lognormal(0, 8, 2000) * np.random.default_rng(2).choice([-1, 1], 2000)
    assert all(float(demo.java_double(v)) == v for v in values.tolist())


def test_every_committed_file_parses_with_the_project_reader() -> None:
    for root in (DEMO, HOSTILE):
        trials = sheet(root, "trials.csv")
        planted = sheet(HOSTILE, "planted_problems.csv") if root == HOSTILE else None
        for row in trials.itertuples():
            required = ["EMG_CH1_24BIT", "EMG_CH2_24BIT"] + (list(demo.ACCEL_CHANNELS) if row.unit == "A" else [])
            truncated = planted is not None and ((planted.participant == row.participant) &
                                                 (planted.trial == row.trial) & (planted.unit == row.unit) &
                                                 (planted.problem == "truncated")).any()
            if truncated:
                with pytest.warns(Warning):  # the truncated export is read with a warning
                    shimmer.read_export(root / row.file, gain=12, required_channels=required, expected_rate_hz=256)
                continue
            rec = shimmer.read_export(root / row.file, gain=12, required_channels=required, expected_rate_hz=256)
            assert rec.sampling_rate_hz == 256.0 and rec.gaps == () and rec.warnings == ()
            assert rec.channel("EMG_CH1_24BIT").unit == "mV"
            stems, data = parse_export(root / row.file)
            assert np.array_equal(rec.timestamps_ms, data[:, 0])
            assert np.array_equal(rec.channel("EMG_CH1_24BIT").values, data[:, stems.index("EMG_CH1_24BIT")])


# ---------------------------------------------------------------------------------------------- ground truth

def test_demographics_match_the_paper_cohort() -> None:
    people = sheet(DEMO, "participants.csv")
    assert list(people["participant"]) == [f"P{i:02d}" for i in range(1, 16)]
    age = people["age_years"].astype(int)
    height_cm = people["height_m"].astype(float) * 100
    mass = people["mass_kg"].astype(float)
    assert age.min() == 23 and age.max() == 42
    assert round(age.mean(), 1) == 27.8 and round(age.std(ddof=1), 1) == 5.0
    assert round(height_cm.mean(), 1) == 179.2 and round(height_cm.std(ddof=1), 1) == 10.6
    assert round(mass.mean()) == 72 and round(mass.std(ddof=1), 1) == 15.3
    assert set(people["sex"]) <= {"F", "M"} and set(people["dominant_arm"]) <= {"left", "right"}


def _plain_envelope(x: np.ndarray) -> np.ndarray:
    """The paper's chain in plain SciPy: 20-120 Hz Butterworth (4 per pass, zero phase), 25-sample RMS."""
    sos = signal.butter(4, [20, 120], "bandpass", fs=256, output="sos")
    return np.sqrt(np.convolve(signal.sosfiltfilt(sos, x) ** 2, np.ones(25) / 25, mode="same"))


def _true_cycles(truth: pd.DataFrame, pid: str, muscle: str) -> np.ndarray:
    rows = truth[(truth.participant == pid) & (truth.muscle == muscle)]
    return rows.pivot(index="cycle", columns="time_s", values="activation").to_numpy(dtype=float)


def _true_time_and_envelope(trials: pd.DataFrame, timing: pd.DataFrame, pid: str, trial: str, unit: str,
                            channel: str) -> tuple[np.ndarray, np.ndarray]:
    """True sample times (Unix ms, clock offset removed) and the plain envelope of one channel."""
    row = trials[(trials.participant == pid) & (trials.trial == trial) & (trials.unit == unit)]
    stems, data = parse_export(DEMO / row.file.iloc[0])
    offset = timing[(timing.participant == pid) & (timing.trial == trial) & (timing.unit == unit)]
    return data[:, 0] - float(offset.clock_offset_ms.iloc[0]), _plain_envelope(data[:, stems.index(channel)])


def test_ground_truth_is_recovered_by_a_plain_scipy_chain_on_the_true_timing() -> None:
    # independent of the project's EMG chain: true cycle instants from events.csv and timing.csv
    trials, timing, events = (sheet(DEMO, n) for n in ("trials.csv", "ground_truth/timing.csv",
                                                         "ground_truth/events.csv"))
    truth = pd.read_csv(DEMO / "ground_truth/activation.csv")
    mvc = pd.read_csv(DEMO / "ground_truth/mvc.csv")
    grid_ms = np.linspace(0, 2000, 201)
    for pid in ("P01", "P08", "P15"):
        onset = float(events[(events.participant == pid) & (events.event == "motion_onset")].true_unix_ms.iloc[0])
        for muscle, (unit, channel) in CHANNELS.items():
            t, env = _true_time_and_envelope(trials, timing, pid, f"MVC-{muscle}", unit, channel)
            plateau = np.convolve(env, np.ones(256) / 256, mode="valid").max()
            expected = mvc[(mvc.participant == pid) & (mvc.muscle == muscle)].iloc[0]
            # the true MVC amplitude, seen through the 20-120 Hz band, is what the plateau measures
            assert plateau == pytest.approx(expected.mvc_rms_mV * np.sqrt(expected.in_20_120_fraction), rel=0.12)
            t, env = _true_time_and_envelope(trials, timing, pid, "FlexExt", unit, channel)
            cycles = np.array([np.interp(onset + 2000 * c + grid_ms, t, env / plateau) for c in range(10)])
            true = _true_cycles(truth, pid, muscle)
            r = np.corrcoef(cycles.mean(0), true.mean(0))[0, 1]
            rmse = np.sqrt(np.mean((cycles.mean(0) - true.mean(0)) ** 2))
            assert r >= 0.95 and rmse < 0.03, (pid, muscle, r, rmse)


def test_ground_truth_envelope_is_recovered_by_the_documented_chain(config: dict) -> None:
    settings = EmgSettings.from_config(config["emg"], config["cohorts"]["demo"], cohort_name="demo")
    trials = sheet(DEMO, "trials.csv")
    truth = pd.read_csv(DEMO / "ground_truth/activation.csv")
    grid = np.linspace(0.0, 2.0, 201)
    worst = (1.0, "")
    for pid in sorted(trials.participant.unique()):
        tables = process_participant(pid, trials[trials.participant == pid], DEMO, settings, grid)
        summary = tables["summary"]
        for muscle in demo.MUSCLES:
            estimate = summary[summary.muscle == muscle].sort_values("time_s")["mean"].to_numpy()
            r = np.corrcoef(estimate, _true_cycles(truth, pid, muscle).mean(0))[0, 1]
            worst = min(worst, (r, f"{pid} {muscle}"))
    assert worst[0] >= 0.95, f"lowest r {worst[0]:.3f} ({worst[1]})"


def test_true_activation_is_not_a_symmetric_model_pattern() -> None:
    truth = pd.read_csv(DEMO / "ground_truth/activation.csv")
    assert truth.activation.between(0, 1).all() and len(truth) == 15 * 10 * 201 * 3
    for pid in truth.participant.unique():
        biceps = _true_cycles(truth, pid, "biceps").mean(0)
        triceps = _true_cycles(truth, pid, "triceps").mean(0)
        # shortening (0-1 s) costs more activation than lowering the same load (1-2 s)
        assert biceps[20:80].mean() > biceps[120:180].mean()
        # the triceps brakes the flexion: its peak sits just before full flexion (t = 1 s)
        assert 0.75 <= np.argmax(triceps) / 100 <= 1.05
        assert triceps.min() > 0.01  # co-contraction: never silent while moving
        cycles = _true_cycles(truth, pid, "biceps")
        assert np.ptp(cycles.max(1)) > 0.002  # cycles differ


def test_emg_spectrum_peaks_between_60_and_100_hz_and_aliases() -> None:
    mvc = pd.read_csv(DEMO / "ground_truth/mvc.csv")
    assert mvc.spectrum_peak_hz.between(60, 100).all()
    assert (mvc.aliased_fraction > 0.05).all()  # no ideal anti-alias filter before the 256 Hz sampling
    trials, events, timing = (sheet(DEMO, n) for n in ("trials.csv", "ground_truth/events.csv",
                                                         "ground_truth/timing.csv"))
    spectra = []
    for pid in trials.participant.unique():
        row = trials[(trials.participant == pid) & (trials.trial == "MVC-biceps") & (trials.unit == "A")]
        stems, data = parse_export(DEMO / row.file.iloc[0])
        offset = float(timing[(timing.participant == pid) & (timing.trial == "MVC-biceps")
                              & (timing.unit == "A")].clock_offset_ms.iloc[0])
        hold = float(events[(events.participant == pid) & (events.trial == "MVC-biceps")
                            & (events.event == "hold_start")].true_unix_ms.iloc[0])
        held = (data[:, 0] - offset >= hold) & (data[:, 0] - offset < hold + 2000)
        f, p = signal.welch(data[held, stems.index("EMG_CH1_24BIT")], fs=256, nperseg=128)
        spectra.append(p / p.sum())
    pooled = np.mean(spectra, axis=0)
    assert 50 <= f[np.argmax(np.where(f > 20, pooled, 0))] <= 100


# ---------------------------------------------------------------------------------------------- hostile cohort

def test_hostile_cohort_has_each_planted_problem() -> None:
    planted = sheet(HOSTILE, "planted_problems.csv")
    assert set(planted.problem) == {"truncated", "disconnected", "clipped_mvc", "missing_trial"}
    readme = (HOSTILE / "README.md").read_text()
    trials = sheet(HOSTILE, "trials.csv")
    for p in planted.itertuples():
        assert p.participant in readme and p.problem in readme
        rows = trials[(trials.participant == p.participant) & (trials.trial == p.trial)]
        if p.problem == "missing_trial":
            assert rows.empty and not list((HOSTILE / p.participant).glob(f"*_{p.trial}_*"))
            assert trials[trials.participant == p.participant].trial.nunique() == 3
            continue
        path = HOSTILE / rows[rows.unit == p.unit].file.iloc[0]
        text = gzip.decompress(path.read_bytes()).decode("ascii")
        if p.problem == "truncated":
            last = text.split("\r\n")[-1]
            assert not text.endswith("\r\n") and 0 < last.count("\t") < text.split("\r\n")[1].count("\t")
            continue
        stems, data = parse_export(path)
        x = data[:, stems.index(p.channel)]
        at_rail = np.isclose(x, FULL_SCALE_MV, rtol=0, atol=1e-9)
        if p.problem == "disconnected":
            start = int(8.0 * 256)
            assert at_rail[start:].all() and not at_rail[:start].any()
        if p.problem == "clipped_mvc":
            assert 0.02 < at_rail.mean() < 0.5
    # the clean participant has none of these
    for row in trials[trials.participant == "H01"].itertuples():
        stems, data = parse_export(HOSTILE / row.file)
        emg = data[:, [i for i, s in enumerate(stems) if s.startswith("EMG")]]
        assert not np.isclose(np.abs(emg), FULL_SCALE_MV, rtol=0, atol=1e-9).any()


def test_documented_chain_names_each_planted_problem_and_processes_the_rest(config: dict) -> None:
    settings = EmgSettings.from_config(config["emg"], config["cohorts"]["demo"], cohort_name="demo")
    trials = sheet(HOSTILE, "trials.csv")
    truth = pd.read_csv(HOSTILE / "ground_truth/activation.csv")
    grid = np.linspace(0.0, 2.0, 201)
    planted = {p.participant: p for p in sheet(HOSTILE, "planted_problems.csv").itertuples()}
    for pid in sorted(trials.participant.unique()):
        rows = trials[trials.participant == pid]
        problem = planted.get(pid)
        if problem is not None and problem.problem == "missing_trial":
            with pytest.raises(ValueError, match="triceps"):
                process_participant(pid, rows, HOSTILE, settings, grid)
            continue
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            tables = process_participant(pid, rows, HOSTILE, settings, grid)
        qc = tables["qc"]
        said = " ".join([str(w.message) for w in caught] + qc["problems"].astype(str).tolist())
        if problem is None:
            assert qc["problems"].astype(str).eq("").all(), said
        elif problem.problem == "truncated":
            assert "truncated" in said
        else:
            muscle = {"disconnected": "brachioradialis", "clipped_mvc": "biceps"}[problem.problem]
            flagged = qc[(qc.trial == problem.trial) & (qc.muscle == muscle)]["problems"].astype(str).str.cat()
            assert ("disconnected" if problem.problem == "disconnected" else "clipping") in flagged
        intact = [m for m in demo.MUSCLES if problem is None or problem.problem != "disconnected"
                  or m != "brachioradialis"]
        summary = tables["summary"]
        for muscle in intact:  # everything not damaged still matches its truth
            estimate = summary[summary.muscle == muscle].sort_values("time_s")["mean"].to_numpy()
            assert np.corrcoef(estimate, _true_cycles(truth, pid, muscle).mean(0))[0, 1] >= 0.95, (pid, muscle)


def test_config_errors_name_the_key(config: dict) -> None:
    cohort = dict(config["cohorts"]["demo"])
    with pytest.raises(demo.DemoConfigError, match=r"cohorts\.demo\.gain: must be one of"):
        demo.DemoDesign.from_config({**cohort, "gain": 5})
    with pytest.raises(demo.DemoConfigError, match=r"cohorts\.demo\.sampling_rate_hz: Shimmer rates"):
        demo.DemoDesign.from_config({**cohort, "sampling_rate_hz": 250})
    with pytest.raises(demo.DemoConfigError, match=r"channel_map: the simulator models exactly"):
        demo.DemoDesign.from_config({**cohort, "channel_map": {"biceps": {"unit": "A", "channel": "EMG_CH1_24BIT"}}})
    with pytest.raises(demo.DemoConfigError, match=r"participants \['P99'\] are not in the demo cohort"):
        demo.simulate_cohort(Path("unused"), demo.DemoDesign(), participants=["P99"])

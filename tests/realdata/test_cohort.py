"""The real-data-like test cohort itself: readable exports, the pace, the events and the layout it claims."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import signal

from elbowsim.io.shimmer import read_export
from tests.realdata import cohort as rd


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> rd.Cohort:
    lab = tmp_path_factory.mktemp("lab")
    cohort = rd.write_cohort(lab)
    rd.write_sheets(cohort, lab / "sheets" / "realdata")
    rd.write_sheets(cohort, lab / "sheets" / "flexors", flexors=True)
    return cohort


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def test_every_export_reads_with_its_channels_at_256_hz_and_uncal_counts_become_mV(written):
    for pid, truth in written.truth.items():
        person = next(p for p in rd.PEOPLE if p.pid == pid)
        for (_trial, unit), rel in truth.files.items():
            recording = read_export(written.raw_dir / rel, gain=rd.GAIN, expected_rate_hz=rd.FS,
                                    required_channels=rd.EXG_STEMS)
            assert recording.sampling_rate_hz == pytest.approx(rd.FS, rel=1e-6)
            emg = recording.channel("EMG_CH1_24BIT")
            assert emg.unit == "mV" and emg.source_unit == ("mV" if person.calibrated else "no_units")
            if unit == rd.MOTION_UNIT:
                accel = recording.channel(rd.MOTION_STEM)
                assert accel.unit == ("m/(s^2)" if person.calibrated else "no_units")
            if not person.calibrated:
                # the reader's mV are whole counts times 2420 mV / gain / (2^23 - 1)
                counts = np.asarray(emg.values) / rd.exg_lsb_mV()
                assert np.allclose(counts, np.round(counts), atol=1e-6)
            dc = float(np.mean(emg.values))
            assert 1.0 < abs(dc) < 10.0, f"{rel}: real exports carry a DC offset of a few mV, got {dc}"


def test_the_pace_is_about_1_97_s_with_jitter_and_the_motion_channel_follows_it(written):
    for pid, truth in written.truth.items():
        person = next(p for p in rd.PEOPLE if p.pid == pid)
        periods = np.diff(truth.boundaries_s)
        assert len(periods) == person.n_cycles
        assert truth.mean_period_s == pytest.approx(person.pace_s, abs=1e-9)
        assert 1.95 < truth.mean_period_s < 1.98 and np.std(periods) > 0.01  # not the configured 2.0 s
        recording = read_export(written.raw_dir / truth.files[(rd.TASK, rd.MOTION_UNIT)], gain=rd.GAIN)
        x = np.asarray(recording.channel(rd.MOTION_STEM).values, dtype=float)
        smooth = signal.sosfiltfilt(signal.butter(2, 2.5, fs=rd.FS, output="sos"), x)
        # full flexion: the forearm's gravity reading swings from -g (hanging) to about +0.6 g
        peaks, _ = signal.find_peaks(smooth - np.median(smooth[:200]), height=0.5 * np.ptp(smooth), distance=256)
        assert len(peaks) == person.n_cycles, pid
        assert np.mean(np.diff(peaks)) / rd.FS == pytest.approx(truth.mean_period_s, abs=0.03)


def test_events_give_the_true_cycle_starts_from_the_trials_first_common_sample(written):
    truth = written.truth["R05"]
    events = _rows(written.raw_dir / "R05" / "FlexExt_events.csv")
    assert [int(r["cycle"]) for r in events] == list(range(1, len(truth.boundaries_s) + 1))
    starts = np.array([float(r["start_s"]) for r in events])
    first = max(read_export(written.raw_dir / truth.files[(rd.TASK, u)], gain=rd.GAIN).timestamps_ms[0]
                for u in ("A", "B"))
    recording = read_export(written.raw_dir / truth.files[(rd.TASK, "A")], gain=rd.GAIN)
    x = np.asarray(recording.channel(rd.MOTION_STEM).values, dtype=float)
    flexion_peak_ms = recording.timestamps_ms[int(np.argmax(x))]
    # the largest gravity reading lies inside one of the listed cycles, about half-way through it
    t = (flexion_peak_ms - first) / 1000.0
    k = int(np.searchsorted(starts, t)) - 1
    assert 0 <= k < len(starts) - 1
    assert (t - starts[k]) / (starts[k + 1] - starts[k]) == pytest.approx(0.48, abs=0.08)


def test_layout_raw_data_elsewhere_a_symlinked_folder_and_sheets_with_overrides(written):
    raw = written.raw_dir
    assert (raw / "R05").is_symlink() and (raw / "R05").resolve().parent.name == rd.ARCHIVE_NAME
    assert written.flexors_dir.is_symlink() and written.flexors_dir.resolve() == raw.resolve()
    sheets = written.lab / "sheets"
    people = {r["participant"]: r for r in _rows(sheets / "realdata" / "participants.csv")}
    assert list(people) == ["R01", "R02", "R03", "R04", "R05"]
    assert people["R04"]["height_m"] == "NA" and people["R04"]["mass_kg"] == ""
    assert people["R02"]["muscles"] == "biceps;brachioradialis" and people["R05"]["segmentation"] == "events"
    trials = _rows(sheets / "realdata" / "trials.csv")
    assert all((raw / r["file"]).is_file() for r in trials)
    assert not [r for r in trials if r["participant"] == "R02" and (r["unit"] == "B" or r["muscle"] == "triceps")]
    flexor_trials = _rows(sheets / "flexors" / "trials.csv")
    assert {r["unit"] for r in flexor_trials} == {"A"} and "triceps" not in {r["muscle"] for r in flexor_trials}
    assert all((written.flexors_dir / r["file"]).is_file() for r in flexor_trials)


def test_the_cohort_is_the_same_every_time_it_is_written(written, tmp_path):
    again = rd.write_cohort(tmp_path / "lab")
    assert rd.file_digests(again.raw_dir) == rd.file_digests(written.raw_dir)


def test_the_config_block_names_both_cohorts_and_the_fallbacks():
    text = rd.config_yaml("/data/study", "../lab/flexors", "data/sheets/realdata", "data/sheets/flexors")
    config = yaml.safe_load(text)
    assert config["run_cohorts"] == ["realdata", "realdata-flexors"]
    assert sorted(config["cohorts"]["realdata-flexors"]["channel_map"]) == ["biceps", "brachioradialis"]
    assert config["cohorts"]["realdata"]["anthropometrics_fallback"] == {"height_m": "cohort_mean", "mass_kg": 75.0}
    assert config["cohorts"]["realdata"]["raw_dir"] == "/data/study"

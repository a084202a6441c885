"""The tidy tables of one participant from its trial files, on a synthetic participant with known truth."""

from __future__ import annotations

import copy
import warnings
import zlib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from elbowsim.emg.participant import TABLE_COLUMNS, EmgDataError, cohort_summary, process_participant
from elbowsim.emg.settings import EmgSettings
from elbowsim.io.participants import Overrides
from elbowsim.io.recording import Channel, Recording

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "data" / "raw" / "demo"
FS = 256.0
PERIOD_MS = 1000.0 / FS
T0 = 1.75e12
N, P = 10, 2.0
REST = 3.0
MVC_MV = {"biceps": 0.9, "brachioradialis": 0.6, "triceps": 0.7}
UNIT_CHANNELS = {"A": ("EMG_CH1_24BIT", "EMG_CH2_24BIT"), "B": ("EMG_CH1_24BIT",)}
MUSCLE_OF = {("A", "EMG_CH1_24BIT"): "biceps", ("A", "EMG_CH2_24BIT"): "brachioradialis",
             ("B", "EMG_CH1_24BIT"): "triceps"}
TAU = np.linspace(0.0, 2.0, 201)


def config() -> dict:
    with open(REPO / "config" / "config.yaml") as fh:
        return yaml.safe_load(fh)


def settings(**cohort_changes: object) -> EmgSettings:
    cfg = config()
    cohort = copy.deepcopy(cfg["cohorts"]["demo"])
    cohort.update(cohort_changes)
    return EmgSettings.from_config(cfg["emg"], cohort, cohort_name="demo")


def carrier(t: np.ndarray, seed: int) -> np.ndarray:
    """Unit-RMS tones at multiples of 256/25 Hz: whole periods in the 25-sample window, so the RMS
    envelope of amplitude x carrier is the amplitude itself."""
    phases = np.random.default_rng(seed).uniform(0, 2 * np.pi, 3)
    return sum(np.sin(2 * np.pi * k * FS / 25 * t + ph) for k, ph in zip((4, 6, 9), phases, strict=True)) / np.sqrt(1.5)


def task_profile(muscle: str, u: np.ndarray) -> np.ndarray:
    """True normalised activation over the cycle time u (s, 0..2 within each cycle)."""
    theta = np.deg2rad(65 - 65 * np.cos(np.pi * u))
    return {"biceps": 0.15 + 0.35 * np.sin(theta), "brachioradialis": 0.1 + 0.2 * np.sin(theta),
            "triceps": 0.05 + 0.1 * (1 - np.cos(np.pi * u))}[muscle]


def make_unit(path: str, unit: str, kind: str, start_ms: float, seconds: float, *, target: str | None = None,
              overrides: dict | None = None, warnings_: tuple[str, ...] = ()) -> Recording:
    """One unit's export; time 0 of the trial's story is T0 (true), this unit starts at ``start_ms``."""
    n = int(seconds * FS)
    stamps = start_ms + np.arange(n) * PERIOD_MS
    t = (stamps - T0) / 1000.0  # trial time of each sample
    channels = {}
    for i, stem in enumerate(UNIT_CHANNELS[unit]):
        muscle = MUSCLE_OF[(unit, stem)]
        if kind == "mvc":
            # Rest, then a 2-s hold at the MVC level for the target, a weak co-contraction for the others.
            level = MVC_MV[muscle] * (1.0 if muscle == target else 0.1)
            amplitude = 0.01 + level * ((t > 1.0) & (t < 3.0))
        else:
            inside = (t >= REST) & (t < REST + N * P)
            amplitude = 0.01 + inside * MVC_MV[muscle] * task_profile(muscle, np.mod(t - REST, P))
        values = 3.0 + i + amplitude * carrier(t, seed=zlib.crc32(f"{path}:{stem}".encode()))
        if overrides and (unit, stem) in overrides:
            values = overrides[(unit, stem)](values)
        channels[stem] = Channel(stem, f"Shimmer_{unit}_{stem}_CAL", "mV", "mV", True, values)
    if unit == "A":
        inside = (t >= REST) & (t < REST + N * P)
        theta = np.where(inside, np.deg2rad(65 - 65 * np.cos(np.pi * (t - REST))), 0.0) if kind == "task" else 0 * t
        channels["Accel_LN_X"] = Channel("Accel_LN_X", "Shimmer_A_Accel_LN_X_CAL", "m/(s^2)", "m/(s^2)", True,
                                         -9.81 * np.cos(theta))
    return Recording(path=Path(path), variant="consensys", device=f"Shimmer_{unit}", delimiter="\t",
                     timestamp_column="TimestampSync_Unix_CAL", timestamps_ms=stamps, sampling_rate_hz=FS,
                     start_unix_ms=float(stamps[0]), channels=channels, warnings=warnings_)


def participant(pid: str = "P01", *, overrides: dict | None = None, drop_mvc: str | None = None,
                truncated: str | None = None) -> tuple[pd.DataFrame, dict[Path, Recording]]:
    """trials.csv rows and the recordings behind them (unit B's clock starts 37.3 ms after A's)."""
    rows, recordings = [], {}
    trials = [(f"MVC-{m}", "mvc", m, 4.0) for m in MVC_MV if m != drop_mvc] + [("FlexExt", "task", "", REST * 2 + N * P)]
    for trial, kind, muscle, seconds in trials:
        for unit, offset in (("A", 0.0), ("B", 37.3)):
            file = f"{pid}/{trial}_{unit}.csv"
            note = (f"{file}: line 9000: truncated last line dropped",) if truncated == f"{trial}_{unit}" else ()
            recordings[Path("/raw") / file] = make_unit(file, unit, kind, T0 + offset, seconds, target=muscle or None,
                                                        overrides=overrides, warnings_=note)
            rows.append({"participant": pid, "trial": trial, "kind": kind, "muscle": muscle, "unit": unit, "file": file})
    return pd.DataFrame(rows), recordings


def run(rows: pd.DataFrame, recordings: dict[Path, Recording], s: EmgSettings | None = None, **kwargs: object):
    def fake_read(path: Path, *, gain, required_channels, expected_rate_hz):
        recording = recordings[Path(path)]
        missing = [c for c in required_channels if c not in recording.channels]
        assert not missing, missing
        return recording

    return process_participant(str(rows["participant"].iloc[0]), rows, Path("/raw"), s or settings(), TAU,
                               read=fake_read, **kwargs)


@pytest.fixture(scope="module")
def tables() -> dict[str, pd.DataFrame]:
    return run(*participant())


def test_tables_have_exactly_the_documented_columns(tables: dict[str, pd.DataFrame]) -> None:
    assert set(tables) == set(TABLE_COLUMNS)
    for name, table in tables.items():
        assert tuple(table.columns) == TABLE_COLUMNS[name]
    assert TABLE_COLUMNS["cycles"] == ("participant", "cycle", "time_s", "muscle", "normalised")
    assert TABLE_COLUMNS["summary"] == ("participant", "time_s", "muscle", "mean", "sd", "n_cycles")
    assert TABLE_COLUMNS["mvc"] == ("participant", "muscle", "mvc_envelope_mV", "method", "trial_file")
    assert TABLE_COLUMNS["envelopes"][:8] == ("participant", "trial", "time_s", "muscle", "raw_mV", "filtered_mV",
                                              "envelope_mV", "normalised")


def test_mvc_references_are_the_hold_levels(tables: dict[str, pd.DataFrame]) -> None:
    mvc = tables["mvc"].set_index("muscle")
    for muscle, level in MVC_MV.items():
        assert mvc.loc[muscle, "mvc_envelope_mV"] == pytest.approx(level + 0.01, rel=0.02)
        assert mvc.loc[muscle, "method"] == "plateau"
        unit = "B" if muscle == "triceps" else "A"
        assert mvc.loc[muscle, "trial_file"] == f"P01/MVC-{muscle}_{unit}.csv"
    peak = run(*participant(), s=settings(mvc_method="peak"))["mvc"].set_index("muscle")
    assert (peak["mvc_envelope_mV"] >= mvc["mvc_envelope_mV"]).all()  # the maximum is never below a mean


def test_cycles_and_summary_recover_the_true_profile(tables: dict[str, pd.DataFrame]) -> None:
    cycles, summary = tables["cycles"], tables["summary"]
    assert sorted(cycles["cycle"].unique()) == list(range(1, N + 1))
    assert len(cycles) == N * len(TAU) * 3 and len(summary) == len(TAU) * 3
    for muscle in MVC_MV:
        rows = summary[summary["muscle"] == muscle]
        np.testing.assert_allclose(rows["time_s"], TAU)
        truth = (0.01 + MVC_MV[muscle] * task_profile(muscle, TAU)) / (MVC_MV[muscle] + 0.01)  # baseline 0.01 mV
        inner = (TAU > 0.1) & (TAU < 1.9)  # the boundaries' neighbours see the next cycle through the window
        np.testing.assert_allclose(rows["mean"].to_numpy()[inner], truth[inner], atol=0.01)
        assert (rows["n_cycles"] == N).all() and (rows["sd"].to_numpy()[inner] < 0.01).all()
        # the summary is the mean and SD of the cycles table
        wide = cycles[cycles["muscle"] == muscle].pivot(index="cycle", columns="time_s", values="normalised")
        np.testing.assert_allclose(rows["mean"], wide.mean(axis=0).to_numpy(), atol=1e-12)
        np.testing.assert_allclose(rows["sd"], wide.std(axis=0, ddof=1).to_numpy(), atol=1e-12)


def test_envelopes_are_normalised_by_the_mvc_reference(tables: dict[str, pd.DataFrame]) -> None:
    env, mvc = tables["envelopes"], tables["mvc"].set_index("muscle")["mvc_envelope_mV"]
    assert set(env["trial"]) == {"MVC-biceps", "MVC-brachioradialis", "MVC-triceps", "FlexExt"}
    task = env[env["trial"] == "FlexExt"]
    for muscle, rows in task.groupby("muscle"):
        np.testing.assert_allclose(rows["normalised"], rows["envelope_mV"] / mvc[muscle], rtol=1e-12)
        assert abs(rows["filtered_mV"].mean()) < 1e-3 < abs(rows["raw_mV"].mean())  # offset removed
    assert not task["above_mvc"].any()
    # Unit B started 37.3 ms later: the common time base starts there, on A's grid to the nearest sample.
    assert task["time_s"].min() == 0.0 and np.allclose(np.diff(np.unique(task["time_s"])), 1 / FS)


def test_qc_has_one_row_per_trial_and_muscle_with_no_false_alarm(tables: dict[str, pd.DataFrame]) -> None:
    qc = tables["qc"]
    assert len(qc) == 3 + 3  # each MVC trial's target muscle, and the task's three muscles
    assert not qc.duplicated(["participant", "trial", "muscle"]).any()
    flags = ["clipping", "flat_or_disconnected", "mains", "mvc_below_task_peak"]
    assert not qc[flags].any().any(), qc[flags + ["problems"]]
    task = qc[qc["kind"] == "task"].set_index("muscle")
    assert (task["peak_normalised"] < 1).all() and (task["residual_offset_s"] <= 0.5 / FS).all()


def test_disconnected_channel_is_flagged_not_fatal() -> None:
    rows, recordings = participant(overrides={("B", "EMG_CH1_24BIT"): lambda v: np.zeros_like(v) + 2.0})
    with pytest.warns(UserWarning, match="triceps: cycles .* left out"):
        out = run(rows, recordings)
    assert np.isnan(out["mvc"].set_index("muscle").loc["triceps", "mvc_envelope_mV"])
    qc = out["qc"].set_index(["trial", "muscle"])
    assert qc.loc[("FlexExt", "triceps"), "flat_or_disconnected"]
    assert "flat or disconnected" in qc.loc[("FlexExt", "triceps"), "problems"]
    assert "MVC reference is zero" in qc.loc[("FlexExt", "triceps"), "problems"]
    triceps = out["summary"][out["summary"]["muscle"] == "triceps"]
    assert triceps["mean"].isna().all()  # no number where there is no signal
    assert out["summary"][out["summary"]["muscle"] == "biceps"]["mean"].notna().all()


def test_electrode_coming_off_mid_trial_drops_only_the_cycles_it_spoils() -> None:
    story_time = REST + 7 * P + 0.5  # the lead comes off half a second into cycle 8 (trial time: -37.3 ms)

    def comes_off(values: np.ndarray) -> np.ndarray:
        t = np.arange(len(values)) / FS
        return np.where(t >= story_time, 2420 / 12, values)  # sits at +full scale from then on

    rows, recordings = participant()
    task = Path("/raw/P01/FlexExt_A.csv")
    broken = participant(overrides={("A", "EMG_CH2_24BIT"): comes_off})[1][task]
    recordings[task] = broken
    with pytest.warns(UserWarning, match=r"brachioradialis: cycles \[8, 9, 10\] left out"):
        out = run(rows, recordings)
    summary = out["summary"].set_index("muscle")
    assert (summary.loc["brachioradialis", "n_cycles"] == 7).all()
    assert (summary.loc["biceps", "n_cycles"] == 10).all()
    qc = out["qc"].set_index(["trial", "muscle"])
    assert qc.loc[("FlexExt", "brachioradialis"), "clipping"]
    assert qc.loc[("FlexExt", "brachioradialis"), "unusable_fraction"] > 0.3
    # the seven cycles left are the clean ones: same mean as the first seven of an intact trial
    intact = run(*participant())["cycles"]
    first7 = intact[(intact["muscle"] == "brachioradialis") & (intact["cycle"] <= 7)].groupby("time_s")["normalised"]
    # (the zero-phase filter's tail of the step reaches back past the margin only at the 1e-7 level)
    np.testing.assert_allclose(summary.loc["brachioradialis", "mean"], first7.mean().to_numpy(), atol=1e-5)


def test_task_above_mvc_is_kept_and_flagged() -> None:
    rows, recordings = participant(overrides={("A", "EMG_CH2_24BIT"): lambda v: v + 3 * (v - v.mean())})
    # Scale the brachioradialis only in the task trial: its MVC file is replaced by an unscaled one.
    clean_rows, clean = participant()
    for path in clean:
        if "MVC" in path.name:
            recordings[path] = clean[path]
    out = run(rows, recordings)
    qc = out["qc"].set_index(["trial", "muscle"])
    assert qc.loc[("FlexExt", "brachioradialis"), "mvc_below_task_peak"]
    assert qc.loc[("FlexExt", "brachioradialis"), "peak_normalised"] == pytest.approx(4 * (0.01 + 0.6 * 0.3) / 0.61, rel=0.02)
    env = out["envelopes"]
    above = env[(env["trial"] == "FlexExt") & (env["muscle"] == "brachioradialis")]
    assert above["above_mvc"].any() and (above.loc[above["above_mvc"], "normalised"] > 1).all()


def test_missing_mvc_trial_is_an_error_naming_participant_and_muscle() -> None:
    with pytest.raises(EmgDataError, match=r"participant P07: no MVC trial for muscle 'triceps'"):
        run(*participant("P07", drop_mvc="triceps"))


def test_truncation_warning_reaches_the_qc_table() -> None:
    out = run(*participant(truncated="FlexExt_A"))
    qc = out["qc"].set_index(["trial", "muscle"])
    assert "truncated last line" in qc.loc[("FlexExt", "biceps"), "problems"]
    assert "truncated" not in qc.loc[("FlexExt", "triceps"), "problems"]


def test_sheet_problems_are_refused() -> None:
    rows, recordings = participant()
    two_tasks = pd.concat([rows, rows[rows["kind"] == "task"].assign(trial="FlexExt2")], ignore_index=True)
    with pytest.raises(EmgDataError, match="expected one task trial"):
        run(two_tasks, recordings)
    mixed = pd.concat([rows, rows.head(1).assign(participant="P99")], ignore_index=True)
    with pytest.raises(EmgDataError, match=r"also holds rows of \['P99'\]"):
        process_participant("P01", mixed, Path("/raw"), settings(), TAU, read=lambda *a, **k: None)
    no_unit = rows[~((rows["trial"] == "MVC-triceps") & (rows["unit"] == "B"))]
    with pytest.raises(EmgDataError, match="no file for unit 'B'"):
        run(no_unit, recordings)


@pytest.mark.parametrize("method", ["envelope", "events"])
def test_other_segmentation_methods_give_the_same_cycles(method: str, tables: dict[str, pd.DataFrame],
                                                         tmp_path: Path) -> None:
    events = None
    if method == "events":
        # Trial time starts at unit B's first sample, 37.3 ms after the story's zero.
        start = REST - 0.0373
        events = pd.DataFrame({"participant": "P01", "trial": "FlexExt", "cycle": np.arange(1, N + 1),
                               "start_s": start + P * np.arange(N)})
    s = settings(segmentation=method, events_file=str(tmp_path / "unused.csv") if method == "events" else None)
    out = run(*participant(), s=s, events=events)
    # Boundaries within a sample or two of the motion's: the steepest curve (1.3 / s) moves < 0.02.
    np.testing.assert_allclose(out["summary"]["mean"], tables["summary"]["mean"], atol=0.02)


@pytest.mark.parametrize("change", [{"rms_edge": "nan"}, {"rms_edge": "reflect"},
                                    {"notch": {"enabled": True, "mains_hz": 50.0, "quality_factor": 30.0,
                                               "harmonics": True}}])
def test_edge_policies_and_notch_run_through(change: dict, tables: dict[str, pd.DataFrame]) -> None:
    cfg = config()
    s = EmgSettings.from_config({**cfg["emg"], **change}, cfg["cohorts"]["demo"], cohort_name="demo")
    out = run(*participant(), s=s)
    assert out["summary"]["mean"].notna().all()
    # Edges only touch the rest at the trial's ends; the notch takes little of this carrier (41-92 Hz tones).
    atol = 0.03 if "notch" in change else 1e-9
    np.testing.assert_allclose(out["summary"]["mean"], tables["summary"]["mean"], atol=atol)
    if change.get("rms_edge") == "nan":
        env = out["envelopes"]
        assert env.groupby(["trial", "muscle"])["envelope_mV"].apply(lambda e: e.isna().sum()).eq(24).all()


def test_delay_shift_moves_the_curves_later(tables: dict[str, pd.DataFrame]) -> None:
    shifted = run(*participant(), delay_s=0.05)["summary"]
    for muscle in MVC_MV:
        plain = tables["summary"][tables["summary"]["muscle"] == muscle]["mean"].to_numpy()
        moved = shifted[shifted["muscle"] == muscle]["mean"].to_numpy()
        np.testing.assert_allclose(moved[5:], plain[:-5], atol=1e-3)  # 0.05 s = 5 frames of 0.01 s


def test_cohort_summary_equals_numpy() -> None:
    rng = np.random.default_rng(8)
    summaries, means = [], []
    for i in range(4):
        m = rng.random((2, len(TAU)))
        means.append(m)
        summaries.append(pd.DataFrame({"participant": f"P{i}", "time_s": np.tile(TAU, 2),
                                       "muscle": np.repeat(["biceps", "triceps"], len(TAU)), "mean": m.ravel(),
                                       "sd": 0.1, "n_cycles": 10}))
    out = cohort_summary(summaries)
    assert tuple(out.columns) == ("time_s", "muscle", "mean", "sd", "n_participants")
    stack = np.stack(means)
    for j, muscle in enumerate(["biceps", "triceps"]):
        rows = out[out["muscle"] == muscle]
        np.testing.assert_allclose(rows["mean"], stack[:, j].mean(axis=0), atol=1e-14)
        np.testing.assert_allclose(rows["sd"], stack[:, j].std(axis=0, ddof=1), atol=1e-14)
        assert (rows["n_participants"] == 4).all()
    assert list(dict.fromkeys(out["muscle"])) == ["biceps", "triceps"]
    bad = summaries[1].assign(time_s=summaries[1]["time_s"] * 1.01)
    with pytest.raises(EmgDataError, match="different time grid"):
        cohort_summary([summaries[0], bad])
    with pytest.raises(EmgDataError, match="no participant summaries"):
        cohort_summary([])


def test_cohort_summary_of_a_muscle_uses_the_participants_who_have_it() -> None:
    rng = np.random.default_rng(9)
    curves = {f"P{i}": rng.random((2, len(TAU))) for i in range(3)}
    summaries = []
    for pid, m in curves.items():
        muscles = ["biceps"] if pid == "P1" else ["biceps", "triceps"]  # P1 has no triceps EMG
        summaries.append(pd.DataFrame({"participant": pid, "time_s": np.tile(TAU, len(muscles)),
                                       "muscle": np.repeat(muscles, len(TAU)), "mean": m[:len(muscles)].ravel(),
                                       "sd": 0.1, "n_cycles": 10}))
    out = cohort_summary(summaries).set_index(["muscle", "time_s"])
    triceps = out.loc["triceps"]
    np.testing.assert_allclose(triceps["mean"], (curves["P0"][1] + curves["P2"][1]) / 2)
    np.testing.assert_allclose(triceps["sd"], np.std([curves["P0"][1], curves["P2"][1]], axis=0, ddof=1))
    assert (triceps["n_participants"] == 2).all() and (out.loc["biceps", "n_participants"] == 3).all()
    np.testing.assert_allclose(out.loc["biceps", "mean"], np.mean([c[0] for c in curves.values()], axis=0))


def test_fewer_repetitions_than_expected_in_a_long_recording_do_not_blame_a_cut_file() -> None:
    # 10 repetitions in a 26-s recording, 12 expected (24 s): long enough, so the file was not cut short.
    s = settings().for_participant(Overrides(n_cycles=12), Path("/raw"))
    with pytest.warns(UserWarning) as caught:
        out = run(*participant(), s=s)
    note = next(str(w.message) for w in caught if "repetitions" in str(w.message))
    assert "only 10 of 12 repetitions were found" in note and "did not repeat 12 times" in note
    assert "cut short" not in note
    assert out["segmentation"]["n_cycles_found"].tolist() == [10]
    assert out["segmentation"]["n_cycles_expected"].tolist() == [12]
    assert "did not repeat 12 times" in out["qc"].loc[out["qc"]["kind"] == "task", "problems"].iloc[0]


def test_the_segmentation_row_reports_the_estimated_period() -> None:
    out = run(*participant())
    row = out["segmentation"].iloc[0]
    assert (row["method"], row["period_source"], row["trial"]) == ("motion", "estimated", "FlexExt")
    assert abs(row["period_s"] - P) < 0.002 and row["periodicity_score"] > 0.9 and row["n_cycles_found"] == N


def test_a_participant_without_a_muscle_has_no_rows_for_it() -> None:
    rows, recordings = participant()
    rows = rows[rows["trial"] != "MVC-triceps"]  # triceps not recorded: no MVC trial either
    s = settings().for_participant(Overrides(muscles=("biceps", "brachioradialis")), Path("/raw"))
    out = run(rows[rows["unit"] == "A"], recordings, s=s)
    for name in ("summary", "cycles", "mvc", "qc", "envelopes"):
        assert set(out[name]["muscle"]) == {"biceps", "brachioradialis"}, name
    assert out["summary"]["mean"].notna().all()


# ---- through the real reader --------------------------------------------------------------------------

def write_consensys(path: Path, recording: Recording) -> None:
    """A Consensys export of the recording: sep line, names and units rows, trailing tabs."""
    names = [f"{recording.device}_TimestampSync_Unix_CAL"] + [f"{recording.device}_{k}_CAL" for k in recording.channels]
    units = ["ms"] + [c.unit for c in recording.channels.values()]
    lines = ['"sep=\t"', "\t".join(names) + "\t", "\t".join(units) + "\t"]
    columns = [recording.timestamps_ms] + [c.values for c in recording.channels.values()]
    for row in zip(*columns, strict=True):
        lines.append("\t".join(repr(float(v)) for v in row) + "\t")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\r\n".join(lines) + "\r\n")


def test_process_participant_through_the_shimmer_reader(tmp_path: Path, tables: dict[str, pd.DataFrame]) -> None:
    rows, recordings = participant()
    for path, recording in recordings.items():
        write_consensys(tmp_path / path.relative_to("/raw"), recording)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # clean files: no warning
        out = process_participant("P01", rows, tmp_path, settings(), TAU)
    for name in ("summary", "mvc"):
        numeric = [c for c in TABLE_COLUMNS[name] if pd.api.types.is_float_dtype(tables[name][c])]
        np.testing.assert_allclose(out[name][numeric].to_numpy(float), tables[name][numeric].to_numpy(float),
                                   rtol=1e-9, atol=1e-12)


def test_demo_participant_matches_its_ground_truth() -> None:
    truth_mvc = DEMO / "ground_truth" / "mvc.csv"
    trials = pd.read_csv(DEMO / "trials.csv", dtype=str, keep_default_na=False)
    truth = pd.read_csv(truth_mvc)
    pid = sorted(trials["participant"].unique())[0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = process_participant(pid, trials[trials["participant"] == pid], DEMO, settings(), TAU)
    mvc = out["mvc"].set_index("muscle")["mvc_envelope_mV"]
    expected = truth[truth["participant"] == pid].set_index("muscle")["mvc_rms_mV"]
    for muscle in mvc.index:
        assert mvc[muscle] == pytest.approx(expected[muscle], rel=0.1), muscle
    assert (out["summary"]["n_cycles"] == 10).all()


def test_hostile_demo_cohort_problems_are_handled_per_participant() -> None:
    hostile = REPO / "data" / "raw" / "demo-hostile"
    planted = hostile / "planted_problems.csv"
    trials = pd.read_csv(hostile / "trials.csv", dtype=str, keep_default_na=False)
    problems = pd.read_csv(planted, dtype=str, keep_default_na=False)
    for row in problems.itertuples(index=False):
        rows = trials[trials["participant"] == row.participant]
        if row.problem == "missing_trial":
            muscle = row.trial.split("-", 1)[1]
            with pytest.raises(EmgDataError, match=rf"participant {row.participant}: no MVC trial for muscle '{muscle}'"):
                process_participant(row.participant, rows, hostile, settings(), TAU)
            continue
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            out = process_participant(row.participant, rows, hostile, settings(), TAU)
        qc = out["qc"]
        mine = qc[qc["trial"] == row.trial]
        if row.problem == "truncated":
            assert any("truncated" in str(w.message) for w in caught)
            assert mine["problems"].str.contains("truncated").any()
            assert (out["summary"]["n_cycles"] < 10).all() and (out["summary"]["n_cycles"] > 0).all()
        elif row.problem == "disconnected":
            hit = mine[mine["unit"] == row.unit].set_index("muscle")
            muscle = [m for m, r in settings().channel_map.items() if (r.unit, r.channel) == (row.unit, row.channel)][0]
            assert hit.loc[muscle, "flat_or_disconnected"] or hit.loc[muscle, "clipping"]
            assert "left out" in hit.loc[muscle, "problems"]
        elif row.problem == "clipped_mvc":
            assert mine["clipping"].any()
            task = qc[qc["kind"] == "task"].set_index("muscle")
            assert task["problems"].str.contains("MVC trial .* is flagged").any()

"""Damaged exports of the demo's P01: each is refused with a named cause, or flagged with the cycles it
spoils left out of the muscle's mean and counted in the QC table."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from elbowsim.emg.policy import COUNT_COLUMNS, QualityPolicy
from elbowsim.io.shimmer import read_export
from tests.hostile.corpus import (
    COLUMNS_A,
    TASK_A,
    column,
    copy_cohort,
    edit_rows,
    outcome,
    read_rows,
    set_column,
    summary_of,
    task_qc,
    write_rows,
)

GAP = slice(3000, 3077)  # 77 samples = 0.3 s at 256 Hz, inside the recording


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    cohort = copy_cohort(tmp_path_factory.mktemp("clean") / "raw")
    return outcome(cohort)


def _damaged(tmp_path, damage, relative=TASK_A):
    cohort = copy_cohort(tmp_path / "raw")
    edit_rows(cohort.export(relative), damage)
    return outcome(cohort)


def _cycles_accounted(result, muscle):
    qc = task_qc(result, muscle)
    counts = {c: int(qc[c]) for c in COUNT_COLUMNS}
    assert sum(counts.values()) == 10  # every cycle is used or left out for one reason
    assert summary_of(result, muscle)["n_cycles"].max() == counts["cycles_used"]
    return counts


def test_the_clean_copy_uses_every_cycle(clean):
    assert clean.usable
    for muscle in ("biceps", "brachioradialis", "triceps"):
        assert _cycles_accounted(clean, muscle)["cycles_used"] == 10
        assert task_qc(clean, muscle)["filled_samples"] == 0


def test_dropped_packets_and_the_same_samples_left_empty_give_the_same_outcome(tmp_path, clean):
    dropped = _damaged(tmp_path / "dropped", lambda rows: rows[:GAP.start] + rows[GAP.stop:])

    def empty(rows):
        for row in rows[GAP]:
            row[1:6] = [""] * 5  # every signal cell of unit A, the timestamp kept
        return rows

    blank = _damaged(tmp_path / "empty", empty)
    assert dropped.usable and blank.usable
    for muscle in ("biceps", "brachioradialis"):
        a, b = _cycles_accounted(dropped, muscle), _cycles_accounted(blank, muscle)
        assert a == b and a["cycles_excluded_filled"] >= 1 and a["cycles_used"] < 10
        assert task_qc(dropped, muscle)["filled_samples"] == task_qc(blank, muscle)["filled_samples"] == 77
        pd.testing.assert_frame_equal(summary_of(dropped, muscle), summary_of(blank, muscle), rtol=1e-6)
        # The cycles left out are exactly the ones the clean mean had more of.
        assert not np.allclose(summary_of(dropped, muscle)["mean"], summary_of(clean, muscle)["mean"])
    assert _cycles_accounted(dropped, "triceps")["cycles_used"] == 10  # unit B is intact


def test_a_single_dropped_sample_is_filled_and_the_cycle_kept(tmp_path):
    result = _damaged(tmp_path, lambda rows: rows[:3000] + rows[3001:])
    assert task_qc(result, "biceps")["filled_samples"] == 1
    assert 1 / 512 < QualityPolicy().max_filled_fraction  # one sample of a 2-s cycle is under the limit
    assert _cycles_accounted(result, "biceps")["cycles_used"] == 10


def test_a_nan_burst_is_an_interpolated_run_and_spoils_its_cycle(tmp_path):
    def burst(rows):
        for row in rows[4000:4128]:
            row[COLUMNS_A["biceps"]] = "NaN"
        return rows

    result = _damaged(tmp_path, burst)
    assert task_qc(result, "biceps")["filled_samples"] == 128
    assert _cycles_accounted(result, "biceps")["cycles_excluded_filled"] >= 1
    assert task_qc(result, "brachioradialis")["filled_samples"] == 0


def test_clipping_below_full_scale_is_found_and_its_cycles_left_out(tmp_path):
    def flat_top(rows):
        x = column(rows, COLUMNS_A["biceps"])
        return set_column(rows, COLUMNS_A["biceps"], np.minimum(x, np.quantile(x, 0.8)))

    result = _damaged(tmp_path, flat_top)
    qc = task_qc(result, "biceps")
    env = result.tables["envelopes"]
    raw = env[(env["trial"] == "FlexExt") & (env["muscle"] == "biceps")]["raw_mV"].to_numpy()
    assert qc["clipping"] and qc["clipping_fraction"] == pytest.approx(np.mean(raw == raw.max()), abs=1e-12)
    assert qc["clipping_fraction"] == pytest.approx(0.2, abs=0.01)
    assert _cycles_accounted(result, "biceps")["cycles_excluded_clipped"] == 10
    assert summary_of(result, "biceps")["mean"].isna().all()
    assert _cycles_accounted(result, "brachioradialis")["cycles_used"] == 10


def test_a_disconnected_channel_is_left_out_of_the_mean(tmp_path):
    def disconnect(rows):
        return set_column(rows, COLUMNS_A["brachioradialis"], np.full(len(rows), 3.25))

    result = _damaged(tmp_path, disconnect)
    assert task_qc(result, "brachioradialis")["flat_or_disconnected"]
    assert _cycles_accounted(result, "brachioradialis")["cycles_excluded_flat"] == 10
    assert summary_of(result, "brachioradialis")["mean"].isna().all()
    assert _cycles_accounted(result, "biceps")["cycles_used"] == 10


def _to_uncal(header, rows, values_for):
    """The EMG columns of unit A renamed UNCAL with a counts units row; cells from ``values_for``."""
    names, units = header[1].split("\t"), header[2].split("\t")
    for key in ("biceps", "brachioradialis"):
        i = COLUMNS_A[key]
        names[i], units[i] = names[i].replace("_CAL", "_UNCAL"), "no_units"
        set_column(rows, i, values_for(column(rows, i)))
    return [header[0], "\t".join(names), "\t".join(units)], rows


def test_mv_values_under_a_counts_header_are_refused(tmp_path):
    cohort = copy_cohort(tmp_path / "raw")
    path = cohort.export(TASK_A)
    write_rows(path, *_to_uncal(*read_rows(path), lambda mv: mv))
    result = outcome(cohort)
    assert not result.usable
    assert f"{path}: line 4: column 'Shimmer_8F3A_EMG_CH1_24BIT_UNCAL' is UNCAL" in result.reason
    assert "non-integer value(s)" in result.reason and "mV under a counts header?" in result.reason


def test_true_counts_are_read_back_to_mv_within_one_step(tmp_path):
    lsb = 2420.0 / 12 / (2**23 - 1)  # mV per count at gain 12 (24-bit)
    clean_path = copy_cohort(tmp_path / "clean").export(TASK_A)
    cohort = copy_cohort(tmp_path / "raw")
    path = cohort.export(TASK_A)
    write_rows(path, *_to_uncal(*read_rows(path), lambda mv: np.round(mv / lsb)))
    counts = read_export(path, gain=12).channels["EMG_CH1_24BIT"].values
    np.testing.assert_allclose(counts, read_export(clean_path).channels["EMG_CH1_24BIT"].values, atol=lsb / 2 + 1e-12)
    assert outcome(cohort).usable


@pytest.mark.parametrize(("name", "damage", "expected"), [
    ("duplicated block", lambda rows: rows[:2000] + rows[1900:2000] + rows[2000:],
     "line 2004: timestamps go backwards"),
    ("wrong rate", None, "sampled at 512 Hz (from its timestamps) but the configuration expects 256 Hz"),
    ("a semicolon in a number", lambda rows: [r if i != 10 else [r[0], r[1].replace(".", ";"), *r[2:]]
                                        for i, r in enumerate(rows)], "line 14: non-numeric cell"),
])
def test_damaged_rows_are_refused_naming_file_and_line(tmp_path, name, damage, expected):
    cohort = copy_cohort(tmp_path / "raw")
    path = cohort.export(TASK_A)
    if damage is None:  # the same rows stamped twice as fast
        header, rows = read_rows(path)
        t0 = float(rows[0][0])
        write_rows(path, header, set_column(rows, 0, t0 + np.arange(len(rows)) * 1000 / 512))
    else:
        edit_rows(path, damage)
    result = outcome(cohort)
    assert not result.usable
    assert str(path) in result.reason and expected in result.reason, result.reason


def test_truncation_keeps_the_complete_cycles_and_says_so(tmp_path):
    cohort = copy_cohort(tmp_path / "raw")
    path = cohort.export(TASK_A)
    header, rows = read_rows(path)
    cut = int(0.6 * len(rows))
    rows = rows[:cut] + [rows[cut][:3]]  # the last row stops mid-line, without a line end
    write_rows(path, header, rows, final_newline=False)
    result = outcome(cohort)
    assert result.usable
    qc = task_qc(result, "biceps")
    assert "truncated" in qc["problems"] and "repetitions are complete" in qc["problems"]
    assert summary_of(result, "biceps")["n_cycles"].max() < 10


@pytest.mark.parametrize("variant", ["bom", "lf", "comma_decimal"])
def test_harmless_encodings_read_the_same_values(tmp_path, variant):
    cohort = copy_cohort(tmp_path / "raw")
    path = cohort.export(TASK_A)
    header, rows = read_rows(path)
    reference = read_export(path).channels["EMG_CH1_24BIT"].values
    plain = path.with_name("plain.csv")
    if variant == "comma_decimal":
        rows = [[c.replace(".", ",") for c in r] for r in rows]
    write_rows(plain, header, rows, newline="\n" if variant == "lf" else "\r\n")
    if variant == "bom":
        plain.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())
    np.testing.assert_array_equal(read_export(plain).channels["EMG_CH1_24BIT"].values, reference)


def test_doubled_carriage_returns_are_refused_as_blank_lines(tmp_path):
    cohort = copy_cohort(tmp_path / "raw")
    path = cohort.export(TASK_A)
    header, rows = read_rows(path)
    plain = path.with_name("crcr.csv")
    write_rows(plain, header, rows, newline="\r\r\n")
    with pytest.raises(Exception, match=r"crcr\.csv: line 5: the timestamp .* is empty \(a blank or damaged line\)"):
        read_export(plain)


@pytest.mark.parametrize(("damage", "expected"), [
    (lambda data: data[: len(data) // 2], "the gzip stream is damaged (Compressed file ended"),
    (lambda data: data[: len(data) // 2] + b"x" * 64 + data[len(data) // 2 + 64:], "the gzip stream is damaged"),
])
def test_a_corrupt_gzip_makes_the_participant_unusable_naming_the_file(tmp_path, damage, expected):
    cohort = copy_cohort(tmp_path / "raw")
    path = cohort.export(TASK_A)
    path.write_bytes(damage(path.read_bytes()))
    result = outcome(cohort)
    assert not result.usable and f"{path}: {expected}" in result.reason


def test_a_channel_in_volts_instead_of_mv_is_flat_and_left_out(tmp_path):
    result = _damaged(tmp_path, lambda rows: set_column(rows, COLUMNS_A["biceps"],
                                                        column(rows, COLUMNS_A["biceps"]) / 1000))
    qc = task_qc(result, "biceps")
    assert qc["flat_or_disconnected"] and qc["filtered_rms_mV"] < 0.001
    assert _cycles_accounted(result, "biceps")["cycles_excluded_flat"] == 10

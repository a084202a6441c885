"""The Shimmer export reader on the real fixtures and on variants written here by hand."""

from __future__ import annotations

import csv
import gzip
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from elbowsim.io.recording import Gap, ShimmerFormatError
from elbowsim.io.shimmer import ShimmerWarning, describe, read_export
from elbowsim.io.timebase import TimebaseError, estimate_timebase, snap_to_shimmer_rate
from tests.shared_fixtures import REAL, needs_real

EMG_CAL = "pyshimmer_exg-emg24bit_calibrated_consensys.csv"
EMG_UNCAL = "pyshimmer_exg-emg24bit_uncalibrated_consensys.csv"
IMU = "pyshimmer_imu_calibrated_comma_consensys.csv"
SYNC = "pyshimmer_ppg_sync-slave_uncalibrated_consensys.csv"
PAIR = "pyshimmer_ppg_pair_uncalibrated_consensys.csv"
GSR_PC = "default_exp_Session1_Shimmer_92E8_Calibrated_PC.csv"
ECG = "SampleECG_Session1_Shimmer_B64E_Calibrated_SD.first32rows.csv"
RESAVED = "SampleGSRPPG_Session1_Shimmer_B640_Calibrated_SD.spreadsheet-resaved.csv"


def plain_table(path: Path, delimiter: str) -> tuple[list[str], list[list[str]]]:
    """Names and data cells via the csv module: an independent reading of a Consensys file."""
    with path.open(newline="") as handle:
        rows = list(csv.reader(handle, delimiter=delimiter))
    names = [n for n in rows[1] if n]
    return names, [r[: len(names)] for r in rows[3:]]


# ---------------------------------------------------------------------------------------------
# Real exports

# file -> (delimiter, rate Hz, rows, device, {stem: unit}, [(after_sample, missing)])
REAL_EXPECTED = {
    EMG_CAL: ("\t", 512.0, 4688, "TEST", {"EMG_CH1_24BIT": "mV", "EMG_CH2_24BIT": "mV"}, [(0, 2)]),
    IMU: (
        ",",
        32768 / 448,
        2149,
        "Shimmer_952D",
        {
            "Accel_LN_X": "m/(s^2)",
            "Accel_WR_Z": "m/(s^2)",
            "Battery": "mV",
            "Gyro_Y": "deg/s",
            "Mag_Z": "local_flux",
        },
        [],
    ),
    SYNC: (
        "\t",
        512.0,
        30700,
        "S_PPG",
        {"Int_Exp_A13": "no_units"},
        [(0, 2)] + [(i, 1) for i in (8878, 9926, 14862, 15302, 20446, 25518, 30638)],
    ),
    PAIR: ("\t", 32768 / 65, 1482, "SEEMOO", {"PPG_A13": "no_units"}, [(0, 2)]),
    GSR_PC: ("\t", 256.0, 23922, "Shimmer_92E8", {"GSR_Skin_Conductance": "uS", "PPG_A13": "mV"}, []),
}


@needs_real
@pytest.mark.parametrize("name", sorted(REAL_EXPECTED))
def test_real_export_rate_channels_units_gaps(name: str) -> None:
    delimiter, rate, rows, device, units, gaps = REAL_EXPECTED[name]
    rec = read_export(REAL / name)
    assert rec.variant == "consensys"
    assert rec.device == device
    assert rec.sampling_rate_hz == pytest.approx(rate, rel=1e-12)
    assert rec.n_samples == rows
    for stem, unit in units.items():
        assert rec.channels[stem].unit == unit
    assert [(g.after_sample, g.missing_samples) for g in rec.gaps] == gaps

    # Independent check of rate and values from a csv-module reading of the same file.
    names, cells = plain_table(REAL / name, delimiter)
    stamps = np.array([float(r[0]) for r in cells])
    median_step = float(np.median(np.diff(stamps)))
    assert 32768 / round(32768 * median_step / 1000) == pytest.approx(rec.sampling_rate_hz, rel=1e-12)
    np.testing.assert_array_equal(rec.timestamps_ms, stamps)
    for stem in units:
        column = next(
            i
            for i, n in enumerate(names)
            if n.endswith("_" + stem + "_CAL") or n.endswith("_" + stem + "_UNCAL")
        )
        np.testing.assert_array_equal(rec.channels[stem].values, [float(r[column]) for r in cells])


@needs_real
def test_real_gsr_pc_rate_is_256_despite_pc_clock_drift() -> None:
    # PC-streamed sync stamps step 3.906006 ms on median (256.016 Hz); the grid neighbours are
    # 32768/127 = 258.0 Hz and 32768/129 = 254.0 Hz, so 256 Hz is the only sensible answer.
    rec = read_export(REAL / GSR_PC)
    steps = np.diff(rec.timestamps_ms)
    assert abs(np.median(steps) - 1000 / 256) < 1e-3
    assert rec.sampling_rate_hz == 256.0


@needs_real
def test_real_uncal_with_gain_4_equals_consensys_calibration() -> None:
    # Consensys calibrated the same recording itself; gain 4 is what its cal/uncal ratio implies.
    cal = read_export(REAL / EMG_CAL)
    uncal = read_export(REAL / EMG_UNCAL, gain=4)
    for stem in ("EMG_CH1_24BIT", "EMG_CH2_24BIT"):
        assert uncal.channels[stem].unit == "mV" and not uncal.channels[stem].calibrated
        assert uncal.channels[stem].source_unit == "no_units"
        np.testing.assert_allclose(uncal.channels[stem].values, cal.channels[stem].values, rtol=1e-12, atol=0)
    wrong = read_export(REAL / EMG_UNCAL, gain=6)
    assert not np.allclose(wrong.channels["EMG_CH1_24BIT"].values, cal.channels["EMG_CH1_24BIT"].values)


@needs_real
def test_real_uncal_exg_without_gain_is_refused() -> None:
    with pytest.raises(ShimmerFormatError) as err:
        read_export(REAL / EMG_UNCAL)
    message = str(err.value)
    assert EMG_UNCAL in message and "gain" in message and "config" in message


@needs_real
def test_real_formatted_stamps_ecg_is_1024_hz() -> None:
    # The text stamps repeat a millisecond (24.560 twice): more than 1000 samples per second, so
    # 32768/33 = 993 Hz is impossible and 32768/32 = 1024 Hz is the grid rate. (The full original
    # export repeats a millisecond every ~42 rows, 1 / (1 - 1000/1024) = 42.7.)
    rec = read_export(REAL / ECG)
    assert rec.sampling_rate_hz == 1024.0
    assert rec.n_samples == 32
    assert set(rec.channels) == {"ECG_LA-RA_24BIT", "ECG_LL-RA_24BIT", "ECG_RESP_24BIT", "ECG_Vx-RL_24BIT"}
    assert all(c.unit == "mV" for c in rec.channels.values())
    np.testing.assert_allclose(np.diff(rec.timestamps_ms), 1000 / 1024, rtol=1e-9)
    _, cells = plain_table(REAL / ECG, "\t")
    text_ms = np.array(
        [
            (np.datetime64(r[0].replace("/", "-").replace(" ", "T"), "ms") - np.datetime64(0, "ms")).astype(
                float
            )
            for r in cells
        ]
    )
    assert np.max(np.abs(rec.timestamps_ms - text_ms)) <= 1.0
    assert rec.start_unix_ms == pytest.approx(text_ms[0], abs=1.0)
    assert describe(REAL / ECG)["start_time"].startswith("2015-06-25T15:39:24.5")


@needs_real
def test_real_spreadsheet_resaved_file_is_refused_as_such() -> None:
    with pytest.raises(ShimmerFormatError) as err:
        read_export(REAL / RESAVED)
    message = str(err.value)
    assert RESAVED in message and "line 1" in message
    assert "re-saved by a spreadsheet program" in message and "sep=" in message
    report = describe(REAL / RESAVED)
    assert report["ok"] is False and "re-saved by a spreadsheet program" in report["problems"][0]


# ---------------------------------------------------------------------------------------------
# Variants written here

FS = 512.0
PERIOD_MS = 1000.0 / FS
T0_MS = 1.5893587476505737e12


def signal(n: int, k: int) -> np.ndarray:
    rng = np.random.default_rng(k)
    return 4.0 + k + rng.standard_normal(n)


def write_consensys(
    path: Path,
    channels: dict[str, tuple[str, list[str]]],
    *,
    stamps: list[str],
    stamp_column: str = "Timestamp_Unix_CAL",
    stamp_unit: str = "ms",
    delimiter: str = "\t",
    eol: str = "\r\n",
    device: str = "Shimmer_B64E",
    trailing: bool = True,
    compress: bool = False,
) -> Path:
    """A Consensys export: sep line, names row, units row, data; cells given as text."""
    end = delimiter if trailing else ""
    prefix = f"{device}_" if device else ""
    names = [prefix + stamp_column] + [prefix + n for n in channels]
    units = [stamp_unit] + [u for u, _ in channels.values()]
    lines = [f'"sep={delimiter}"', delimiter.join(names) + end, delimiter.join(units) + end]
    for i, stamp in enumerate(stamps):
        lines.append(delimiter.join([stamp] + [cells[i] for _, cells in channels.values()]) + end)
    text = eol.join(lines) + eol
    data = text.encode("ascii")
    path.write_bytes(gzip.compress(data) if compress else data)
    return path


def unix_stamps(
    n: int, period_ms: float = PERIOD_MS, skip: set[int] | None = None
) -> tuple[np.ndarray, list[str]]:
    index = np.array([i for i in range(n + len(skip or ())) if i not in (skip or set())])[:n]
    values = T0_MS + index * period_ms
    return values, [repr(float(v)).replace("e+", "E") for v in values]


def emg_file(path: Path, n: int = 600, **kwargs: object) -> tuple[Path, dict[str, np.ndarray], np.ndarray]:
    stamps, text = unix_stamps(n)
    values = {"EMG_CH1_24BIT": signal(n, 1), "EMG_CH2_24BIT": signal(n, 2)}
    cols = {f"{k}_CAL": ("mV", [repr(float(v)) for v in x]) for k, x in values.items()}
    return write_consensys(path, cols, stamps=text, **kwargs), values, stamps  # type: ignore[arg-type]


@pytest.mark.parametrize("delimiter", ["\t", ","])
@pytest.mark.parametrize("eol", ["\r\n", "\n"])
@pytest.mark.parametrize("trailing", [True, False])
def test_delimiters_line_endings_trailing_round_trip(
    tmp_path: Path, delimiter: str, eol: str, trailing: bool
) -> None:
    path, values, stamps = emg_file(tmp_path / "x.csv", delimiter=delimiter, eol=eol, trailing=trailing)
    rec = read_export(path)
    assert rec.delimiter == delimiter
    assert rec.sampling_rate_hz == FS
    np.testing.assert_array_equal(rec.timestamps_ms, stamps)
    for stem, expected in values.items():
        np.testing.assert_array_equal(rec.channels[stem].values, expected)
        assert rec.channels[stem].unit == "mV" and rec.channels[stem].calibrated
    assert rec.gaps == () and rec.warnings == ()


@pytest.mark.parametrize("device", ["Shimmer_B64E", "TEST", "S_PPG", "My_Lab_Unit_3", ""])
def test_any_device_prefix_is_matched_away(tmp_path: Path, device: str) -> None:
    path, values, _ = emg_file(tmp_path / "x.csv", device=device)
    rec = read_export(path, required_channels=["EMG_CH1_24BIT", "EMG_CH2_24BIT"])
    assert rec.device == device
    assert set(rec.channels) == set(values)
    assert rec.channels["EMG_CH1_24BIT"].column == (f"{device}_" if device else "") + "EMG_CH1_24BIT_CAL"


def test_bom_and_unquoted_sep_line_accepted(tmp_path: Path) -> None:
    path, values, _ = emg_file(tmp_path / "x.csv")
    data = path.read_bytes()
    path.write_bytes("\ufeff".encode() + data.replace(b'"sep=\t"', b"sep=\t", 1))
    rec = read_export(path)
    np.testing.assert_array_equal(rec.channels["EMG_CH1_24BIT"].values, values["EMG_CH1_24BIT"])
    assert rec.channels["EMG_CH1_24BIT"].values.flags.writeable


def test_sync_timestamps(tmp_path: Path) -> None:
    path, _, stamps = emg_file(tmp_path / "x.csv", stamp_column="TimestampSync_Unix_CAL")
    rec = read_export(path)
    assert rec.timestamp_column == "Shimmer_B64E_TimestampSync_Unix_CAL"
    assert rec.start_unix_ms == stamps[0]


@pytest.mark.parametrize("divisor", [32, 64, 128])
def test_formatted_timestamps_give_time_from_the_rate(tmp_path: Path, divisor: int) -> None:
    fs = 32768 / divisor
    n = 400
    true_ms = 1435246764532.3 + np.arange(n) * 1000 / fs
    # Consensys-style text: milliseconds truncated, so they repeat or skip.
    text = [
        np.datetime_as_string(np.datetime64(int(math.floor(t)), "ms"), unit="ms")
        .replace("-", "/")
        .replace("T", " ")
        for t in true_ms
    ]
    values = signal(n, 3)
    path = write_consensys(
        tmp_path / "f.csv",
        {"ECG_LA-RA_24BIT_CAL": ("mV", [repr(float(v)) for v in values])},
        stamps=text,
        stamp_column="Timestamp_FormattedUnix_CAL",
        stamp_unit="yyyy/mm/dd hh:mm:ss.000",
    )
    rec = read_export(path)
    assert rec.sampling_rate_hz == fs
    np.testing.assert_allclose(np.diff(rec.timestamps_ms), 1000 / fs, rtol=1e-9)
    assert np.max(np.abs(rec.timestamps_ms - true_ms)) < 1.0
    np.testing.assert_array_equal(rec.channels["ECG_LA-RA_24BIT"].values, values)


def test_streaming_clock_with_system_timestamp_start(tmp_path: Path) -> None:
    n = 300
    device_ms = 12.5 + np.arange(n) * PERIOD_MS
    cols = {
        "System_Timestamp_CAL": ("ms", [repr(float(T0_MS + 3.0 + v)) for v in device_ms]),
        "EMG_CH1_24BIT_CAL": ("mV", [repr(float(v)) for v in signal(n, 1)]),
    }
    path = write_consensys(
        tmp_path / "s.csv", cols, stamps=[repr(float(v)) for v in device_ms], stamp_column="Timestamp_CAL"
    )
    rec = read_export(path)
    assert rec.timestamp_column.endswith("_Timestamp_CAL")
    assert rec.sampling_rate_hz == FS
    assert rec.start_unix_ms == pytest.approx(T0_MS + 3.0 + 12.5)
    assert set(rec.channels) == {"EMG_CH1_24BIT"}


@pytest.mark.parametrize(("bits", "gain"), [(24, 12), (24, 1), (16, 4), (16, 8)])
def test_uncal_exg_counts_converted_with_gain(tmp_path: Path, bits: int, gain: int) -> None:
    n = 300
    rng = np.random.default_rng(bits + gain)
    counts = rng.integers(-(2 ** (bits - 1)) + 1, 2 ** (bits - 1) - 1, n)
    stem = f"EMG_CH1_{bits}BIT"
    _, stamps = unix_stamps(n)
    cols = {
        f"{stem}_UNCAL": ("no_units", [f"{c}.0" for c in counts]),
        "ECG_EMG_Status1_UNCAL": ("no_units", ["128.0"] * n),
    }
    path = write_consensys(tmp_path / "u.csv", cols, stamps=stamps)
    rec = read_export(path, gain=gain)
    channel = rec.channels[stem]
    full_scale = {24: 8388607, 16: 32767}[bits]
    np.testing.assert_allclose(channel.values, counts * (2420.0 / gain) / full_scale, rtol=1e-13)
    assert channel.unit == "mV" and channel.source_unit == "no_units" and not channel.calibrated
    # Full scale (2^(bits-1) - 1 counts) is Vref / gain = 2420 / gain mV whatever the resolution.
    status = rec.channels["ECG_EMG_Status1"]
    assert status.unit == "no_units" and np.all(status.values == 128.0)


@pytest.mark.parametrize("gain", [5, 0, -4, "4", True])
def test_bad_gain_is_refused_naming_the_key(tmp_path: Path, gain: object) -> None:
    path, _, _ = emg_file(tmp_path / "x.csv")
    with pytest.raises(ValueError, match=r"gain: must be one of .*\[1, 2, 3, 4, 6, 8, 12\]"):
        read_export(path, gain=gain)  # type: ignore[arg-type]


def test_cal_kept_when_cal_and_uncal_both_exported(tmp_path: Path) -> None:
    n = 200
    _, stamps = unix_stamps(n)
    cal = signal(n, 1)
    cols = {
        "EMG_CH1_24BIT_UNCAL": ("no_units", ["1000.0"] * n),
        "EMG_CH1_24BIT_CAL": ("mV", [repr(float(v)) for v in cal]),
    }
    rec = read_export(write_consensys(tmp_path / "b.csv", cols, stamps=stamps))
    assert rec.channels["EMG_CH1_24BIT"].calibrated
    np.testing.assert_array_equal(rec.channels["EMG_CH1_24BIT"].values, cal)


def shimmercapture_text(n: int, delimiter: str, decimal: str = ".") -> tuple[str, np.ndarray, np.ndarray]:
    ms = np.arange(n) * PERIOD_MS + 1000.0
    emg = signal(n, 5)

    def fmt(v: float) -> str:
        return repr(float(v)).replace(".", decimal)

    head = [
        ["Shimmer3-A1B2"] * 5,
        ["Timestamp", "Timestamp", "EMG CH1", "EMG CH1", "Low Noise Accelerometer X"],
        ["RAW", "CAL", "RAW", "CAL", "CAL"],
        ["no units", "mSecs", "no units", "mVolts", "m/(sec^2)"],
    ]
    rows = [[str(int(i * 64)), fmt(ms[i]), str(1000 + i), fmt(emg[i]), fmt(0.5)] for i in range(n)]
    text = "\r\n".join(delimiter.join(r) + delimiter for r in head + rows) + "\r\n"
    return text, ms, emg


@pytest.mark.parametrize(("delimiter", "decimal"), [(",", "."), ("\t", "."), (";", ","), ("\t", ",")])
def test_shimmercapture_four_row_header_takes_cal(tmp_path: Path, delimiter: str, decimal: str) -> None:
    text, ms, emg = shimmercapture_text(300, delimiter, decimal)
    path = tmp_path / "capture.csv"
    path.write_text(text)
    rec = read_export(path)
    assert rec.variant == "shimmercapture"
    assert rec.device == "Shimmer3-A1B2"
    assert rec.sampling_rate_hz == FS
    assert set(rec.channels) == {"EMG_CH1", "Low_Noise_Accelerometer_X"}
    channel = rec.channels["EMG_CH1"]
    assert channel.calibrated and channel.unit == "mV" and channel.source_unit == "mVolts"
    np.testing.assert_array_equal(channel.values, emg)
    np.testing.assert_array_equal(rec.timestamps_ms, ms)
    assert math.isnan(rec.start_unix_ms)  # the capture clock counts from power-on
    assert describe(path)["start_time"] is None


def test_comma_decimal_with_comma_delimiter_is_refused_as_ambiguous(tmp_path: Path) -> None:
    text, _, _ = shimmercapture_text(50, ",", ",")
    path = tmp_path / "capture.csv"
    path.write_text(text)
    with pytest.raises(ShimmerFormatError, match=r"capture\.csv: line 5: .*comma decimal mark.*ambiguous"):
        read_export(path)


def test_mixed_decimal_marks_are_refused(tmp_path: Path) -> None:
    path, _, _ = emg_file(tmp_path / "x.csv")
    lines = path.read_bytes().decode().split("\r\n")
    lines[10] = lines[10].replace(".", ",", 2)
    path.write_bytes("\r\n".join(lines).encode())
    with pytest.raises(ShimmerFormatError, match=r"x\.csv: line \d+: .*decimal mark is ambiguous"):
        read_export(path)


def test_consensys_tab_with_comma_decimals_is_read(tmp_path: Path) -> None:
    n = 200
    _, stamps = unix_stamps(n)
    emg = signal(n, 1)
    cols = {"EMG_CH1_24BIT_CAL": ("mV", [repr(float(v)).replace(".", ",") for v in emg])}
    path = write_consensys(tmp_path / "c.csv", cols, stamps=[s.replace(".", ",") for s in stamps])
    rec = read_export(path)
    np.testing.assert_array_equal(rec.channels["EMG_CH1_24BIT"].values, emg)


@pytest.mark.parametrize("cut", ["fields", "number"])
def test_truncated_last_line_dropped_with_warning(tmp_path: Path, cut: str) -> None:
    path, values, stamps = emg_file(tmp_path / "t.csv", n=300)
    data = path.read_bytes().rstrip(b"\r\n")
    last_start = data.rfind(b"\n") + 1
    last = data[last_start:]
    if cut == "fields":
        kept = last.split(b"\t")[0] + b"\t" + last.split(b"\t")[1] + b"\t\r\n"  # one column short
    else:
        kept = last[: len(last) - 7]  # cut inside the last number, no line ending
    path.write_bytes(data[:last_start] + kept)
    with pytest.warns(ShimmerWarning, match=r"line 303: the last line is truncated"):
        rec = read_export(path)
    assert rec.n_samples == 299
    np.testing.assert_array_equal(rec.channels["EMG_CH2_24BIT"].values, values["EMG_CH2_24BIT"][:299])
    assert len(rec.warnings) == 1 and "truncated" in rec.warnings[0] and "dropped" in rec.warnings[0]


def test_gaps_reported_with_missing_sample_count(tmp_path: Path) -> None:
    n = 500
    stamps, text = unix_stamps(n, skip={100, 101, 102, 300})
    values = signal(n, 1)
    path = write_consensys(
        tmp_path / "g.csv", {"EMG_CH1_24BIT_CAL": ("mV", [repr(float(v)) for v in values])}, stamps=text
    )
    rec = read_export(path)
    assert rec.sampling_rate_hz == FS
    assert rec.gaps == (
        Gap(after_sample=99, time_s=pytest.approx(99 * PERIOD_MS / 1000), missing_samples=3),
        Gap(after_sample=296, time_s=pytest.approx(299 * PERIOD_MS / 1000), missing_samples=1),
    )
    assert rec.duration_s == pytest.approx((n + 4 - 1) * PERIOD_MS / 1000)


def test_missing_values_interpolated_and_masked_like_dropped_packets(tmp_path: Path) -> None:
    n = 300
    stamp_ms, stamps = unix_stamps(n)
    values = signal(n, 1)
    cells = [repr(float(v)) for v in values]
    cells[50] = ""
    cells[120] = "NaN"
    path = write_consensys(tmp_path / "n.csv", {"EMG_CH1_24BIT_CAL": ("mV", cells)}, stamps=stamps)
    with pytest.warns(ShimmerWarning, match=r"2 missing value\(s\) in 2 run\(s\), longest 1 \(line\(s\) 54, 124\)"):
        rec = read_export(path)
    got = rec.channels["EMG_CH1_24BIT"].values
    assert got[50] == pytest.approx((values[49] + values[51]) / 2, rel=1e-12)
    assert got[120] == pytest.approx((values[119] + values[121]) / 2, rel=1e-12)
    np.testing.assert_array_equal(np.delete(got, [50, 120]), np.delete(values, [50, 120]))
    assert np.flatnonzero(rec.channels["EMG_CH1_24BIT"].filled).tolist() == [50, 120]

    # A run of empty cells is filled the same way (straight line in time) and masked: the data-quality
    # policy, not the reader, decides which cycles it spoils, exactly as for dropped packets.
    cells[51] = cells[52] = ""
    path = write_consensys(tmp_path / "n2.csv", {"EMG_CH1_24BIT_CAL": ("mV", cells)}, stamps=stamps)
    with pytest.warns(ShimmerWarning, match=r"4 missing value\(s\) in 2 run\(s\), longest 3"):
        rec = read_export(path)
    expected = np.interp(stamp_ms[50:53], stamp_ms[[49, 53]], values[[49, 53]])
    np.testing.assert_allclose(rec.channels["EMG_CH1_24BIT"].values[50:53], expected, rtol=1e-12)
    assert np.flatnonzero(rec.channels["EMG_CH1_24BIT"].filled).tolist() == [50, 51, 52, 120]
    empty = write_consensys(tmp_path / "n3.csv", {"EMG_CH1_24BIT_CAL": ("mV", [""] * n)}, stamps=stamps)
    with pytest.raises(ShimmerFormatError, match=r"n3\.csv: line 4: column '.*EMG_CH1_24BIT_CAL' holds no values"):
        read_export(empty)


def test_non_numeric_cell_refused_with_line(tmp_path: Path) -> None:
    path, _, _ = emg_file(tmp_path / "x.csv")
    lines = path.read_bytes().decode().split("\r\n")
    cells = lines[41].split("\t")
    cells[2] = "12.3.4"
    lines[41] = "\t".join(cells)
    path.write_bytes("\r\n".join(lines).encode())
    with pytest.raises(
        ShimmerFormatError,
        match=r"x\.csv: line 42: non-numeric cell '12\.3\.4' in column 'Shimmer_B64E_EMG_CH2_24BIT_CAL'",
    ):
        read_export(path)


@pytest.mark.parametrize("kind", ["backwards", "duplicate"])
def test_non_monotonic_or_duplicated_timestamps_refused(tmp_path: Path, kind: str) -> None:
    n = 200
    _, stamps = unix_stamps(n)
    stamps[80] = stamps[70] if kind == "backwards" else stamps[79]
    path = write_consensys(tmp_path / "m.csv", {"EMG_CH1_24BIT_CAL": ("mV", ["1.0"] * n)}, stamps=stamps)
    expected = "timestamps go backwards" if kind == "backwards" else "duplicated timestamp"
    with pytest.raises(ShimmerFormatError, match=rf"m\.csv: line 84: {expected}"):
        read_export(path)


@pytest.mark.parametrize("compress", [False, True])
@pytest.mark.parametrize("row", [0, 57])
def test_extra_field_refused_even_on_the_first_row(tmp_path: Path, row: int, compress: bool) -> None:
    # pandas alone would silently drop the surplus of a too-long first row; line numbers must be
    # right both when pandas reads the file itself and when it reads a decompressed buffer.
    path, _, _ = emg_file(tmp_path / "x.csv")
    lines = path.read_bytes().decode().split("\r\n")
    lines[3 + row] += "9.9\t8.8\t"
    data = "\r\n".join(lines).encode()
    path.write_bytes(gzip.compress(data) if compress else data)
    with pytest.raises(
        ShimmerFormatError, match=rf"x\.csv: line {4 + row}: has 5 fields but the header names 3"
    ):
        read_export(path)


def test_trailing_blank_lines_are_ignored(tmp_path: Path) -> None:
    path, values, _ = emg_file(tmp_path / "x.csv")
    path.write_bytes(path.read_bytes() + b"\r\n\r\n")
    rec = read_export(path)
    assert rec.n_samples == 600 and rec.warnings == ()
    np.testing.assert_array_equal(rec.channels["EMG_CH1_24BIT"].values, values["EMG_CH1_24BIT"])


def test_blank_line_refused(tmp_path: Path) -> None:
    path, _, _ = emg_file(tmp_path / "x.csv")
    lines = path.read_bytes().decode().split("\r\n")
    lines.insert(20, "")
    path.write_bytes("\r\n".join(lines).encode())
    with pytest.raises(ShimmerFormatError, match=r"x\.csv: line 21: the timestamp .* is empty"):
        read_export(path)


def test_no_header_and_unknown_header_refused(tmp_path: Path) -> None:
    plain = tmp_path / "plain.csv"
    plain.write_text("time,emg\n0.0,1.0\n0.002,1.1\n")
    with pytest.raises(ShimmerFormatError, match=r"plain\.csv: line 1: no Shimmer header"):
        read_export(plain)
    unknown = tmp_path / "unknown.csv"
    unknown.write_text('"sep=\t"\ntime\temg\t\nms\tmV\t\n0.0\t1.0\t\n')
    with pytest.raises(ShimmerFormatError, match=r"unknown\.csv: line 2: column 1 'time' .*unknown header"):
        read_export(unknown)
    no_stamp = tmp_path / "nostamp.csv"
    no_stamp.write_text('"sep=\t"\nX_EMG_CH1_24BIT_CAL\t\nmV\t\n1.0\t\n')
    with pytest.raises(ShimmerFormatError, match=r"nostamp\.csv: line 2: no calibrated timestamp column"):
        read_export(no_stamp)


def test_required_channel_missing_names_file_channel_and_contents(tmp_path: Path) -> None:
    path, _, _ = emg_file(tmp_path / "unitB.csv")
    with pytest.raises(ShimmerFormatError) as err:
        read_export(path, required_channels=["EMG_CH1_24BIT", "ECG_LL-RA_24BIT"])
    message = str(err.value)
    assert "unitB.csv" in message and "'ECG_LL-RA_24BIT'" in message
    assert "'EMG_CH1_24BIT', 'EMG_CH2_24BIT'" in message and "channel_map" in message


def test_expected_rate_mismatch_refused(tmp_path: Path) -> None:
    path, _, _ = emg_file(tmp_path / "x.csv")
    assert read_export(path, expected_rate_hz=512).sampling_rate_hz == 512.0
    with pytest.raises(
        ShimmerFormatError, match=r"x\.csv: sampled at 512 Hz .* expects 256 Hz .*sampling_rate_hz"
    ):
        read_export(path, expected_rate_hz=256)
    with pytest.raises(ValueError, match=r"expected_rate_hz: must be a positive number"):
        read_export(path, expected_rate_hz=-1)


def test_off_grid_rate_refused(tmp_path: Path) -> None:
    n = 300
    _, stamps = unix_stamps(n, period_ms=1.0)  # 1000 Hz: the nearest 32768/N are 993 and 1024 Hz
    path = write_consensys(tmp_path / "o.csv", {"EMG_CH1_24BIT_CAL": ("mV", ["1.0"] * n)}, stamps=stamps)
    with pytest.raises(ShimmerFormatError, match=r"o\.csv: .*not sampled by a Shimmer3 clock"):
        read_export(path)


def test_gzip_reads_like_plain(tmp_path: Path) -> None:
    plain, values, stamps = emg_file(tmp_path / "x.csv")
    packed, _, _ = emg_file(tmp_path / "x.csv.gz", compress=True)
    a, b = read_export(plain), read_export(packed)
    np.testing.assert_array_equal(a.timestamps_ms, b.timestamps_ms)
    for stem in values:
        np.testing.assert_array_equal(a.channels[stem].values, b.channels[stem].values)
    broken = tmp_path / "broken.csv.gz"
    broken.write_bytes(packed.read_bytes()[:200])
    with pytest.raises(ShimmerFormatError, match=r"broken\.csv\.gz: the gzip stream is damaged"):
        read_export(broken)


def test_describe_never_raises_and_reports(tmp_path: Path) -> None:
    missing = describe(tmp_path / "nope.csv")
    assert missing["ok"] is False and "cannot read the file" in missing["problems"][0]
    path, _, _ = emg_file(tmp_path / "x.csv")
    report = describe(path)
    assert report["ok"] is True and report["problems"] == []
    assert report["sampling_rate_hz"] == FS and report["n_samples"] == 600
    assert report["duration_s"] == pytest.approx(599 * PERIOD_MS / 1000)
    assert report["start_time"] == "2020-05-13T08:32:27.650Z"
    assert [c["name"] for c in report["channels"]] == ["EMG_CH1_24BIT", "EMG_CH2_24BIT"]


# ---------------------------------------------------------------------------------------------
# The timebase on its own


@pytest.mark.parametrize("divisor", [16, 32, 33, 64, 65, 128, 448, 3277])
def test_timebase_recovers_every_grid_rate_from_ms_text(divisor: int) -> None:
    period = 1000 * divisor / 32768
    rng = np.random.default_rng(divisor)
    for _ in range(10):
        stamps = np.floor(rng.uniform(0, 1000) + np.arange(300) * period)
        assert estimate_timebase(stamps, quantum_ms=1.0).divisor == divisor


def test_timebase_short_ms_text_is_consistent_and_uses_the_expected_rate() -> None:
    # 32 rows of millisecond text: a repeated millisecond proves > 1000 Hz, a 2 ms step without a
    # repeat proves < 1000 Hz; several grids may still fit, so the chosen one must fit every stamp
    # to within the 1 ms resolution, and the configured rate decides among those that fit.
    # From 64 rows on the grid is unique (checked on 200 draws per rate).
    rng = np.random.default_rng(1)
    for divisor in (32, 33, 65):
        for _ in range(200):
            offset = rng.uniform(0, 1000)
            stamps = np.floor(offset + np.arange(32) * 1000 * divisor / 32768)
            steps = np.diff(stamps)
            tb = estimate_timebase(stamps, quantum_ms=1.0)
            assert tb.residual_range_ms <= 1.0
            if np.any(steps == 0):
                assert tb.sampling_rate_hz > 1000
            if np.any(steps == 2) and not np.any(steps == 0):
                assert tb.sampling_rate_hz < 1000
            assert (
                estimate_timebase(stamps, quantum_ms=1.0, prefer_rate_hz=32768 / divisor).divisor == divisor
            )
            longer = np.floor(offset + np.arange(64) * 1000 * divisor / 32768)
            assert estimate_timebase(longer, quantum_ms=1.0).divisor == divisor


def test_snap_and_refusals() -> None:
    assert snap_to_shimmer_rate(73.14) == 32768 / 448
    assert snap_to_shimmer_rate(1000.0) == 32768 / 33
    with pytest.raises(TimebaseError, match="at least 3"):
        estimate_timebase(np.array([0.0, 1.0]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tb = estimate_timebase(np.arange(100) * 1000 / 256)
    assert tb.sampling_rate_hz == 256.0 and tb.gaps == ()

"""Benchmark: read (and process) a one-hour, four-channel 256 Hz Consensys export.

Target: reading + processing at most 1.5x a bare ``pandas.read_csv`` of the same file,
timed in the same run. Run on demand from the repository root:

    .venv/bin/python benchmarks/bench_reader.py [--minutes 60] [--repeats 3] [--gzip]
    .venv/bin/python benchmarks/bench_reader.py --quick      # 60-s file, a few seconds in all

Prints a table of best-of-N wall times (the cases take turns) and the ratios to both bare parses,
then the envelope chain's stages timed one by one (best of N, summed over the four channels), so
that the share of read_export, DC removal, band-pass (sosfiltfilt), rectification and moving RMS
is visible. A --quick run is a smoke test: on a 60-s file fixed costs dominate and the ratios say
nothing about the target.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]
try:
    from elbowsim.io.shimmer import read_export
except ImportError:  # not installed in this interpreter: use the source tree
    sys.path.insert(0, str(REPO / "src"))
    from elbowsim.io.shimmer import read_export

RATE_HZ = 256.0
CHANNELS = ("EMG_CH1_24BIT", "EMG_CH2_24BIT", "ECG_LL-RA_24BIT", "ECG_LA-RA_24BIT")


def write_export(path: Path, minutes: float, *, compress: bool) -> int:
    """A Consensys tab export (sep line, names, units, trailing tabs, full-precision numbers)."""
    n = int(round(minutes * 60 * RATE_HZ))
    rng = np.random.default_rng(0)
    stamps = 1.6e12 + np.arange(n) * (1000.0 / RATE_HZ)
    table = {"Shimmer_A1B2_Timestamp_Unix_CAL": stamps}
    for k, stem in enumerate(CHANNELS):
        table[f"Shimmer_A1B2_{stem}_CAL"] = 3.0 + k + 0.2 * rng.standard_normal(n)
    frame = pd.DataFrame(table)
    frame[""] = ""  # the trailing delimiter of every line
    body = frame.to_csv(sep="\t", index=False, header=False, lineterminator="\r\n")
    header = (
        '"sep=\t"\r\n' + "\t".join(table) + "\t\r\n" + "\t".join(["ms"] + ["mV"] * len(CHANNELS)) + "\t\r\n"
    )
    text = (header + body).encode("ascii")
    if compress:
        import gzip

        text = gzip.compress(text, compresslevel=6)
    path.write_bytes(text)
    return n


def best_times(cases: list[tuple[str, Callable[[], object]]], repeats: int) -> dict[str, float]:
    """Best wall time of each case; the cases take turns so that machine load hits them alike."""
    best = {label: float("inf") for label, _ in cases}
    for _ in range(repeats):
        for label, fn in cases:
            start = time.perf_counter()
            fn()
            best[label] = min(best[label], time.perf_counter() - start)
    return best


def emg_settings() -> tuple[object, object] | None:
    """elbowsim.emg.chain and its settings from the project's config (demo cohort, at 256 Hz)."""
    try:
        emg = importlib.import_module("elbowsim.emg.chain")
        import yaml
    except ImportError:
        return None
    if not (hasattr(emg, "EmgSettings") and hasattr(emg, "envelope")):
        return None
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    cohort = dict(config["cohorts"]["demo"], sampling_rate_hz=RATE_HZ)
    return emg, emg.EmgSettings.from_config(config["emg"], cohort, cohort_name="demo")


def envelope_chain() -> tuple[str, Callable[[np.ndarray, float], object]] | None:
    """The EMG envelope chain of elbowsim.emg.chain with the project's config (demo cohort, 256 Hz)."""
    found = emg_settings()
    if found is None:
        return None
    emg, settings = found
    return "elbowsim.emg.chain.envelope", lambda x, fs: emg.envelope(x, fs, settings)


def stage_times(path: Path, repeats: int) -> list[tuple[str, float]] | None:
    """Each step of read + envelope on its own: best of ``repeats``, summed over the channels."""
    found = emg_settings()
    if found is None:
        return None
    emg, s = found
    rec = read_export(path, expected_rate_hz=RATE_HZ)
    fs = rec.sampling_rate_hz
    raw = [np.asarray(rec.channels[stem].values, dtype=float) for stem in CHANNELS]
    dc = [emg.remove_dc(x) for x in raw]
    band = [emg.bandpass(x, fs, s.bandpass_low_hz, s.bandpass_high_hz, s.bandpass_order_per_pass) for x in dc]
    steps: list[tuple[str, Callable[[], object]]] = [
        ("read_export", lambda: read_export(path, expected_rate_hz=RATE_HZ)),
        ("remove_dc (incl. finiteness check)", lambda: [emg.remove_dc(x) for x in raw]),
        ("bandpass (sosfiltfilt)", lambda: [
            emg.bandpass(x, fs, s.bandpass_low_hz, s.bandpass_high_hz, s.bandpass_order_per_pass) for x in dc]),
    ]
    if s.notch_enabled:
        steps.append(("notch", lambda: [
            emg.notch(x, fs, s.notch_mains_hz, s.notch_quality_factor, s.notch_harmonics) for x in band]))
    steps += [
        ("rectify", lambda: [emg.rectify(x) for x in band]),
        (f"moving_rms ({s.rms_edge})", lambda: [emg.moving_rms(x, fs, s.rms_window_s, s.rms_edge) for x in band]),
        ("envelope, whole chain", lambda: [emg.envelope(x, fs, s) for x in raw]),
    ]
    best = best_times(steps, repeats)
    return list(best.items())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=60.0, help="length of the file (default 60)")
    parser.add_argument("--repeats", type=int, default=3, help="runs of each case; the best counts (default 3)")
    parser.add_argument("--gzip", action="store_true", help="also time a .csv.gz copy")
    parser.add_argument("--quick", action="store_true",
                        help="smoke run: a 60-s file, 2 repeats (overrides --minutes and --repeats)")
    parser.add_argument("--no-stages", action="store_true", help="skip the per-stage table")
    args = parser.parse_args()
    if args.quick:
        args.minutes, args.repeats = 1.0, 2

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench_Session1_Shimmer_A1B2_Calibrated_SD.csv"
        n = write_export(path, args.minutes, compress=False)
        size_mb = path.stat().st_size / 1e6
        # Two bare baselines: the call a user would write (names row kept as header) and the
        # fastest plain parse of the numeric block (skipping the header by count is ~15 % faster).
        named, block = (
            "pandas.read_csv(sep, skiprows=[0, 2])",
            "pandas.read_csv(sep, skiprows=3, header=None)",
        )
        cases: list[tuple[str, Callable[[], object]]] = [
            (named, lambda: pd.read_csv(path, sep="\t", skiprows=[0, 2], engine="c")),
            (block, lambda: pd.read_csv(path, sep="\t", skiprows=3, header=None, engine="c")),
            ("elbowsim read_export", lambda: read_export(path, expected_rate_hz=RATE_HZ)),
        ]
        checked = ["elbowsim read_export"]
        found = envelope_chain()
        if found is not None:
            chain_name, chain = found

            def read_and_process() -> None:
                rec = read_export(path, expected_rate_hz=RATE_HZ)
                for stem in CHANNELS:
                    chain(rec.channels[stem].values, rec.sampling_rate_hz)

            label = f"read_export + {chain_name} (4 channels)"
            cases.append((label, read_and_process))
            checked.append(label)
        if args.gzip:
            gz = Path(tmp) / (path.name + ".gz")
            write_export(gz, args.minutes, compress=True)
            cases.append(("pandas.read_csv (.csv.gz)", lambda: pd.read_csv(gz, sep="\t", skiprows=[0, 2])))
            cases.append(("elbowsim read_export (.csv.gz)", lambda: read_export(gz)))
        times = best_times(cases, args.repeats)
        a, b = times[named], times[block]

        print(
            f"file: {args.minutes:g} min, {len(CHANNELS)} channels, {RATE_HZ:g} Hz, {n} rows, {size_mb:.1f} MB"
        )
        print(f"{'what':<50} {'best of ' + str(args.repeats) + ' (s)':>14} {'x [0, 2]':>9} {'x 3/None':>9}")
        for label, seconds in times.items():
            print(f"{label:<50} {seconds:>14.3f} {seconds / a:>9.2f} {seconds / b:>9.2f}")
        for label in checked:
            for base_label, base in ((named, a), (block, b)):
                ratio = times[label] / base
                verdict = "met" if ratio <= 1.5 else "NOT met"
                print(f"target: {label} <= 1.50 x {base_label}: {ratio:.2f} -> {verdict}")
        if found is None:
            print("elbowsim.emg.chain provides no envelope chain yet: processing not timed")
        elif not args.no_stages:
            stages = stage_times(path, args.repeats)
            if stages is not None:
                print(f"\nstages, each timed alone (best of {args.repeats}, {len(CHANNELS)} channels summed):")
                print(f"{'stage':<50} {'s':>8} {'x [0, 2]':>9} {'ms/channel':>11}")
                for label, seconds in stages:
                    per_channel = "" if label == "read_export" else f"{1e3 * seconds / len(CHANNELS):>11.1f}"
                    print(f"{label:<50} {seconds:>8.3f} {seconds / a:>9.2f} {per_channel}")
        if args.quick:
            print("(--quick: a smoke run on a short file; the ratios are not the target's)")


if __name__ == "__main__":
    main()

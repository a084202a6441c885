"""Benchmark: read (and process) a one-hour, four-channel 256 Hz Consensys export.

Target (issue 3): reading + processing at most 1.5x a bare ``pandas.read_csv`` of the same file,
timed in the same run. Run on demand:

    .venv/bin/python benchmarks/bench_reader.py [--minutes 60] [--repeats 3] [--gzip]

Prints a table of best-of-N wall times and the ratios.
"""

from __future__ import annotations

import argparse
import importlib
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from elbowsim.shimmer import read_export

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


def envelope_chain() -> tuple[str, Callable[[np.ndarray, float], object]] | None:
    """The EMG envelope chain of elbowsim.emg with the project's config (demo cohort, 256 Hz)."""
    try:
        emg = importlib.import_module("elbowsim.emg")
        import yaml
    except ImportError:
        return None
    if not (hasattr(emg, "EmgSettings") and hasattr(emg, "envelope")):
        return None
    config = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "config.yaml").read_text())
    cohort = dict(config["cohorts"]["demo"], sampling_rate_hz=RATE_HZ)
    settings = emg.EmgSettings.from_config(config["emg"], cohort, cohort_name="demo")
    return "elbowsim.emg.envelope", lambda x, fs: emg.envelope(x, fs, settings)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=60.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--gzip", action="store_true", help="also time a .csv.gz copy")
    args = parser.parse_args()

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
            print("elbowsim.emg provides no envelope chain yet: processing not timed")


if __name__ == "__main__":
    main()

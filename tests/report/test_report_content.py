"""The methods text is written from the configuration: each value traceable to its key."""

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from elbowsim.emg.chain import rms_window_samples
from elbowsim.report.content import (
    certification_summary,
    ground_truth_recovery,
    limitations_html,
    methods_html,
    provenance_html,
    repeated_measures_html,
)
from elbowsim.report.notebook import file_checksums
from elbowsim.workflow_lint import findings

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(("window_s", "fs"), [(0.1, 256), (0.1, 1000), (0.25, 512), (0.05, 256), (0.3, 73.14)])
def test_rms_window_is_the_nearest_odd_count(window_s, fs):
    # Brute force: the odd integer nearest window_s * fs, ties to the larger.
    exact = window_s * fs
    expected = min(range(1, 1001, 2), key=lambda n: (abs(n - exact), -n))
    assert rms_window_samples(window_s, fs) == expected


def keyed_values(html: str) -> dict[str, list[str]]:
    values: dict[str, list[str]] = {}
    for key, value in re.findall(r'<span data-key="([^"]+)">([^<]*)</span>', html):
        values.setdefault(key, []).append(value)
    return values


def test_methods_values_equal_the_configuration():
    config = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    cohort = {"name": "demo", **config["cohorts"]["demo"]}
    mvc = pd.DataFrame({"method": ["plateau"] * 3})
    html = methods_html(cohort, config["emg"], config["model"], ["sum_squared_activation", "hill_langmuir_k4"],
                        config["methods"], config["solvers"], mvc, 15, {"sum_squared_activation": "201/201"})
    v = keyed_values(html)
    assert v["cohort.sampling_rate_hz"] == ["256"]
    assert v["emg.bandpass.low_hz"] == ["20"] and v["emg.bandpass.high_hz"] == ["120"]
    assert v["emg.bandpass.order_per_pass"] == [str(config["emg"]["bandpass"]["order_per_pass"])]
    assert v["emg.rms_window_s_ms"] == ["100"] and v["emg.rms_window_samples"] == ["25"]
    assert v["cohort.mvc_method"] == [config["cohorts"]["demo"]["mvc_method"]]
    assert v["model.force_velocity.c"] == [str(config["model"]["force_velocity"]["c"])]
    assert v["methods"] == config["methods"]
    assert "94 % of the Nyquist" in html  # 120 / 128
    assert "SYNTHETIC" in html


def test_provenance_lists_versions_and_checksums():
    html = provenance_html({"numpy": "2.0"}, [{"file": "a.csv", "sha256": "ab" * 32}])
    assert "numpy" in html and "ab" * 32 in html and "(1 files)" in html


def test_lint_findings_are_parsed_per_rule():
    text = ("Lints for rule a (line 5, x.smk):\n    * Specify a conda environment or container for each rule.:\n"
            "      This way...\nLints for snakefile x.smk:\n    * Mixed rules and functions in same snakefile.:\n")
    assert findings(text) == [("rule a (line 5, x.smk)", "Specify a conda environment or container for each rule."),
                              ("snakefile x.smk", "Mixed rules and functions in same snakefile.")]


def test_ground_truth_recovery_against_a_hand_computed_curve():
    t = np.linspace(0, 2, 21)
    truth_rows = []
    for participant, gain in (("P1", 1.0), ("P2", 3.0)):
        for cycle in (1, 2):
            truth_rows.append(pd.DataFrame({"participant": participant, "cycle": cycle, "time_s": t,
                                            "muscle": "biceps", "activation": gain * np.sin(np.pi * t / 2) ** 2}))
    truth = pd.concat(truth_rows)
    true_mean = 2.0 * np.sin(np.pi * t / 2) ** 2  # mean of gains 1 and 3
    recovered = pd.DataFrame({"time_s": t, "muscle": "biceps", "mean": true_mean + 0.1, "sd": 0.0})
    table = ground_truth_recovery(truth, recovered)
    assert table["rmse"].iloc[0] == pytest.approx(0.1, rel=1e-12)
    assert table["pearson_r"].iloc[0] == pytest.approx(1.0, abs=1e-12)
    assert table["true_peak_time_s"].iloc[0] == pytest.approx(1.0)


def test_certification_summary_counts_frames_by_all_their_rows():
    rows = []
    statuses = {0.0: ["optimal", "zero_capacity"], 0.5: ["infeasible", "infeasible"], 1.0: ["optimal", "optimal"]}
    gaps = {0.0: 1e-12, 0.5: np.nan, 1.0: 3e-11}
    for t, sts in statuses.items():
        for muscle, st in zip(("biceps", "brachioradialis"), sts, strict=True):
            rows.append({"criterion": "k4", "method": "global", "time_s": t, "muscle": muscle, "status": st,
                         "certified_gap": gaps[t]})
    rows.append({"criterion": "k4", "method": "slsqp", "time_s": 0.0, "muscle": "biceps", "status": "slsqp_failed",
                 "certified_gap": np.nan})
    table = certification_summary(pd.DataFrame(rows))
    assert table.to_dict("records") == [{"criterion": "k4", "n_frames": 3, "n_solved": 2, "n_infeasible": 1,
                                         "max_certified_gap": 3e-11}]


def test_limitations_state_this_cohorts_sampling_and_synthetic_data():
    cohort, emg = {"sampling_rate_hz": 256}, {"bandpass": {"high_hz": 100}}
    text = limitations_html(cohort, emg)
    assert "sampled at 256 Hz" in text and "(100 Hz) is 78 % of Nyquist" in text  # 100 / 128
    assert text.count("<li>") == 5 and "SYNTHETIC" not in text
    synthetic = limitations_html({**cohort, "synthetic": True}, emg)
    assert synthetic.count("<li>") == 6 and synthetic.startswith("<ul><li>The data are SYNTHETIC")


def test_repeated_measures_text_follows_the_configured_method():
    assert "Friedman" in repeated_measures_html("friedman", 15) and "with 15 participants" in \
        repeated_measures_html("friedman", 15)
    assert "MixedLM" in repeated_measures_html("mixedlm", 15) and "Friedman" not in repeated_measures_html("mixedlm", 15)


def test_file_checksums_name_files_relative_to_the_root(tmp_path):
    (tmp_path / "raw").mkdir()
    for name, text in (("b.csv", "2"), ("a.csv", "1")):
        (tmp_path / "raw" / name).write_text(text)
    rows = file_checksums([tmp_path / "raw" / "b.csv", tmp_path / "raw" / "a.csv"], root=tmp_path)
    assert [r["file"] for r in rows] == ["raw/a.csv", "raw/b.csv"]
    # sha256 of the one-byte file "1"
    assert rows[0]["sha256"] == "6b86b273ff34fce19d6b804eff5a3f5747ada4eaa22f1d49c01e52ddb7875b4b"
    assert file_checksums([tmp_path / "raw" / "a.csv"])[0]["file"] == str(tmp_path / "raw" / "a.csv")

"""The configuration check names the key, the value and what is allowed, and fills defaults."""

import copy
from pathlib import Path

import pytest
import yaml

from elbowsim.config import ConfigError, validate_config

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture()
def config():
    with open(ROOT / "config" / "config.yaml") as fh:
        return yaml.safe_load(fh)


def test_shipped_config_is_valid_and_defaults_are_filled(config):
    del config["comparison"]
    filled = validate_config(config, base_dir=ROOT)
    assert filled["comparison"]["lag_search_s"] == 0.15
    assert filled["comparison"]["repeated_measures"] == "friedman"
    assert filled["report"]["kernel"] == "elbowsim"
    assert "report" not in config  # the input is not modified


@pytest.mark.parametrize(
    ("path", "value", "expected"),
    [
        (("model", "force_velocity", "c"), -1, "model.force_velocity.c: got -1"),
        (("model", "dynamics"), "fast", "one of ['quasi_static', 'inverse_dynamics']"),
        (("emg", "bandpass", "order_per_pass"), 0, "emg.bandpass.order_per_pass: got 0; allowed: a number >= 1"),
        (("cohorts", "demo", "segmentation"), "magic", "cohorts.demo.segmentation"),
        (("cohorts", "demo", "gain"), 5, "cohorts.demo.gain: got 5"),
        (("methods",), ["slsqp"], "methods: got ['slsqp']; allowed: a list containing global"),
        (("criteria",), [{"name": "entropy"}], "criteria[0].name: got 'entropy'"),
    ],
)
def test_bad_values_are_refused_naming_key_value_and_allowed(config, path, value, expected):
    target = config
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    with pytest.raises(ConfigError) as info:
        validate_config(config)
    assert expected in str(info.value)


def test_unknown_key_is_refused(config):
    config["emg"]["bandpas"] = {}
    with pytest.raises(ConfigError, match=r"config key emg: .*only the keys"):
        validate_config(config)


def test_cross_section_checks(config):
    bad = copy.deepcopy(config)
    bad["emg"]["bandpass"]["high_hz"] = 130.0
    with pytest.raises(ConfigError, match=r"emg.bandpass.high_hz: 130.0 Hz is not below the Nyquist frequency 128.0"):
        validate_config(bad)
    bad = copy.deepcopy(config)
    bad["model"]["active_muscles"] = ["biceps", "anconeus"]
    with pytest.raises(ConfigError, match=r"model.active_muscles: 'anconeus' has no entry"):
        validate_config(bad)
    bad = copy.deepcopy(config)
    bad["cohorts"]["demo"]["channel_map"]["deltoid"] = {"unit": "B", "channel": "EMG_CH2_24BIT"}
    with pytest.raises(ConfigError, match=r"cohorts.demo.channel_map: muscles \['deltoid'\]"):
        validate_config(bad)


def test_missing_cohort_paths_are_named(config, tmp_path):
    with pytest.raises(ConfigError, match=r"cohorts.demo.raw_dir: 'data/raw/demo' does not exist"):
        validate_config(config, base_dir=tmp_path)


def test_stage_settings_checks_run_before_any_job(config):
    config["emg"]["rms_window_s"] = 0.005  # valid type and range, but fewer than 3 samples at 256 Hz
    with pytest.raises(ConfigError, match=r"emg.rms_window_s: 0.005 s is fewer than 3 samples at 256 Hz"):
        validate_config(config)

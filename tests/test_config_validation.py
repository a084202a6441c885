"""The one configuration check: every bad value gives exactly one message naming the key, the value and
what is allowed; defaults come from the schema; the rules across keys; config/README.md covers the schema."""

import copy
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from elbowsim.config import ConfigError, validate_config
from elbowsim.io.packaged import configured_file
from elbowsim.io.schema import SCHEMA_PATH, load_schema

ROOT = Path(__file__).resolve().parents[1]
DELETE = object()  # marker: remove the key instead of setting it


@pytest.fixture()
def config():
    with open(ROOT / "config" / "config.yaml") as fh:
        return yaml.safe_load(fh)


def changed(config: dict, dotted: str, value: object) -> dict:
    """A deep copy of ``config`` with ``dotted`` (e.g. ``emg.bandpass.low_hz``, ``criteria.0``) set or deleted."""
    out = copy.deepcopy(config)
    *parents, last = dotted.split(".")
    node = out
    for key in parents:
        node = node[int(key)] if isinstance(node, list) else node[key]
    if value is DELETE:
        del node[last]
    elif isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return out


def problems(config: dict, **kwargs) -> list[str]:
    """The messages of the ConfigError raised for ``config`` (one per line item)."""
    with pytest.raises(ConfigError) as info:
        validate_config(config, **kwargs)
    return str(info.value).split("\n  - ")[1:]


def test_shipped_config_is_valid_and_defaults_are_filled(config):
    del config["comparison"]
    filled = validate_config(config, base_dir=ROOT)
    assert filled["comparison"]["lag_search_s"] == 0.15
    assert filled["comparison"]["repeated_measures"] == "friedman"
    assert filled["report"]["kernel"] == "elbowsim"
    assert filled["model"]["force_velocity"]["eccentric_max"] == 1.8  # absent from config.yaml
    assert filled["cohorts"]["demo"]["mvc_plateau_s"] == 1.0
    assert "report" not in config  # the input is not modified


def merged(base: dict, extra: dict) -> dict:
    """``extra`` laid over ``base`` mapping by mapping, as Snakemake merges a --configfile."""
    out = copy.deepcopy(base)
    for key, value in extra.items():
        out[key] = merged(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


# The scenarios that need a third-party model the repository does not ship, and where the user names it.
THIRD_PARTY = {"opensim-parity.yaml": ("model", "opensim"), "opensim-reference.yaml": ("comparison", "opensim_reference")}


ELBOWSIM = str(Path(sys.executable).parent / "elbowsim")
# Scenarios whose cohort the simulator writes at run time (the folder, and a few participants for the test).
GENERATED = {"known-answer.yaml": ("data/raw/known-answer", "P01,P02")}


def test_every_shipped_scenario_is_valid(config, tmp_path):
    """Valid as shipped, or (a scenario that needs a third-party model) refused until the user names their
    copy, then valid with a placeholder file of the user's own; no scenario names a path outside the
    repository."""
    scenarios = sorted((ROOT / "config" / "scenarios").glob("*.yaml"))
    assert scenarios and set(THIRD_PARTY) <= {s.name for s in scenarios}
    placeholder = tmp_path / "MOBL_ARMS_fixed_41.osim"
    placeholder.write_text("<OpenSimDocument/>\n")
    for scenario in scenarios:
        text = scenario.read_text()
        assert "../" not in text.replace("# ", ""), f"{scenario.name} names a path outside the repository"
        override = yaml.safe_load(text)
        if scenario.name in GENERATED:  # its cohort is written by the simulator at run time, not shipped
            folder, participants = GENERATED[scenario.name]
            with pytest.raises(ConfigError, match=rf"cohorts\.{Path(folder).name}\.raw_dir: '{folder}' does not exist"):
                validate_config(merged(config, override), base_dir=tmp_path)
            subprocess.run([ELBOWSIM, "simulate-known-answer", "--out", str(tmp_path / folder), "--participants",
                            participants], check=True, capture_output=True)
            validate_config(merged(config, override), base_dir=tmp_path)  # resources/ from the package
            continue
        if scenario.name not in THIRD_PARTY:
            validate_config(merged(config, override), base_dir=ROOT)
            continue
        section, key = THIRD_PARTY[scenario.name]
        with pytest.raises(ConfigError, match=rf"{section}\.{key}\.file: not set.*my-models\.yaml"):
            validate_config(merged(config, override), base_dir=ROOT)
        mine = {section: {key: {"file": str(placeholder)}}}
        validate_config(merged(merged(config, override), mine), base_dir=ROOT)


# Every bad value that the stages' settings used to refuse by hand, now refused by the one check.
# (dotted key, value or DELETE, text the single message must contain)
BAD = [
    # the EMG chain (emg section and cohort block)
    ("emg.bandpass.low_hz", -1, "emg.bandpass.low_hz: got -1; allowed: a number > 0"),
    ("emg.bandpass.order_per_pass", 0, "emg.bandpass.order_per_pass: got 0; allowed: an integer >= 1"),
    ("emg.bandpass.order_per_pass", 2.5, "emg.bandpass.order_per_pass: got 2.5; allowed: an integer"),
    ("emg.rms_edge", "zeros", "emg.rms_edge: got 'zeros'; allowed: one of ['shortened', 'nan', 'reflect']"),
    ("emg.rms_window_s", "0.1", "emg.rms_window_s: got '0.1'; allowed: a number > 0"),
    ("emg.notch.quality_factor", 0, "emg.notch.quality_factor: got 0; allowed: a number > 0"),
    ("emg.notch.mains_hz", 55, "emg.notch.mains_hz: got 55; allowed: one of [50, 60]"),
    ("emg.remove_dc", "yes", "emg.remove_dc: got 'yes'; allowed: true or false"),
    ("emg.n_cycles", 0, "emg.n_cycles: got 0; allowed: an integer >= 1"),
    ("emg.cycle_period_s", -2, "emg.cycle_period_s: got -2; allowed: a number > 0"),
    ("emg.bandpas", {}, "emg.bandpas: unknown key; the keys allowed under emg are ['bandpass', "),
    ("cohorts.demo.mvc_method", "max", "cohorts.demo.mvc_method: got 'max'; allowed: one of ['peak', 'plateau']"),
    ("cohorts.demo.mvc_plateau_s", 0, "cohorts.demo.mvc_plateau_s: got 0; allowed: a number > 0"),
    ("cohorts.demo.segmentation", "video", "cohorts.demo.segmentation: got 'video'; allowed: one of ['events', "),
    ("cohorts.demo.sampling_rate_hz", None, "cohorts.demo.sampling_rate_hz: got None; allowed: a number > 0"),
    ("cohorts.demo.sampling_rate_hz", DELETE, "cohorts.demo.sampling_rate_hz: missing"),
    ("cohorts.demo.emg_delay_s", 0.5, "cohorts.demo.emg_delay_s: got 0.5; allowed: a number >= 0 and <= 0.3"),
    ("cohorts.demo.gain", "12", "cohorts.demo.gain: got '12'; allowed: a number or null"),
    ("cohorts.demo.channel_map.biceps", {"unit": "A"}, "cohorts.demo.channel_map.biceps.channel: missing"),
    ("cohorts.demo.channel_map", {}, "cohorts.demo.channel_map: got {}; allowed: a mapping"),
    ("cohorts.demo.motion_channel", None, "cohorts.demo.motion_channel: got None; allowed: a mapping "
                                          "(segmentation 'motion' needs {unit, channel}"),
    ("cohorts.demo.motion_channel", DELETE, "cohorts.demo.motion_channel: missing (required when segmentation "
                                            "is 'motion')"),
    ("cohorts.demo.segmentation", "events", "cohorts.demo.events_file: got None; allowed: a non-empty string "
                                            "(segmentation 'events' needs a CSV"),
    ("cohorts.demo.chanel_map", {}, "cohorts.demo.chanel_map: unknown key; the keys allowed under cohorts.demo "
                                    "are ['allow_shared_files', 'anthropometrics_fallback', 'channel_map', "),
    # the elbow model
    ("model.force_velocity.c", -1, "model.force_velocity.c: got -1; allowed: a number > 0"),
    ("model.force_velocity.v0_L0_per_s", 0, "model.force_velocity.v0_L0_per_s: got 0; allowed: a number > 0"),
    ("model.force_velocity.eccentric", "printed", "model.force_velocity.eccentric: got 'printed'; allowed: one of "
                                                  "['continuous', 'cadova_printed']"),
    ("model.force_velocity.eccentric_max", 0.9, "model.force_velocity.eccentric_max: got 0.9; allowed: a number > 1"),
    ("model.force_velocity.cadova_a_prime_over_F0", 0.3, "model.force_velocity.cadova_a_prime_over_F0: got 0.3; "
                                                         "allowed: a number < 0"),
    ("model.n_frames", 1, "model.n_frames: got 1; allowed: an integer >= 3"),
    ("model.n_frames", 20.5, "model.n_frames: got 20.5; allowed: an integer >= 3"),
    ("model.dynamics", "static", "model.dynamics: got 'static'; allowed: one of ['quasi_static', 'inverse_dynamics']"),
    ("model.gravity_m_s2", "9.81", "model.gravity_m_s2: got '9.81'; allowed: a number > 0"),
    ("model.motion.omega_rad_s", -3.14, "model.motion.omega_rad_s: got -3.14; allowed: a number > 0"),
    ("model.motion.speed", 1.0, "model.motion.speed: unknown key; the keys allowed under model.motion are"),
    ("model.anthropometrics.mass_fraction", 1.5, "model.anthropometrics.mass_fraction: got 1.5; allowed: a number > 0 "
                                                 "and <= 0.2"),
    ("model.anthropometrics.com_fraction", 1.0, "model.anthropometrics.com_fraction: got 1.0; allowed: a number > 0 "
                                                "and < 1"),
    ("model.anthropometrics.hand_load_kg", -2, "model.anthropometrics.hand_load_kg: got -2; allowed: a number >= 0"),
    ("model.anthropometrics.scaling", "median", "model.anthropometrics.scaling: got 'median'; allowed: one of"),
    ("model.geometry.source", "osim", "model.geometry.source: got 'osim'; allowed: one of ['table', 'pigeon', 'opensim']"),
    ("model.geometry.table", None, "model.geometry.table: got None; allowed: a non-empty string (source 'table' "
                                   "needs the path of a CSV"),
    ("model.geometry", {"source": "table"}, "model.geometry.table: missing (required when model.geometry.source is "
                                            "'table')"),
    ("model.active_muscles", ["biceps", "biceps"], "model.active_muscles: got ['biceps', 'biceps']; allowed: a list "
                                                   "with at least 1 item(s) and without repeats"),
    ("model.active_muscles", [], "model.active_muscles: got []; allowed: a list with at least 1 item(s)"),
    ("model.muscles.biceps.heads.BIClong.max_isometric_force_N", 0,
     "model.muscles.biceps.heads.BIClong.max_isometric_force_N: got 0; allowed: a number > 0"),
    ("model.muscles.biceps.heads.BIClong.max_isometric_force_N", DELETE,
     "model.muscles.biceps.heads.BIClong.max_isometric_force_N: missing"),
    ("model.muscles.triceps.heads.TRIlat.pennation_deg", 95,
     "model.muscles.triceps.heads.TRIlat.pennation_deg: got 95; allowed: a number >= 0 and < 90"),
    ("model.active_curve", "hill", "model.active_curve: got 'hill'; allowed: one of ['millard', 'martin_schovanec']"),
    ("model.millard.active.max_length", 0.9, "model.millard.active.max_length: got 0.9; allowed: a number > 1"),
    ("model.muscles.triceps.pigeon_coefficients", [1, 2, 3], "model.muscles.triceps.pigeon_coefficients: got [1, 2, "
                                                             "3]; allowed: a list with exactly 6 items"),
    ("model.muscles.biceps.heads.BICshort.tendon_slack_length_m", True,
     "model.muscles.biceps.heads.BICshort.tendon_slack_length_m: got True; allowed: a number >= 0"),
    ("model.muscles.biceps.optimal_length", 0.1, "model.muscles.biceps.optimal_length: unknown key; the keys allowed "
                                                 "under model.muscles.biceps are"),
    # the criteria
    ("criteria.0", {"name": "hill_langmiur", "k": 2}, "criteria[0].name: got 'hill_langmiur'; allowed: one of "
                                                      "['sum_squared_activation', 'hill_langmuir', "),
    ("criteria.0", {"k": 2}, "criteria[0].name: missing"),
    ("criteria.0", {"name": "hill_langmuir"}, "criteria[0].k: missing (hill_langmuir needs k); give a number > 0"),
    ("criteria.0", {"name": "hill_langmuir", "k": 0}, "criteria[0].k: got 0; allowed: a number > 0"),
    ("criteria.0", {"name": "hill_langmuir", "k": "3"}, "criteria[0].k: got '3'; allowed: a number > 0"),
    ("criteria.0", {"name": "hill_langmuir", "k": 0.5, "form": "as_printed"},
     "criteria[0]: hill_langmuir.k: 0.5 with form as_printed: below 1 the printed cost"),
    ("criteria.0", {"name": "hill_langmuir", "k": 2, "half_saturation": 0},
     "criteria[0].half_saturation: got 0; allowed: a number > 0"),
    ("criteria.0", {"name": "hill_langmuir", "k": 2, "force": "passive"},
     "criteria[0].force: got 'passive'; allowed: one of ['total', 'active']"),
    ("criteria.0", {"name": "hill_langmuir", "k": 2, "form": "printed"},
     "criteria[0].form: got 'printed'; allowed: one of ['corrected', 'as_printed']"),
    ("criteria.0", {"name": "hill_langmuir", "k": 2, "p": 3},
     "criteria[0].p: unknown key; the keys allowed under criteria[0] are ['force', 'form', 'half_saturation', 'k', "),
    ("criteria.0", {"name": "activation_power", "p": 1}, "criteria[0].p: got 1; allowed: a number > 1"),
    ("criteria.0", {"name": "activation_power"}, "criteria[0].p: missing (activation_power needs p)"),
    ("criteria.0", {"name": "sum_squared_activation", "k": 2},
     "criteria[0].k: unknown key; the keys allowed under criteria[0] are ['name']"),
    ("methods", ["slsqp"], "methods: got ['slsqp']; allowed: a list"),
    # comparison, figures
    ("comparison.lag_search_s", -1, "comparison.lag_search_s: got -1; allowed: a number >= 0 and <= 1"),
    ("comparison.repeated_measures", "anova", "comparison.repeated_measures: got 'anova'; allowed: one of "
                                              "['friedman', 'mixedlm']"),
    ("comparison.alpha", None, "comparison.alpha: got None; allowed: a number > 0 and < 1"),
    ("figures.dpi", 0, "figures.dpi: got 0; allowed: an integer >= 72 and <= 1200"),
    ("figures.formats", ["png", "jpg"], "figures.formats[1]: got 'jpg'; allowed: one of ['png', 'svg', 'pdf']"),
]


@pytest.mark.parametrize(("key", "value", "expected"), BAD, ids=[f"{k}={v!r}"[:60] for k, v, _ in BAD])
def test_each_bad_value_gives_exactly_one_message_naming_the_key(config, key, value, expected):
    found = problems(changed(config, key, value))
    assert len(found) == 1, found
    assert found[0].startswith("config key ") and expected in found[0], found[0]


def test_several_bad_values_give_one_message_each(config):
    bad = changed(changed(config, "emg.rms_edge", "zeros"), "model.n_frames", 1)
    bad = changed(bad, "cohorts.demo.gain", "x")  # fails both 'type' and the ExG gains: still one message
    found = problems(bad)
    assert [m.split(":")[0] for m in found] == ["config key cohorts.demo.gain", "config key emg.rms_edge",
                                                "config key model.n_frames"]


def test_unknown_key_suggests_the_likely_one(config):
    (message,) = problems(changed(config, "emg.bandpas", {}))
    assert message.endswith("did you mean 'bandpass'?")


def test_the_schema_read_by_the_c_parser_is_the_pure_python_parsers():
    """The schema is read with libyaml's parser for speed (where PyYAML has it); it must be the same
    document PyYAML's own SafeLoader builds."""
    with open(SCHEMA_PATH) as fh:
        assert load_schema() == yaml.load(fh, Loader=yaml.SafeLoader)


def test_omitted_keys_take_the_schema_default(config):
    # Keys that the stages used to call "missing" now have schema defaults (config/README.md lists them).
    filled = validate_config(changed(config, "model.motion.duration_s", DELETE))
    assert filled["model"]["motion"]["duration_s"] == load_schema()["properties"]["model"]["properties"]["motion"][
        "properties"]["duration_s"]["default"] == 2.0
    assert validate_config(changed(config, "comparison.alpha", DELETE))["comparison"]["alpha"] == 0.05
    assert validate_config(changed(config, "emg", {}))["emg"]["bandpass"] == {"low_hz": 20.0, "high_hz": 120.0,
                                                                               "order_per_pass": 4}


# ---- the rules across keys -------------------------------------------------------------------------------

CROSS = [
    ("emg.bandpass", {"low_hz": 20, "high_hz": 130, "order_per_pass": 4},
     "emg.bandpass.high_hz: 130 Hz is not below the Nyquist frequency of cohort(s) demo (256 Hz); use less than "
     "128 Hz"),
    ("emg.bandpass", {"low_hz": 120, "high_hz": 100, "order_per_pass": 4},
     "emg.bandpass.low_hz: 120 Hz must be below emg.bandpass.high_hz (100 Hz)"),
    ("emg.rms_window_s", 0.005, "emg.rms_window_s: 0.005 s is fewer than 3 samples at cohort(s) demo (256 Hz); use "
                                "at least 0.01172 s"),
    ("cohorts.demo.sampling_rate_hz", 90, "emg.notch.mains_hz: 50 Hz is not below the Nyquist frequency"),
    ("cohorts.demo.gain", 5, "cohorts.demo.gain: got 5; allowed: one of the Shimmer3 ExG gains [1, 2, 3, 4, 6, 8, 12]"),
    ("cohorts.demo.motion_channel", {"unit": "A", "channel": "Battery"},
     "cohorts.demo.motion_channel.channel: got 'Battery'; allowed: an accelerometer (Accel_*) or gyroscope"),
    ("cohorts.demo.channel_map", {"biceps": {"unit": "A", "channel": "X"}, "triceps": {"unit": "A", "channel": "X"}},
     "cohorts.demo.channel_map.triceps: unit A channel X is already mapped to biceps"),
    ("cohorts.demo.channel_map.deltoid", {"unit": "B", "channel": "EMG_CH2_24BIT"},
     "cohorts.demo.channel_map: muscles ['deltoid'] are not in model.active_muscles"),
    ("model.active_muscles", ["biceps", "deltoid"], "model.active_muscles: ['deltoid'] have no entry under "
                                                    "model.muscles"),
    ("run_cohorts", ["demo", "pilot"], "run_cohorts: 'pilot' is not a cohort (defined: ['demo', 'noraxon-grips']"),
]


@pytest.mark.parametrize(("key", "value", "expected"), CROSS, ids=[k for k, _, _ in CROSS])
def test_rules_across_keys_give_exactly_one_message(config, key, value, expected):
    bad = changed(config, key, value)
    if key == "cohorts.demo.sampling_rate_hz":  # the notch only counts when it is on; the band must fit too
        bad = changed(changed(bad, "emg.notch.enabled", True), "emg.bandpass.high_hz", 40)
    found = problems(bad)
    assert len(found) == 1, found
    assert expected in found[0], found[0]


def test_nyquist_follows_each_cohort_rate(config):
    fast = changed(changed(config, "cohorts.demo.sampling_rate_hz", 512), "emg.bandpass.high_hz", 200)
    assert validate_config(fast)["emg"]["bandpass"]["high_hz"] == 200
    slow = changed(config, "cohorts.demo.sampling_rate_hz", 128)
    slow["cohorts"]["other"] = dict(slow["cohorts"]["demo"], sampling_rate_hz=200)
    slow["run_cohorts"] = ["demo", "other"]
    (message,) = problems(slow)  # one message for the key, naming both cohorts
    assert "emg.bandpass.high_hz: 120 Hz is not below the Nyquist frequency of cohort(s) demo (128 Hz), other " \
           "(200 Hz); use less than 64 Hz" in message


def test_only_the_cohorts_being_run_are_checked(config, tmp_path):
    # A cohort not in run_cohorts, with a rate too slow for the band-pass and no folders, blocks nothing.
    config["cohorts"]["pilot"] = dict(config["cohorts"]["demo"], sampling_rate_hz=100, raw_dir="nowhere",
                                      participants="nowhere/p.csv", trials="nowhere/t.csv")
    config["run_cohorts"] = ["demo"]
    assert validate_config(config, base_dir=ROOT)["cohorts"]["pilot"]["raw_dir"] == "nowhere"
    config["run_cohorts"] = ["demo", "pilot"]
    found = problems(config, base_dir=ROOT)
    assert [m.split(":")[0] for m in found] == ["config key cohorts.pilot.raw_dir", "config key cohorts.pilot.participants",
                                                "config key cohorts.pilot.trials", "config key emg.bandpass.high_hz"]


def test_missing_cohort_paths_are_named(config, tmp_path):
    # Only the cohort's paths (a relative geometry table is missing under tmp_path as well, reported apart).
    found = [m for m in problems(config, base_dir=tmp_path) if m.startswith("config key cohorts.")]
    assert [m.split(":")[0] for m in found] == [f"config key cohorts.demo.{f}" for f in ("raw_dir", "participants",
                                                                                          "trials")]
    assert "'data/raw/demo' does not exist" in found[0]


def test_geometry_table_is_checked_when_the_run_starts(config, tmp_path):
    for name in ("raw", "p.csv", "t.csv"):
        (tmp_path / name).touch()
    config["cohorts"]["demo"].update(raw_dir="raw", participants="p.csv", trials="t.csv")
    table = changed(config, "model.geometry", {"source": "table", "table": "geometry.csv"})
    (message,) = problems(table, base_dir=tmp_path)
    assert message.startswith("config key model.geometry.table: 'geometry.csv' does not exist")
    (tmp_path / "geometry.csv").write_text("angle_deg,muscle,moment_arm_m,mt_length_m\n"
                                           + "".join(f"{a},biceps,0.0,0.3\n" for a in (0, 70, 140)))
    (message,) = problems(table, base_dir=tmp_path)
    assert "has no rows for active muscle(s) or head(s) ['BRD', 'TRIlong', 'TRIlat', 'TRImed']" in message


# ---- one source for each fact ---------------------------------------------------------------------------

def test_schema_choices_match_what_the_code_accepts():
    from elbowsim.emg.settings import MVC_METHODS, RMS_EDGES
    from elbowsim.model.moment import DYNAMICS
    from elbowsim.model.muscle import ECCENTRIC_FORMS
    from elbowsim.optimise.criteria import CRITERIA
    from elbowsim.optimise.solve import METHODS

    props = load_schema()["properties"]
    cohort = props["cohorts"]["additionalProperties"]["properties"]
    model = props["model"]["properties"]
    assert tuple(props["emg"]["properties"]["rms_edge"]["enum"]) == RMS_EDGES
    assert tuple(cohort["mvc_method"]["enum"]) == MVC_METHODS
    assert tuple(model["dynamics"]["enum"]) == DYNAMICS
    assert tuple(model["force_velocity"]["properties"]["eccentric"]["enum"]) == ECCENTRIC_FORMS
    assert tuple(props["methods"]["items"]["enum"]) == METHODS == tuple(props["comparison"]["properties"]["method"]
                                                                        ["enum"])
    assert sorted(props["criteria"]["items"]["properties"]["name"]["enum"]) == sorted(CRITERIA)
    # Each criterion's allowed keys in the schema are its class's parameters.
    for branch in props["criteria"]["items"]["allOf"]:
        names = branch["if"]["properties"]["name"].get("enum") or [branch["if"]["properties"]["name"]["const"]]
        for name in names:
            assert set(branch["then"]["properties"]) == {"name", *CRITERIA[name].parameters}, name


def test_settings_defaults_are_the_schema_defaults():
    from elbowsim.emg.settings import EmgSettings

    plain = EmgSettings(sampling_rate_hz=256.0, channel_map={})
    emg = load_schema()["properties"]["emg"]["properties"]
    assert plain.bandpass_high_hz == emg["bandpass"]["properties"]["high_hz"]["default"]
    assert plain.rms_window_s == emg["rms_window_s"]["default"]


# ---- config/README.md documents every key ----------------------------------------------------------------

def schema_keys(node: dict, root: dict, prefix: str = "") -> set[str]:
    """Every key of the schema at any depth: ``cohorts.<>.gain``, ``criteria[].k`` (``<>``: any name)."""
    while "$ref" in node:
        target = root
        for part in node["$ref"].removeprefix("#/").split("/"):
            target = target[part]
        node = target
    keys: set[str] = set()
    branches = [node] + [b["then"] for b in node.get("allOf", [])]
    for branch in branches:
        for name, sub in branch.get("properties", {}).items():
            key = f"{prefix}.{name}" if prefix else name
            keys.add(key)
            if isinstance(sub, dict):
                keys |= schema_keys(sub, root, key)
        extra = branch.get("additionalProperties")
        if isinstance(extra, dict):
            keys |= schema_keys(extra, root, f"{prefix}.<>")
    if isinstance(node.get("items"), dict):
        keys |= schema_keys(node["items"], root, f"{prefix}[]")
    return keys


def test_every_schema_key_is_documented_in_config_readme():
    schema = yaml.safe_load(SCHEMA_PATH.read_text())
    keys = schema_keys(schema, schema)
    assert {"emg.bandpass.low_hz", "cohorts.<>.channel_map.<>.unit", "criteria[].k", "model.muscles.<>.pennation_deg",
            "comparison.claims.mid_range_s"} <= keys  # the walk reaches every depth
    documented = {re.sub(r"<[^>]*>", "<>", k) for k in re.findall(r"`([A-Za-z_][\w.<>\[\]]*)`",
                                                                  (ROOT / "config" / "README.md").read_text())}
    assert sorted(keys - documented) == []


def test_the_readme_check_notices_a_missing_key():
    schema = yaml.safe_load(SCHEMA_PATH.read_text())
    schema["properties"]["emg"]["properties"]["bandpass"]["properties"]["new_knob"] = {"type": "number"}
    assert "emg.bandpass.new_knob" in schema_keys(schema, schema)


def _written(value: object) -> set[str]:
    """How config/README.md may write a default."""
    if value is None:
        return {"null"}
    if isinstance(value, bool):
        return {str(value).lower()}
    if isinstance(value, str):
        return {value or '""'}
    if isinstance(value, float) and abs(value - 3.141592653589793) < 1e-15:
        return {"pi"}
    if isinstance(value, int | float):
        return {repr(value), f"{value:g}", f"{float(value)!r}"}
    if isinstance(value, list):
        return {"[" + ", ".join(sorted(_written(v))[0] for v in value) + "]"}
    return {"{}", "the default"}  # a section's default is its keys' defaults


def test_readme_defaults_are_the_schema_defaults():
    schema = yaml.safe_load(SCHEMA_PATH.read_text())
    rows = {}
    for line in (ROOT / "config" / "README.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 4 and cells[0].startswith("`"):
            rows[re.sub(r"<[^>]*>", "<>", cells[0].strip("`"))] = cells[3]
    from elbowsim.io.schema import schema_node

    checked = 0
    for key in sorted(schema_keys(schema, schema)):
        if key.startswith("criteria[]") or key not in rows:
            continue
        node = schema_node(key.replace("<>", "*"))
        if "default" in node:
            assert any(w in rows[key] for w in _written(node["default"])), (key, node["default"], rows[key])
            checked += 1
    assert checked > 70


def test_reference_model_is_checked_before_any_job(config, tmp_path):
    for name in ("raw", "p.csv", "t.csv"):
        (tmp_path / name).touch()
    config["cohorts"]["demo"].update(raw_dir="raw", participants="p.csv", trials="t.csv")
    config["model"]["geometry"]["table"] = str(configured_file(config["model"]["geometry"]["table"], ROOT))
    ref = changed(config, "comparison.opensim_reference", {"file": "arm.osim", "heads": {"biceps": ["BIClong"]}})
    (message,) = problems(ref, base_dir=tmp_path)
    assert message.startswith("config key comparison.opensim_reference.file: 'arm.osim' does not exist")
    (tmp_path / "arm.osim").touch()
    (message,) = problems(ref, base_dir=tmp_path)
    assert message.startswith("config key comparison.opensim_reference.heads: no OpenSim muscles for active "
                              "muscle(s) ['brachioradialis', 'triceps']")

"""Validate config/config.yaml against its JSON schema, before any job runs.

Errors name the key (dotted path), the value and what is allowed, so a user can fix the file without
reading the schema. Defaults from the schema are filled in.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import jsonschema
import yaml

SCHEMA_PATH = Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "config.schema.yaml"


INVALID = ("the configuration (config/config.yaml with any --configfile / --config overrides) is invalid; "
           "fix these keys:\n  - ")


class ConfigError(ValueError):
    """config/config.yaml has a value the pipeline cannot use."""


def _dotted(path: Any) -> str:
    parts = []
    for p in path:
        parts.append(f"[{p}]" if isinstance(p, int) else ("." if parts else "") + str(p))
    return "".join(parts) or "(top level)"


def _allowed(error: jsonschema.ValidationError) -> str:
    s = error.schema if isinstance(error.schema, Mapping) else {}
    v = error.validator
    if v == "enum":
        return f"one of {s['enum']}"
    if v in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
        words = {"minimum": ">=", "maximum": "<=", "exclusiveMinimum": ">", "exclusiveMaximum": "<"}
        return f"a number {words[v]} {s[v]}"
    if v == "type":
        return f"of type {s['type']}"
    if v == "additionalProperties":
        allowed = sorted(s.get("properties", {}))
        return f"only the keys {allowed}" if allowed else "no other keys"
    if v == "required":
        return f"the keys {s['required']}"
    if v == "contains":
        return f"a list containing {s['contains'].get('const', s['contains'])}"
    return f"{v} {error.validator_value}"


def _format(error: jsonschema.ValidationError) -> str:
    key = _dotted(error.absolute_path)
    value = error.instance
    shown = value if not isinstance(value, (dict, list)) or len(str(value)) < 80 else type(value).__name__
    return f"config key {key}: got {shown!r}; allowed: {_allowed(error)} ({error.message})"


def _fill_defaults(instance: Any, schema: Mapping[str, Any]) -> None:
    if not isinstance(instance, dict):
        return
    for name, sub in schema.get("properties", {}).items():
        if name not in instance and "default" in sub:
            instance[name] = copy.deepcopy(sub["default"])
        if name in instance:
            _fill_defaults(instance[name], sub)
    extra = schema.get("additionalProperties")
    if isinstance(extra, Mapping):
        for name, value in instance.items():
            if name not in schema.get("properties", {}):
                _fill_defaults(value, extra)


def load_schema(path: Path = SCHEMA_PATH) -> dict[str, Any]:
    with open(path) as fh:
        return yaml.safe_load(fh)


def validate_config(config: Mapping[str, Any], schema_path: Path = SCHEMA_PATH,
                    base_dir: Path | None = None) -> dict[str, Any]:
    """Return a copy of ``config`` with defaults filled; raise ConfigError listing every problem.

    ``base_dir``: when given, the cohorts' raw folders and sheets must exist relative to it.
    """
    schema = load_schema(schema_path)
    # Resolve local $refs against the schema itself.
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(config), key=lambda e: list(map(str, e.absolute_path)))
    problems = [_format(e) for e in errors]
    if problems:
        raise ConfigError(INVALID + "\n  - ".join(problems))
    filled = copy.deepcopy(dict(config))
    _fill_defaults(filled, schema)
    problems = _cross_checks(filled, base_dir)
    if not problems:
        problems = _library_checks(filled, base_dir)
    if problems:
        raise ConfigError(INVALID + "\n  - ".join(problems))
    return filled


def _library_checks(config: dict[str, Any], base_dir: Path | None) -> list[str]:
    """The stages' own settings checks (e.g. an RMS window of at least 3 samples at each cohort's rate),
    run here so a bad value stops the run before any job instead of failing inside every job."""
    from elbowsim.emg.settings import EmgSettings
    from elbowsim.model.settings import ModelSettings
    from elbowsim.optimise.criteria import criterion_from_config

    problems: list[str] = []
    checks = [lambda: ModelSettings.from_config(config["model"], base_dir=base_dir)]
    checks += [lambda i=i, c=c: criterion_from_config(c, where=f"criteria[{i}]")
               for i, c in enumerate(config["criteria"])]
    checks += [lambda name=name, c=c: EmgSettings.from_config(config["emg"], c, cohort_name=name)
               for name, c in config["cohorts"].items()]
    for check in checks:
        try:
            check()
        except ValueError as error:
            problems.append(f"config key {error}" if not str(error).startswith("config key") else str(error))
    return problems


def _cross_checks(config: dict[str, Any], base_dir: Path | None) -> list[str]:
    problems: list[str] = []
    model = config["model"]
    muscles = model.get("muscles", {})
    for name in model.get("active_muscles", []):
        if name not in muscles:
            problems.append(f"config key model.active_muscles: {name!r} has no entry under model.muscles "
                            f"(defined: {sorted(muscles)}); add its parameters or remove it")
        elif model.get("geometry", {}).get("source") == "pigeon" and "pigeon_coefficients" not in muscles[name]:
            problems.append(f"config key model.muscles.{name}.pigeon_coefficients: missing, but "
                            "model.geometry.source is 'pigeon'; give the six coefficients or use a table")
    if model.get("geometry", {}).get("source") == "table" and not model["geometry"].get("table"):
        problems.append("config key model.geometry.table: required when model.geometry.source is 'table' "
                        "(a CSV with angle_deg, muscle, moment_arm_m, mt_length_m)")
    band = config["emg"].get("bandpass", {})
    run = config.get("run_cohorts") or []
    for name in run:
        if name not in config["cohorts"]:
            problems.append(f"config key run_cohorts: {name!r} is not a cohort (defined: {sorted(config['cohorts'])})")
    for name, cohort in config["cohorts"].items():
        key = f"cohorts.{name}"
        nyquist = cohort["sampling_rate_hz"] / 2
        if band.get("high_hz", 0) >= nyquist:
            problems.append(f"config key emg.bandpass.high_hz: {band['high_hz']} Hz is not below the Nyquist "
                            f"frequency {nyquist} Hz of cohort {name!r}; lower it")
        if band.get("low_hz", 0) >= band.get("high_hz", 0):
            problems.append(f"config key emg.bandpass.low_hz: {band['low_hz']} must be below high_hz {band['high_hz']}")
        unknown = sorted(set(cohort["channel_map"]) - set(model.get("active_muscles", [])))
        if unknown:
            problems.append(f"config key {key}.channel_map: muscles {unknown} are not in model.active_muscles "
                            f"{model.get('active_muscles')}; rename them or add them to the model")
        if cohort.get("segmentation") == "motion" and not cohort.get("motion_channel"):
            problems.append(f"config key {key}.motion_channel: required when {key}.segmentation is 'motion'")
        if cohort.get("segmentation") == "events" and not cohort.get("events_file"):
            problems.append(f"config key {key}.events_file: required when {key}.segmentation is 'events'")
        if base_dir is not None:
            for field in ("raw_dir", "participants", "trials"):
                path = base_dir / cohort[field]
                if not path.exists():
                    problems.append(f"config key {key}.{field}: {cohort[field]!r} does not exist "
                                    f"(relative to {base_dir}); create it or fix the path")
    return problems

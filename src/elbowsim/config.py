"""The one check of config/config.yaml: its JSON schema, then the rules across keys a schema cannot express.

``validate_config`` returns the configuration with the schema's defaults filled in; the stages' settings
(``EmgSettings.from_config``, ``ModelSettings.from_config``, ``criterion_from_config``) only build typed
objects from that dictionary. Every problem is reported once, naming the key, the value and what is
allowed, so a user can fix the file without reading the schema. The sheets (``io/sheets.py``) use the same
messages through ``elbowsim.io.schema``.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from elbowsim.io.schema import SCHEMA_PATH, dotted_key, fill_defaults, load_schema, schema_problems

INVALID = ("the configuration (config/config.yaml with any --configfile / --config overrides) is invalid; "
           "fix these keys:\n  - ")


class ConfigError(ValueError):
    """config/config.yaml has a value the pipeline cannot use."""


def validate_config(config: Mapping[str, Any], schema_path: Path = SCHEMA_PATH,
                    base_dir: Path | None = None) -> dict[str, Any]:
    """Return a copy of ``config`` with defaults filled; raise ConfigError listing every problem once.

    ``base_dir``: when given, the cohorts' raw folders and sheets and a geometry table must exist
    relative to it. The rules across keys run only on a configuration the schema accepts, so a bad value
    is never reported twice.
    """
    schema = load_schema(Path(schema_path))
    problems = [f"config key {dotted_key(p.path)}: {p.message}" for p in schema_problems(config, schema)]
    if problems:
        raise ConfigError(INVALID + "\n  - ".join(problems))
    filled = fill_defaults(copy.deepcopy(dict(config)), schema)
    problems = [f"config key {key}: {text}" for key, text in _cross_checks(filled, base_dir)]
    if problems:
        raise ConfigError(INVALID + "\n  - ".join(problems))
    return filled


def _cross_checks(config: dict[str, Any], base_dir: Path | None) -> list[tuple[str, str]]:
    problems = _model_checks(config["model"], base_dir)
    # With a bad model.active_muscles, the channel maps are not compared with it (one mistake, one message).
    active = None if problems else config["model"]["active_muscles"]
    known = sorted(config["cohorts"])
    for name in config["run_cohorts"]:
        if name not in config["cohorts"]:
            problems.append(("run_cohorts", f"{name!r} is not a cohort (defined: {known}); add its block under "
                                            "cohorts or remove it"))
    for name, cohort in config["cohorts"].items():
        problems += _cohort_checks(name, cohort, active, base_dir)
    problems += _rate_checks(config["emg"], config["cohorts"])
    return problems


def _model_checks(model: dict[str, Any], base_dir: Path | None) -> list[tuple[str, str]]:
    muscles, active = model["muscles"], model["active_muscles"]
    undefined = [name for name in active if name not in muscles]
    if undefined:
        return [("model.active_muscles", f"{undefined} have no entry under model.muscles (defined: "
                                         f"{sorted(muscles)}); add their parameters or remove them")]
    geometry = model["geometry"]
    if geometry["source"] != "table" or base_dir is None:
        return []
    from elbowsim.model.geometry import GeometryTable, GeometryTableError

    path = Path(geometry["table"])
    path = path if path.is_absolute() else Path(base_dir) / path
    if not path.is_file():
        return [("model.geometry.table", f"{geometry['table']!r} does not exist (relative to {base_dir}); "
                                         "create it or fix the path")]
    try:
        table = GeometryTable.from_csv(path, consistency_tolerance_m=geometry["table_tolerance_m"])
    except GeometryTableError as error:
        return [("model.geometry.table", str(error))]
    absent = [name for name in active if name not in table.curves]
    if absent:
        return [("model.geometry.table", f"{path} has no rows for active muscle(s) {absent} (it has "
                                         f"{list(table.curves)}); add them or edit model.active_muscles")]
    return []


def _cohort_checks(name: str, cohort: dict[str, Any], active: list[str] | None,
                   base_dir: Path | None) -> list[tuple[str, str]]:
    from elbowsim.emg.settings import motion_kind
    from elbowsim.io.device import EXG_GAINS

    key = f"cohorts.{name}"
    problems = []
    if cohort["gain"] is not None and cohort["gain"] not in EXG_GAINS:
        problems.append((f"{key}.gain", f"got {cohort['gain']!r}; allowed: one of the Shimmer3 ExG gains "
                                        f"{list(EXG_GAINS)}, or null for CAL exports"))
    unknown = [m for m in cohort["channel_map"] if active is not None and m not in active]
    if unknown:
        problems.append((f"{key}.channel_map", f"muscles {unknown} are not in model.active_muscles {active}; "
                                               "rename them or add them to the model"))
    seen: dict[tuple[str, str], str] = {}
    for muscle, ref in cohort["channel_map"].items():
        where = (ref["unit"], ref["channel"])
        if where in seen:
            problems.append((f"{key}.channel_map.{muscle}", f"unit {where[0]} channel {where[1]} is already "
                                                            f"mapped to {seen[where]}; each muscle needs its own "
                                                            "channel"))
        seen.setdefault(where, muscle)
    motion = cohort["motion_channel"]
    if motion is not None and motion_kind(motion["channel"]) is None:
        problems.append((f"{key}.motion_channel.channel", f"got {motion['channel']!r}; allowed: an accelerometer "
                                                          "(Accel_*) or gyroscope (Gyro_*) channel stem"))
    if base_dir is not None:
        for field in ("raw_dir", "participants", "trials"):
            if not (Path(base_dir) / cohort[field]).exists():
                problems.append((f"{key}.{field}", f"{cohort[field]!r} does not exist (relative to {base_dir}); "
                                                   "create it or fix the path"))
    return problems


def _rate_checks(emg: dict[str, Any], cohorts: dict[str, Any]) -> list[tuple[str, str]]:
    """Limits that depend on each cohort's sampling rate: one message per key, naming every cohort."""
    from elbowsim.emg.settings import rms_window_samples

    band, notch, window = emg["bandpass"], emg["notch"], emg["rms_window_s"]
    rates = {name: float(c["sampling_rate_hz"]) for name, c in cohorts.items()}

    def at(names: list[str]) -> str:
        return ", ".join(f"{n} ({rates[n]:g} Hz)" for n in names)

    problems = []
    high_over = [n for n, fs in rates.items() if band["high_hz"] >= fs / 2]
    if high_over:
        lowest = min(rates[n] for n in high_over)
        problems.append(("emg.bandpass.high_hz", f"{band['high_hz']:g} Hz is not below the Nyquist frequency of "
                                                 f"cohort(s) {at(high_over)}; use less than {lowest / 2:g} Hz"))
    elif band["low_hz"] >= band["high_hz"]:
        problems.append(("emg.bandpass.low_hz", f"{band['low_hz']:g} Hz must be below emg.bandpass.high_hz "
                                                f"({band['high_hz']:g} Hz)"))
    mains_over = [n for n, fs in rates.items() if notch["mains_hz"] >= fs / 2]
    if notch["enabled"] and mains_over:
        problems.append(("emg.notch.mains_hz", f"{notch['mains_hz']:g} Hz is not below the Nyquist frequency of "
                                               f"cohort(s) {at(mains_over)}; disable the notch (emg.notch.enabled)"))
    short = [n for n, fs in rates.items() if rms_window_samples(window, fs) < 3]
    if short:
        need = 3 / min(rates[n] for n in short)
        problems.append(("emg.rms_window_s", f"{window:g} s is fewer than 3 samples at cohort(s) {at(short)}; "
                                             f"use at least {need:.4g} s"))
    return problems

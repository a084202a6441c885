"""Pre-flight: what can be known to fail before any job runs, checked once for the whole run.

From the configuration (already checked by ``elbowsim.config.validate_config``), the cohort sheets
(``io/sheets.py``) and each export's header lines only (read once per file and cached): the units of the
trials sheet against the cohort's ``channel_map``, each participant's task and MVC trials, the events
file, and every mapped channel in the headers. Every problem is listed at once, naming the sheet and
line or the file, and the fix; a run with any of them is refused before the DAG is built. Problems that
only the data show (a truncated file, a flat channel) are the EMG stage's and the data-quality policy's.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from elbowsim.io.recording import DataError

MAX_LISTED = 30  # a systematic mistake would otherwise give one line per file


class PreflightError(DataError):
    """The run cannot succeed as configured; the message lists every problem and its fix."""


@functools.cache
def _channels(path: str, mtime_ns: int, size: int) -> tuple[tuple[str, bool], ...]:
    """(stem, calibrated) of every signal column in an export's header (cached per file version)."""
    from elbowsim.io.shimmer_header import read_head, read_header

    header = read_header(Path(path), read_head(Path(path)))
    return tuple((c.stem, c.calibrated) for c in header.columns)


def header_channels(path: Path) -> dict[str, bool]:
    """Channel stem -> calibrated, from the header lines of one export (``io/shimmer_header.py``)."""
    stat = Path(path).stat()
    return dict(_channels(str(path), stat.st_mtime_ns, stat.st_size))


def _units(cohort: Mapping[str, Any]) -> dict[str, list[str]]:
    """Unit label -> channel stems a task file of that unit must hold (mapped muscles, motion channel)."""
    units: dict[str, list[str]] = {}
    for ref in cohort["channel_map"].values():
        units.setdefault(ref["unit"], []).append(ref["channel"])
    motion = cohort["motion_channel"]
    if cohort["segmentation"] == "motion" and motion is not None:
        units.setdefault(motion["unit"], []).append(motion["channel"])
    return units


def _trial_problems(name: str, cohort: Mapping[str, Any], trials: pd.DataFrame, sheet: str,
                    participants: list[str]) -> list[str]:
    """Units, task trial and MVC trials of every participant, from the trials sheet alone."""
    key = f"cohorts.{name}"
    units = _units(cohort)
    problems = [f"{sheet} line {i}: unit {u!r} is not a unit of {key}.channel_map (units: {sorted(units)}); "
                "fix the unit or map its channels"
                for i, u in enumerate(trials["unit"], start=2) if u not in units]
    for pid in participants:
        rows = trials[trials["participant"] == pid]
        for trial, group in rows.groupby("trial", sort=False):
            if group["kind"].nunique() != 1 or group["muscle"].nunique() != 1:
                lines = [int(i) + 2 for i in group.index]
                problems.append(f"{sheet} lines {lines}: participant {pid}, trial {trial}: the rows disagree on "
                                "kind or muscle; give one kind and muscle per trial")
        tasks = list(dict.fromkeys(rows.loc[rows["kind"] == "task", "trial"]))
        if len(tasks) != 1:
            problems.append(f"{sheet}: participant {pid} has {len(tasks)} task trials ({tasks}); allowed: exactly one")
        else:
            have = set(rows.loc[rows["trial"] == tasks[0], "unit"])
            for unit in sorted(set(units) - have):
                problems.append(f"{sheet}: participant {pid}, task trial {tasks[0]}: no file for unit {unit!r}, which "
                                f"records {units[unit]}; add its row")
        for muscle, ref in cohort["channel_map"].items():
            mvc = rows[(rows["kind"] == "mvc") & (rows["muscle"] == muscle)]
            if ref["unit"] not in set(mvc["unit"]):
                problems.append(f"{sheet}: participant {pid}: no MVC trial of {muscle} for unit {ref['unit']!r} (a row "
                                f"with kind 'mvc', muscle '{muscle}', unit '{ref['unit']}'); record it, or remove the "
                                "participant's rows to leave it out")
    return problems


def _header_problems(cohort: Mapping[str, Any], trials: pd.DataFrame, participants: list[str],
                     gain: float | None) -> list[str]:
    """Every channel a file is read for, present in its header; UNCAL ExG only with a gain."""
    from elbowsim.io.shimmer import is_exg_stem

    raw_dir, units = Path(cohort["raw_dir"]), _units(cohort)
    problems = []
    for row in trials[trials["participant"].isin(participants)].itertuples(index=False):
        if row.unit not in units:
            continue  # reported with the sheet
        needed = (units[row.unit] if row.kind == "task" else
                  [cohort["channel_map"][row.muscle]["channel"]]
                  if cohort["channel_map"].get(row.muscle, {}).get("unit") == row.unit else [])
        path = raw_dir / row.file
        try:
            channels = header_channels(path)
        except DataError as error:
            problems.append(str(error))
            continue
        missing = [c for c in needed if c not in channels]
        if missing:
            problems.append(f"{path}: no channel(s) {missing} in its header (it has {sorted(channels)}); fix the "
                            "cohort's channel_map or the unit of this file in the trials sheet")
        uncal = [c for c, calibrated in channels.items() if not calibrated and is_exg_stem(c)]
        if uncal and gain is None:
            problems.append(f"{path}: ExG channel(s) {uncal} are UNCAL (ADC counts) and the cohort has no gain; set "
                            "the cohort's gain (the ExG gain configured in Consensys)")
    return problems


def _event_problems(name: str, cohort: Mapping[str, Any], trials: pd.DataFrame, participants: list[str]) -> list[str]:
    if cohort["segmentation"] != "events":
        return []
    from elbowsim.emg.cycles import read_events

    try:
        events = read_events(Path(cohort["events_file"]))
    except DataError as error:
        return [f"cohorts.{name}.events_file: {error}"]
    have = set(zip(events["participant"], events["trial"], strict=True))
    tasks = trials[(trials["kind"] == "task") & trials["participant"].isin(participants)]
    return [f"{cohort['events_file']}: no events for participant {p}, trial {t}; add its cycle starts"
            for p, t in dict.fromkeys(zip(tasks["participant"], tasks["trial"], strict=True)) if (p, t) not in have]


def cohort_problems(name: str, cohort: Mapping[str, Any], people: pd.DataFrame, trials: pd.DataFrame) -> list[str]:
    """Every problem of one cohort that would fail a job, as messages naming the place and the fix."""
    trials = trials.reset_index(drop=True)
    sheet = str(cohort["trials"])
    participants = [p for p in people["participant"] if p in set(trials["participant"])]
    if not participants:
        return [f"cohorts.{name}: no participant of {cohort['participants']} has a row in {sheet}; the cohort is "
                "empty: list its trials or remove it from run_cohorts"]
    return (_trial_problems(name, cohort, trials, sheet, participants)
            + _header_problems(cohort, trials, participants, cohort["gain"])
            + _event_problems(name, cohort, trials, participants))


def preflight(config: Mapping[str, Any], sheets: Mapping[str, tuple[pd.DataFrame, pd.DataFrame]],
              cohorts: Iterable[str]) -> None:
    """Raise PreflightError listing every problem of the ``cohorts`` to run (``sheets``: name -> (people,
    trials) as read by ``io/sheets.py``); return quietly when there is none."""
    problems = []
    for name in cohorts:
        people, trials = sheets[name]
        problems += [f"cohort {name!r}: {p}" for p in cohort_problems(name, config["cohorts"][name], people, trials)]
    if problems:
        shown = problems[:MAX_LISTED] + ([f"... and {len(problems) - MAX_LISTED} more"]
                                         if len(problems) > MAX_LISTED else [])
        raise PreflightError("the run was refused before any job; fix these:\n  - " + "\n  - ".join(shown))

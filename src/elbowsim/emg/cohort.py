"""Per-participant outcomes and cohort aggregates of the EMG stage.

A participant whose data cannot be used is not dropped silently: its outcome records why, the cohort
aggregates leave it out and list it in the exclusions table, and the workflow's check job fails naming it.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from elbowsim.io.recording import DataError

log = logging.getLogger(__name__)

TABLE_NAMES = ("envelopes", "cycles", "summary", "mvc", "qc")


@dataclass
class ParticipantOutcome:
    participant: str
    usable: bool
    tables: dict[str, pd.DataFrame]
    reason: str = ""
    warnings: list[str] = field(default_factory=list)
    # Usable data left out of the cohort's means by the data-quality policy (channels that look swapped), and why.
    left_out: str = ""

    def status(self) -> dict[str, object]:
        return {"participant": self.participant, "usable": self.usable, "reason": self.reason,
                "warnings": self.warnings, "left_out": self.left_out}


def in_means(status: dict[str, object]) -> bool:
    """Whether a participant's EMG enters the cohort's tables and means: usable, and not left out."""
    return bool(status["usable"]) and not status.get("left_out")


def _identity(participant: str, trials: pd.DataFrame, raw_dir: Path, settings: object,
              tables: dict[str, pd.DataFrame]) -> str:
    """The channel-identity check (``elbowsim.emg.identity``): its finding noted on the task rows of the QC
    table it names and warned; returns why the participant is left out of the means ("" if not)."""
    import warnings as warnings_module

    from elbowsim.emg.identity import check_identity
    from elbowsim.emg.settings import EmgSettings

    assert isinstance(settings, EmgSettings)
    identity = check_identity(participant, trials, raw_dir, settings, tables["summary"])
    if not identity.suspect:
        return ""
    excluded = settings.quality.exclude_swapped
    note = identity.message + ("; the participant is left out of the means (emg.quality.exclude_swapped)"
                               if excluded else "; flagged only (emg.quality.exclude_swapped is false)")
    qc = tables["qc"]
    rows = (qc["kind"] == "task") & qc["muscle"].isin(identity.muscles)
    qc.loc[rows, "problems"] = [f"{p}; {note}" if p else note for p in qc.loc[rows, "problems"]]
    warnings_module.warn(f"participant {participant}: {note}", stacklevel=2)
    return note if excluded else ""


def process_participant_outcome(participant: str, trials: pd.DataFrame, raw_dir: Path, settings: object,
                                model_time_s: np.ndarray) -> ParticipantOutcome:
    """Run the EMG stage for one participant; data errors become an 'unusable' outcome with the reason.

    Only the project's data errors (``DataError``: a bad export, trial, segmentation, signal) mean the
    participant is unusable; any other exception is a bug and propagates with its traceback.
    """
    import warnings as warnings_module

    from elbowsim.emg.participant import TABLE_COLUMNS, process_participant

    with warnings_module.catch_warnings(record=True) as caught:
        warnings_module.simplefilter("always")
        try:
            tables = process_participant(participant, trials, raw_dir, settings, model_time_s)
            left_out = _identity(participant, trials, raw_dir, settings, tables)
        except DataError as error:
            log.error("participant %s is unusable: %s", participant, error)
            empty = {name: pd.DataFrame(columns=list(TABLE_COLUMNS[name])) for name in TABLE_NAMES}
            return ParticipantOutcome(participant, False, empty, reason=str(error),
                                      warnings=[str(w.message) for w in caught])
    messages = [str(w.message) for w in caught]
    for message in messages:
        log.warning("participant %s: %s", participant, message)
    return ParticipantOutcome(participant, True, tables, warnings=messages, left_out=left_out)


def write_status(outcome: ParticipantOutcome, path: Path) -> None:
    with open(path, "w") as fh:
        json.dump(outcome.status(), fh, indent=2, sort_keys=True)


def exclusions_table(statuses: list[dict[str, object]], participants_sheet: pd.DataFrame,
                     processed: list[str]) -> pd.DataFrame:
    """Who is left out of the cohort results and why (unusable data, left out by the data-quality policy, or
    no trials in the sheet)."""
    rows = [{"participant": s["participant"], "reason": s["reason"] if not s["usable"] else s["left_out"]}
            for s in statuses if not in_means(s)]
    for pid in participants_sheet["participant"]:
        if pid not in processed:
            rows.append({"participant": pid, "reason": "no trials listed in the trials sheet"})
    return pd.DataFrame(rows, columns=["participant", "reason"]).sort_values("participant", kind="stable")


def no_usable_participant_message(cohort: str, exclusions: pd.DataFrame, written: dict[str, Path]) -> str:
    """Why the cohort step stops when nobody is usable: each participant's reason (the root cause), and
    where the exclusions and QC tables are (``written``: name -> path)."""
    reasons = "; ".join(f"{r.participant}: {r.reason}" for r in exclusions.itertuples())
    where = " and ".join(f"the {_TABLE_TITLES.get(name, name)} table {path}" for name, path in written.items())
    return (f"no participant of cohort {cohort} has usable EMG, so there is nothing to average or compare "
            f"({len(exclusions)} excluded: {reasons}). See {where}; fix the data named above and run again.")


_TABLE_TITLES = {"exclusions": "exclusions", "qc": "QC"}


def concat_usable(tables: list[pd.DataFrame], statuses: list[dict[str, object]]) -> pd.DataFrame:
    """Concatenate the per-participant tables of the participants in the means (``in_means``), in order."""
    kept = [t for t, s in zip(tables, statuses, strict=True) if in_means(s) and len(t)]
    if not kept:
        raise ValueError("no participant of this cohort has usable EMG; see the exclusions and QC tables")
    return pd.concat(kept, ignore_index=True)


def qc_summary(qc: pd.DataFrame, exclusions: pd.DataFrame) -> pd.DataFrame:
    """The cohort's QC table with one row per excluded participant added (``excluded`` True, the reason in
    ``problems``), so the QC summary lists every exclusion and why."""
    kept = qc.assign(excluded=False)
    dropped = pd.DataFrame({"participant": exclusions["participant"], "excluded": True,
                            "problems": "EXCLUDED from the cohort results: " + exclusions["reason"].astype(str)})
    table = pd.concat([kept, dropped], ignore_index=True) if len(dropped) else kept
    return table.sort_values("participant", kind="stable", ignore_index=True)

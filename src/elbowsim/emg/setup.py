"""The cohort's set-up tables for the report: which muscles have EMG for whom (``muscle_coverage.csv``) and
how each task trial was cut (``segmentation.csv``). Written even when no participant is usable."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import pandas as pd

from elbowsim.emg.participant import TABLE_COLUMNS
from elbowsim.emg.settings import EmgSettings
from elbowsim.io.participants import participant_overrides

COVERAGE_COLUMNS = ("muscle", "n_participants_recorded", "n_participants_usable", "participants_without")


def recorded_muscles(settings: EmgSettings, people: pd.DataFrame, processed: Sequence[str],
                     raw_dir: Path) -> dict[str, tuple[str, ...]]:
    """Participant -> the muscles with EMG in its recordings (the channel map, or its own 'muscles')."""
    return {pid: settings.for_participant(participant_overrides(people, pid), raw_dir).muscles for pid in processed}


def usable_muscles(summary: pd.DataFrame) -> tuple[str, ...]:
    """The muscles of one participant's summary with at least one finite mean (a flat channel has none)."""
    if summary.empty:
        return ()
    return tuple(dict.fromkeys(summary.loc[summary["mean"].notna(), "muscle"].astype(str)))


def muscle_coverage(model_muscles: Sequence[str], recorded: Mapping[str, Sequence[str]],
                    usable: Mapping[str, Sequence[str] | None]) -> pd.DataFrame:
    """Per muscle of the model (then any other recorded one): how many participants have it recorded, how
    many have usable EMG of it (``usable``: participant -> muscles, None for an unusable participant), and
    which usable participants lack it (``;``-separated). A muscle no one recorded has n = 0."""
    kept = [p for p, muscles in usable.items() if muscles is not None]
    rows = []
    for muscle in dict.fromkeys([*model_muscles, *(m for ms in recorded.values() for m in ms)]):
        with_emg = [p for p in kept if muscle in (usable[p] or ())]
        rows.append({"muscle": muscle, "n_participants_recorded": sum(muscle in ms for ms in recorded.values()),
                     "n_participants_usable": len(with_emg),
                     "participants_without": ";".join(p for p in kept if p not in with_emg)})
    return pd.DataFrame(rows, columns=list(COVERAGE_COLUMNS))


def segmentation_table(tables: Sequence[pd.DataFrame], statuses: Sequence[Mapping[str, object]],
                       settings: Mapping[str, EmgSettings]) -> pd.DataFrame:
    """The participants' segmentation rows; a participant refused before its cycles were cut gets a row with
    its method, no period, period_source 'none' and n_cycles_found 0 (the reason is in the exclusions)."""
    rows = []
    for table, status in zip(tables, statuses, strict=True):
        if len(table):
            rows.append(table)
            continue
        pid = str(status["participant"])
        s = settings[pid]
        rows.append(pd.DataFrame([{"participant": pid, "trial": "", "method": s.segmentation,
                                   "period_s": float("nan"), "period_source": "none",
                                   "estimated_period_s": float("nan"), "periodicity_score": float("nan"),
                                   "configured_period_s": s.cycle_period_s, "n_cycles_expected": s.n_cycles,
                                   "n_cycles_found": 0}]))
    columns = list(TABLE_COLUMNS["segmentation"])
    return pd.concat(rows, ignore_index=True)[columns] if rows else pd.DataFrame(columns=columns)

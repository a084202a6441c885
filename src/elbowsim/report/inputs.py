"""What the report rule reads besides the results tables: every raw input of the cohort, for the
provenance table."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd


def _cell(value: Any) -> str:
    text = "" if value is None or (isinstance(value, float) and pd.isna(value)) else str(value).strip()
    return "" if text.upper() == "NA" else text


def provenance_paths(cohort: Mapping[str, Any], participants: pd.DataFrame, trials: pd.DataFrame) -> list[str]:
    """Every raw input of a cohort, paths as configured (relative to the working directory, absolute, or
    through symlinks; nothing resolved): the two sheets, each export of the trials sheet under
    ``raw_dir``, the cohort's events file and the participants' own events files (relative to
    ``raw_dir`` or absolute)."""
    raw_dir = Path(str(cohort["raw_dir"]))
    files = [str(cohort["participants"]), str(cohort["trials"])]
    files += [str(raw_dir / str(f)) for f in trials["file"]]
    if cohort.get("events_file"):
        files.append(str(cohort["events_file"]))
    if "events_file" in participants.columns:
        files += [str(raw_dir / cell) for cell in map(_cell, participants["events_file"]) if cell]
    return sorted(set(files))

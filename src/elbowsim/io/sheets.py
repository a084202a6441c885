"""Cohort sheets: participants and trials, checked against each other and the raw folder."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

PARTICIPANT_COLUMNS = ("participant", "age_years", "sex", "height_m", "mass_kg", "dominant_arm")
TRIAL_COLUMNS = ("participant", "trial", "kind", "muscle", "unit", "file")
TRIAL_KINDS = ("mvc", "task")


class SheetError(ValueError):
    """A cohort sheet the pipeline cannot use; the message names the sheet, the row and the fix."""


def _read(path: Path, columns: tuple[str, ...]) -> pd.DataFrame:
    path = Path(path)
    if not path.exists():
        raise SheetError(f"{path}: sheet not found; check the cohort's entry in config/config.yaml")
    table = pd.read_csv(path, dtype=str, keep_default_na=False)
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise SheetError(f"{path}: missing columns {missing}; the sheet needs {list(columns)}")
    return table


def read_participants(path: Path) -> pd.DataFrame:
    """The participants sheet with numeric height (m) and mass (kg); ids must be unique."""
    table = _read(path, PARTICIPANT_COLUMNS)
    dup = table["participant"][table["participant"].duplicated()].tolist()
    if dup:
        raise SheetError(f"{path}: participant ids {dup} appear more than once; ids must be unique")
    for column in ("age_years", "height_m", "mass_kg"):
        values = pd.to_numeric(table[column], errors="coerce")
        bad = table.loc[values.isna(), "participant"].tolist()
        if bad:
            raise SheetError(f"{path}: column {column!r} is not a number for participants {bad}")
        table[column] = values
    out_of_range = table.loc[(table["height_m"] < 1.0) | (table["height_m"] > 2.5), "participant"].tolist()
    if out_of_range:
        raise SheetError(f"{path}: height_m outside 1.0-2.5 m for {out_of_range} (is it in cm? give metres)")
    return table


def read_trials(path: Path, raw_dir: Path, participants: pd.DataFrame | None = None) -> pd.DataFrame:
    """The trials sheet; every file must exist under ``raw_dir``; kinds and participants are checked."""
    table = _read(path, TRIAL_COLUMNS)
    for i, row in enumerate(table.itertuples(index=False), start=2):
        if row.kind not in TRIAL_KINDS:
            raise SheetError(f"{path}, line {i}: kind {row.kind!r} is not one of {list(TRIAL_KINDS)}")
        if row.kind == "mvc" and not row.muscle:
            raise SheetError(f"{path}, line {i}: an mvc trial needs its muscle in the 'muscle' column")
        if not (Path(raw_dir) / row.file).exists():
            raise SheetError(f"{path}, line {i}: file {row.file!r} not found under {raw_dir}")
    if participants is not None:
        unknown = sorted(set(table["participant"]) - set(participants["participant"]))
        if unknown:
            raise SheetError(f"{path}: participants {unknown} are not in the participants sheet")
    return table

"""A participant's EMG status file (status.json), read without numpy or pandas: the per-participant check
job (emg_participant_usable) reads only this, once per participant."""

from __future__ import annotations

import json
from pathlib import Path


def read_status(path: Path) -> dict[str, object]:
    with open(path) as fh:
        return json.load(fh)


def unusable_message(status: dict[str, object], cohort: str) -> str | None:
    """Why the participant of ``status`` is left out of ``cohort``'s results, or None when usable."""
    if status["usable"]:
        return None
    return (f"participant {status['participant']} of cohort {cohort} is unusable and was excluded from the "
            f"cohort results: {status['reason']}")

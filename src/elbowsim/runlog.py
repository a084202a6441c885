"""Logging for Snakemake script jobs: everything (warnings included) to the rule's log file."""

from __future__ import annotations

import logging
import sys
import warnings
from pathlib import Path


def log_to(path: str | Path, name: str = "elbowsim") -> logging.Logger:
    """Send log records and Python warnings of this job to ``path`` (and stderr)."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    handlers: list[logging.Handler] = [logging.FileHandler(path, mode="w"), logging.StreamHandler(sys.stderr)]
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(message)s", handlers=handlers, force=True)
    logging.captureWarnings(True)
    warnings.simplefilter("default")
    return logging.getLogger(name)

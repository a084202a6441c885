"""Logging for Snakemake script jobs: everything (warnings and a failing job's traceback) to the rule's log file."""

from __future__ import annotations

import logging
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import Any

ExceptHook = Callable[[type[BaseException], BaseException, TracebackType | None], Any]


def log_to(path: str | Path, name: str = "elbowsim") -> logging.Logger:
    """Send log records, Python warnings and any uncaught exception of this job to ``path`` (and stderr).

    Snakemake runs each ``script:`` in its own Python process and does not capture its stderr in the
    rule's log, so without the hook a failing job would leave its log without the reason.
    """
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    handlers: list[logging.Handler] = [logging.FileHandler(path, mode="w"), logging.StreamHandler(sys.stderr)]
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(message)s", handlers=handlers, force=True)
    logging.captureWarnings(True)
    warnings.simplefilter("default")
    logger = logging.getLogger(name)
    sys.excepthook = _log_uncaught(logger, sys.excepthook)
    return logger


def _log_uncaught(logger: logging.Logger, previous: ExceptHook) -> ExceptHook:
    """An excepthook writing the exception and its traceback through ``logger`` (file and stderr).

    Python still exits with status 1 after the hook returns, so the job fails. Ctrl-C is left to the
    previous hook (no traceback wanted there).
    """

    def hook(kind: type[BaseException], error: BaseException, traceback: TracebackType | None) -> None:
        if issubclass(kind, KeyboardInterrupt):
            previous(kind, error, traceback)
            return
        logger.critical("the job failed with an uncaught %s:", kind.__name__, exc_info=(kind, error, traceback))

    return hook

"""Shared set-up of the uncertainty tests: the shipped configuration, its model settings and a small section."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from elbowsim.config import validate_config
from elbowsim.model.settings import ModelSettings

REPO = Path(__file__).resolve().parents[2]


def shipped_config() -> dict:
    return validate_config(yaml.safe_load((REPO / "config" / "config.yaml").read_text()), base_dir=REPO)


def settings_of(config: dict) -> ModelSettings:
    return ModelSettings.from_config(config["model"], base_dir=REPO)


def small_section(config: dict, **changes) -> dict:
    """The shipped uncertainty section with a small design."""
    section = copy.deepcopy(config["uncertainty"])
    section.update({"n_draws": 3, "chunk_size": 2})
    section["sobol"] = {**section["sobol"], "base_samples": 2}
    section.update(changes)
    return section


def cohort_summary(times: np.ndarray, muscles: list[str], seed: int = 0) -> pd.DataFrame:
    """A smooth synthetic cohort-mean EMG on the model's frames (a stand-in for the EMG stage's table)."""
    rng = np.random.default_rng(seed)
    rows = []
    for k, m in enumerate(muscles):
        mean = 0.1 + 0.05 * np.sin(np.pi * times / times[-1] + k) + 0.005 * rng.standard_normal(len(times))
        rows.append(pd.DataFrame({"time_s": times, "muscle": m, "mean": mean, "sd": 0.02, "n_participants": 10}))
    return pd.concat(rows, ignore_index=True)

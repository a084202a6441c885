"""The paper's elbow model (config/scenarios/paper-model.yaml over config/config.yaml), for the tests of
its Pigeon geometry, lumped muscles and curves."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import yaml

REPO = Path(__file__).resolve().parents[2]


def merged(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``over`` on ``base``, dictionaries merged key by key as Snakemake merges a --configfile."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        out[key] = merged(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


def paper_config() -> dict[str, Any]:
    base = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    return merged(base, yaml.safe_load((REPO / "config" / "scenarios" / "paper-model.yaml").read_text()))


def lumped(muscle: dict[str, Any]) -> dict[str, Any]:
    """A muscle entry of the paper model without its ``heads: null`` marker."""
    return {k: v for k, v in muscle.items() if k != "heads"}

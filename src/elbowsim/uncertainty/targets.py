"""The uncertainty stage's files, from the configuration: what the workflow rules and the report read."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from elbowsim.model.settings import ModelSettings
from elbowsim.uncertainty.parameters import model_factors, planned_chunks, salib_problem

REPORT_TABLES = {
    "uncertainty_quantiles": "activations_quantiles",
    "uncertainty_metrics_summary": "metrics_summary",
    "uncertainty_robustness": "claims_robustness",
    "uncertainty_sobol": "sobol_indices",
}


def enabled(config: Mapping[str, Any]) -> bool:
    """``uncertainty.enabled``, except with an OpenSim model as the geometry source, whose geometry and
    muscle parameters the stage does not sample (docs/uncertainty.md; the report says it was not run)."""
    return bool(config["uncertainty"]["enabled"]) and config["model"]["geometry"]["source"] != "opensim"


def check(config: Mapping[str, Any]) -> None:
    """Refuse an ``uncertainty:`` section that cannot be sampled (UncertaintyConfigError naming the key), before
    any job runs."""
    if enabled(config):
        factors = model_factors(ModelSettings.from_config(config["model"]), config["uncertainty"])
        if config["uncertainty"]["sobol"]["enabled"]:
            salib_problem(factors, config["uncertainty"]["sobol"]["groups"])


def chunk_ids(config: Mapping[str, Any]) -> list[str]:
    """The chunk ids of the design (zero-padded), known before the design is written."""
    n = planned_chunks(ModelSettings.from_config(config["model"]), config["uncertainty"])
    return [f"{i:03d}" for i in range(n)]


def chunk_paths(config: Mapping[str, Any], cohort: str, name: str) -> list[str]:
    """One chunk table (``activations``, ``metrics``, ``claims`` or ``outputs``) of every chunk."""
    return [f"results/{cohort}/uncertainty/chunks/{c}/{name}.csv" for c in chunk_ids(config)]


def report_inputs(config: Mapping[str, Any], cohort: str) -> dict[str, str]:
    """The uncertainty tables the report reads (none when uncertainty.enabled is false)."""
    if not enabled(config):
        return {}
    out = {k: f"results/{cohort}/uncertainty/{v}.csv" for k, v in REPORT_TABLES.items()}
    if config["uncertainty"]["spm"]["enabled"]:
        out["uncertainty_spm_clusters"] = f"results/{cohort}/uncertainty/spm_clusters.csv"
        out["uncertainty_spm_curves"] = f"results/{cohort}/uncertainty/spm_curves.csv"
    return out


def default_targets(config: Mapping[str, Any], cohorts: Iterable[str]) -> list[str]:
    """What the default target builds for ``cohorts``."""
    return [path for cohort in cohorts for path in report_inputs(config, cohort).values()]


def report_figures(config: Mapping[str, Any]) -> list[str]:
    """The report's uncertainty figures (names without extension), in the order the notebook draws them."""
    if not enabled(config):
        return []
    names = ["figU1_predicted_activations_bands", "figU2_prediction_vs_emg_bands"]
    names += ["figU3_sobol_indices"] if config["uncertainty"]["sobol"]["enabled"] else []
    return names + (["figU4_spm"] if config["uncertainty"]["spm"]["enabled"] else [])

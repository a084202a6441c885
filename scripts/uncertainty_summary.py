"""Snakemake adapter: quantiles, the draws' metrics, claim robustness and Sobol' indices over all chunks."""

import pandas as pd

from elbowsim.io.tables import read_table, write_table
from elbowsim.model.settings import ModelSettings
from elbowsim.runlog import log_to
from elbowsim.uncertainty.parameters import model_factors
from elbowsim.uncertainty.sensitivity import SOBOL_COLUMNS, sobol_indices
from elbowsim.uncertainty.summaries import activation_quantiles, claims_robustness, metrics_summary

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
section = snakemake.params.uncertainty


def gathered(name):
    # A chunk of Sobol' draws only has empty propagation tables; they would turn the columns to object.
    # The chunks hold every n-th draw (the design deals them in turn): back in draw order.
    tables = [read_table(path) for path in getattr(snakemake.input, name)]
    joined = pd.concat([t for t in tables if len(t)] or tables[:1], ignore_index=True)
    return joined.sort_values("draw", kind="stable", ignore_index=True)


activations, metrics, claims, outputs = (gathered(n) for n in ("activations", "metrics", "claims", "outputs"))
write_table(activation_quantiles(activations), snakemake.output.quantiles)
write_table(metrics, snakemake.output.draw_metrics)
write_table(metrics_summary(metrics, read_table(snakemake.input.nominal_metrics)), snakemake.output.metrics_summary)
write_table(claims, snakemake.output.draw_claims)
robustness = claims_robustness(claims, read_table(snakemake.input.nominal_claims))
write_table(robustness, snakemake.output.robustness)
write_table(outputs, snakemake.output.outputs)
sob = section["sobol"]
if sob["enabled"]:
    factors = model_factors(ModelSettings.from_config(snakemake.params.model), section)
    indices = sobol_indices(outputs, factors, sob["groups"], num_resamples=int(sob["resamples"]),
                            conf_level=float(sob["confidence_level"]), seed=int(section["seed"]))
else:
    indices = pd.DataFrame(columns=SOBOL_COLUMNS)
write_table(indices, snakemake.output.sobol)
log.info("claims robustness: %s", robustness[["claim", "fraction_holds"]].to_dict("records"))

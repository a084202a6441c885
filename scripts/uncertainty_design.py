"""Snakemake adapter: the uncertainty design (every draw's factors) from the model and uncertainty sections."""

from elbowsim.io.tables import write_table
from elbowsim.model.settings import ModelSettings
from elbowsim.runlog import log_to
from elbowsim.uncertainty.parameters import design_table, model_factors

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
section = snakemake.params.uncertainty
factors = model_factors(ModelSettings.from_config(snakemake.params.model), section)
design = design_table(factors, section)
log.info("%d factors; %s draws in %d chunks", len(factors), design["design"].value_counts().to_dict(),
         design["chunk"].nunique())
write_table(design, snakemake.output.design)

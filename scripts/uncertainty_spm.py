"""Snakemake adapter: SPM{t} of the participants' EMG minus the nominal prediction (spm1d)."""

from elbowsim.io.tables import read_table, write_table
from elbowsim.runlog import log_to
from elbowsim.uncertainty.spm import spm_available, spm_tests

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
if not spm_available():
    raise SystemExit("uncertainty.spm.enabled is true but spm1d is not installed: install the optional extra "
                     "(pip install 'elbowsim[spm]', or make setup) or set uncertainty.spm.enabled: false")
clusters, curves = spm_tests(read_table(snakemake.input.activations), read_table(snakemake.input.summary),
                             alpha=float(snakemake.params.alpha),
                             min_capacity_fraction=float(snakemake.params.min_capacity_fraction),
                             frames=read_table(snakemake.input.frames), method=snakemake.params.method)
write_table(clusters, snakemake.output.clusters)
write_table(curves, snakemake.output.curves)
log.info("SPM clusters: %d", len(clusters))

"""Snakemake adapter: metrics, repeated-measures tests, solver comparison and the paper's claims."""

from elbowsim.comparison import comparison_metrics, criteria_tests, paper_claims, solver_comparison
from elbowsim.runlog import log_to
from elbowsim.tables import read_table, write_table

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
options = snakemake.params.comparison
activations = read_table(snakemake.input.activations)
summary = read_table(snakemake.input.summary)
cohort_summary = read_table(snakemake.input.cohort_summary)
metrics = comparison_metrics(activations, summary, cohort_summary, method=options["method"],
                             delay_s=snakemake.params.delay_s, lag_search_s=options["lag_search_s"],
                             onset_threshold=options["onset_threshold"])
write_table(metrics, snakemake.output.metrics)
write_table(criteria_tests(metrics, method=options["repeated_measures"], alpha=options["alpha"]),
            snakemake.output.criteria_tests)
write_table(solver_comparison(activations), snakemake.output.solver_comparison)
claims = paper_claims(activations, cohort_summary, metrics, method=options["method"])
write_table(claims, snakemake.output.claims)
log.info("claims: %s", claims[["claim", "holds"]].to_dict("records"))

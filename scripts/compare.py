"""Snakemake adapter: metrics, repeated-measures tests, solver comparison and the paper's claims."""

import pandas as pd

from elbowsim.compare.claims import claims_by_solver, paper_claims
from elbowsim.compare.metrics import comparison_metrics
from elbowsim.compare.solver_check import solver_comparison
from elbowsim.compare.statistics import criteria_tests
from elbowsim.io.tables import read_table, write_table
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
options = snakemake.params.comparison
claim_options = dict(options["claims"])
claim_options["mid_range_s"] = tuple(claim_options["mid_range_s"])
frames = read_table(snakemake.input.frames)
curve_options = {"delay_s": snakemake.params.delay_s, "lag_search_s": options["lag_search_s"],
                 "onset_threshold": options["onset_threshold"]}
capacity = {"min_capacity_fraction": options["min_capacity_fraction"], "frames": frames}
activations = read_table(snakemake.input.activations)
summary = read_table(snakemake.input.summary)
cohort_summary = read_table(snakemake.input.cohort_summary)
# Per-participant model scaling: each participant's EMG against the model scaled to that participant.
own = {pid: read_table(path) for pid, path in zip(snakemake.params.participants,
                                                   snakemake.input.participant_activations, strict=True)}
metrics = comparison_metrics(activations, summary, cohort_summary, method=options["method"],
                             participant_activations=own or None, **curve_options, **capacity)
write_table(metrics, snakemake.output.metrics)
write_table(criteria_tests(metrics, method=options["repeated_measures"], alpha=options["alpha"]),
            snakemake.output.criteria_tests)
has_slsqp = "slsqp" in set(activations["method"])
# Without the SLSQP replica there is nothing to compare: the tables are written empty (the report says so).
empty = pd.DataFrame(columns=["criterion"])
write_table(solver_comparison(activations) if has_slsqp else empty, snakemake.output.solver_comparison)
cohort_metrics = metrics[metrics["level"] == "cohort"]
claims = paper_claims(activations, cohort_summary, cohort_metrics, method=options["method"], **claim_options,
                      **capacity)
write_table(claims, snakemake.output.claims)
by_solver = (claims_by_solver(activations, cohort_summary, **curve_options, **claim_options, **capacity)
             if has_slsqp
             else claims.iloc[0:0])
write_table(by_solver, snakemake.output.claims_by_solver)
log.info("claims: %s", claims[["claim", "holds"]].to_dict("records"))

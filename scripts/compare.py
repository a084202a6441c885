"""Snakemake adapter: metrics, repeated-measures tests, solver comparison and the paper's claims."""

import pandas as pd

from elbowsim.compare.claims import claims_by_solver, emg_participant_counts, muscles_with_emg, paper_claims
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
# Participants with their own model (per-participant scaling, or their own hand load): their EMG against it.
own = {pid: read_table(path) for pid, path in zip(snakemake.params.participants,
                                                   snakemake.input.participant_activations, strict=True)}
predicted = sorted(set(activations["muscle"]))
with_emg = muscles_with_emg(cohort_summary)
log.info("muscles predicted: %s; with EMG (participants): %s; without EMG: %s", predicted,
         emg_participant_counts(cohort_summary), [m for m in predicted if m not in with_emg] or "none")
metrics = comparison_metrics(activations, summary, cohort_summary, method=options["method"],
                             participant_activations=own or None,
                             every_participant_own=snakemake.params.every_participant_own, **curve_options,
                             **capacity)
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
for row in claims[claims["holds"].isna()].itertuples():
    log.info("claim %s %s", row.claim, row.value)

"""Snakemake adapter: metrics, repeated-measures tests, solver comparison, the paper's claims and the
cohort's prediction (elbowsim.compare.stage)."""

from elbowsim.compare.claim_checks import emg_participant_counts
from elbowsim.compare.claims import muscles_with_emg
from elbowsim.compare.stage import compare_stage
from elbowsim.io.tables import read_table, write_table
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
activations = read_table(snakemake.input.activations)
cohort_summary = read_table(snakemake.input.cohort_summary)
# Participants with their own model (per-participant scaling, or their own hand load): their EMG against it.
own = {pid: read_table(path) for pid, path in zip(snakemake.params.participants,
                                                   snakemake.input.participant_activations, strict=True)}
predicted = sorted(set(activations["muscle"]))
with_emg = muscles_with_emg(cohort_summary)
log.info("muscles predicted: %s; with EMG (participants): %s; without EMG: %s", predicted,
         emg_participant_counts(cohort_summary), [m for m in predicted if m not in with_emg] or "none")
if own:
    log.info("own models: %s; the cohort's prediction is the mean of the participants' own", sorted(own))
tables = compare_stage(activations, read_table(snakemake.input.frames), read_table(snakemake.input.summary),
                       cohort_summary, comparison=snakemake.params.comparison, delay_s=snakemake.params.delay_s,
                       participant_activations=own, every_participant_own=snakemake.params.every_participant_own)
for name, table in tables.items():
    write_table(table, snakemake.output[name])
claims = tables["claims"]
log.info("claims: %s", claims[["claim", "holds"]].to_dict("records"))
for row in claims[claims["holds"].isna()].itertuples():
    log.info("claim %s %s", row.claim, row.value)

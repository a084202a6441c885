"""Snakemake adapter: the cohort's EMG tables from its usable participants' tables."""

from pathlib import Path

from elbowsim.emg.cohort import concat_usable, in_means, no_usable_participant_message
from elbowsim.emg.participant import cohort_summary
from elbowsim.emg.status import read_status
from elbowsim.io.tables import read_table, write_table
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
statuses = [read_status(Path(p)) for p in snakemake.input.status]
if not any(in_means(s) for s in statuses):
    message = no_usable_participant_message(snakemake.wildcards.cohort, read_table(snakemake.input.exclusions),
                                            {"exclusions": Path(snakemake.input.exclusions),
                                             "qc": Path(snakemake.input.qc)})
    log.error(message)
    raise SystemExit(message)
for name in ("cycles", "summary", "mvc"):
    tables = [read_table(p) for p in snakemake.input[name]]
    write_table(concat_usable(tables, statuses), snakemake.output[name])
    if name == "summary":
        summaries = [t for t, s in zip(tables, statuses, strict=True) if in_means(s)]
        write_table(cohort_summary(summaries), snakemake.output.cohort_summary)
log.info("%d participants, %d in the means", len(statuses), sum(in_means(s) for s in statuses))

"""Snakemake adapter: the cohort's EMG tables from its participants' tables."""

from pathlib import Path

import pandas as pd

from elbowsim.emg.cohort import concat_usable, exclusions_table, qc_summary, read_status
from elbowsim.emg.participant import cohort_summary
from elbowsim.io.sheets import read_participants
from elbowsim.io.tables import read_table, write_table
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
statuses = [read_status(Path(p)) for p in snakemake.input.status]
processed = [s["participant"] for s in statuses]
for name in ("cycles", "summary", "mvc"):
    tables = [read_table(p) for p in snakemake.input[name]]
    combined = concat_usable(tables, statuses)
    write_table(combined, snakemake.output[name])
    if name == "summary":
        summaries = [t for t, s in zip(tables, statuses, strict=True) if s["usable"]]
        write_table(cohort_summary(summaries), snakemake.output.cohort_summary)
exclusions = exclusions_table(statuses, read_participants(Path(snakemake.input.participants)), processed)
write_table(exclusions, snakemake.output.exclusions)
qc = [read_table(p) for p in snakemake.input.qc]
write_table(qc_summary(pd.concat(qc, ignore_index=True), exclusions), snakemake.output.qc)
log.info("%d participants, %d usable; excluded: %s", len(statuses), sum(bool(s["usable"]) for s in statuses),
         exclusions.to_dict("records"))

"""Snakemake adapter: the cohort's exclusions and QC tables, written whether or not anyone is usable."""

from pathlib import Path

import pandas as pd

from elbowsim.emg.cohort import exclusions_table, qc_summary
from elbowsim.emg.status import read_status
from elbowsim.io.sheets import read_participants
from elbowsim.io.tables import read_table, write_table
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
statuses = [read_status(Path(p)) for p in snakemake.input.status]
exclusions = exclusions_table(statuses, read_participants(Path(snakemake.input.participants)),
                              [s["participant"] for s in statuses])
qc = qc_summary(pd.concat([read_table(p) for p in snakemake.input.qc], ignore_index=True), exclusions)
write_table(exclusions, snakemake.output.exclusions)
write_table(qc, snakemake.output.qc)
log.info("%d participants, %d excluded: %s", len(statuses), len(exclusions), exclusions.to_dict("records"))

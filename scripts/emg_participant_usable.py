"""Snakemake adapter: fail, naming the participant and the reason, when its EMG was unusable."""

from pathlib import Path

from elbowsim.emg.status import read_status, unusable_message
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
message = unusable_message(read_status(Path(snakemake.input.status)), snakemake.wildcards.cohort)
if message:
    log.error(message)
    raise SystemExit(message)
Path(snakemake.output.ok).write_text("usable\n")

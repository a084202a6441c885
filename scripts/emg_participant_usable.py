"""Snakemake adapter: fail, naming the participant and the reason, when its EMG was unusable."""

from pathlib import Path

from elbowsim.emg.cohort import read_status
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
status = read_status(Path(snakemake.input.status))
if not status["usable"]:
    message = (f"participant {status['participant']} of cohort {snakemake.wildcards.cohort} is unusable and "
               f"was excluded from the cohort results: {status['reason']}")
    log.error(message)
    raise SystemExit(message)
Path(snakemake.output.ok).write_text("usable\n")

"""Snakemake adapter: the EMG stage for one participant."""

from pathlib import Path

import numpy as np

from elbowsim.emg.cohort import TABLE_NAMES, process_participant_outcome, write_status
from elbowsim.emg.settings import EmgSettings
from elbowsim.io.sheets import read_trials
from elbowsim.io.tables import write_table
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
participant = snakemake.wildcards.participant
raw_dir = Path(snakemake.params.raw_dir)
trials = read_trials(Path(snakemake.input.trials), raw_dir).query("participant == @participant")
settings = EmgSettings.from_config(snakemake.params.settings["emg"], snakemake.params.settings["cohort"],
                                 cohort_name=snakemake.wildcards.cohort)
model_time_s = np.linspace(0.0, snakemake.params.duration_s, snakemake.params.n_frames)
log.info("participant %s: %d trial files", participant, len(trials))
outcome = process_participant_outcome(participant, trials, raw_dir, settings, model_time_s)
for name in TABLE_NAMES:
    write_table(outcome.tables[name], getattr(snakemake.output, name))
write_status(outcome, Path(snakemake.output.status))
log.info("participant %s: %s", participant, "done" if outcome.usable else f"UNUSABLE: {outcome.reason}")

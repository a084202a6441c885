"""Snakemake adapter: the cohort's muscle coverage, segmentation, anthropometrics and plausibility tables."""

from pathlib import Path

from elbowsim.emg.cohort import in_means
from elbowsim.emg.settings import EmgSettings
from elbowsim.emg.setup import muscle_coverage, recorded_muscles, segmentation_table, usable_muscles
from elbowsim.emg.status import read_status
from elbowsim.io.participants import participant_overrides, resolved_anthropometrics
from elbowsim.io.plausibility import PlausibilityLimits, plausibility_table
from elbowsim.io.sheets import read_participants
from elbowsim.io.tables import read_table, write_table
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
p = snakemake.params.settings
raw_dir = Path(p["cohort"]["raw_dir"])
people = read_participants(Path(snakemake.input.participants))
statuses = [read_status(Path(s)) for s in snakemake.input.status]
processed = [str(s["participant"]) for s in statuses]
settings = EmgSettings.from_config(p["emg"], p["cohort"], cohort_name=snakemake.wildcards.cohort)
own = {pid: settings.for_participant(participant_overrides(people, pid), raw_dir) for pid in processed}
usable = {str(s["participant"]): usable_muscles(read_table(path)) if in_means(s) else None
          for s, path in zip(statuses, snakemake.input.summary, strict=True)}
coverage = muscle_coverage(p["active_muscles"], recorded_muscles(settings, people, processed, raw_dir), usable)
write_table(coverage, snakemake.output.coverage)
segmentation = segmentation_table([read_table(t) for t in snakemake.input.segmentation], statuses, own)
write_table(segmentation, snakemake.output.segmentation)
anthropometrics = resolved_anthropometrics(people, p["cohort"]["anthropometrics_fallback"],
                                           sheet=str(snakemake.input.participants), key=p["fallback_key"],
                                           needed=p["own_models"])
write_table(anthropometrics, snakemake.output.anthropometrics)
plausibility = plausibility_table(people, PlausibilityLimits.from_config(p["cohort"].get("plausibility")))
write_table(plausibility, snakemake.output.plausibility)
for row in plausibility[plausibility["flagged"]].itertuples():
    log.warning("participant %s: %s", row.participant, row.problems)
log.info("coverage:\n%s\nsegmentation:\n%s", coverage.to_string(), segmentation.to_string())

"""Snakemake adapter: the model frames on the cohort's mean anthropometrics."""

import json

from elbowsim.io.sheets import read_participants
from elbowsim.io.tables import read_table, write_table
from elbowsim.model.frames import compute_frames
from elbowsim.model.settings import ModelSettings
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
people = read_participants(snakemake.input.participants)
participant = snakemake.params.participant
if participant is not None:
    people = people[people["participant"] == participant]
mass_kg, height_m = float(people["mass_kg"].mean()), float(people["height_m"].mean())
log.info("model on %s: %.2f kg, %.4f m", participant or f"the cohort mean of {len(people)} participants",
         mass_kg, height_m)
settings = ModelSettings.from_config(snakemake.params.model)
opensim = list(snakemake.input.opensim)  # the OpenSim table with model.geometry.source: opensim, else empty
frames = compute_frames(settings, body_mass_kg=mass_kg, height_m=height_m,
                        opensim_table=read_table(opensim[0]) if opensim else None)
write_table(frames, snakemake.output.frames)
with open(snakemake.output.anthropometrics, "w") as fh:
    json.dump({"participant": participant or "all", "n_participants": len(people), "body_mass_kg": mass_kg,
               "height_m": height_m}, fh, indent=2)
log.info("wrote %d rows", len(frames))

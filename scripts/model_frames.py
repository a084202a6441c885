"""Snakemake adapter: the model frames on the cohort's mean anthropometrics, or on one participant's."""

import json

from elbowsim.io.participants import (
    cohort_model_anthropometrics,
    participant_model_anthropometrics,
    resolved_anthropometrics,
)
from elbowsim.io.sheets import read_participants
from elbowsim.io.tables import read_table, write_table
from elbowsim.model.frames import compute_frames
from elbowsim.model.settings import ModelSettings
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
sheet = str(snakemake.input.participants)
people = read_participants(sheet)
participant, own = snakemake.params.participant, snakemake.params.own
model = snakemake.params.model
if participant is None:
    table = resolved_anthropometrics(people, own["fallback"], sheet=sheet, key=own["fallback_key"])
    used = cohort_model_anthropometrics(table, sheet=sheet, key=own["fallback_key"])
else:
    table = resolved_anthropometrics(people, own["fallback"], sheet=sheet, key=own["fallback_key"],
                                     needed=[participant])
    used = participant_model_anthropometrics(table, participant)
    if own["hand_load_kg"] is not None:  # the participant's own load from the participants sheet
        model = {**model, "anthropometrics": {**model["anthropometrics"], "hand_load_kg": own["hand_load_kg"]}}
hand_load = float(model["anthropometrics"]["hand_load_kg"])
log.info("model on %s: %.2f kg (%s), %.4f m (%s), hand load %g kg",
         participant or f"the cohort of {len(people)} participants", used["mass_kg"], used["mass_kg_source"],
         used["height_m"], used["height_m_source"], hand_load)
settings = ModelSettings.from_config(model)
opensim = list(snakemake.input.opensim)  # the OpenSim table with model.geometry.source: opensim, else empty
frames = compute_frames(settings, body_mass_kg=used["mass_kg"], height_m=used["height_m"],
                        opensim_table=read_table(opensim[0]) if opensim else None)
write_table(frames, snakemake.output.frames)
with open(snakemake.output.anthropometrics, "w") as fh:
    json.dump({"participant": participant or "all", "n_participants": used["n_participants"],
               "body_mass_kg": used["mass_kg"], "body_mass_source": used["mass_kg_source"],
               "height_m": used["height_m"], "height_source": used["height_m_source"],
               "n_measured_height": used["n_measured_height_m"], "n_measured_mass": used["n_measured_mass_kg"],
               "hand_load_kg": hand_load}, fh, indent=2)
log.info("wrote %d rows", len(frames))

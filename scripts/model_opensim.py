"""Snakemake adapter: the OpenSim model evaluated once on the run's motion (model.geometry.source: opensim)."""

import time

from elbowsim.io.tables import write_table
from elbowsim.model.frames import model_motion
from elbowsim.model.opensim_model import evaluate_opensim
from elbowsim.model.settings import ModelSettings
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
settings = ModelSettings.from_config(snakemake.params.model)
motion = model_motion(settings)
start = time.perf_counter()
table = evaluate_opensim(settings.opensim, motion.time_s, motion.angle_deg, motion.angular_velocity_deg_s,
                         motion.angular_acceleration_deg_s2)
log.info("evaluated %s: %d frames x %d heads in %.2f s", settings.opensim.file, len(motion.time_s),
         table["head"].nunique(), time.perf_counter() - start)
write_table(table, snakemake.output.table)

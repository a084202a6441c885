"""Snakemake adapter: the run's model against the reference OpenSim model (comparison.opensim_reference)."""

import time

from elbowsim.io.tables import read_table, write_table
from elbowsim.report.opensim import reference_frames, reference_tables
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
model, reference = snakemake.params.model, snakemake.params.reference
frames = read_table(snakemake.input.frames)
start = time.perf_counter()
ref = reference_frames(model, reference, frames)
log.info("evaluated the reference %s on %d frames x %d heads in %.2f s", reference["file"],
         ref["time_s"].nunique(), ref["head"].nunique(), time.perf_counter() - start)
start = time.perf_counter()
geometry, activations = reference_tables(frames, ref, list(model["active_muscles"]), model["activation"])
log.info("J1 (global) on both models in %.2f s", time.perf_counter() - start)
write_table(geometry, snakemake.output.geometry)
write_table(activations, snakemake.output.activations)

"""Snakemake adapter: k and the delay fitted to the EMG, out of sample, the ceiling (elbowsim.compare.inference)."""

import time

from elbowsim.compare.inference import inference_stage
from elbowsim.io.tables import read_table, write_table
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
p = snakemake.params
started = time.perf_counter()
# In the order of own_model_participants: each participant's own model frames and activations.
own = {str(pid): (read_table(f), read_table(a)) for pid, f, a in
       zip(p.own_participants, snakemake.input.own_frames, snakemake.input.own_activations, strict=True)}
tables = inference_stage(read_table(snakemake.input.activations), read_table(snakemake.input.frames),
                         read_table(snakemake.input.summary), settings=p.inference, muscles=list(p.muscles),
                         activation=p.activation, min_capacity_fraction=p.min_capacity_fraction,
                         repeated_measures=p.repeated_measures, alpha=p.alpha, rms_window_s=p.rms_window_s,
                         own_models=own)
if own:
    log.info("fitted to their own models: %s", ", ".join(sorted(own)))
for name, table in tables.items():
    write_table(table, snakemake.output[name])
log.info("grid solves: %s", tables["grid_solver"]["status"].value_counts().to_dict())
cohort = tables["fit"].set_index("participant").loc["all"]
log.info("cohort fit: k = %.3g [%.3g, %.3g], delay %.3g s, RMSE %.3g (J1 %.3g)", cohort["k_hat"], cohort["k_low"],
         cohort["k_high"], cohort["delay_s"], cohort["rmse"], cohort["rmse_j1"])
log.info("wall time %.2f s", time.perf_counter() - started)

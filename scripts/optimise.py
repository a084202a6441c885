"""Snakemake adapter: every criterion with every method on the model frames."""

import json

from elbowsim.io.tables import read_table, write_table
from elbowsim.optimise.criteria import criterion_from_config
from elbowsim.optimise.heads import with_muscle_rows
from elbowsim.optimise.problem import Problem
from elbowsim.optimise.solve import solve_all
from elbowsim.optimise.storage import write_storages
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
problem = Problem.from_frames(read_table(snakemake.input.frames), muscles=snakemake.params.muscles,
                             activation=snakemake.params.activation)
criteria = [criterion_from_config(entry) for entry in snakemake.params.criteria]
options = snakemake.params.solvers
log.info("%d frames x %d muscles; criteria %s; methods %s", problem.n_frames, problem.n_muscles,
         [c.label for c in criteria], snakemake.params.methods)
by_unknown = solve_all(problem, criteria, list(snakemake.params.methods), **options)
# Per head, the muscles' own rows follow the heads' (the comparison with EMG reads those).
activations = with_muscle_rows(by_unknown, problem)
activations.attrs = by_unknown.attrs
write_table(activations, snakemake.output.activations)
write_storages(by_unknown, snakemake.output.sto)  # OpenSim .sto files (one column per unknown) beside the CSV
# Wall times go to the log and the benchmark file, not into results that must be byte-stable.
info = {k: v for k, v in activations.attrs.items() if k != "wall_time_s"}
for label, seconds in sorted(activations.attrs.get("wall_time_s", {}).items()):
    log.info("wall time %s: %.3f s", label, seconds)
with open(snakemake.output.solver_info, "w") as fh:
    json.dump(info, fh, indent=2, sort_keys=True, default=str)
for (criterion, method), group in activations.groupby(["criterion", "method"], sort=True):
    log.info("%s / %s: %s", criterion, method, group.drop_duplicates("time_s")["status"].value_counts().to_dict())

"""Snakemake adapter: leave one condition out (elbowsim.compare.out_of_condition)."""

from elbowsim.compare.inference import delay_grid
from elbowsim.compare.out_of_condition import (
    curves_from_tables,
    leave_one_condition_out,
    out_of_condition_summary,
    out_of_condition_tests,
)
from elbowsim.compare.out_of_sample import FITTED
from elbowsim.io.tables import read_table, write_table
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
p = snakemake.params
curves, configured = {}, None
for name, predictions, summary in zip(p.conditions, snakemake.input.predictions, snakemake.input.summaries,
                                      strict=True):
    curves[name], configured = curves_from_tables(read_table(predictions), read_table(summary), predictions)
delays = delay_grid(p.delay_s["lower"], p.delay_s["upper"], p.delay_s["step"])
held = leave_one_condition_out(curves, configured, delays)
summary = out_of_condition_summary(held, [*configured, FITTED])
write_table(held, snakemake.output.held_out)
write_table(summary, snakemake.output.summary)
write_table(out_of_condition_tests(held, method=p.repeated_measures, alpha=p.alpha), snakemake.output.tests)
best = summary[summary["rmse_rank"] == 1]
log.info("best held-out criterion per condition and muscle: %s",
         best[["condition", "muscle", "criterion", "rmse_mean"]].to_dict("records"))

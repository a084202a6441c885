"""Snakemake adapter: the conditions of a cohort compared within participants (elbowsim.compare.conditions)
and the page that shows them (elbowsim.report.conditions)."""

from pathlib import Path

from elbowsim.compare.conditions import condition_predictions, condition_quantities, condition_tests
from elbowsim.io.tables import read_table, write_table
from elbowsim.report.conditions import conditions_page, plot_conditions
from elbowsim.report.style import save_figure
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
names = list(snakemake.params.conditions)
cohorts = dict(zip(names, snakemake.params.condition_cohorts, strict=True))


def per_condition(paths):
    return {name: read_table(path) for name, path in zip(names, paths, strict=True)}


options = snakemake.params.comparison
summaries, metrics = per_condition(snakemake.input.summaries), per_condition(snakemake.input.metrics)
cohort_summaries = per_condition(snakemake.input.cohort_summaries)
predictions = per_condition(snakemake.input.predictions)
quantities = condition_quantities(summaries, metrics, method=options["method"])
tests = condition_tests(quantities, names, method=options["repeated_measures"], alpha=options["alpha"])
versus = condition_predictions(predictions, cohort_summaries, method=options["method"])
write_table(quantities, snakemake.output.quantities)
write_table(tests, snakemake.output.tests)
write_table(versus, snakemake.output.predictions)
figure = plot_conditions(predictions, cohort_summaries, method=options["method"])
save_figure(figure, Path(snakemake.output.figure).with_suffix(""), formats=("png",))
page_dir = str(Path(snakemake.output.page).parent)
csv_dir = str(Path(snakemake.output.tests).parent)
held_out = {"summary": read_table(snakemake.input.out_of_condition),
            "tests": read_table(snakemake.input.out_of_condition_tests)} \
    if "out_of_condition" in snakemake.input.keys() else None
Path(snakemake.output.page).write_text(conditions_page(snakemake.wildcards.cohort, cohorts, figure, versus, tests,
                                                       csv_dir=csv_dir, report_dir=page_dir,
                                                       out_of_condition=held_out))
log.info("conditions %s compared within participants: %d test rows", names, len(tests))

"""Snakemake adapter: the executed report notebook as HTML without code."""

from pathlib import Path

from elbowsim.report.notebook import render_html
from elbowsim.runlog import log_to

snakemake = globals()["snakemake"]
log = log_to(snakemake.log[0])
render_html(Path(snakemake.input.notebook), Path(snakemake.output.html))
log.info("wrote %s", snakemake.output.html)

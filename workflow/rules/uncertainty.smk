# Parameter uncertainty (docs/uncertainty.md): a sampled design, its draws solved in chunks (separate jobs,
# so a cluster spreads them), quantiles, claim robustness, Sobol' indices and SPM over the cycle.
from elbowsim.uncertainty import targets as uncertainty
from elbowsim.uncertainty.parameters import UncertaintyConfigError

# A distribution that cannot be sampled is refused here, naming its key, before any job.
try:
    uncertainty.check(config)
except UncertaintyConfigError as error:
    raise WorkflowError(f"the configuration is invalid: {error}") from None

# The report's uncertainty figures join the report_notebook rule's outputs (report.smk is included after
# this file and reads FIGURES when its rule is defined).
FIGURES += uncertainty.report_figures(config)


localrules:
    uncertainty_design,


rule uncertainty_design:
    input:
        geometry=geometry_table_input,
    output:
        design="results/{cohort}/uncertainty/design.csv",
    log:
        "logs/{cohort}/uncertainty/design.log",
    benchmark:
        "results/{cohort}/benchmarks/uncertainty_design.tsv"
    params:
        model=lambda wc: model_of(wc.cohort),
        uncertainty=config["uncertainty"],
    script:
        "../../scripts/uncertainty_design.py"


rule uncertainty_chunk:
    input:
        design="results/{cohort}/uncertainty/design.csv",
        anthropometrics="results/{cohort}/model/anthropometrics.json",
        # Participants with their own model (own load, per-participant scaling): the draws perturb each.
        own_anthropometrics=participant_anthropometrics_inputs,
        summary="results/{cohort}/emg/summary.csv",
        cohort_summary="results/{cohort}/emg/cohort_summary.csv",
        geometry=geometry_table_input,
    output:
        activations="results/{cohort}/uncertainty/chunks/{chunk}/activations.csv",
        metrics="results/{cohort}/uncertainty/chunks/{chunk}/metrics.csv",
        claims="results/{cohort}/uncertainty/chunks/{chunk}/claims.csv",
        outputs="results/{cohort}/uncertainty/chunks/{chunk}/outputs.csv",
    log:
        "logs/{cohort}/uncertainty/chunk_{chunk}.log",
    benchmark:
        "results/{cohort}/benchmarks/uncertainty_chunk/{chunk}.tsv"
    wildcard_constraints:
        chunk=r"\d+",
    # The chunks, compare and the summary are the longest chain to the report: run before the jobs that are
    # ready beside them (inference, SPM), which then fill the cores while the summary runs.
    priority: 10
    resources:
        mem_mb=1000,
        runtime=30,
        cpus_per_task=1,
    params:
        model=lambda wc: model_of(wc.cohort),
        criteria=config["criteria"],
        comparison=config["comparison"],
        delay_s=lambda wc: cohort_config(wc.cohort)["emg_delay_s"],
        uncertainty=config["uncertainty"],
    script:
        "../../scripts/uncertainty_chunk.py"


rule uncertainty_summary:
    input:
        activations=lambda wc: uncertainty.chunk_paths(config, wc.cohort, "activations"),
        metrics=lambda wc: uncertainty.chunk_paths(config, wc.cohort, "metrics"),
        claims=lambda wc: uncertainty.chunk_paths(config, wc.cohort, "claims"),
        outputs=lambda wc: uncertainty.chunk_paths(config, wc.cohort, "outputs"),
        nominal_metrics="results/{cohort}/comparison/metrics.csv",
        nominal_claims="results/{cohort}/comparison/claims.csv",
        geometry=geometry_table_input,
    output:
        quantiles="results/{cohort}/uncertainty/activations_quantiles.csv",
        draw_metrics="results/{cohort}/uncertainty/draw_metrics.csv",
        metrics_summary="results/{cohort}/uncertainty/metrics_summary.csv",
        draw_claims="results/{cohort}/uncertainty/draw_claims.csv",
        robustness="results/{cohort}/uncertainty/claims_robustness.csv",
        outputs="results/{cohort}/uncertainty/draw_outputs.csv",
        sobol="results/{cohort}/uncertainty/sobol_indices.csv",
    log:
        "logs/{cohort}/uncertainty/summary.log",
    benchmark:
        "results/{cohort}/benchmarks/uncertainty_summary.tsv"
    priority: 10
    resources:
        mem_mb=1000,
        runtime=10,
        cpus_per_task=1,
    params:
        model=lambda wc: model_of(wc.cohort),
        uncertainty=config["uncertainty"],
    script:
        "../../scripts/uncertainty_summary.py"


rule uncertainty_spm:
    input:
        activations="results/{cohort}/optimisation/activations.csv",
        summary="results/{cohort}/emg/summary.csv",
        frames="results/{cohort}/model/frames.csv",
    output:
        clusters="results/{cohort}/uncertainty/spm_clusters.csv",
        curves="results/{cohort}/uncertainty/spm_curves.csv",
    log:
        "logs/{cohort}/uncertainty/spm.log",
    benchmark:
        "results/{cohort}/benchmarks/uncertainty_spm.tsv"
    resources:
        mem_mb=1000,
        runtime=10,
        cpus_per_task=1,
    params:
        alpha=config["uncertainty"]["spm"]["alpha"],
        min_capacity_fraction=config["comparison"]["min_capacity_fraction"],
        method=config["comparison"]["method"],
    script:
        "../../scripts/uncertainty_spm.py"

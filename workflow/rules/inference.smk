# Which criterion explains the EMG: k and the delay fitted per participant (profile and interval), leave-
# one-participant-out predictions and the EMG-informed ceiling (docs/criteria-inference.md); in a cohort
# with conditions, leave-one-condition-out too.

# The report's section draws the profile figure (included before report.smk, which reads FIGURES).
FIGURES += ["figI1_k_profile"] if config["inference"]["enabled"] else []


rule inference:
    input:
        activations="results/{cohort}/optimisation/activations.csv",
        frames="results/{cohort}/model/frames.csv",
        summary="results/{cohort}/emg/summary.csv",
        # Participants with their own model (own hand load, per-participant scaling) are fitted to it.
        own_frames=participant_frames_inputs,
        own_activations=participant_activation_inputs,
    output:
        fit="results/{cohort}/inference/fit.csv",
        profile="results/{cohort}/inference/profile.csv",
        grid_solver="results/{cohort}/inference/grid_solver.csv",
        out_of_sample="results/{cohort}/inference/out_of_sample.csv",
        out_of_sample_summary="results/{cohort}/inference/out_of_sample_summary.csv",
        out_of_sample_tests="results/{cohort}/inference/out_of_sample_tests.csv",
        ceiling="results/{cohort}/inference/ceiling.csv",
        ceiling_summary="results/{cohort}/inference/ceiling_summary.csv",
        # What was fitted (each criterion's prediction as an envelope), for leave-one-condition-out.
        predictions="results/{cohort}/inference/predictions.csv",
    log:
        "logs/{cohort}/inference/inference.log",
    benchmark:
        "results/{cohort}/benchmarks/inference.tsv"
    resources:
        mem_mb=2000,
        runtime=20,
        cpus_per_task=1,
    params:
        inference={k: v for k, v in config["inference"].items() if k != "enabled"},
        own_participants=lambda wc: own_model_participants(wc.cohort),
        muscles=lambda wc: model_of(wc.cohort)["active_muscles"],
        activation=lambda wc: model_of(wc.cohort)["activation"],
        min_capacity_fraction=config["comparison"]["min_capacity_fraction"],
        repeated_measures=config["comparison"]["repeated_measures"],
        alpha=config["comparison"]["alpha"],
        # The predictions are fitted as envelopes: the EMG chain's moving RMS applied to them.
        rms_window_s=config["emg"]["rms_window_s"],
    script:
        "../../scripts/inference.py"


# A cohort with conditions: each condition predicted from the delays (and k) fitted on the others.
rule inference_conditions:
    input:
        predictions=lambda wc: condition_files(wc.cohort, "inference/predictions.csv"),
        summaries=lambda wc: condition_files(wc.cohort, "emg/summary.csv"),
    output:
        held_out="results/{cohort}/conditions/out_of_condition.csv",
        summary="results/{cohort}/conditions/out_of_condition_summary.csv",
        tests="results/{cohort}/conditions/out_of_condition_tests.csv",
    log:
        "logs/{cohort}/inference/conditions.log",
    benchmark:
        "results/{cohort}/benchmarks/inference_conditions.tsv"
    wildcard_constraints:
        cohort=r"[A-Za-z0-9_-]+",
    resources:
        mem_mb=1000,
        runtime=10,
        cpus_per_task=1,
    params:
        conditions=lambda wc: [cohort_config(c)["condition"] for c in conditions_of(wc.cohort)],
        delay_s=config["inference"]["delay_s"],
        repeated_measures=config["comparison"]["repeated_measures"],
        alpha=config["comparison"]["alpha"],
    script:
        "../../scripts/inference_conditions.py"

# Predicted activations against the cohort's EMG, and the certified optimum against SLSQP.


rule compare:
    input:
        activations="results/{cohort}/optimisation/activations.csv",
        frames="results/{cohort}/model/frames.csv",
        summary="results/{cohort}/emg/summary.csv",
        cohort_summary="results/{cohort}/emg/cohort_summary.csv",
        participant_activations=participant_activation_inputs,
    output:
        metrics=report(
            "results/{cohort}/comparison/metrics.csv", caption="../report/metrics.rst", category="Tables"
        ),
        criteria_tests="results/{cohort}/comparison/criteria_tests.csv",
        solver_comparison=report(
            "results/{cohort}/comparison/solver_comparison.csv",
            caption="../report/solver_comparison.rst",
            category="Tables",
        ),
        claims=report(
            "results/{cohort}/comparison/claims.csv", caption="../report/claims.rst", category="Tables"
        ),
        claims_by_solver="results/{cohort}/comparison/claims_by_solver.csv",
        # The cohort's prediction: the mean over the participants' own predictions, with its SD and n.
        cohort_predictions="results/{cohort}/comparison/cohort_predictions.csv",
    log:
        "logs/{cohort}/comparison/compare.log",
    benchmark:
        "results/{cohort}/benchmarks/compare.tsv"
    # The uncertainty summary reads the nominal metrics: with the chunks, on the longest chain to the report.
    priority: 10
    resources:
        mem_mb=1000,
        runtime=10,
        cpus_per_task=1,
    params:
        # Without the reference model's keys: it feeds the report only, so setting it reruns no comparison.
        comparison={k: v for k, v in config["comparison"].items() if k != "opensim_reference"},
        delay_s=lambda wc: cohort_config(wc.cohort)["emg_delay_s"],
        # In the order of participant_activation_inputs.
        participants=lambda wc: own_model_participants(wc.cohort),
        every_participant_own=lambda wc: per_participant_model(wc.cohort),
    script:
        "../../scripts/compare.py"


# A cohort with conditions (a 'condition' column in its trials sheet): the conditions compared within
# participants, and each condition's prediction against its EMG (report/<cohort>/conditions.html).
rule conditions:
    input:
        # With the inference stage: leave-one-condition-out (inference_conditions), shown on the page.
        unpack(out_of_condition_inputs),
        summaries=lambda wc: condition_files(wc.cohort, "emg/summary.csv"),
        cohort_summaries=lambda wc: condition_files(wc.cohort, "emg/cohort_summary.csv"),
        metrics=lambda wc: condition_files(wc.cohort, "comparison/metrics.csv"),
        predictions=lambda wc: condition_files(wc.cohort, "comparison/cohort_predictions.csv"),
    output:
        quantities="results/{cohort}/conditions/quantities.csv",
        tests="results/{cohort}/conditions/tests.csv",
        predictions="results/{cohort}/conditions/predictions.csv",
        figure="results/{cohort}/conditions/fig_conditions.png",
        page="report/{cohort}/conditions.html",
    log:
        "logs/{cohort}/comparison/conditions.log",
    wildcard_constraints:
        cohort=r"[A-Za-z0-9_-]+",
    params:
        conditions=lambda wc: [cohort_config(c)["condition"] for c in conditions_of(wc.cohort)],
        condition_cohorts=lambda wc: conditions_of(wc.cohort),
        comparison={k: v for k, v in config["comparison"].items() if k != "opensim_reference"},
    script:
        "../../scripts/conditions.py"

# Predicted activations against the cohort's EMG, and the certified optimum against SLSQP.


rule compare:
    input:
        activations="results/{cohort}/optimisation/activations.csv",
        summary="results/{cohort}/emg/summary.csv",
        cohort_summary="results/{cohort}/emg/cohort_summary.csv",
    output:
        metrics="results/{cohort}/comparison/metrics.csv",
        criteria_tests="results/{cohort}/comparison/criteria_tests.csv",
        solver_comparison="results/{cohort}/comparison/solver_comparison.csv",
        claims="results/{cohort}/comparison/claims.csv",
        claims_by_solver="results/{cohort}/comparison/claims_by_solver.csv",
    params:
        comparison=config.get("comparison", {}),
        delay_s=lambda wc: cohort_config(wc.cohort)["emg_delay_s"],
    log:
        "logs/{cohort}/comparison/compare.log",
    benchmark:
        "results/{cohort}/benchmarks/compare.tsv"
    script:
        "../../scripts/compare.py"

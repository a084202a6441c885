# The elbow model on the cohort's mean anthropometrics: one row per frame and muscle.


rule model_frames:
    input:
        participants=lambda wc: cohort_config(wc.cohort)["participants"],
        geometry=geometry_table_input,
    output:
        frames="results/{cohort}/model/frames.csv",
        anthropometrics="results/{cohort}/model/anthropometrics.json",
    params:
        model=config["model"],
    log:
        "logs/{cohort}/model/frames.log",
    benchmark:
        "results/{cohort}/benchmarks/model_frames.tsv"
    script:
        "../../scripts/model_frames.py"

# The elbow model on the cohort's mean anthropometrics: one row per frame and muscle.


rule model_frames:
    input:
        participants=lambda wc: cohort_config(wc.cohort)["participants"],
        geometry=geometry_table_input,
    output:
        frames="results/{cohort}/model/frames.csv",
        anthropometrics="results/{cohort}/model/anthropometrics.json",
    log:
        "logs/{cohort}/model/frames.log",
    benchmark:
        "results/{cohort}/benchmarks/model_frames.tsv"
    params:
        model=config["model"],
        participant=None,
    script:
        "../../scripts/model_frames.py"


# With model.anthropometrics.scaling: per_participant, one model per participant as well.
rule model_frames_participant:
    input:
        participants=lambda wc: cohort_config(wc.cohort)["participants"],
        geometry=geometry_table_input,
    output:
        frames="results/{cohort}/model/participants/{participant}/frames.csv",
        anthropometrics="results/{cohort}/model/participants/{participant}/anthropometrics.json",
    log:
        "logs/{cohort}/model/{participant}.log",
    benchmark:
        "results/{cohort}/benchmarks/model_frames_participant/{participant}.tsv"
    params:
        model=config["model"],
        participant=lambda wc: wc.participant,
    script:
        "../../scripts/model_frames.py"

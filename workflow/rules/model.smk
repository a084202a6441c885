# The elbow model on the cohort's mean anthropometrics: one row per frame and head.


# The OpenSim model evaluated once on the motion: geometry, head parameters, fibre forces, joint moment.
rule model_opensim:
    input:
        osim=lambda wc: config["model"]["opensim"]["file"],
    output:
        table="results/{cohort}/model/opensim.csv",
    log:
        "logs/{cohort}/model/opensim.log",
    benchmark:
        "results/{cohort}/benchmarks/model_opensim.tsv"
    resources:
        mem_mb=1000,
        runtime=5,
        cpus_per_task=1,
    params:
        model=config["model"],
    script:
        "../../scripts/model_opensim.py"


rule model_frames:
    input:
        participants=lambda wc: cohort_config(wc.cohort)["participants"],
        geometry=geometry_table_input,
        opensim=opensim_evaluation_input,
    output:
        frames="results/{cohort}/model/frames.csv",
        anthropometrics="results/{cohort}/model/anthropometrics.json",
    log:
        "logs/{cohort}/model/frames.log",
    benchmark:
        "results/{cohort}/benchmarks/model_frames.tsv"
    resources:
        mem_mb=500,
        runtime=5,
        cpus_per_task=1,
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
        opensim=opensim_evaluation_input,
    output:
        frames="results/{cohort}/model/participants/{participant}/frames.csv",
        anthropometrics="results/{cohort}/model/participants/{participant}/anthropometrics.json",
    log:
        "logs/{cohort}/model/{participant}.log",
    benchmark:
        "results/{cohort}/benchmarks/model_frames_participant/{participant}.tsv"
    group:
        "participant"
    resources:
        mem_mb=500,
        runtime=5,
        cpus_per_task=1,
    params:
        model=config["model"],
        participant=lambda wc: wc.participant,
    script:
        "../../scripts/model_frames.py"

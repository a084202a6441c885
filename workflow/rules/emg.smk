# EMG: one job per participant (its raw files only, so editing one file reruns one participant),
# then the cohort aggregates.


# Quick checks and concatenation: on a cluster they run on the submitting host, not as jobs (so that a
# failed check, as locally, stops nothing else). The per-participant jobs share the group "participant":
# on a cluster, bundles of participants go to the scheduler as one job.
localrules:
    emg_participant_usable,
    emg_cohort,


rule emg_participant:
    input:
        raw=participant_raw_files,
        trials=lambda wc: cohort_config(wc.cohort)["trials"],
    output:
        envelopes="results/{cohort}/emg/participants/{participant}/envelopes.csv",
        cycles="results/{cohort}/emg/participants/{participant}/cycles.csv",
        summary="results/{cohort}/emg/participants/{participant}/summary.csv",
        mvc="results/{cohort}/emg/participants/{participant}/mvc.csv",
        qc="results/{cohort}/emg/participants/{participant}/qc.csv",
        status="results/{cohort}/emg/participants/{participant}/status.json",
    log:
        "logs/{cohort}/emg/{participant}.log",
    benchmark:
        "results/{cohort}/benchmarks/emg_participant/{participant}.tsv"
    group:
        "participant"
    resources:
        mem_mb=1000,
        runtime=10,
        cpus_per_task=1,
    params:
        settings=emg_params,
        raw_dir=lambda wc: cohort_config(wc.cohort)["raw_dir"],
        n_frames=config["model"]["n_frames"],
        duration_s=config["model"]["motion"]["duration_s"],
    script:
        "../../scripts/emg_participant.py"


# Fails, naming the participant and the reason, when its data were unusable. With --keep-going the
# rest of the cohort (aggregates, report) still completes and lists the exclusion.
rule emg_participant_usable:
    input:
        status="results/{cohort}/emg/participants/{participant}/status.json",
    output:
        ok="results/{cohort}/emg/participants/{participant}/usable.ok",
    log:
        "logs/{cohort}/emg/{participant}.usable.log",
    script:
        "../../scripts/emg_participant_usable.py"


rule emg_cohort:
    input:
        cycles=per_participant("results/{cohort}/emg/participants/{participant}/cycles.csv"),
        summary=per_participant("results/{cohort}/emg/participants/{participant}/summary.csv"),
        mvc=per_participant("results/{cohort}/emg/participants/{participant}/mvc.csv"),
        qc=per_participant("results/{cohort}/emg/participants/{participant}/qc.csv"),
        status=per_participant("results/{cohort}/emg/participants/{participant}/status.json"),
        participants=lambda wc: cohort_config(wc.cohort)["participants"],
    output:
        cycles="results/{cohort}/emg/cycles.csv",
        summary="results/{cohort}/emg/summary.csv",
        cohort_summary="results/{cohort}/emg/cohort_summary.csv",
        mvc="results/{cohort}/emg/mvc.csv",
        qc="results/{cohort}/emg/qc.csv",
        exclusions="results/{cohort}/emg/exclusions.csv",
    log:
        "logs/{cohort}/emg/cohort.log",
    benchmark:
        "results/{cohort}/benchmarks/emg_cohort.tsv"
    script:
        "../../scripts/emg_cohort.py"

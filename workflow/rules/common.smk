# Sheets, wildcard constraints and input functions. No rules here.
from pathlib import Path

from elbowsim.io.sheets import SheetError, read_participants, read_trials
from elbowsim.preflight import PreflightError, preflight


wildcard_constraints:
    cohort=r"[A-Za-z0-9_-]+",
    participant=r"[A-Za-z0-9_-]+",


def cohort_names():
    return list(config.get("run_cohorts") or config["cohorts"])


def cohort_config(cohort):
    return config["cohorts"][cohort]


def _load_sheets():
    sheets = {}
    for name in config["cohorts"]:
        c = cohort_config(name)
        try:
            people = read_participants(Path(c["participants"]))
            trials = read_trials(Path(c["trials"]), Path(c["raw_dir"]), people)
        except SheetError as error:
            raise WorkflowError(f"cohort {name!r}: {error}") from None
        sheets[name] = (people, trials)
    return sheets


SHEETS = _load_sheets()

# Pre-flight: what would fail a job (units, MVC and task trials, events, channels in the exports'
# headers) is refused here, before the DAG is built. Jobs that re-read the Snakefile skip it.
if workflow.is_main_process:
    try:
        preflight(config, SHEETS, cohort_names())
    except PreflightError as error:
        raise WorkflowError(str(error)) from None


def participants(cohort):
    people, trials = SHEETS[cohort]
    # Only participants with at least one trial are processed; the rest are listed in the QC summary.
    return [p for p in people["participant"] if p in set(trials["participant"])]


def participant_trials(cohort, participant):
    return SHEETS[cohort][1].query("participant == @participant")


def participant_raw_files(wildcards):
    c = cohort_config(wildcards.cohort)
    rows = participant_trials(wildcards.cohort, wildcards.participant)
    return sorted(str(Path(c["raw_dir"]) / f) for f in rows["file"])


def per_participant(pattern):
    """Input function: one path per participant of the cohort."""

    def paths(wildcards):
        return expand(pattern, cohort=wildcards.cohort, participant=participants(wildcards.cohort))

    return paths


def geometry_table_input(wildcards):
    geometry = config["model"]["geometry"]
    return [geometry["table"]] if geometry["source"] == "table" else []


def opensim_evaluation_input(wildcards):
    """The OpenSim model's evaluation, when it is the geometry source."""
    if config["model"]["geometry"]["source"] == "opensim":
        return [f"results/{wildcards.cohort}/model/opensim.csv"]
    return []


def per_participant_model():
    return config["model"]["anthropometrics"]["scaling"] == "per_participant"


def participant_activation_inputs(wildcards):
    """Per-participant model predictions, when the model is scaled per participant."""
    if not per_participant_model():
        return []
    return expand(
        "results/{cohort}/optimisation/participants/{participant}/activations.csv",
        cohort=wildcards.cohort,
        participant=participants(wildcards.cohort),
    )


def emg_params(wildcards):
    return {"emg": config["emg"], "cohort": cohort_config(wildcards.cohort)}


FIGURES = [
    "fig3_objective_functions",
    "fig4_predicted_activations",
    "fig5_prediction_vs_emg",
    "figS1_kinematics_moment",
    "figS2_muscle_forces",
    "figS3_emg_quality",
    "figS4_metrics_heatmap",
] + (["figS5_solver_comparison"] if "slsqp" in config["methods"] else [])


def report_inputs(wildcards):
    r = f"results/{wildcards.cohort}"
    return {
        "notebook": "notebooks/report.py",
        "frames": f"{r}/model/frames.csv",
        "anthropometrics": f"{r}/model/anthropometrics.json",
        "activations": f"{r}/optimisation/activations.csv",
        "solver_info": f"{r}/optimisation/solver_info.json",
        "summary": f"{r}/emg/summary.csv",
        "cohort_summary": f"{r}/emg/cohort_summary.csv",
        "mvc": f"{r}/emg/mvc.csv",
        "qc": f"{r}/emg/qc.csv",
        "exclusions": f"{r}/emg/exclusions.csv",
        "example_envelopes": f"{r}/emg/participants/{participants(wildcards.cohort)[0]}/envelopes.csv",
        "metrics": f"{r}/comparison/metrics.csv",
        "criteria_tests": f"{r}/comparison/criteria_tests.csv",
        "solver_comparison": f"{r}/comparison/solver_comparison.csv",
        "claims": f"{r}/comparison/claims.csv",
        "claims_by_solver": f"{r}/comparison/claims_by_solver.csv",
    } | ground_truth_input(wildcards.cohort)


def ground_truth_input(cohort):
    """A synthetic cohort's true activations, when its simulator stored them (the report shows recovery)."""
    c = cohort_config(cohort)
    truth = Path(c["raw_dir"]) / "ground_truth" / "activation.csv"
    return {"ground_truth": str(truth)} if c.get("synthetic") and truth.exists() else {}


def all_targets():
    targets = []
    for cohort in cohort_names():
        targets += [
            f"results/{cohort}/emg/summary.csv",
            f"results/{cohort}/emg/qc.csv",
            f"results/{cohort}/model/frames.csv",
            f"results/{cohort}/optimisation/activations.csv",
            f"results/{cohort}/comparison/metrics.csv",
            f"report/{cohort}/index.html",
        ]
        targets += expand(
            "results/{cohort}/emg/participants/{participant}/usable.ok",
            cohort=cohort,
            participant=participants(cohort),
        )
    return targets

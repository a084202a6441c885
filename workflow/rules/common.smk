# Sheets, wildcard constraints and input functions. No rules here.
from pathlib import Path
from types import SimpleNamespace

from elbowsim.conditions import ConditionError, condition_trials, expand_conditions
from elbowsim.io.participants import events_path, participant_overrides
from elbowsim.io.sheets import SheetError, read_cohort_sheets
from elbowsim.io.packaged import configured_file
from elbowsim.preflight import PreflightError, preflight
from elbowsim.preflight import own_model_participants as own_model_participants_of
from elbowsim.preflight_files import plausibility_notes
from snakemake.logging import logger


wildcard_constraints:
    # A condition cohort is <cohort>@<condition> (elbowsim.conditions).
    cohort=r"[A-Za-z0-9_-]+(@[A-Za-z0-9_]+)?",
    participant=r"[A-Za-z0-9_-]+",


def configured_cohorts():
    return list(config.get("run_cohorts") or config["cohorts"])


def cohort_config(cohort):
    return config["cohorts"][cohort]


def _read_sheets(name):
    """A cohort's (participants, trials); a condition cohort's trials are its condition's and the MVC trials."""
    block = cohort_config(name)
    try:
        people, trials = read_cohort_sheets(block)
    except SheetError as error:
        raise WorkflowError(f"cohort {name!r}: {error}") from None
    return people, condition_trials(trials, block.get("condition"))


class CohortSheets(dict):
    """The sheets of the cohorts being run, read at start; another cohort's only if one of its files is
    asked for (its sheets cannot block this run)."""

    def __missing__(self, name):
        self[name] = _read_sheets(name)
        return self[name]


# Conditions (a 'condition' column in a trials sheet): each condition is a cohort <cohort>@<condition> of
# its own, with its trials and its model block (cohorts.<name>.conditions); see elbowsim.conditions.
try:
    CONDITION_COHORTS = expand_conditions(config, {name: _read_sheets(name) for name in configured_cohorts()})
except ConditionError as error:
    raise WorkflowError(str(error)) from None
config["cohorts"].update(CONDITION_COHORTS)


def conditions_of(cohort):
    """The condition cohorts of a cohort ([] when it has one condition)."""
    return [n for n, b in CONDITION_COHORTS.items() if b["condition_of"] == cohort]


def cohort_names():
    """The cohorts the run processes: each configured cohort, or its condition cohorts."""
    return [n for name in configured_cohorts() for n in (conditions_of(name) or [name])]


def condition_files(cohort, name):
    """One results file per condition cohort of ``cohort``, e.g. name 'emg/summary.csv'."""
    return [f"results/{c}/{name}" for c in conditions_of(cohort)]


def out_of_condition_inputs(wildcards):
    """The leave-one-condition-out tables of a cohort with conditions (empty without the inference stage)."""
    if not config["inference"]["enabled"]:
        return {}
    return {
        "out_of_condition": f"results/{wildcards.cohort}/conditions/out_of_condition_summary.csv",
        "out_of_condition_tests": f"results/{wildcards.cohort}/conditions/out_of_condition_tests.csv",
    }


def model_of(cohort):
    """The model block of a cohort: a condition's merged block, else the configured one."""
    return cohort_config(cohort).get("model") or config["model"]


SHEETS = CohortSheets({name: _read_sheets(name) for name in cohort_names()})

# Pre-flight: what would fail a job (units, MVC and task trials, events, channels in the exports'
# headers) is refused here, before the DAG is built. Jobs that re-read the Snakefile skip it.
if workflow.is_main_process:
    try:
        preflight(config, SHEETS, cohort_names())
    except PreflightError as error:
        raise WorkflowError(str(error)) from None
    # Plausibility flags on height and mass: printed, not refused (real people vary; docs/data-quality.md).
    for note in plausibility_notes(config, SHEETS, cohort_names()):
        logger.warning(f"plausibility: {note}")


def participants(cohort):
    people, trials = SHEETS[cohort]
    # Only participants with at least one trial are processed; the rest are listed in the QC summary.
    return [p for p in people["participant"] if p in set(trials["participant"])]


def participant_trials(cohort, participant):
    return SHEETS[cohort][1].query("participant == @participant")


def participant_raw_files(wildcards):
    return raw_files_of(wildcards.cohort, wildcards.participant)


def raw_files_of(cohort, participant):
    c = cohort_config(cohort)
    rows = participant_trials(cohort, participant)
    return sorted(str(Path(c["raw_dir"]) / f) for f in rows["file"])


def participant_setup(cohort, participant):
    """The participant's overrides from the participants sheet (muscles, segmentation, events, load, cycles)."""
    return participant_overrides(SHEETS[cohort][0], participant)


def participant_events_input(wildcards):
    return events_files_of(wildcards.cohort, wildcards.participant)


def events_files_of(cohort, participant):
    """The events file a participant's task trial is cut with, when its segmentation is 'events'."""
    c = cohort_config(cohort)
    own = participant_setup(cohort, participant)
    if (own.segmentation or c["segmentation"]) != "events":
        return []
    if own.events_file:
        return [str(events_path(own.events_file, Path(c["raw_dir"])))]
    return [c["events_file"]]


def own_model_participants(cohort):
    """Participants modelled on their own: all with scaling per_participant, else those with their own hand load."""
    people = SHEETS[cohort][0]
    own = set(own_model_participants_of(model_of(cohort), people))
    return [p for p in participants(cohort) if p in own]


def cohort_model_params(wildcards):
    """What the cohort's model needs beyond model: the anthropometrics fallback (no own hand load)."""
    c = cohort_config(wildcards.cohort)
    return {
        "hand_load_kg": None,
        "fallback": c["anthropometrics_fallback"],
        "fallback_key": f"cohorts.{wildcards.cohort}.anthropometrics_fallback",
    }


def participant_model_params(wildcards):
    """What a participant's own model needs beyond model: its hand load and the cohort's fallback."""
    own = participant_setup(wildcards.cohort, wildcards.participant)
    return cohort_model_params(wildcards) | {"hand_load_kg": own.hand_load_kg}


def emg_batches():
    """(cohort, participants) of each EMG job when participants_per_emg_job > 1: consecutive participants of
    a cohort being run, in the sheet's order, the last batch of a cohort possibly smaller."""
    size = config["participants_per_emg_job"]
    for cohort in cohort_names():
        people = participants(cohort)
        for start in range(0, len(people), size):
            yield cohort, people[start : start + size]


def per_participant(pattern):
    """Input function: one path per participant of the cohort."""

    def paths(wildcards):
        return expand(pattern, cohort=wildcards.cohort, participant=participants(wildcards.cohort))

    return paths


def geometry_table_input(wildcards):
    """The geometry table: the deployment's file, else the copy bundled with elbowsim (resources/...)."""
    geometry = config["model"]["geometry"]
    return [str(configured_file(geometry["table"]))] if geometry["source"] == "table" else []


def opensim_evaluation_input(wildcards):
    """The OpenSim model's evaluation, when it is the geometry source."""
    if config["model"]["geometry"]["source"] == "opensim":
        return [f"results/{wildcards.cohort}/model/opensim.csv"]
    return []


def per_participant_model(cohort):
    return model_of(cohort)["anthropometrics"]["scaling"] == "per_participant"


def own_model_files(wildcards, name):
    """One file per participant with their own model (in the order of own_model_participants), e.g. name
    'model/participants/{participant}/frames.csv'."""
    return expand(
        f"results/{{cohort}}/{name}",
        cohort=wildcards.cohort,
        participant=own_model_participants(wildcards.cohort),
    )


def participant_activation_inputs(wildcards):
    """Per-participant model predictions: every participant's with scaling per_participant, else those of
    the participants with their own hand load (in the order of own_model_participants)."""
    return own_model_files(wildcards, "optimisation/participants/{participant}/activations.csv")


def participant_frames_inputs(wildcards):
    """The model frames of the participants' own models (in the order of own_model_participants)."""
    return own_model_files(wildcards, "model/participants/{participant}/frames.csv")


def participant_anthropometrics_inputs(wildcards):
    """The anthropometrics of the participants' own models (in the order of own_model_participants)."""
    return own_model_files(wildcards, "model/participants/{participant}/anthropometrics.json")


def emg_params(wildcards):
    # Without the condition's model block: a condition's model settings rerun no EMG job.
    block = {k: v for k, v in cohort_config(wildcards.cohort).items() if k != "model"}
    return {"emg": config["emg"], "cohort": block}


def emg_tables_params(wildcards):
    return emg_params(wildcards) | {
        "active_muscles": model_of(wildcards.cohort)["active_muscles"],
        "fallback_key": f"cohorts.{wildcards.cohort}.anthropometrics_fallback",
        "own_models": own_model_participants(wildcards.cohort),
    }


FIGURES = [
    "fig3_objective_functions",
    "fig4_predicted_activations",
    "fig5_prediction_vs_emg",
    "figS1_kinematics_moment",
    "figS2_muscle_forces",
    "figS3_emg_quality",
    "figS4_metrics_heatmap",
] + (["figS5_solver_comparison"] if "slsqp" in config["methods"] else [])
# The section "The model against OpenSim" draws its figure only with a reference model.
if config["comparison"]["opensim_reference"]["file"]:
    FIGURES.append("fig_opensim_reference")


# The workflow's own files (not the working directory's): found from this file, in a clone or a module.
REPORT_NOTEBOOK = workflow.source_path("../../notebooks/report.py")


def report_inputs(wildcards):
    r = f"results/{wildcards.cohort}"
    return {
        "notebook": REPORT_NOTEBOOK,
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
        "cohort_predictions": f"{r}/comparison/cohort_predictions.csv",
        **opensim_reference_input(wildcards.cohort),
        **uncertainty.report_inputs(config, wildcards.cohort),
        **inference_targets(wildcards.cohort),
    } | ground_truth_input(wildcards.cohort)


def opensim_reference_input(cohort):
    """The run's model against the reference OpenSim model, when comparison.opensim_reference names one."""
    if not config["comparison"]["opensim_reference"]["file"]:
        return {}
    r = f"results/{cohort}/model/opensim_reference"
    return {
        "opensim_reference_geometry": f"{r}_geometry.csv",
        "opensim_reference_activations": f"{r}_activations.csv",
    }


def ground_truth_input(cohort):
    """A synthetic cohort's true activations, when its simulator stored them (the report shows recovery)."""
    c = cohort_config(cohort)
    truth = Path(c["raw_dir"]) / "ground_truth" / "activation.csv"
    return {"ground_truth": str(truth)} if c.get("synthetic") and truth.exists() else {}


def inference_targets(cohort):
    """The inference tables of a cohort (inference.enabled), {name: path}."""
    if not config["inference"]["enabled"]:
        return {}
    names = ["fit", "profile", "grid_solver", "out_of_sample", "out_of_sample_summary"]
    names += ["out_of_sample_tests", "ceiling", "ceiling_summary"]
    return {f"inference_{n}": f"results/{cohort}/inference/{n}.csv" for n in names}


def all_targets():
    targets = [f"report/{name}/conditions.html" for name in configured_cohorts() if conditions_of(name)]
    for cohort in cohort_names():
        targets += [
            f"results/{cohort}/emg/summary.csv",
            f"results/{cohort}/emg/qc.csv",
            f"results/{cohort}/emg/muscle_coverage.csv",
            f"results/{cohort}/emg/segmentation.csv",
            f"results/{cohort}/emg/anthropometrics.csv",
            f"results/{cohort}/model/frames.csv",
            f"results/{cohort}/optimisation/activations.csv",
            f"results/{cohort}/comparison/metrics.csv",
            f"report/{cohort}/index.html",
        ]
        targets += list(inference_targets(cohort).values())
        targets += expand(
            "results/{cohort}/emg/participants/{participant}/usable.ok",
            cohort=cohort,
            participant=participants(cohort),
        )
    return targets

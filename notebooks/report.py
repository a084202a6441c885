# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: elbowsim (Python 3)
#     language: python
#     name: elbowsim
# ---

# %%
# The elbowsim report. Executed by papermill from the `report_notebook` rule; every path and value comes
# in as a parameter; nbconvert hides these code cells in the rendered HTML.

# %% tags=["parameters"]
inputs: dict = {}
cohort: dict = {}
emg: dict = {}
model: dict = {}
criteria: list = []
methods: list = []
solvers: dict = {}
comparison: dict = {}
figures: dict = {}
raw_files: list = []
figure_dir: str = "figures"
root_dir: str = "."
report_dir: str = "."
captions: dict = {}  # figure name -> its caption (reStructuredText, workflow/report/<name>.rst)
workflow_version: str = "not given"

# %%
import json
from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd
from IPython.display import HTML, display

from elbowsim.compare.tables import MIN_CAPACITY_FRACTION
from elbowsim.optimise.criteria import criterion_from_config
from elbowsim.report import figures as fig_main
from elbowsim.report import supplementary as fig_supp
from elbowsim.report.cohort_text import (
    anthropometrics_html,
    assumed_anthropometrics,
    condition_html,
    coverage_from_summary,
    emg_coverage_html,
    export_calibration,
    own_models_html,
    plural,
    segmentation_html,
)
from elbowsim.report.recording_text import normalisation_of, normalised_unit, not_recorded, not_recorded_html
from elbowsim.report.content import (
    certification_summary,
    ground_truth_recovery,
    limitations_html,
    methods_html,
    model_scaling_html,
    provenance_html,
    repeated_measures_html,
)
from elbowsim.report.notebook import file_checksums, software_versions
from elbowsim.report.overview import summary_html
from elbowsim.report.page import CONTENTS_MARK, Outline, caption_html, figure_html
from elbowsim.report.readable import table_html
from elbowsim.report.style import apply_style, criterion_label, drop_empty_axes, save_figure, screen_png
from elbowsim.report.summaries import (
    certified_notes,
    cohort_metric_tables,
    cycle_counts,
    participant_metric_summary,
    qc_flag_table,
    segmentation_table,
    solver_tables,
    split_criteria_tests,
)

apply_style()
table = {name: pd.read_csv(path) for name, path in inputs.items() if path.endswith(".csv")}
solver_info = json.loads(Path(inputs["solver_info"]).read_text())
anthropometrics = json.loads(Path(inputs["anthropometrics"]).read_text())
figure_dir_path = Path(figure_dir)
figure_dir_path.mkdir(parents=True, exist_ok=True)
formats = list(figures.get("formats", ["png", "svg"]))
if "png" not in formats:
    formats.append("png")  # the workflow report links the PNGs
dpi = int(figures.get("dpi", 300))
compared_method = comparison.get("method", "global")
labels = [criterion_from_config(c).label for c in criteria]
activations = table["activations"]
# With participants' own models (their hand load, their condition, per-participant scaling) the figures show
# the cohort's prediction: the mean of the participants' own predictions (compare stage), not the cohort model.
cohort_predictions = table.get("cohort_predictions")
own_predictions = cohort_predictions is not None and bool((cohort_predictions["n_own_models"] > 0).any())
shown, shown_frames = (cohort_predictions, None) if own_predictions else (activations, table["frames"])
own_note = (f"The predictions are the mean over the {plural(int(cohort_predictions['n_participants'].max()), 'participant')} "
            "of the predictions of each one's own model (their own hand load, condition or scaling; "
            f"{plural(int(cohort_predictions['n_own_models'].max()), 'own model')}), the band ± their SD: never a model "
            "made for the cohort's mean that nobody performed." if own_predictions else "")
n_participants = int(table["summary"]["participant"].nunique())
predicted_muscles = list(dict.fromkeys(activations["muscle"].astype(str)))
coverage = table.get("muscle_coverage_table")
if coverage is None:  # results written before the EMG stage wrote muscle_coverage.csv
    coverage = coverage_from_summary(table["summary"], predicted_muscles)
segmentation = table.get("segmentation_table")
exports = export_calibration(raw_files, root=root_dir)
uncal = [f for f, is_uncal in exports.items() if is_uncal]
emg_n = table["cohort_summary"].groupby("muscle")["n_participants"].max() if "n_participants" in \
    table["cohort_summary"] else pd.Series(dtype=float)
single_participant = len(emg_n) > 0 and int(emg_n.max()) <= 1


outline = Outline()


def section(title, key):
    display(HTML(outline.h2(title, key)))


def subsection(title, key):
    display(HTML(outline.h3(title, key)))


def show(fig, name, *, note="", empty="nothing to show"):
    """Save the figure under its report name (results/: figures.formats at figures.dpi) and show it once on
    the page at screen resolution with its caption (workflow/report/<name>.rst, as Snakemake's report). A
    panel without data is left out and named in one line of text (``empty``: why)."""
    dropped = drop_empty_axes(fig)
    drawn = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    if not drawn:
        fig.text(0.5, 0.5, f"Nothing to show: {empty}", ha="center", va="center")
    saved = save_figure(fig, figure_dir_path / name, formats=formats, dpi=dpi)
    png = next((path for path in saved if path.suffix == ".png"), None)
    caption = caption_html(captions[name]) if name in captions else ""
    title = caption.split("</strong>")[0].split("<strong>")[-1].rstrip(". ") if "<strong>" in caption else name
    if drawn:
        extra = f"<p class='note'>{note}</p>" if note else ""
        if dropped:
            extra += (f"<p class='empty-panel'>Not drawn, {empty}: {', '.join(dropped)}.</p>")
        display(HTML(figure_html(f"fig-{name}", title, screen_png(fig, png, dpi), int(fig.get_figwidth() * 100),
                                 caption + extra)))
    else:
        display(HTML(f"<p class='empty-panel' id='fig-{name}'>{title}: not drawn, {empty}.</p>"))
    plt.close(fig)


def show_table(frame, caption, csv=None, **kwargs):
    """A table for people (elbowsim.report.readable): headers in words, one number format, long tables
    collapsed; ``csv``: the key of the results table it summarises, linked under the caption."""
    display(HTML(table_html(frame, caption, csv=inputs.get(csv) if csv else None, report_dir=report_dir,
                            root_dir=root_dir, **kwargs)))


# %%
title = f"elbowsim report: cohort {cohort['name']}"
banner = ("<p class='banner'><strong>SYNTHETIC DATA.</strong> This cohort was "
          "written by the project's simulator (see data/raw/demo/README.md); results show the pipeline "
          "working, not findings about people.</p>") if cohort.get("synthetic") else ""
display(HTML(f"<h1>{title}</h1>{banner}<p>{cohort.get('description', '')}</p>{condition_html(cohort)}"))
robustness_rows = table.get("uncertainty_robustness")
display(HTML(summary_html(
    cohort, n_used=n_participants, n_sheet=int(anthropometrics["n_participants"]),
    n_excluded=len(table["exclusions"]), criteria_labels=labels, claims=table["claims"],
    robustness=robustness_rows, metrics=table["metrics"], muscles=predicted_muscles, method=compared_method,
    links={"claims": "claims", "agreement": "agreement", "participants": "exclusions", "criteria": "methods",
           **({"robustness": "robustness"} if robustness_rows is not None else {})})))
display(HTML(CONTENTS_MARK))

# %%
section("Methods", "methods")
certification = certification_summary(activations, method="global")
certified = certified_notes(certification)
display(HTML(methods_html(cohort, emg, model, [criterion_label(c) for c in labels], methods, solvers, table["mvc"],
                          n_participants, certified,
                          uncal_exports=uncal, n_exports=len(exports), segmentation=segmentation)))
subsection("EMG per muscle", "coverage")
display(HTML(emg_coverage_html(coverage, predicted_muscles, n_participants)
             + not_recorded_html(cohort, predicted_muscles)))
show_table(coverage, "EMG per muscle: participants recorded, participants usable (in the means and metrics) "
           "and who has none; a muscle of the model with no EMG has n = 0.", csv="muscle_coverage_table")
subsection("Anthropometrics and scaling", "scaling")
assumed = (assumed_anthropometrics(table["anthropometrics_table"]) if "anthropometrics_table" in table
           else pd.DataFrame(columns=["participant"]))
display(HTML(model_scaling_html(anthropometrics, sorted(table["summary"]["participant"].astype(str).unique()),
                                table["exclusions"], n_assumed=int(assumed["participant"].nunique()))))
if "anthropometrics_table" in table:
    display(HTML(anthropometrics_html(table["anthropometrics_table"])))
    show_table(table["anthropometrics_table"], "Height and body mass per participant and where each value "
               f"came from (measured, or assumed by cohorts.{cohort['name']}.anthropometrics_fallback).",
               csv="anthropometrics_table")
plausibility = table.get("plausibility_table")
if plausibility is not None and plausibility["flagged"].astype(bool).any():
    limits = cohort["plausibility"]
    show_table(plausibility[plausibility["flagged"].astype(bool)],
               "Implausible height or body mass (flags, not refusals: the values are used as given): a BMI outside "
               f"{limits['bmi_min']:g}-{limits['bmi_max']:g} kg/m^2, or a value far from the cohort's "
               f"median (more than {limits['spread_z']:g} robust SDs), with the likely cause; check the "
               "participants sheet.", csv="plausibility_table")
people_sheet = pd.read_csv(Path(root_dir) / str(cohort["participants"]), dtype=str, keep_default_na=False)
display(HTML(own_models_html(people_sheet, float(model["anthropometrics"].get("hand_load_kg", 0.0)))))
subsection("Comparing the criteria across participants", "repeated-measures")
display(HTML(repeated_measures_html(comparison.get("repeated_measures", "friedman"), n_participants)))

# %%
section("Results", "results")
subsection("The criteria as functions of normalised force", "criteria")
show(fig_main.plot_objective_functions(), "fig3_objective_functions")

# %%
subsection("Predicted activations over the cycle", "predictions")
low_capacity = float(comparison.get("min_capacity_fraction", MIN_CAPACITY_FRACTION))
show(fig_main.plot_predicted_activations(shown, method="global", frames=shown_frames,
                                         low_capacity_fraction=low_capacity),
     "fig4_predicted_activations", note=own_note)

# %%
# The heading fits the data: one participant has no SD band.
subsection("Prediction against EMG (" + ("one participant's mean" if single_participant else "cohort mean ± SD")
           + ")", "prediction-vs-emg")
show(fig_main.plot_prediction_vs_emg(shown, table["cohort_summary"], method=compared_method,
                                     frames=shown_frames, low_capacity_fraction=low_capacity,
                                     emg_unit=normalised_unit(cohort),
                                     not_recorded=not_recorded(cohort, predicted_muscles),
                                     prediction_spread=own_predictions),
     "fig5_prediction_vs_emg",
     note=" ".join(n for n in ("One participant: the dashed line is that participant's mean over cycles; there is "
                               "no SD band." if single_participant else "", own_note) if n))

# %%
subsection("Agreement with EMG (cohort mean curves)", "agreement")
metrics = table["metrics"]
agreement, timing = cohort_metric_tables(metrics)
show_table(agreement,
           f"RMSE ({normalised_unit(cohort)}) and Pearson r with its 95 % CI between the predicted activation and the "
           f"cohort-mean EMG ({compared_method} optima). Frames where a muscle's active capacity is below "
           f"{100 * low_capacity:g} % of F0 are left out (its activation is nearly undetermined there). p treats "
           "frames as independent and is optimistic.", csv="metrics")
show_table(timing,
           f"Timing and shape: RMSE and r after shifting the EMG later by {1000 * cohort.get('emg_delay_s', 0):g} ms "
           "(electromechanical delay); the lag maximising the cross-correlation within "
           f"±{comparison.get('lag_search_s', 0.15):g} s (positive: the EMG leads; at the search limit: no maximum "
           "inside the search, the lag is at least this large); the Sprague-Geers combined error (magnitude and "
           "phase, 0 = identical curves); the note says why a value is missing.", csv="metrics")
show_table(participant_metric_summary(metrics), "Per-participant RMSE and r: mean and SD across participants "
           "(per muscle over the participants with its EMG; no SD for one participant).", csv="metrics")

# %%
subsection("Criteria compared across participants", "criteria-tests")
omnibus, pairwise = split_criteria_tests(table["criteria_tests"])
test_columns = [c for c in ("muscle", "metric", "test", "criterion_a", "criterion_b", "n_participants", "statistic",
                            "p_value", "p_holm", "note") if c in table["criteria_tests"]]
show_table(omnibus[[c for c in test_columns if c not in ("criterion_a", "criterion_b", "p_holm")]],
           "The omnibus repeated-measures test per muscle and metric.", csv="criteria_tests")
show_table(pairwise[test_columns], "Pairwise comparisons of the criteria with Holm-corrected p-values.",
           csv="criteria_tests")

# %%
subsection("The paper's claims, measured", "claims")
claims = table["claims"]
show_table(claims[["claim", "statement", "quantity", "value", "holds"]],
           "Each claim of the paper with the quantity measured here, our value and whether it holds "
           "(computed from the results tables).", csv="claims")

# %%
subsection("Certified global optimum against the paper's SLSQP", "solvers")
if len(table["solver_comparison"]) == 0:
    display(HTML("<p>The SLSQP replica was not run (add <code>slsqp</code> to <code>methods</code>).</p>"))
else:
    frames_table, gaps_table = solver_tables(table["solver_comparison"])
    show_table(frames_table, "Per criterion: frames compared, and on how many SLSQP (from its start point) failed, "
               "found a worse objective than the certified global optimum (by more than 1e-9), or a better one.",
               csv="solver_comparison")
    show_table(gaps_table, "Per criterion: the objective gaps (SLSQP minus global; objective units) and the "
               "activation differences between the two solutions.", csv="solver_comparison")
if len(table["claims_by_solver"]):
    by_solver = table["claims_by_solver"]
    show_table(by_solver[[c for c in ("claim", "statement", "holds_global", "holds_slsqp", "conclusion_changes")
                          if c in by_solver]],
               "The claims evaluated on SLSQP's solutions: does any conclusion change? (the values: the CSV)",
               csv="claims_by_solver")
show_table(certification, "Certified global optimum per criterion: frames solved, infeasible frames and the "
           "largest per-frame certified gap (a proven bound on the distance to the global optimum).",
           csv="activations")

# %%
subsection("The model against OpenSim", "opensim")
from elbowsim.report import opensim as versus_opensim

if "opensim_reference_geometry" not in inputs:
    display(HTML(versus_opensim.not_configured_html()))
else:
    ref_geometry, ref_activations = table["opensim_reference_geometry"], table["opensim_reference_activations"]
    ref_name = Path(comparison["opensim_reference"]["file"]).name
    display(HTML(
        f"<p>This run's model against the OpenSim model <code>{ref_name}</code> on the same task: the run's motion, "
        "active muscles and required moment, J1 (sum of squared activations) solved with the certified global "
        "method. The reference takes OpenSim's own active and passive fibre forces (rigid tendons, its force-velocity "
        "curve at the run's speeds) with one activation per muscle; the model its configured curves and "
        f"activation ({model.get('activation', 'shared')}). Values on the flexion half, every 10 deg; a muscle's "
        "moment arm is the F0-weighted mean of its heads'.</p><p>"
        + " ".join(versus_opensim.reference_sentences(ref_geometry, ref_activations)) + "</p>"))
    for part, arms in enumerate(versus_opensim.by_muscle_groups(versus_opensim.moment_arm_table(ref_geometry))):
        show_table(arms, f"Moment arms (mm; flexion positive) per muscle: this run's model, the OpenSim model {ref_name} "
                   "and their difference (model minus OpenSim)" + (" (continued)." if part else "."),
                   csv="opensim_reference_geometry")
    for part, acts in enumerate(versus_opensim.by_muscle_groups(versus_opensim.activation_table(ref_activations))):
        show_table(acts, f"J1 activations per muscle: this run's model, the OpenSim model {ref_name} (with its passive "
                   "fibre force) and their difference (model minus OpenSim)" + (" (continued)." if part else "."),
                   csv="opensim_reference_activations")
    show(versus_opensim.plot_reference_comparison(ref_geometry, ref_activations), "fig_opensim_reference",
         note=f"The OpenSim model: {ref_name}.")

# %%
section("Which criterion explains the EMG", "inference")
from elbowsim.report import inference as inf

if "inference_fit" not in inputs:
    display(HTML("<p>Not run: <code>inference.enabled</code> is false (docs/criteria-inference.md).</p>"))
else:
    display(HTML(
        "<p>The paper's question asked three more ways (docs/criteria-inference.md): the Hill coefficient k fitted "
        "to each participant's EMG over a grid of certified solves (one gain per participant shared by its muscles, "
        "so the ratios between muscles inform k and the EMG's normalisation does not); every criterion judged on "
        "participants it was not fitted to (leave one participant out); and the EMG-informed ceiling, the "
        "moment-consistent activations closest to the scaled EMG, calibrated on the other half of the "
        "participants.</p>"
        + inf.findings_html(table["inference_fit"], table["inference_out_of_sample_summary"],
                            table["inference_out_of_sample_tests"], table["inference_ceiling_summary"],
                            table["inference_grid_solver"], "triceps")))
    show(inf.plot_profile(table["inference_profile"], table["inference_fit"]), "figI1_k_profile")
    show_table(inf.fit_table(table["inference_fit"]), "The fitted k per participant and for the cohort: the "
               "interval (profile likelihood per participant, bootstrap over participants for the cohort; '<' or '+' "
               "where it reaches the end of the grid), the delay and the RMSE beside J1's.", csv="inference_fit")
for key in ("inference_out_of_sample_summary", "inference_ceiling_summary"):
    if key in inputs and "note" in table[key].columns:
        display(HTML(f"<p>{'Out of sample' if 'sample' in key else 'The ceiling'}: not computed, "
                     f"{table[key]['note'].iloc[0]}.</p>"))
if "inference_fit" in inputs and "note" not in table["inference_out_of_sample_summary"].columns:
    show_table(inf.out_of_sample_table(table["inference_out_of_sample_summary"]), "Out of sample: each participant "
               "predicted from a fit to the others; mean held-out RMSE and r per muscle and criterion, rank 1 = lowest "
               "RMSE.", csv="inference_out_of_sample_summary")
if "inference_fit" in inputs and "note" not in table["inference_ceiling_summary"].columns:
    show_table(inf.ceiling_table(table["inference_ceiling_summary"], table["inference_out_of_sample_summary"]),
               "The EMG-informed ceiling per recorded muscle beside the best criterion out of sample: how close any "
               "criterion could come with this model, and the gap.", csv="inference_ceiling_summary")

# %%
section("Supplementary figures", "supplementary")
show(fig_supp.plot_kinematics_and_moment(table["frames"]), "figS1_kinematics_moment")
show(fig_supp.plot_muscle_forces(activations, method="global"), "figS2_muscle_forces")
example = table["example_envelopes"]
participant = str(example["participant"].iloc[0])
show(fig_supp.plot_emg_quality(example, table["mvc"], participant=participant), "figS3_emg_quality")
show(fig_supp.plot_metrics_heatmap(metrics, level="cohort"), "figS4_metrics_heatmap")
if "slsqp" in set(activations["method"]):
    show(fig_supp.plot_solver_comparison(activations), "figS5_solver_comparison")

# %%
section("Parameter uncertainty and sensitivity", "uncertainty")
from elbowsim.report import uncertainty as unc

if "uncertainty_quantiles" not in inputs:
    display(HTML("<p>Not run: <code>uncertainty.enabled</code> is false, or the geometry comes from an OpenSim "
                 "model (<code>model.geometry.source: opensim</code>), whose parameters the uncertainty stage "
                 "does not sample (docs/uncertainty.md).</p>"))
else:
    bands = table["uncertainty_quantiles"]
    robustness = table["uncertainty_robustness"]
    sobol_table = table["uncertainty_sobol"]
    display(HTML(unc.uncertainty_intro_html(bands, robustness, sobol_table)))
    subsection("Bands of the parameter draws", "bands")
    show(unc.with_bands(fig_main.plot_predicted_activations(activations, method="global", frames=table["frames"],
                                                            low_capacity_fraction=low_capacity), bands,
                        list(unc.FIGURE_CRITERIA)), "figU1_predicted_activations_bands",
         note="Every criterion's quantiles: results/&lt;cohort&gt;/uncertainty/activations_quantiles.csv.")
    show(unc.with_bands(fig_main.plot_prediction_vs_emg(activations, table["cohort_summary"], method=compared_method,
                                                        frames=table["frames"], low_capacity_fraction=low_capacity,
                                                        emg_unit=normalised_unit(cohort),
                                                        not_recorded=not_recorded(cohort, predicted_muscles)),
                        bands, list(unc.FIGURE_CRITERIA)), "figU2_prediction_vs_emg_bands")
    show_table(unc.metrics_band_table(table["uncertainty_metrics_summary"]),
               "Agreement with the cohort-mean EMG over the draws: RMSE and Pearson r of the nominal model and "
               "the median and 5-95 % range over the draws.", csv="uncertainty_metrics_summary")
    subsection("Robustness of the claims", "robustness")
    show_table(unc.robustness_table(robustness),
               "Robustness of the paper's claims: in how many draws each claim holds (the same measurements as "
               "the claims table above, on each draw's certified solutions).", csv="uncertainty_robustness")
    if len(sobol_table):
        subsection("Sobol' sensitivity indices", "sobol")
        show(unc.plot_sobol_indices(sobol_table), "figU3_sobol_indices", empty="no EMG of this muscle to compare with")
        display(HTML(unc.sobol_summary_html(sobol_table)))
        show_table(unc.sobol_table(sobol_table), "Sobol' indices of every criterion, muscle and output beside the "
                   "widths of their confidence intervals; \"not resolved\" where an interval is wider than "
                   f"{unc.RESOLVED_WIDTH:g}.", csv="uncertainty_sobol")
    if "uncertainty_spm_curves" in inputs:
        subsection("SPM over the cycle", "spm")
        display(HTML("<p>" + unc.SPM_ADDS + "</p>"))
        show(unc.plot_spm(table["uncertainty_spm_curves"]), "figU4_spm",
             empty="no muscle has the EMG of enough participants for SPM")
        show_table(unc.spm_table(table["uncertainty_spm_clusters"]),
                   "Supra-threshold clusters per criterion and muscle: where in the cycle the EMG differs from "
                   "the prediction, the cluster's p-value and the direction.", csv="uncertainty_spm_clusters")

# %%
section("Data quality and exclusions", "quality")
subsection("Exclusions", "exclusions")
exclusions = table["exclusions"]
if len(exclusions):
    show_table(exclusions, "Participants excluded from the cohort results, with the reason.", csv="exclusions")
else:
    display(HTML("<p>No participant was excluded.</p>"))
subsection("Quality-control flags", "qc")
qc = table["qc"]
flagged = qc_flag_table(qc)
show_table(flagged, f"Quality-control flags raised ({len(flagged)} of {len(qc)} participant × trial × muscle "
           "rows); nothing was excluded silently.", csv="qc")
if segmentation is not None:
    subsection("Segmentation", "segmentation")
    display(HTML(segmentation_html(segmentation, float(emg.get("cycle_period_s", 0)))))
    show_table(segmentation_table(segmentation), "Segmentation per participant: method, cycle period and where it "
               "came from (events, configured, or estimated from the data).", csv="segmentation_table")
subsection("Cycles and MVC references", "cycles")
quality = emg.get("quality", {})
show_table(cycle_counts(qc), "Task cycles per muscle, summed over the usable participants: in the means "
           "(cycles used) and left out by the data-quality policy: flat or disconnected channel, clipped or stuck "
           "samples within reach, or more than "
           f"{100 * quality.get('max_filled_fraction', 0):g} % interpolated samples (dropped packets or empty cells).",
           csv="qc")
show_table(table["mvc"], ("Normalisation references (task peak: no MVC trial): envelope value, method and the "
                          "trial that gave it." if normalisation_of(cohort) == "task_peak" else
                          "MVC references: envelope value, method and the trial that gave it."), csv="mvc")

# %%
section("Limitations", "limitations")
display(HTML(limitations_html(cohort, emg, activations=shown, frames=table["frames"], model=model,
                              emg_muscles=list(table["cohort_summary"].dropna(subset=["mean"])["muscle"].unique()))))
if "ground_truth" in inputs:
    show_table(ground_truth_recovery(table["ground_truth"], table["cohort_summary"]),
               "Synthetic cohort only: the EMG chain's cohort-mean envelope (fraction of MVC) against the "
               "simulator's true activation, per muscle.", csv="ground_truth")

# %%
section("Provenance", "provenance")
# The workflow's version (tag or commit: elbowsim.workflow_version) above the library's and the tools'.
display(HTML(provenance_html({"elbowsim workflow": workflow_version, **software_versions()},
                             file_checksums(raw_files, root=root_dir))))

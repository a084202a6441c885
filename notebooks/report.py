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

# %%
import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import HTML, Image, display

from elbowsim.report import plotting
from elbowsim.optimise.criteria import criterion_from_config
from elbowsim.report.notebook import file_checksums, software_versions
from elbowsim.report.content import certification_summary, ground_truth_recovery, methods_html, provenance_html

plotting.apply_style()
pd.set_option("display.precision", 4)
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
n_participants = int(table["summary"]["participant"].nunique())


def show(fig, name):
    """Save the figure under its report name and show it once."""
    paths = plotting.save_figure(fig, figure_dir_path / name, formats=formats, dpi=dpi)
    png = next(p for p in paths if str(p).endswith(".png"))
    display(Image(filename=str(png), width=int(fig.get_figwidth() * 100)))
    plt.close(fig)


def show_table(frame, caption, collapsed=False, **kwargs):
    styled = frame.to_html(index=False, float_format=lambda x: f"{x:.4g}", na_rep="", **kwargs)
    if collapsed:
        display(HTML(f"<details><summary>{caption} ({len(frame)} rows)</summary>{styled}</details>"))
    else:
        display(HTML(f"<figure class='table'><figcaption>{caption}</figcaption>{styled}</figure>"))


# %%
title = f"elbowsim report: cohort {cohort['name']}"
banner = ("<p style='border:2px solid #D55E00;padding:0.5em'><strong>SYNTHETIC DATA.</strong> This cohort was "
          "written by the project's simulator (see data/raw/demo/README.md); results show the pipeline "
          "working, not findings about people.</p>") if cohort.get("synthetic") else ""
display(HTML(f"<h1>{title}</h1>{banner}<p>{cohort.get('description', '')}</p>"))

# %% [markdown]
# ## Methods

# %%
certification = certification_summary(activations, method="global")
certified = {r.criterion: f"{r.n_solved}/{r.n_frames} frames certified, largest gap {r.max_certified_gap:.1e}"
             for r in certification.itertuples()}
display(HTML(methods_html(cohort, emg, model, labels, methods, solvers, table["mvc"], n_participants, certified)))
display(HTML(
    f"<p>Anthropometrics used: cohort mean body mass {anthropometrics['body_mass_kg']:.2f} kg and height "
    f"{anthropometrics['height_m']:.3f} m over {anthropometrics['n_participants']} participants.</p>"))
rm = comparison.get("repeated_measures", "friedman")
why = ("Friedman's test with pairwise Wilcoxon signed-rank tests and Holm correction: the same participants are "
       "measured under every criterion (repeated measures), the metrics are bounded and skewed, and with "
       f"{n_participants} participants a rank test makes no normality assumption." if rm == "friedman" else
       "a linear mixed model (statsmodels MixedLM, metric ~ criterion, random intercept per participant): the same "
       "participants are measured under every criterion, and the model gives effect sizes with their uncertainty.")
display(HTML(f"<p>Criteria are compared across participants as a repeated-measures question by {why}</p>"))

# %% [markdown]
# ## Results
# ### Fig. 3 — the criteria as functions of normalised force

# %%
show(plotting.plot_objective_functions(), "fig3_objective_functions")

# %% [markdown]
# ### Fig. 4 — predicted activations over the cycle (certified global optima)

# %%
low_capacity = float(comparison.get("min_capacity_fraction", 0.05))
show(plotting.plot_predicted_activations(activations, method="global", frames=table["frames"],
                                         low_capacity_fraction=low_capacity),
     "fig4_predicted_activations")

# %% [markdown]
# ### Fig. 5 — prediction against EMG (cohort mean ± SD)

# %%
show(plotting.plot_prediction_vs_emg(activations, table["cohort_summary"], method=compared_method,
                                     frames=table["frames"], low_capacity_fraction=low_capacity),
     "fig5_prediction_vs_emg")

# %% [markdown]
# ### Agreement with EMG (cohort mean curves)

# %%
metrics = table["metrics"]
cohort_metrics = metrics[metrics["level"] == "cohort"]
columns = [c for c in ("muscle", "criterion", "rmse", "pearson_r", "r_ci_low", "r_ci_high", "p_value",
                       "rmse_delayed", "pearson_r_delayed", "lag_s", "lag_at_bound", "sg_combined", "note")
           if c in cohort_metrics]
show_table(cohort_metrics[columns].sort_values(["muscle", "criterion"]),
           "RMSE (fraction of MVC) and Pearson r with 95 % CI between predicted activation and cohort-mean EMG; "
           f"delayed columns after shifting the EMG by {1000 * cohort.get('emg_delay_s', 0):g} ms; lag_s maximises "
           f"the cross-correlation within ±{comparison.get('lag_search_s', 0.15):g} s (lag_at_bound: no maximum "
           "inside the search, the lag is at least this large). Frames where a muscle's active capacity is below "
           f"{100 * low_capacity:g} % of F0 are left out (its activation is nearly undetermined there). p-values "
           "treat frames as independent and are optimistic.")
per_participant = (metrics[metrics["level"] == "participant"].groupby(["muscle", "criterion"])[["rmse", "pearson_r"]]
                   .agg(["mean", "std"]).round(4))
per_participant.columns = [f"{a}_{b}" for a, b in per_participant.columns]
show_table(per_participant.reset_index(), "Per-participant RMSE and r: mean and SD across participants.")
tests = table["criteria_tests"]
pairwise = tests["criterion_b"].notna() & (tests["criterion_b"].astype(str) != "")
show_table(tests[~pairwise], "Criteria compared across participants (repeated measures): the omnibus test per "
           "muscle and metric.")
show_table(tests[pairwise], "Pairwise comparisons with Holm-corrected p-values (click to open)", collapsed=True)

# %% [markdown]
# ### The paper's claims, measured

# %%
claims = table["claims"]
show_table(claims[["claim", "statement", "quantity", "value", "holds"]],
           "Each claim of the paper with the quantity measured here, our value and whether it holds "
           "(computed from the results tables).")

# %% [markdown]
# ### Certified global optimum against the paper's SLSQP

# %%
if len(table["solver_comparison"]) == 0:
    display(HTML("<p>The SLSQP replica was not run (add <code>slsqp</code> to <code>methods</code>).</p>"))
else:
    show_table(table["solver_comparison"], "Per criterion: share of frames where SLSQP (from its start point) differs "
               "from the certified global optimum, and the objective gaps.")
if len(table["claims_by_solver"]):
    show_table(table["claims_by_solver"], "The claims evaluated on SLSQP's solutions: does any conclusion change?")
show_table(certification, "Certified global optimum per criterion: frames solved, infeasible frames and the "
           "largest per-frame certified gap (a proven bound on the distance to the global optimum).")

# %% [markdown]
# ## Supplementary figures

# %%
show(plotting.plot_kinematics_and_moment(table["frames"]), "figS1_kinematics_moment")
show(plotting.plot_muscle_forces(activations, method="global"), "figS2_muscle_forces")
example = table["example_envelopes"]
participant = str(example["participant"].iloc[0])
show(plotting.plot_emg_quality(example, table["mvc"], participant=participant), "figS3_emg_quality")
show(plotting.plot_metrics_heatmap(metrics, level="cohort"), "figS4_metrics_heatmap")
if "slsqp" in set(activations["method"]):
    show(plotting.plot_solver_comparison(activations), "figS5_solver_comparison")

# %% [markdown]
# ## Data quality and exclusions

# %%
exclusions = table["exclusions"]
if len(exclusions):
    show_table(exclusions, "Participants excluded from the cohort results, with the reason.")
else:
    display(HTML("<p>No participant was excluded.</p>"))
qc = table["qc"]
# Flag columns are the boolean ones (object dtype once excluded participants' rows are added).
flag_columns = [c for c in qc.columns
                if qc[c].notna().any() and qc[c].dropna().map(lambda x: isinstance(x, (bool, np.bool_))).all()]
flagged = qc[qc[flag_columns].fillna(False).astype(bool).any(axis=1)] if flag_columns else qc.iloc[0:0]
show_table(flagged if len(flagged) else qc.head(0), f"Quality-control flags raised ({len(flagged)} of {len(qc)} "
           "participant x trial x muscle rows); nothing was excluded silently.")
show_table(table["mvc"], "MVC references: envelope value, method and the trial that gave it.")

# %% [markdown]
# ## Limitations

# %%
fs = float(cohort["sampling_rate_hz"])
limits = [f"The EMG was sampled at {fs:g} Hz, below the ISEK/SENIAM recommendation of at least 1000 Hz for "
          f"surface EMG; the band-pass upper cut-off ({emg['bandpass']['high_hz']:g} Hz) is "
          f"{100 * emg['bandpass']['high_hz'] / (fs / 2):.0f} % of Nyquist and EMG power above it is aliased.",
          "The model is planar and quasi-static with a rigid tendon; brachialis is not in the default muscle set, "
          "so the flexor load is shared between biceps and brachioradialis only.",
          "Near full extension the model's biceps is stretched beyond its optimal length and its passive force "
          "(with the default geometry and parameters) exceeds the gravity moment, so the model predicts triceps "
          "activity where the external moment is zero; this drives the triceps rows of the comparison.",
          "Near full flexion brachioradialis has almost no active capacity (short fibres), so its predicted "
          "activation there is nearly undetermined (shaded in Figs. 4 and 5).",
          "Brachioradialis EMG is prone to crosstalk from the wrist extensors."]
if cohort.get("synthetic"):
    limits.insert(0, "The data are SYNTHETIC: simulated by the project's own demo simulator. Its true activations "
                     "are a physiologically shaped pattern (with co-contraction, antagonist bursts and per-participant "
                     "variation), deliberately NOT the model's prediction, so the agreement between model and EMG "
                     "here measures neither the pipeline's accuracy nor physiology, and the claims C1-C4 are shown "
                     "to exercise the machinery, not as findings. How well the EMG chain recovers the true "
                     "activation is shown in the table below.")
display(HTML("<ul>" + "".join(f"<li>{x}</li>" for x in limits) + "</ul>"))
if "ground_truth" in inputs:
    show_table(ground_truth_recovery(table["ground_truth"], table["cohort_summary"]),
               "Synthetic cohort only: the EMG chain's cohort-mean envelope (fraction of MVC) against the "
               "simulator's true activation, per muscle.")

# %% [markdown]
# ## Provenance

# %%
checksums = [{**row, "file": str(Path(row["file"]).relative_to(root_dir))} for row in file_checksums(raw_files)]
display(HTML(provenance_html(software_versions(), checksums)))

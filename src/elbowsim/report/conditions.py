"""The between-condition page: each condition's cohort prediction against its cohort EMG (one figure,
a panel per muscle, a colour per condition), the paired tests between conditions and links to each
condition's own report (figures, tables and claims of that condition)."""

from __future__ import annotations

import base64
import html
from collections.abc import Mapping, Sequence

import pandas as pd
from matplotlib.figure import Figure

from elbowsim.compare.out_of_sample import FITTED
from elbowsim.compare.tables import J1, hill_criterion, predicted_activation_table
from elbowsim.report.inference import fitted_label
from elbowsim.report.readable import table_html
from elbowsim.report.style import OKABE_ITO, criterion_label, new_figure, screen_png

FIGURE_CRITERIA = (hill_criterion(4), J1)
_LINES = {hill_criterion(4): "-", J1: ":"}


def condition_colours(conditions: Sequence[str]) -> dict[str, str]:
    palette = [c for name, c in OKABE_ITO.items() if name != "black"]
    return {c: palette[i % len(palette)] for i, c in enumerate(conditions)}


def plot_conditions(predictions: Mapping[str, pd.DataFrame], cohort_summaries: Mapping[str, pd.DataFrame], *,
                    method: str = "global", criteria: Sequence[str] = FIGURE_CRITERIA) -> Figure:
    """One panel per predicted muscle: per condition its cohort EMG (dashed) and its cohort prediction
    (the mean of the participants' own predictions) for ``criteria``; a muscle without EMG in any
    condition says so in its title."""
    conditions = list(predictions)
    colours = condition_colours(conditions)
    muscles = list(dict.fromkeys(next(iter(predictions.values()))["muscle"].astype(str)))
    fig, axes = new_figure(1, len(muscles), width=2.6 * len(muscles) + 2.6, height=2.8)
    for ax, muscle in zip(axes[0], muscles, strict=True):
        has_emg = False
        for condition in conditions:
            emg = cohort_summaries[condition]
            emg = emg[(emg["muscle"] == muscle) & emg["mean"].notna()].sort_values("time_s")
            if len(emg):
                has_emg = True
                ax.plot(emg["time_s"], emg["mean"], color=colours[condition], linestyle="--",
                        label=f"{condition}: EMG mean")
            for criterion in criteria:
                pred = predictions[condition]
                if criterion not in set(pred.loc[pred["method"] == method, "criterion"]):
                    continue
                wide = predicted_activation_table(pred, method=method, criterion=criterion, min_capacity_fraction=0.0)
                ax.plot(wide.index, wide[muscle], color=colours[condition], linestyle=_LINES.get(criterion, "-"),
                        label=f"{condition}: {criterion_label(criterion)}")
        ax.set_title(muscle if has_emg else f"{muscle} (no EMG)")
        ax.set_xlabel("Time (s)")
    axes[0, 0].set_ylabel("Activation / EMG (–)")
    seen: dict[str, object] = {}
    for ax in axes.ravel():
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(label, handle)
    fig.legend(list(seen.values()), list(seen.keys()), loc="outside right center")
    return fig


def conditions_page(cohort: str, conditions: Mapping[str, str], figure: Figure, predictions: pd.DataFrame,
                    tests: pd.DataFrame, *, csv_dir: str, report_dir: str,
                    out_of_condition: Mapping[str, pd.DataFrame] | None = None) -> str:
    """The page: ``conditions`` maps each condition to its condition cohort (its report is linked);
    ``out_of_condition`` the leave-one-condition-out ``summary`` and ``tests`` (with the inference stage)."""
    links = "".join(f"<li><a href='../{html.escape(c)}/index.html'>{html.escape(name)}</a>: figures, tables and "
                    "claims of this condition</li>" for name, c in conditions.items())
    png = base64.b64encode(screen_png(figure)).decode()
    ratio = predictions[predictions["muscle"] == "brachioradialis/biceps"]
    # With two conditions Friedman's row only points at the Wilcoxon row: left out of the page (kept in the CSV).
    shown = tests if len(conditions) > 2 else tests[tests["test"] != "friedman"]
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(cohort)}: conditions</title>"
             "</head><body>",
             f"<h1>{html.escape(cohort)}: the conditions compared</h1>",
             f"<p>{len(conditions)} conditions, each run as a cohort of its own (its trials, its model settings):</p>",
             f"<ul>{links}</ul>",
             "<h2>Each condition's prediction against its EMG</h2>",
             f"<figure><img alt='predictions and EMG per condition' src='data:image/png;base64,{png}'>"
             "<figcaption>Per muscle, each condition's cohort-mean EMG (dashed) and its cohort prediction: the mean "
             "over the condition's participants of the predictions of their own models.</figcaption></figure>",
             table_html(ratio, "Brachioradialis/biceps ratio of the cycle means, per condition and criterion: the "
                        "prediction and the cohort EMG.", csv=f"{csv_dir}/predictions.csv", report_dir=report_dir),
             "<h2>Between conditions, within participants</h2>",
             table_html(shown, "Paired comparisons of the conditions (the same participants in every condition; "
                        "participants missing a condition left out): per muscle and quantity (EMG cycle mean and "
                        "peak, the brachioradialis/biceps EMG ratio, each criterion's RMSE against the "
                        "participant's EMG). Estimate: median of the paired differences (b - a).",
                        csv=f"{csv_dir}/tests.csv", report_dir=report_dir),
             *(out_of_condition_html(out_of_condition, csv_dir=csv_dir, report_dir=report_dir)
               if out_of_condition is not None else []),
             "</body></html>"]
    return "\n".join(parts)


def out_of_condition_html(tables: Mapping[str, pd.DataFrame], *, csv_dir: str, report_dir: str) -> list[str]:
    """The section "Each condition predicted from the others": the held-out ranking in words, the table of
    held-out RMSE and r per condition, muscle and criterion, and the test of the criteria."""
    summary, tests = tables["summary"], tables["tests"]
    best = summary[summary["rmse_rank"] == 1]
    words = "; ".join(f"{html.escape(str(r['condition']))}, {html.escape(str(r['muscle']))}: "
                      f"{html.escape(fitted_label(r['criterion']))} ({r['rmse_mean']:.3f})" for _, r in best.iterrows())
    shown = pd.DataFrame({"held-out condition": summary["condition"], "muscle": summary["muscle"],
                          "criterion": summary["criterion"].map(fitted_label),
                          "participants": summary["n_participants"],
                          "held-out RMSE (mean)": summary["rmse_mean"], "SD": summary["rmse_sd"],
                          "held-out r (mean)": summary["pearson_r_mean"], "rank": summary["rmse_rank"]})
    return ["<h2>Each condition predicted from the others</h2>",
            "<p>Leave one condition out: every criterion's delay (and, for the fitted k, k itself) is fitted on "
            "the other conditions, and the held-out condition is predicted by its own model with each "
            "participant's gain from their other conditions, so no number of the prediction comes from the "
            f"condition predicted. The lowest held-out RMSE per condition and muscle: {words}. "
            f"'{fitted_label(FITTED)}' is the k fitted on the other conditions.</p>",
            table_html(shown, "Held-out RMSE and Pearson r (in the EMG's normalisation) per held-out condition, "
                       "muscle and criterion: the mean over the participants; rank 1 = lowest RMSE.",
                       csv=f"{csv_dir}/out_of_condition_summary.csv", report_dir=report_dir),
            table_html(tests, "The criteria compared on the held-out errors (each participant's RMSE and r "
                       "averaged over the held-out conditions), as the report's repeated-measures tests.",
                       csv=f"{csv_dir}/out_of_condition_tests.csv", report_dir=report_dir)]

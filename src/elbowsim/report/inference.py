"""The report's section "Which criterion explains the EMG": the profile figure, the out-of-sample and
ceiling tables and the sentences a reader can act on (docs/criteria-inference.md)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from elbowsim.compare.out_of_sample import FITTED
from elbowsim.report.style import criterion_label


def fitted_label(criterion: str) -> str:
    """A criterion for people: "fitted k" for the fitted family's k, else the criterion's label."""
    return "fitted k" if criterion == FITTED else criterion_label(criterion)


def plot_profile(profile: pd.DataFrame, fit: pd.DataFrame) -> plt.Figure:
    """RMSE against k: each participant (thin) and the cohort (thick), k-hat marked, J1's RMSE dashed."""
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    people = [p for p in profile["participant"].unique() if p != "all"]
    for pid in people:
        part = profile[profile["participant"] == pid]
        ax.plot(part["k"], part["rmse"], color="0.7", lw=0.8)
    cohort = profile[profile["participant"] == "all"]
    row = fit.set_index("participant").loc["all"]
    ax.plot(cohort["k"], cohort["rmse"], color="C0", lw=2.2, label="cohort (one k, a gain each)")
    ax.axvline(row["k_hat"], color="C0", ls=":", lw=1)
    ax.axvspan(row["k_low"], row["k_high"], color="C0", alpha=0.12, label="cohort k: 95 % bootstrap interval")
    if np.isfinite(row["rmse_j1"]):
        ax.axhline(row["rmse_j1"], color="C3", ls="--", lw=1.2, label="J1 (cohort, fitted the same way)")
    ax.set_xlabel("Hill coefficient k")
    ax.set_ylabel("RMSE of the fit (EMG units)")
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    return fig


def fit_table(fit: pd.DataFrame) -> pd.DataFrame:
    """The fit per participant and for the cohort, for people."""
    def interval(r: pd.Series) -> str:
        low = ("<" if r["k_interval_open_low"] else "") + f"{r['k_low']:.2f}"
        high = f"{r['k_high']:.2f}" + ("+" if r["k_interval_open_high"] else "")
        return f"{low} - {high}"

    return pd.DataFrame({
        "participant": fit["participant"].replace({"all": "cohort"}),
        "fitted k": fit["k_hat"].round(2),
        "interval of k": fit.apply(interval, axis=1),
        "delay (ms)": (1000 * fit["delay_s"]).round(0).astype(int).astype(str)
        + np.where(fit["delay_at_bound"], " (bound)", ""),
        "RMSE, fitted k": fit["rmse"],
        "RMSE, J1": fit["rmse_j1"],
    })


def out_of_sample_table(summary: pd.DataFrame) -> pd.DataFrame:
    return pd.DataFrame({
        "muscle": summary["muscle"],
        "criterion": summary["criterion"].map(fitted_label),
        "held-out RMSE (mean)": summary["rmse_mean"],
        "SD": summary["rmse_sd"],
        "held-out r (mean)": summary["pearson_r_mean"],
        "rank": summary["rmse_rank"],
    })


def ceiling_table(ceiling: pd.DataFrame, summary: pd.DataFrame) -> pd.DataFrame:
    """Per muscle with EMG: the ceiling's RMSE beside the best criterion's held-out RMSE, and the gap."""
    rows = []
    for _, r in ceiling[ceiling["has_emg"]].iterrows():
        part = summary[summary["muscle"] == r["muscle"]]
        best = part.loc[part["rmse_mean"].idxmin()] if len(part) else None
        rows.append({"muscle": r["muscle"], "ceiling RMSE": r["rmse_mean"], "ceiling r": r["pearson_r_mean"],
                     "best criterion (held out)": fitted_label(best["criterion"]) if best is not None else "",
                     "its RMSE": best["rmse_mean"] if best is not None else np.nan,
                     "gap to the ceiling": (best["rmse_mean"] - r["rmse_mean"]) if best is not None else np.nan,
                     "scale factor (mean)": r["scale_mean"], "delay (ms, mean)": 1000 * r["delay_s_mean"]})
    return pd.DataFrame(rows)


# Long: the section's sentences, one per finding, in reading order.
def findings_html(fit: pd.DataFrame, summary: pd.DataFrame, tests: pd.DataFrame, ceiling: pd.DataFrame,
                  grid: pd.DataFrame, antagonist: str | None) -> str:
    """What the section found, in words a reader can act on."""
    row = fit.set_index("participant").loc["all"]
    people = fit[fit["participant"] != "all"]
    open_people = int((people["k_interval_open_low"] | people["k_interval_open_high"]).sum())
    parts = [f"<p><strong>Fitted k.</strong> With one k and one delay for the cohort (a gain per participant), the "
             f"EMG is fitted best at k = {row['k_hat']:.2f} (95 % bootstrap interval {row['k_low']:.2f}-"
             f"{row['k_high']:.2f}), delay {1000 * row['delay_s']:.0f} ms"
             + (" (at the end of its range)" if row["delay_at_bound"] else "")
             + f"; RMSE {row['rmse']:.3g} against {row['rmse_j1']:.3g} for J1 fitted the same way. "
             f"Per participant k ranges {people['k_hat'].min():.2f}-{people['k_hat'].max():.2f}"]
    if open_people:
        parts.append(f"; for {open_people} of {len(people)} participants the interval reaches the end of the grid: "
                     "their EMG does not pin k down")
    parts.append(".</p>")
    if "note" in summary.columns:
        return "".join(parts)
    ranking = []
    for muscle, part in summary.groupby("muscle", sort=False):
        order = part.sort_values("rmse_mean")
        ranking.append(f"{muscle}: " + " &lt; ".join(f"{fitted_label(c)} ({v:.3g})" for c, v in
                                                   zip(order["criterion"], order["rmse_mean"], strict=True)))
    parts.append("<p><strong>Out of sample</strong> (each participant predicted from a fit to the others), mean "
                 "held-out RMSE per muscle, best first: " + "; ".join(ranking) + ".")
    omnibus = tests[(tests["metric"] == "rmse") & tests["test"].isin(["friedman", "mixedlm_lrt"])]
    if len(omnibus):
        sig = [str(m) for m, p in zip(omnibus["muscle"], omnibus["p_value"], strict=True) if np.isfinite(p) and p < 0.05]
        parts.append(" The criteria differ on the held-out errors (repeated-measures test, p &lt; 0.05) for "
                     + (", ".join(sig) if sig else "no muscle") + ".")
    parts.append("</p>")
    with_emg = ceiling[ceiling["has_emg"]] if "has_emg" in ceiling.columns else ceiling.iloc[0:0]
    if len(with_emg):
        gaps = []
        for _, r in with_emg.iterrows():
            best = summary[summary["muscle"] == r["muscle"]]["rmse_mean"].min()
            gaps.append((best - r["rmse_mean"], r["muscle"], r["rmse_mean"], best))
        worst = max(gaps)
        parts.append("<p><strong>The ceiling.</strong> The moment-consistent activations closest to the scaled EMG "
                     "reach RMSE " + ", ".join(f"{m} {c:.3g}" for _, m, c, _ in gaps)
                     + f"; the best criterion is furthest from it on {worst[1]} ({worst[3]:.3g} against "
                     f"{worst[2]:.3g}): the muscle the criteria miss most.")
        bound = with_emg[with_emg["scale_at_bound"]]["muscle"].tolist()
        if bound:
            parts.append(f" The scale factor of {', '.join(bound)} is at a bound of inference.ceiling.scale: the "
                         "bound, not the data, set it (e.g. with task-peak normalisation the EMG is not in fractions of "
                         "MVC; widen the bounds to see how far the ceiling moves).")
        if antagonist is not None and antagonist in set(ceiling["muscle"]):
            act = float(ceiling.loc[ceiling["muscle"] == antagonist, "mean_activation"].iloc[0])
            recorded = bool(ceiling.loc[ceiling["muscle"] == antagonist, "has_emg"].iloc[0])
            parts.append(f" The data demand a mean {antagonist} activation of {act:.3g}"
                         + ("" if recorded else f" ({antagonist} not recorded: its target is 0, this is the "
                            "least the moment needs)") + ".")
        parts.append("</p>")
    bad = grid[grid["status"] != "certified"]
    parts.append("<p>Every solve of the grid of k was certified.</p>" if bad.empty else
                 "<p><strong>Not certified:</strong> " + "; ".join(f"k = {k:g}: {s}" for k, s in
                                                                 zip(bad["k"], bad["status"], strict=True)) + ".</p>")
    return "".join(parts)

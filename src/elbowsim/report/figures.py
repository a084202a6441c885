"""The paper's figures: Fig. 3 (the criteria as functions of normalised force), Fig. 4 (predicted
activations) and Fig. 5 (predictions against EMG), with the low-capacity frames shaded."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from elbowsim.compare.tables import (
    J1,
    criterion_order,
    low_capacity_table,
    predicted_activation_table,
    predicted_table,
)
from elbowsim.optimise.criteria import HillLangmuir, SumSquaredActivation
from elbowsim.report.style import (
    CRITERION_COLOURS,
    EMG_COLOUR,
    LOW_CAPACITY_COLOUR,
    LOW_CAPACITY_FRACTION,
    UNDETERMINED_LABEL,
    criterion_colour,
    criterion_label,
    new_figure,
    require_table_columns,
    select_muscles,
)

# ------------------------------------------------------------------------------------------ Fig. 3

def plot_objective_functions(*, ks: Sequence[int] = (1, 2, 3, 4), half_saturation: float = 0.5,
                             n_points: int = 201) -> Figure:
    """Fig. 3: per-muscle cost against normalised force x = F/F0, corrected form beside the printed one.

    Left: J1's a² drawn with a = x, i.e. assuming F = F0 a (the legend says so), and the Hill-Langmuir occupancy
    G_k(x) = (x/h)^k / (1 + (x/h)^k), h = ``half_saturation``. Right: the paper's printed
    1 / (1 + (x/2)^k), which decreases with force. Every curve is computed by the criteria module's own
    ``objective`` (``SumSquaredActivation``, ``HillLangmuir`` with ``form`` corrected / as_printed), so
    the figure shows exactly what the optimiser minimises.
    """
    if not 0 < half_saturation <= 1:
        raise ValueError(f"half_saturation must be in (0, 1], got {half_saturation}")
    x = np.linspace(0.0, 1.0, n_points)
    fig, axes = new_figure(1, 2, width=7.0, height=3.0, sharey=True)
    titles = ("Corrected: Hill-Langmuir occupancy $G_k$", "As printed: $1/(1 + (F/2F_0)^k)$")
    j1 = SumSquaredActivation().muscle_cost(x)
    for ax, title, printed in zip(axes[0], titles, (False, True), strict=True):
        # J1 is a cost on activation; drawn against F/F0 it assumes F = F0 a (no passive force, full capacity).
        ax.plot(x, j1, color=CRITERION_COLOURS[J1], label="J1: $a^2$ (with $a = F/F_0$)")
        for k in ks:
            # The printed "2 F0" is F0 / h at the paper's h = 0.5 (see criteria.HillLangmuir).
            criterion = (HillLangmuir(k, 0.5, form="as_printed") if printed
                         else HillLangmuir(k, half_saturation, form="corrected"))
            ax.plot(x, criterion.muscle_cost(x), color=criterion_colour(f"hill_langmuir_k{k}"), label=f"k = {k}")
        ax.set_title(title)
        ax.set_xlabel("Normalised force $F/F_0$ (–)")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1.05)
    axes[0, 0].set_ylabel("Cost per muscle (–)")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right center")
    return fig


# ------------------------------------------------------------------------------------------ Fig. 4

def _runs(times: np.ndarray, mask: np.ndarray) -> list[tuple[float, float]]:
    """(start, end) of each run of consecutive True frames, widened by half a frame on each side."""
    if not mask.any():
        return []
    half = 0.5 * float(np.median(np.diff(times))) if len(times) > 1 else 0.5
    edges = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return [(float(times[a]) - half, float(times[b]) + half) for a, b in zip(starts, ends, strict=True)]


def _low_capacity(activations: pd.DataFrame, method: str, frames: pd.DataFrame | None,
                  fraction: float) -> pd.DataFrame:
    return low_capacity_table(activations, method=method, min_capacity_fraction=fraction, frames=frames)


def _shade(ax: Any, muscle: str, low: pd.DataFrame, fraction: float) -> None:
    """Shade the frames where ``muscle``'s activation is undetermined (active capacity below ``fraction``
    of F0); the lines leave a gap there."""
    mask = low[muscle] if muscle in low.columns else pd.Series(False, index=low.index)
    for i, (a, b) in enumerate(_runs(mask.index.to_numpy(dtype=float), mask.to_numpy(dtype=bool))):
        ax.axvspan(a, b, color=LOW_CAPACITY_COLOUR, linewidth=0, zorder=0,
                   label=UNDETERMINED_LABEL.format(percent=f"{100 * fraction:g}") if i == 0 else None)


def _figure_legend(fig: Figure, axes: np.ndarray) -> None:
    """One legend for the figure: every labelled artist of every panel, first occurrence of each label."""
    seen: dict[str, Any] = {}
    for ax in axes.ravel():
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(label, handle)
    fig.legend(list(seen.values()), list(seen.keys()), loc="outside right center")


def plot_predicted_activations(activations: pd.DataFrame, *, method: str = "global",
                               criteria: Sequence[str] | None = None,
                               muscles: Sequence[str] | None = None, frames: pd.DataFrame | None = None,
                               low_capacity_fraction: float = LOW_CAPACITY_FRACTION) -> Figure:
    """Fig. 4: predicted activation over the cycle, one panel per muscle, one line per criterion.

    Unsolved frames are gaps in the lines. So are the frames where the muscle's activation is undetermined,
    its active capacity below ``low_capacity_fraction`` of F0 (default: the metrics' threshold
    :data:`elbowsim.compare.tables.MIN_CAPACITY_FRACTION`; capacity from ``frames``, else recovered from the
    table, see :func:`~elbowsim.compare.tables.active_capacity_fraction`): there any activation is nearly
    optimal, so no value is drawn; those frames are shaded, and the metrics and claims leave them out too.
    """
    require_table_columns(activations, ("criterion", "method", "time_s", "muscle", "activation", "status"), "activations")
    names = criterion_order(activations.loc[activations["method"] == method, "criterion"].unique()) \
        if criteria is None else list(criteria)
    muscle_list = select_muscles(activations, muscles)
    low = _low_capacity(activations, method, frames, low_capacity_fraction)
    fig, axes = new_figure(1, len(muscle_list), width=2.6 * len(muscle_list) + 2.2, height=2.8)
    for name in names:
        # Undetermined activations are NaN (gaps), as the metrics leave them out.
        wide = predicted_activation_table(activations, method=method, criterion=name, frames=frames,
                                          min_capacity_fraction=low_capacity_fraction, low_capacity=low)
        for ax, muscle in zip(axes[0], muscle_list, strict=True):
            ax.plot(wide.index, wide[muscle], color=criterion_colour(name), label=criterion_label(name))
    for ax, muscle in zip(axes[0], muscle_list, strict=True):
        _shade(ax, muscle, low, low_capacity_fraction)
        ax.set_title(muscle)
        ax.set_xlabel("Time (s)")
    axes[0, 0].set_ylabel("Activation (–)")
    _figure_legend(fig, axes)
    return fig


# ------------------------------------------------------------------------------------------ Fig. 5

def emg_counts(cohort_summary: pd.DataFrame) -> dict[str, int]:
    """Per muscle of the cohort summary: participants in its mean, the largest ``n_participants`` over
    its frames (0 without a finite mean; without the column, 2: an old table, mean and SD drawn)."""
    counts = {}
    for muscle, rows in cohort_summary.groupby("muscle", sort=False):
        finite = rows["mean"].notna()
        if not finite.any():
            counts[str(muscle)] = 0
        elif "n_participants" in rows.columns:
            counts[str(muscle)] = int(rows.loc[finite, "n_participants"].max())
        else:
            counts[str(muscle)] = 2
    return counts


# Long: one panel per muscle with the EMG band, mean, predictions, shading and the axis limit.
def plot_prediction_vs_emg(activations: pd.DataFrame, cohort_summary: pd.DataFrame, *, method: str = "global",
                           criteria: Sequence[str] = ("hill_langmuir_k4", J1),
                           muscles: Sequence[str] | None = None, frames: pd.DataFrame | None = None,
                           low_capacity_fraction: float = LOW_CAPACITY_FRACTION,
                           emg_unit: str = "fraction of MVC", not_recorded: Sequence[str] = (),
                           prediction_spread: bool = False) -> Figure:
    """Fig. 5: cohort EMG mean +/- SD (``emg_unit``) with the predictions of ``criteria``, per muscle.

    Every predicted muscle has a panel (default ``muscles``: those of the activations); a muscle without
    EMG shows the predictions only and says "no EMG" in its title, so nothing is dropped silently. The SD
    band is drawn only where the mean holds >= 2 participants (``n_participants``); with one participant
    the line is that participant's mean and the legend says so. When the muscles' EMG comes from
    different numbers of participants, each title gives its n. Gaps and the shading of the frames where
    the activation is undetermined as in :func:`plot_predicted_activations`. With ``prediction_spread``
    (the activations are the mean of the participants' own predictions, with an ``sd`` column:
    :func:`~elbowsim.compare.own_models.cohort_prediction`) each prediction has a ± SD band.
    """
    require_table_columns(cohort_summary, ("time_s", "muscle", "mean", "sd"), "cohort summary")
    require_table_columns(activations, ("criterion", "method", "time_s", "muscle", "activation", "status"),
                          "activations")
    muscle_list = select_muscles(activations, muscles)
    counts = {m: emg_counts(cohort_summary).get(m, 0) for m in muscle_list}
    recorded = [n for n in counts.values() if n > 0]
    if not recorded:
        raise ValueError(f"the cohort summary has no EMG for any of the muscles {muscle_list}; check the "
                         "cohort's channel_map and the exclusions table")
    mean_label = "EMG mean" if max(recorded) > 1 else "EMG (one participant)"
    low = _low_capacity(activations, method, frames, low_capacity_fraction)
    shown = {"min_capacity_fraction": low_capacity_fraction, "frames": frames, "low_capacity": low}
    predictions = {name: predicted_activation_table(activations, method=method, criterion=name, **shown)
                   for name in criteria}
    spreads = ({name: predicted_table(activations, method=method, criterion=name, value="sd", **shown)
                for name in criteria} if prediction_spread and "sd" in activations.columns else {})
    fig, axes = new_figure(1, len(muscle_list), width=2.6 * len(muscle_list) + 2.4, height=2.8)
    for ax, muscle in zip(axes[0], muscle_list, strict=True):
        n = counts[muscle]
        if n:
            emg = cohort_summary[cohort_summary["muscle"] == muscle].sort_values("time_s")
            t, mean, sd = (emg[c].to_numpy(dtype=float) for c in ("time_s", "mean", "sd"))
            if n > 1:
                ax.fill_between(t, mean - sd, mean + sd, color=EMG_COLOUR, alpha=0.25, linewidth=0,
                                label="EMG ± SD")
            ax.plot(t, mean, color=EMG_COLOUR, linestyle="--", label=mean_label)
        for name, wide in predictions.items():
            if muscle not in wide.columns:
                raise ValueError(f"activations lack muscle {muscle!r} for criterion {name!r}")
            ax.plot(wide.index, wide[muscle], color=criterion_colour(name), label=criterion_label(name))
            if name in spreads:
                sd = spreads[name][muscle].reindex(wide.index).to_numpy(dtype=float)
                ax.fill_between(wide.index, wide[muscle] - sd, wide[muscle] + sd, color=criterion_colour(name),
                                alpha=0.15, linewidth=0, label=f"{criterion_label(name)} ± SD (participants)")
        _shade(ax, muscle, low, low_capacity_fraction)
        if not n:
            ax.set_title(f"{muscle} ({'not recorded' if muscle in not_recorded else 'no EMG'})")
        elif len(set(recorded)) > 1:
            ax.set_title(f"{muscle} (n = {n})")
        else:
            ax.set_title(muscle)
        ax.set_xlabel("Time (s)")
    label = f"Activation / EMG ({emg_unit})"
    axes[0, 0].set_ylabel(label if len(label) <= 36 else label.replace(" (", "\n(", 1))  # a long unit on 2 lines
    _figure_legend(fig, axes)
    return fig

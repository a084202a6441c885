"""The study's figures in one style, saved byte-stably.

Every ``plot_*`` function takes the tidy tables the pipeline writes and returns a matplotlib Figure;
:func:`save_figure` writes it as PNG/SVG/PDF with fixed metadata so re-running the pipeline does not
change the files. Call :func:`apply_style` once before plotting (the functions also use it).
"""

from __future__ import annotations

import datetime as _dt
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from elbowsim.compare.comparison import (
    J1,
    MIN_CAPACITY_FRACTION,
    criterion_order,
    low_capacity_table,
    predicted_activation_table,
    solved_rows,
)
from elbowsim.compare.comparison import (
    active_capacity_fraction as active_capacity_fraction,  # re-exported: the figures' capacity helper
)
from elbowsim.optimise.criteria import HillLangmuir, SumSquaredActivation

# Okabe & Ito (2008) colour-blind-safe palette.
OKABE_ITO = {
    "black": "#000000", "orange": "#E69F00", "sky_blue": "#56B4E9", "bluish_green": "#009E73",
    "yellow": "#F0E442", "blue": "#0072B2", "vermillion": "#D55E00", "reddish_purple": "#CC79A7",
}
CRITERION_COLOURS = {
    J1: OKABE_ITO["black"], "hill_langmuir_k1": OKABE_ITO["orange"], "hill_langmuir_k2": OKABE_ITO["sky_blue"],
    "hill_langmuir_k3": OKABE_ITO["bluish_green"], "hill_langmuir_k4": OKABE_ITO["vermillion"],
}
MUSCLE_COLOURS = {"biceps": OKABE_ITO["blue"], "brachioradialis": OKABE_ITO["orange"],
                  "triceps": OKABE_ITO["bluish_green"], "brachialis": OKABE_ITO["reddish_purple"]}
EMG_COLOUR = "#555555"
LOW_CAPACITY_COLOUR = "0.88"
# Frames where a muscle's active capacity is below this fraction of F0 are shaded in Figs. 4 and 5: there a
# force-based criterion (J2) can drive the activation to 1 for a few newtons, so the activation says little.
# The same constant as the metrics' and claims' determinacy threshold (comparison.MIN_CAPACITY_FRACTION):
# the shaded values are drawn but left out of every metric and claim.
LOW_CAPACITY_FRACTION = MIN_CAPACITY_FRACTION
# The y-axis is limited (and says so) only when the shaded frames reach beyond this many times the rest.
Y_LIMIT_FACTOR = 1.5
FORMATS = ("png", "svg", "pdf")

STYLE: dict[str, Any] = {
    "axes.prop_cycle": matplotlib.cycler(color=[OKABE_ITO[k] for k in (
        "black", "orange", "sky_blue", "bluish_green", "vermillion", "blue", "reddish_purple", "yellow")]),
    "font.size": 9, "axes.titlesize": 10, "axes.labelsize": 9, "xtick.labelsize": 8, "ytick.labelsize": 8,
    "legend.fontsize": 8, "legend.frameon": False, "figure.titlesize": 11,
    "lines.linewidth": 1.5, "axes.spines.top": False, "axes.spines.right": False,
    "axes.grid": True, "grid.alpha": 0.3, "grid.linewidth": 0.5,
    "figure.constrained_layout.use": True, "figure.dpi": 100, "savefig.dpi": 300,
    # Deterministic output: fixed SVG ids, text as paths (no font lookup), no PDF compression jitter.
    "svg.hashsalt": "elbowsim", "svg.fonttype": "path", "pdf.fonttype": 42,
    "image.cmap": "viridis",
}


def apply_style() -> None:
    """Set the study's matplotlib style (palette, font sizes, constrained layout, deterministic SVG)."""
    matplotlib.rcParams.update(STYLE)


def criterion_label(name: str) -> str:
    """Readable legend label of a criterion name."""
    if name == J1:
        return "J1 (sum a²)"
    if name.startswith("hill_langmuir_k"):
        return f"J2, k = {name.removeprefix('hill_langmuir_k')}"
    return name


def _short_label(name: str) -> str:
    """Compact tick label: J1 or k = n, so five criteria fit side by side without rotation."""
    if name == J1:
        return "J1"
    if name.startswith("hill_langmuir_k"):
        return f"k = {name.removeprefix('hill_langmuir_k')}"
    return name


def _colour(name: str) -> str | None:
    return CRITERION_COLOURS.get(name)


def _fixed_date() -> _dt.datetime | None:
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch is None or epoch == "":
        return None
    try:
        return _dt.datetime.fromtimestamp(int(epoch), tz=_dt.UTC)
    except ValueError:
        raise ValueError(f"SOURCE_DATE_EPOCH must be an integer number of seconds, got {epoch!r}; "
                         "unset it or set it to e.g. $(git log -1 --format=%ct)") from None


def _metadata(fmt: str) -> dict[str, Any]:
    date = _fixed_date()
    software = "elbowsim (matplotlib)"
    if fmt == "png":
        return {"Software": software}
    if fmt == "svg":
        return {"Creator": software, "Date": date.isoformat() if date else None}
    return {"Creator": software, "Producer": software, "CreationDate": date, "ModDate": None}


def validate_figures_config(section: Mapping[str, Any]) -> dict[str, Any]:
    """Check the ``figures`` config section: ``dpi`` (positive integer), ``formats`` (png, svg, pdf)."""
    if not isinstance(section, Mapping):
        raise ValueError(f"figures: must be a mapping, got {type(section).__name__}")
    dpi = section.get("dpi", 300)
    if isinstance(dpi, bool) or not isinstance(dpi, int) or dpi <= 0:
        raise ValueError(f"figures.dpi: must be a positive integer, got {dpi!r}")
    formats = section.get("formats", ["png", "svg"])
    if isinstance(formats, str) or not formats or any(f not in FORMATS for f in formats):
        raise ValueError(f"figures.formats: must be a non-empty list drawn from {list(FORMATS)}, got {formats!r}")
    return {"dpi": dpi, "formats": list(formats)}


def save_figure(fig: Figure, path_stem: str | Path, formats: Sequence[str] = ("png", "svg"),
                dpi: int = 300) -> list[Path]:
    """Write ``fig`` as ``path_stem.<fmt>`` for each format with fixed metadata; return the paths.

    No dates are embedded unless SOURCE_DATE_EPOCH is set (then that date is used), so two runs give
    byte-identical files.
    """
    settings = validate_figures_config({"dpi": dpi, "formats": list(formats)})
    stem = Path(path_stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = []
    with matplotlib.rc_context({"svg.hashsalt": STYLE["svg.hashsalt"], "svg.fonttype": "path"}):
        for fmt in settings["formats"]:
            path = stem.with_name(stem.name + "." + fmt)
            fig.savefig(path, format=fmt, dpi=settings["dpi"], metadata=_metadata(fmt))
            paths.append(path)
    return paths


def _new_figure(nrows: int, ncols: int, *, width: float, height: float, sharex: bool = True,
                sharey: bool = False) -> tuple[Figure, np.ndarray]:
    apply_style()
    # A bare Figure (not pyplot): no global figure registry to leak in loops, no GUI backend needed.
    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(nrows, ncols, sharex=sharex, sharey=sharey, squeeze=False)
    return fig, axes


def _muscles(table: pd.DataFrame, muscles: Sequence[str] | None) -> list[str]:
    present = list(dict.fromkeys(table["muscle"]))
    if muscles is None:
        return present
    missing = [m for m in muscles if m not in present]
    if missing:
        raise ValueError(f"muscles {missing} are not in the table (it has {present})")
    return list(muscles)


def _require(table: pd.DataFrame, columns: Sequence[str], name: str) -> None:
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise ValueError(f"{name} table lacks columns {missing}; it has {list(table.columns)}")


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
    fig, axes = _new_figure(1, 2, width=7.0, height=3.0, sharey=True)
    titles = ("Corrected: Hill-Langmuir occupancy $G_k$", "As printed: $1/(1 + (F/2F_0)^k)$")
    j1 = SumSquaredActivation().muscle_cost(x)
    for ax, title, printed in zip(axes[0], titles, (False, True), strict=True):
        # J1 is a cost on activation; drawn against F/F0 it assumes F = F0 a (no passive force, full capacity).
        ax.plot(x, j1, color=CRITERION_COLOURS[J1], label="J1: $a^2$ (with $a = F/F_0$)")
        for k in ks:
            # The printed "2 F0" is F0 / h at the paper's h = 0.5 (see criteria.HillLangmuir).
            criterion = (HillLangmuir(k, 0.5, form="as_printed") if printed
                         else HillLangmuir(k, half_saturation, form="corrected"))
            ax.plot(x, criterion.muscle_cost(x), color=_colour(f"hill_langmuir_k{k}"), label=f"k = {k}")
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


def _shade_and_limit(ax: Any, muscle: str, low: pd.DataFrame, fraction: float,
                     lines: Sequence[tuple[pd.Series, str | None]], other_top: float, limit_y: bool) -> None:
    """Shade the low-capacity frames of ``muscle``; if the lines reach far higher there than elsewhere,
    limit the y-axis to the rest and mark the points beyond it (a legend entry gives their maximum)."""
    mask = low[muscle] if muscle in low.columns else pd.Series(False, index=low.index)
    for i, (a, b) in enumerate(_runs(mask.index.to_numpy(dtype=float), mask.to_numpy(dtype=bool))):
        ax.axvspan(a, b, color=LOW_CAPACITY_COLOUR, linewidth=0, zorder=0,
                   label=f"active capacity < {100 * fraction:g} % of F0 (undetermined: not in metrics)"
                   if i == 0 else None)
    if not limit_y or not mask.any():
        return
    inside, outside = [other_top], [other_top]
    for series, _ in lines:
        m = mask.reindex(series.index, fill_value=False).to_numpy(dtype=bool)
        v = series.to_numpy(dtype=float)
        inside += list(v[m & np.isfinite(v)])
        outside += list(v[~m & np.isfinite(v)])
    top_in, top_out = float(np.nanmax(inside)), float(np.nanmax(outside))
    if not (top_out > 0 and top_in > Y_LIMIT_FACTOR * top_out):
        return
    limit = 1.15 * top_out
    bottom = min(0.0, ax.get_ylim()[0])
    ax.set_ylim(bottom, limit)
    for series, colour in lines:
        v = series.to_numpy(dtype=float)
        beyond = np.isfinite(v) & (v > limit)
        if beyond.any():
            ax.plot(series.index.to_numpy(dtype=float)[beyond], np.full(beyond.sum(), limit), linestyle="none",
                    marker="^", markersize=4, color=colour, clip_on=False)
    ax.plot([], [], linestyle="none", marker="^", markersize=4, color="0.3",
            label=f"{muscle}: y-axis cut at {limit:.2f}; values up to {top_in:.2f} (▲) in shaded frames")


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
                               low_capacity_fraction: float = LOW_CAPACITY_FRACTION,
                               limit_y: bool = True) -> Figure:
    """Fig. 4: predicted activation over the cycle, one panel per muscle, one line per criterion.

    Unsolved frames and ``zero_capacity`` rows (activation undetermined) are gaps in the lines. Frames
    where the muscle's active capacity is below ``low_capacity_fraction`` of F0 (default: the metrics'
    threshold :data:`elbowsim.compare.comparison.MIN_CAPACITY_FRACTION`) are drawn but shaded: the metrics and
    claims leave them out as undetermined (capacity
    from ``frames``, else recovered from the table, see :func:`active_capacity_fraction`). When the lines
    reach more than 1.5 times higher inside the shaded frames than elsewhere and ``limit_y``, the y-axis
    is limited to the rest, the points beyond it are marked ▲ at the top edge and the legend says so.
    """
    _require(activations, ("criterion", "method", "time_s", "muscle", "activation", "status"), "activations")
    names = criterion_order(activations.loc[activations["method"] == method, "criterion"].unique()) \
        if criteria is None else list(criteria)
    muscle_list = _muscles(activations, muscles)
    low = _low_capacity(activations, method, frames, low_capacity_fraction)
    fig, axes = _new_figure(1, len(muscle_list), width=2.6 * len(muscle_list) + 2.2, height=2.8)
    lines: dict[str, list[tuple[pd.Series, str | None]]] = {m: [] for m in muscle_list}
    for name in names:
        # Shaded (low-capacity) values are drawn, so the figure shows what the metrics leave out.
        wide = predicted_activation_table(activations, method=method, criterion=name, min_capacity_fraction=0.0)
        for ax, muscle in zip(axes[0], muscle_list, strict=True):
            ax.plot(wide.index, wide[muscle], color=_colour(name), label=criterion_label(name))
            lines[muscle].append((wide[muscle], _colour(name)))
    for ax, muscle in zip(axes[0], muscle_list, strict=True):
        _shade_and_limit(ax, muscle, low, low_capacity_fraction, lines[muscle], 0.0, limit_y)
        ax.set_title(muscle)
        ax.set_xlabel("Time (s)")
    axes[0, 0].set_ylabel("Activation (–)")
    _figure_legend(fig, axes)
    return fig


# ------------------------------------------------------------------------------------------ Fig. 5

def plot_prediction_vs_emg(activations: pd.DataFrame, cohort_summary: pd.DataFrame, *, method: str = "global",
                           criteria: Sequence[str] = ("hill_langmuir_k4", J1),
                           muscles: Sequence[str] | None = None, frames: pd.DataFrame | None = None,
                           low_capacity_fraction: float = LOW_CAPACITY_FRACTION,
                           limit_y: bool = True) -> Figure:
    """Fig. 5: cohort EMG mean +/- SD (fraction of MVC) with the predictions of ``criteria``, per muscle.

    Gaps, shading of low-capacity frames and the y-axis limit as in :func:`plot_predicted_activations`
    (the EMG band always stays inside the axis).
    """
    _require(cohort_summary, ("time_s", "muscle", "mean", "sd"), "cohort summary")
    muscle_list = _muscles(cohort_summary, muscles)
    low = _low_capacity(activations, method, frames, low_capacity_fraction)
    fig, axes = _new_figure(1, len(muscle_list), width=2.6 * len(muscle_list) + 2.4, height=2.8)
    for ax, muscle in zip(axes[0], muscle_list, strict=True):
        emg = cohort_summary[cohort_summary["muscle"] == muscle].sort_values("time_s")
        t, mean, sd = (emg[c].to_numpy(dtype=float) for c in ("time_s", "mean", "sd"))
        ax.fill_between(t, mean - sd, mean + sd, color=EMG_COLOUR, alpha=0.25, linewidth=0, label="EMG ± SD")
        ax.plot(t, mean, color=EMG_COLOUR, linestyle="--", label="EMG mean")
        lines = []
        for name in criteria:
            wide = predicted_activation_table(activations, method=method, criterion=name, min_capacity_fraction=0.0)
            if muscle not in wide.columns:
                raise ValueError(f"activations lack muscle {muscle!r} for criterion {name!r}")
            ax.plot(wide.index, wide[muscle], color=_colour(name), label=criterion_label(name))
            lines.append((wide[muscle], _colour(name)))
        emg_top = float(np.nanmax(mean + sd)) if len(mean) else 0.0
        _shade_and_limit(ax, muscle, low, low_capacity_fraction, lines, emg_top, limit_y)
        ax.set_title(muscle)
        ax.set_xlabel("Time (s)")
    axes[0, 0].set_ylabel("Activation / EMG (fraction of MVC)")
    _figure_legend(fig, axes)
    return fig


# ---------------------------------------------------------------------------------- supplementary

def plot_kinematics_and_moment(frames: pd.DataFrame) -> Figure:
    """Elbow angle and the moment the muscles must produce over the cycle (two stacked panels)."""
    _require(frames, ("time_s", "angle_deg", "required_moment_Nm"), "model frames")
    per_frame = frames.groupby("time_s", sort=True)[["angle_deg", "required_moment_Nm"]].first()
    fig, axes = _new_figure(2, 1, width=4.5, height=4.0)
    axes[0, 0].plot(per_frame.index, per_frame["angle_deg"], color=OKABE_ITO["blue"])
    axes[0, 0].set_ylabel("Elbow flexion angle (deg)")
    axes[1, 0].plot(per_frame.index, per_frame["required_moment_Nm"], color=OKABE_ITO["vermillion"])
    axes[1, 0].axhline(0.0, color="0.5", linewidth=0.8)
    axes[1, 0].set_ylabel("Required moment (Nm)")
    axes[1, 0].set_xlabel("Time (s)")
    return fig


def plot_muscle_forces(activations: pd.DataFrame, *, method: str = "global",
                       criteria: Sequence[str] | None = None, muscles: Sequence[str] | None = None) -> Figure:
    """Muscle force (N) over the cycle, one panel per muscle, one line per criterion (solved frames only)."""
    _require(activations, ("criterion", "method", "time_s", "muscle", "force_N", "status"), "activations")
    sel = activations[activations["method"] == method]
    names = criterion_order(sel["criterion"].unique()) if criteria is None else list(criteria)
    muscle_list = _muscles(sel, muscles)
    fig, axes = _new_figure(1, len(muscle_list), width=2.6 * len(muscle_list) + 1.4, height=2.8)
    for name in names:
        crit = sel[sel["criterion"] == name]
        if crit.empty:
            raise ValueError(f"activations have no rows for criterion {name!r} and method {method!r}")
        # Unsolved frames are gaps; a zero-capacity muscle keeps its (passive) force, which is determined.
        frame_ok = solved_rows(crit["status"]).groupby(crit["time_s"]).transform("all")
        force = crit["force_N"].astype(float).where(frame_ok)
        wide = crit.assign(force_N=force).pivot(index="time_s", columns="muscle", values="force_N").sort_index()
        for ax, muscle in zip(axes[0], muscle_list, strict=True):
            ax.plot(wide.index, wide[muscle], color=_colour(name), label=criterion_label(name))
    for ax, muscle in zip(axes[0], muscle_list, strict=True):
        ax.set_title(muscle)
        ax.set_xlabel("Time (s)")
    axes[0, 0].set_ylabel("Muscle force (N)")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right center")
    return fig


def plot_emg_quality(envelopes: pd.DataFrame, mvc: pd.DataFrame, *, participant: str,
                     trial: str | None = None, muscles: Sequence[str] | None = None,
                     time_window_s: tuple[float, float] | None = None) -> Figure:
    """One participant's trial: raw and band-passed EMG (left), RMS envelope with the MVC reference (right).

    One row per muscle. ``trial=None`` takes the participant's first trial; ``time_window_s`` limits the
    plotted span (a 20-s trial at 256 Hz makes a large SVG).
    """
    _require(envelopes, ("participant", "trial", "time_s", "muscle", "raw_mV", "filtered_mV", "envelope_mV"),
             "EMG envelopes")
    _require(mvc, ("participant", "muscle", "mvc_envelope_mV"), "MVC")
    sel = envelopes[envelopes["participant"].astype(str) == str(participant)]
    if sel.empty:
        raise ValueError(f"EMG envelopes have no rows for participant {participant!r}")
    trial = sel["trial"].iloc[0] if trial is None else trial
    sel = sel[sel["trial"] == trial]
    if sel.empty:
        raise ValueError(f"EMG envelopes have no trial {trial!r} for participant {participant!r}")
    if time_window_s is not None:
        start, end = time_window_s
        if not start < end:
            raise ValueError(f"time_window_s must be (start, end) with start < end, got {time_window_s}")
        sel = sel[(sel["time_s"] >= start) & (sel["time_s"] <= end)]
        if sel.empty:
            raise ValueError(f"no samples of trial {trial!r} fall inside time_window_s = {time_window_s}")
    muscle_list = _muscles(sel, muscles)
    refs = mvc[mvc["participant"].astype(str) == str(participant)].set_index("muscle")["mvc_envelope_mV"]
    fig, axes = _new_figure(len(muscle_list), 2, width=7.5, height=1.9 * len(muscle_list) + 0.6)
    for row, muscle in enumerate(muscle_list):
        m = sel[sel["muscle"] == muscle].sort_values("time_s")
        if muscle not in refs.index:
            raise ValueError(f"MVC table has no reference for participant {participant!r}, muscle {muscle!r}")
        left, right = axes[row, 0], axes[row, 1]
        left.plot(m["time_s"], m["raw_mV"], color="0.6", linewidth=0.6, label="raw")
        left.plot(m["time_s"], m["filtered_mV"], color=OKABE_ITO["blue"], linewidth=0.6, label="band-passed")
        right.plot(m["time_s"], m["envelope_mV"], color=OKABE_ITO["vermillion"], label="RMS envelope")
        right.axhline(float(refs[muscle]), color=OKABE_ITO["black"], linestyle=":", label="MVC reference")
        left.set_ylabel(f"{muscle}\nEMG (mV)")
        right.set_ylabel("Envelope (mV)")
    for ax in axes[-1]:
        ax.set_xlabel("Time (s)")
    axes[0, 0].set_title(f"Participant {participant}, trial {trial}: raw and filtered")
    axes[0, 1].set_title("RMS envelope and MVC reference")
    handles = [h for ax in axes[0] for h in ax.get_legend_handles_labels()[0]]
    labels = [lab for ax in axes[0] for lab in ax.get_legend_handles_labels()[1]]
    fig.legend(handles, labels, loc="outside lower center", ncols=4)
    return fig


def plot_metrics_heatmap(metrics: pd.DataFrame, *, level: str = "cohort", method: str | None = None) -> Figure:
    """RMSE and Pearson r as muscle x criterion heat maps (cohort rows, or the participant mean)."""
    _require(metrics, ("level", "muscle", "criterion", "rmse", "pearson_r"), "metrics")
    sel = metrics[metrics["level"] == level]
    if method is not None and "method" in sel.columns:
        sel = sel[sel["method"] == method]
    if sel.empty:
        raise ValueError(f"metrics have no rows with level {level!r}" + (f" and method {method!r}" if method else ""))
    names = criterion_order(sel["criterion"].unique())
    muscle_list = list(dict.fromkeys(sel["muscle"]))
    fig, axes = _new_figure(1, 2, width=8.0, height=0.6 * len(muscle_list) + 2.0, sharex=False, sharey=True)
    panels = (("rmse", "RMSE (fraction of MVC)", "viridis", None), ("pearson_r", "Pearson r (–)", "cividis", (-1, 1)))
    for ax, (column, title, cmap, limits) in zip(axes[0], panels, strict=True):
        grid = sel.pivot_table(index="muscle", columns="criterion", values=column, aggfunc="mean")
        grid = grid.reindex(index=muscle_list, columns=names)
        values = grid.to_numpy(dtype=float)
        vmin, vmax = limits if limits else (np.nanmin(values), np.nanmax(values))
        image = ax.imshow(values, cmap=cmap, vmin=vmin, vmax=vmax, aspect="auto")
        for (i, j), v in np.ndenumerate(values):
            shade = (v - vmin) / (vmax - vmin) if np.isfinite(v) and vmax > vmin else 0.0
            ax.text(j, i, "n/a" if not np.isfinite(v) else f"{v:.3f}", ha="center", va="center", fontsize=7,
                    color="black" if shade > 0.6 else "white")
        ax.set_xticks(range(len(names)), [_short_label(n) for n in names])
        ax.set_yticks(range(len(muscle_list)), muscle_list)
        ax.grid(False)
        ax.set_title(title)
        ax.set_xlabel("Criterion (J1 = sum a²; k = Hill coefficient of J2)")
        fig.colorbar(image, ax=ax, shrink=0.9, label=title)
    axes[0, 0].set_ylabel("Muscle")
    return fig


def plot_solver_comparison(activations: pd.DataFrame, *, criteria: Sequence[str] | None = None) -> Figure:
    """SLSQP against the certified global optimum: activations scatter (left), objective gap per frame (right)."""
    _require(activations, ("criterion", "method", "time_s", "muscle", "activation", "objective", "status"),
             "activations")
    names = criterion_order(activations["criterion"].unique()) if criteria is None else list(criteria)
    fig, axes = _new_figure(1, 2, width=8.0, height=3.2, sharex=False)
    scatter, gaps = axes[0]
    top = 0.0
    for name in names:
        sub = activations[activations["criterion"] == name]
        g = sub[sub["method"] == "global"].set_index(["time_s", "muscle"]).sort_index()
        s = sub[sub["method"] == "slsqp"].set_index(["time_s", "muscle"]).reindex(g.index)
        if g.empty or s["activation"].isna().all():
            raise ValueError(f"criterion {name!r} needs both 'global' and 'slsqp' rows for the solver comparison")
        scatter.scatter(g["activation"], s["activation"], s=6, color=_colour(name), label=criterion_label(name))
        top = max(top, float(np.nanmax(g["activation"])), float(np.nanmax(s["activation"])))
        frame_g = g.groupby(level="time_s")["objective"].first()
        frame_s = s.groupby(level="time_s")["objective"].first()
        gaps.plot(frame_g.index, frame_s - frame_g, color=_colour(name), label=criterion_label(name))
    limit = 1.05 * top if top > 0 else 1.0
    scatter.plot([0, limit], [0, limit], color="0.5", linewidth=0.8, linestyle=":", label="identity")
    scatter.set_xlim(0, limit)
    scatter.set_ylim(0, limit)
    scatter.set_xlabel("Global optimum activation (–)")
    scatter.set_ylabel("SLSQP activation (–)")
    scatter.set_title("Activations (all frames and muscles)")
    gaps.set_yscale("symlog", linthresh=1e-10)
    gaps.set_xlabel("Time (s)")
    gaps.set_ylabel("Objective gap, SLSQP − global (–)")
    gaps.set_title("Objective gap per frame")
    handles, labels = gaps.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right center")
    return fig

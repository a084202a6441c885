"""The study's figure style, labels and colours, and byte-stable saving.

Every ``plot_*`` function (:mod:`elbowsim.report.figures`, :mod:`elbowsim.report.supplementary`) takes
the tidy tables the pipeline writes and returns a matplotlib Figure; :func:`save_figure` writes it as
PNG/SVG/PDF with fixed metadata so re-running the pipeline does not change the files. Call
:func:`apply_style` once before plotting (the functions also use it).
"""

from __future__ import annotations

import datetime as _dt
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.layout_engine import PlaceHolderLayoutEngine

from elbowsim.compare.tables import J1, MIN_CAPACITY_FRACTION

OKABE_ITO = {
    "black": "#000000", "orange": "#E69F00", "sky_blue": "#56B4E9", "bluish_green": "#009E73",
    "yellow": "#F0E442", "blue": "#0072B2", "vermillion": "#D55E00", "reddish_purple": "#CC79A7",
}
CRITERION_COLOURS = {
    J1: OKABE_ITO["black"], "hill_langmuir_k1": OKABE_ITO["orange"], "hill_langmuir_k2": OKABE_ITO["sky_blue"],
    "hill_langmuir_k3": OKABE_ITO["bluish_green"], "hill_langmuir_k4": OKABE_ITO["vermillion"],
}
EMG_COLOUR = "#555555"
LOW_CAPACITY_COLOUR = "0.88"
# Frames where a muscle's active capacity is below this fraction of F0 are shaded in Figs. 4 and 5: there a
# force-based criterion (J2) can drive the activation to 1 for a few newtons, so the activation is nearly
# undetermined. The same constant as the metrics' and claims' determinacy threshold
# (compare.tables.MIN_CAPACITY_FRACTION): the shaded activations are not drawn (gaps), as no metric or claim
# uses them.
LOW_CAPACITY_FRACTION = MIN_CAPACITY_FRACTION
UNDETERMINED_LABEL = "active capacity < {percent} % of F0: activation undetermined, not drawn"
# The report page's figures: PNG at 1.5 x the displayed size (sharp on high-density screens), reduced to a
# palette of this many colours; the files in results/ keep figures.dpi and the SVG.
SCREEN_DPI = 150
SCREEN_COLOURS = 256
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


def short_label(name: str) -> str:
    """Compact tick label: J1 or k = n, so five criteria fit side by side without rotation."""
    if name == J1:
        return "J1"
    if name.startswith("hill_langmuir_k"):
        return f"k = {name.removeprefix('hill_langmuir_k')}"
    return name


def criterion_colour(name: str) -> str | None:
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


def save_figure(fig: Figure, path_stem: str | Path, formats: Sequence[str] = ("png", "svg"),
                dpi: int = 300) -> list[Path]:
    """Write ``fig`` as ``path_stem.<fmt>`` for each format with fixed metadata; return the paths.

    No dates are embedded unless SOURCE_DATE_EPOCH is set (then that date is used), so two runs give
    byte-identical files. Only :data:`FORMATS` have their metadata fixed here, so no other is written.
    The layout (constrained) is computed by the first format's draw and then frozen: every format shows
    the same layout, and the later draws do not solve it again (a third of a figure's draw). A figure
    saved is finished: draw nothing more on it.
    """
    if isinstance(formats, str) or not formats or any(f not in FORMATS for f in formats):
        raise ValueError(f"save_figure: formats must be a non-empty list drawn from {list(FORMATS)} (the ones "
                         f"written byte-stably), got {formats!r}")
    stem = Path(path_stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = []
    with matplotlib.rc_context({"svg.hashsalt": STYLE["svg.hashsalt"], "svg.fonttype": "path"}):
        for fmt in formats:
            path = stem.with_name(stem.name + "." + fmt)
            fig.savefig(path, format=fmt, dpi=dpi, metadata=_metadata(fmt))
            paths.append(path)
            if not isinstance(fig.get_layout_engine(), type(None) | PlaceHolderLayoutEngine):
                fig.set_layout_engine("none")
    return paths


def screen_png(fig: Figure, rendered: Path | None = None, rendered_dpi: float | None = None) -> bytes:
    """``fig`` as a compressed PNG for the report page (:data:`SCREEN_DPI`, a palette of
    :data:`SCREEN_COLOURS` colours, no metadata): the same bytes on every run. With ``rendered``, a PNG
    of ``fig`` that :func:`save_figure` wrote at ``rendered_dpi`` >= :data:`SCREEN_DPI`, that image is
    scaled down (Lanczos) instead of drawing the figure again."""
    import io

    from PIL import Image

    if rendered is not None and rendered_dpi is not None and rendered_dpi >= SCREEN_DPI:
        with Image.open(rendered) as big:
            width, height = (round(fig.get_figwidth() * SCREEN_DPI), round(fig.get_figheight() * SCREEN_DPI))
            image = big.convert("RGB").resize((width, height), Image.Resampling.LANCZOS)
    else:
        raw = io.BytesIO()
        fig.savefig(raw, format="png", dpi=SCREEN_DPI, metadata={"Software": None})
        image = Image.open(io.BytesIO(raw.getvalue())).convert("RGB")
    palette = image.quantize(colors=SCREEN_COLOURS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    out = io.BytesIO()
    palette.save(out, format="PNG", optimize=True)
    return out.getvalue()


def _shows_data(ax: Any) -> bool:
    """Whether ``ax`` draws any finite data value in data coordinates (reference lines such as axhline,
    spans and text do not count)."""
    for line in ax.lines:
        if line.get_transform().contains_branch(ax.transData):
            x, y = (np.asarray(v, dtype=float) for v in line.get_data())
            if np.any(np.isfinite(x) & np.isfinite(y)):
                return True
    for patch in ax.patches:
        if patch.get_transform().contains_branch(ax.transData) and hasattr(patch, "get_height"):
            if np.isfinite(patch.get_height()) and np.isfinite(patch.get_width()):
                return True
    for collection in ax.collections:
        if collection.get_transform().contains_branch(ax.transData):
            for path in collection.get_paths():
                if len(path.vertices) and np.isfinite(path.vertices).all(axis=1).any():
                    return True
            offsets = np.asarray(collection.get_offsets(), dtype=float)
            if offsets.size and not collection.get_paths() and np.isfinite(offsets).all(axis=1).any():
                return True
    return bool(ax.images)


def drop_empty_axes(fig: Figure) -> list[str]:
    """Remove every panel of ``fig`` that shows no data (colour bars aside); return their titles, for the
    one line of text the report prints instead of an empty frame."""
    dropped = []
    for ax in list(fig.axes):
        if ax.get_label() == "<colorbar>" or _shows_data(ax):
            continue
        dropped.append(ax.get_title() or ax.get_ylabel() or "a panel")
        ax.remove()
    return dropped


def new_figure(nrows: int, ncols: int, *, width: float, height: float, sharex: bool = True,
                sharey: bool = False) -> tuple[Figure, np.ndarray]:
    apply_style()
    # A bare Figure (not pyplot): no global figure registry to leak in loops, no GUI backend needed.
    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(nrows, ncols, sharex=sharex, sharey=sharey, squeeze=False)
    return fig, axes


def select_muscles(table: pd.DataFrame, muscles: Sequence[str] | None) -> list[str]:
    present = list(dict.fromkeys(table["muscle"]))
    if muscles is None:
        return present
    missing = [m for m in muscles if m not in present]
    if missing:
        raise ValueError(f"muscles {missing} are not in the table (it has {present})")
    return list(muscles)


def require_table_columns(table: pd.DataFrame, columns: Sequence[str], name: str) -> None:
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise ValueError(f"{name} table lacks columns {missing}; it has {list(table.columns)}")


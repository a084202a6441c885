"""Synthetic tables and figure-inspection helpers shared by the figure tests."""

from __future__ import annotations

from itertools import combinations

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.transforms import Bbox

matplotlib.use("Agg")

from elbowsim.compare.tables import J1  # noqa: E402

T = np.linspace(0.0, 2.0, 201)
MUSCLES = ["biceps", "brachioradialis", "triceps"]
CRITERIA = [J1] + [f"hill_langmuir_k{k}" for k in (1, 2, 3, 4)]


def activations(method_offsets: dict[str, float] | None = None) -> pd.DataFrame:
    offsets = method_offsets or {"global": 0.0, "slsqp": 0.002}
    rows = []
    for j, criterion in enumerate(CRITERIA):
        for i, muscle in enumerate(MUSCLES):
            for method, offset in offsets.items():
                a = 0.02 * (j + 1) * (i + 1) * np.sin(np.pi * T / 2) ** 2 + offset
                status = np.full(T.size, "optimal", dtype=object)
                status[100] = "infeasible" if method == "global" and j == 0 else "optimal"
                rows.append(pd.DataFrame({
                    "criterion": criterion, "method": method, "time_s": T, "muscle": muscle, "activation": a,
                    "force_N": 1000 * a, "normalised_force": a, "moment_Nm": 40 * a * (-1 if i == 2 else 1),
                    "status": status, "objective": 0.01 * (j + 1) + offset * 0.1, "certified_gap": 1e-10}))
    return pd.concat(rows, ignore_index=True)



def cohort_summary() -> pd.DataFrame:
    return pd.concat([pd.DataFrame({"time_s": T, "muscle": m, "mean": 0.05 * np.sin(np.pi * T / 2) ** 2,
                                    "sd": 0.01, "n_participants": 15}) for m in MUSCLES], ignore_index=True)



def data_axes(fig):
    """Axes that hold data (not colour bars)."""
    return [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]



def agg_renderer(fig):
    canvas = FigureCanvasAgg(fig)  # the library returns bare Figures; attach a raster canvas to measure
    canvas.draw()
    return canvas.get_renderer()



def shown_tick_labels(axis):
    """Tick labels drawn inside the view limits (matplotlib also keeps some just outside)."""
    lo, hi = sorted(axis.get_view_interval())
    span = hi - lo
    return [t.label1 for t in axis.get_major_ticks()
            if t.label1.get_visible() and lo - 1e-9 * span <= t.get_loc() <= hi + 1e-9 * span]



def text_boxes(fig, renderer):
    boxes = []
    for ax in data_axes(fig):
        texts = [ax.title, ax.xaxis.label, ax.yaxis.label]
        texts += shown_tick_labels(ax.xaxis) + shown_tick_labels(ax.yaxis)
        texts += ax.texts
        boxes += [(t.get_text(), t.get_window_extent(renderer)) for t in texts if t.get_text().strip()]
    return boxes



def assert_no_overlapping_text(fig):
    renderer = agg_renderer(fig)
    boxes = text_boxes(fig, renderer)
    for (a, box_a), (b, box_b) in combinations(boxes, 2):
        shrunk_a = Bbox.from_extents(box_a.x0 + 1, box_a.y0 + 1, box_a.x1 - 1, box_a.y1 - 1)
        assert not shrunk_a.overlaps(box_b), f"text {a!r} overlaps {b!r}"
    for legend in fig.legends:
        lbox = legend.get_window_extent(renderer)
        for ax in data_axes(fig):
            assert not lbox.overlaps(ax.get_window_extent(renderer)), "legend covers an axes"



def capacity_case() -> tuple[pd.DataFrame, pd.DataFrame]:
    """Brachioradialis with no capacity at 0.95-1.05 s and 2 % of F0 at 0.90-0.94 and 1.06-1.10 s, where
    k = 4 drives it to activation 1 (as on the real run). Statuses as solvers.solve writes them."""
    acts = activations({"global": 0.0})
    acts["status"] = "optimal"
    t = acts["time_s"].round(2)
    br = acts["muscle"] == "brachioradialis"
    zero = br & t.between(0.95, 1.05)
    near = br & (t.between(0.90, 0.94) | t.between(1.06, 1.10))
    acts.loc[zero, ["activation", "normalised_force", "force_N"]] = 0.0
    acts.loc[zero, "status"] = "zero_capacity"
    acts.loc[near & (acts["criterion"] == "hill_langmuir_k4"), "activation"] = 1.0
    capacity = np.where(zero, 0.0, np.where(near, 0.02, 1.0))
    acts["normalised_force"] = acts["activation"] * capacity
    acts["force_N"] = 1000 * acts["normalised_force"]
    frames = acts[acts["criterion"] == J1][["time_s", "muscle"]].copy()
    frames["active_capacity_N"] = 1000 * capacity[(acts["criterion"] == J1).to_numpy()]
    frames["max_isometric_force_N"] = 1000.0
    return acts, frames


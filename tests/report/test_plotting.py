"""Every figure has the expected axes, labels and lines; saved files are byte-stable."""

from __future__ import annotations

from itertools import combinations

import matplotlib
import numpy as np
import pandas as pd
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PolyCollection
from matplotlib.transforms import Bbox

matplotlib.use("Agg")

from elbowsim.compare import comparison as cmp  # noqa: E402
from elbowsim.report import plotting as pl  # noqa: E402

T = np.linspace(0.0, 2.0, 201)
MUSCLES = ["biceps", "brachioradialis", "triceps"]
CRITERIA = [cmp.J1] + [f"hill_langmuir_k{k}" for k in (1, 2, 3, 4)]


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


@pytest.fixture(scope="module")
def acts() -> pd.DataFrame:
    return activations()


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


def test_apply_style_sets_palette_and_deterministic_svg():
    pl.apply_style()
    colours = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    assert [c.upper() for c in colours[:5]] == ["#000000", "#E69F00", "#56B4E9", "#009E73", "#D55E00"]
    assert matplotlib.rcParams["svg.hashsalt"] == "elbowsim"
    assert matplotlib.rcParams["figure.constrained_layout.use"]


def test_objective_functions_figure_has_both_forms_with_the_right_curves():
    fig = pl.plot_objective_functions()
    corrected, printed = data_axes(fig)
    assert "Corrected" in corrected.get_title() and "printed" in printed.get_title()
    for ax in (corrected, printed):
        assert len(ax.get_lines()) == 5
        assert "F/F_0" in ax.get_xlabel() and "(–)" in ax.get_xlabel()
    assert "(–)" in corrected.get_ylabel()
    x = corrected.get_lines()[0].get_xdata()
    assert corrected.get_lines()[0].get_ydata() == pytest.approx(x**2)
    for k, line in zip((1, 2, 3, 4), corrected.get_lines()[1:], strict=True):
        y = line.get_ydata()
        assert y[np.argmin(np.abs(x - 0.5))] == pytest.approx(0.5)  # half-saturation at F0 / 2
        assert y[-1] == pytest.approx(2**k / (1 + 2**k))
        assert np.all(np.diff(y) >= 0)
    for k, line in zip((1, 2, 3, 4), printed.get_lines()[1:], strict=True):
        y = line.get_ydata()
        assert y[0] == pytest.approx(1.0) and y[-1] == pytest.approx(1 / (1 + 0.5**k))
        assert np.all(np.diff(y) <= 0)  # the printed form decreases with force
    assert len(fig.legends) == 1
    assert_no_overlapping_text(fig)


def test_predicted_activations_one_panel_per_muscle_one_line_per_criterion(acts):
    fig = pl.plot_predicted_activations(acts)
    axes = data_axes(fig)
    assert [ax.get_title() for ax in axes] == MUSCLES
    for ax in axes:
        assert len(ax.get_lines()) == len(CRITERIA)
        assert ax.get_xlabel() == "Time (s)"
    assert axes[0].get_ylabel() == "Activation (–)"
    j1_triceps = axes[2].get_lines()[0].get_ydata()
    expected = 0.02 * 3 * np.sin(np.pi * T / 2) ** 2
    assert np.isnan(j1_triceps[100])  # infeasible frame: a gap, not a number
    assert np.delete(j1_triceps, 100) == pytest.approx(np.delete(expected, 100))
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == [pl.criterion_label(c) for c in CRITERIA]
    assert_no_overlapping_text(fig)


def test_prediction_vs_emg_shows_band_mean_and_two_predictions(acts):
    fig = pl.plot_prediction_vs_emg(acts, cohort_summary())
    axes = data_axes(fig)
    assert len(axes) == 3
    for ax in axes:
        assert len(ax.get_lines()) == 3  # EMG mean, k = 4, J1
        bands = [c for c in ax.collections if isinstance(c, PolyCollection)]
        assert len(bands) == 1
        ys = bands[0].get_paths()[0].vertices[:, 1]
        assert ys.max() == pytest.approx(0.06) and ys.min() == pytest.approx(-0.01)
    assert "MVC" in axes[0].get_ylabel()
    assert [t.get_text() for t in fig.legends[0].get_texts()][2:] == ["J2, k = 4", "J1 (sum a²)"]
    assert_no_overlapping_text(fig)


def test_kinematics_and_moment_figure():
    frames = pd.DataFrame({"time_s": np.repeat(T, 3), "muscle": MUSCLES * T.size,
                           "angle_deg": np.repeat(65 - 65 * np.cos(np.pi * T), 3),
                           "required_moment_Nm": np.repeat(2.77 * np.sin(np.radians(65 - 65 * np.cos(np.pi * T))), 3)})
    fig = pl.plot_kinematics_and_moment(frames)
    angle, moment = data_axes(fig)
    assert "(deg)" in angle.get_ylabel() and "(Nm)" in moment.get_ylabel() and moment.get_xlabel() == "Time (s)"
    assert angle.get_lines()[0].get_ydata() == pytest.approx(65 - 65 * np.cos(np.pi * T))
    assert len(moment.get_lines()) == 2  # the moment and the zero line
    assert_no_overlapping_text(fig)


def test_muscle_forces_figure(acts):
    fig = pl.plot_muscle_forces(acts, method="slsqp")
    axes = data_axes(fig)
    assert len(axes) == 3 and axes[0].get_ylabel() == "Muscle force (N)"
    assert all(len(ax.get_lines()) == len(CRITERIA) for ax in axes)
    k4_biceps = axes[0].get_lines()[-1].get_ydata()
    assert k4_biceps == pytest.approx(1000 * (0.1 * np.sin(np.pi * T / 2) ** 2 + 0.002))
    assert_no_overlapping_text(fig)


def test_emg_quality_figure_shows_raw_filtered_envelope_and_mvc():
    t = np.arange(0, 4, 1 / 256)
    rng = np.random.default_rng(0)
    env = pd.concat([pd.DataFrame({"participant": "P01", "trial": "flexion", "time_s": t, "muscle": m,
                                   "raw_mV": 3 + rng.normal(0, 0.1, t.size), "filtered_mV": rng.normal(0, 0.1, t.size),
                                   "envelope_mV": np.full(t.size, 0.1), "normalised": 0.5}) for m in MUSCLES])
    mvc = pd.DataFrame({"participant": "P01", "muscle": MUSCLES, "mvc_envelope_mV": [0.2, 0.3, 0.4],
                        "method": "plateau", "trial_file": "mvc.csv"})
    fig = pl.plot_emg_quality(env, mvc, participant="P01")
    axes = data_axes(fig)
    assert len(axes) == 6
    for row, muscle in enumerate(MUSCLES):
        left, right = axes[2 * row], axes[2 * row + 1]
        assert len(left.get_lines()) == 2 and len(right.get_lines()) == 2
        assert muscle in left.get_ylabel() and "(mV)" in left.get_ylabel() and "(mV)" in right.get_ylabel()
        mvc_line = right.get_lines()[1].get_ydata()
        assert mvc_line == pytest.approx([0.2, 0.3, 0.4][row] * np.ones(len(mvc_line)))
    assert axes[-1].get_xlabel() == "Time (s)"
    assert_no_overlapping_text(fig)
    with pytest.raises(ValueError, match="no rows for participant 'P99'"):
        pl.plot_emg_quality(env, mvc, participant="P99")
    window = data_axes(pl.plot_emg_quality(env, mvc, participant="P01", time_window_s=(1.0, 2.0)))
    shown = window[0].get_lines()[0].get_xdata()
    assert shown.min() >= 1.0 and shown.max() <= 2.0 and len(shown) == 257


def test_metrics_heatmap_cells_hold_the_metric_values():
    rows = [{"level": "cohort", "participant": "all", "muscle": m, "criterion": c, "method": "global",
             "rmse": 0.01 * (i + 1) + 0.001 * j, "pearson_r": 0.9 - 0.1 * j}
            for i, m in enumerate(MUSCLES) for j, c in enumerate(CRITERIA)]
    fig = pl.plot_metrics_heatmap(pd.DataFrame(rows))
    rmse_ax, r_ax = data_axes(fig)
    assert len(fig.axes) == 4  # two heat maps, two colour bars
    grid = rmse_ax.images[0].get_array()
    assert grid.shape == (3, 5)
    assert grid[2, 4] == pytest.approx(0.034) and grid[0, 0] == pytest.approx(0.01)
    assert r_ax.images[0].get_array()[1, 3] == pytest.approx(0.6)
    assert [t.get_text() for t in rmse_ax.get_yticklabels()] == MUSCLES
    assert len(rmse_ax.texts) == 15 and rmse_ax.texts[-1].get_text() == "0.034"
    assert "RMSE" in rmse_ax.get_title() and "r" in r_ax.get_title()
    assert_no_overlapping_text(fig)


def test_solver_comparison_figure(acts):
    fig = pl.plot_solver_comparison(acts)
    scatter, gaps = data_axes(fig)
    assert len(scatter.collections) == len(CRITERIA)
    assert len(gaps.get_lines()) == len(CRITERIA)
    assert "Global" in scatter.get_xlabel() and "SLSQP" in scatter.get_ylabel()
    assert gaps.get_lines()[0].get_ydata() == pytest.approx(np.full(T.size, 0.0002))
    assert_no_overlapping_text(fig)


def test_save_figure_is_byte_identical_across_runs(tmp_path, monkeypatch, acts):
    monkeypatch.delenv("SOURCE_DATE_EPOCH", raising=False)
    contents = []
    for run in ("a", "b"):
        fig = pl.plot_prediction_vs_emg(acts, cohort_summary())
        paths = pl.save_figure(fig, tmp_path / run / "fig5", formats=("png", "svg", "pdf"), dpi=100)
        assert [p.suffix for p in paths] == [".png", ".svg", ".pdf"]
        contents.append([p.read_bytes() for p in paths])
    assert contents[0] == contents[1]
    png, svg, _ = contents[0]
    assert png.startswith(b"\x89PNG") and b"<svg" in svg
    assert b"<dc:date>" not in svg


def test_save_figure_honours_source_date_epoch(tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    (svg,) = pl.save_figure(pl.plot_objective_functions(), tmp_path / "fig3", formats=("svg",), dpi=72)
    assert b"<dc:date>2023-11-14T22:13:20+00:00</dc:date>" in svg.read_bytes()


def test_save_figure_and_figures_config_refuse_bad_settings(tmp_path):
    fig = pl.plot_objective_functions()
    with pytest.raises(ValueError, match=r"figures\.formats"):
        pl.save_figure(fig, tmp_path / "x", formats=("jpg",))
    with pytest.raises(ValueError, match=r"figures\.dpi: must be a positive integer, got 0"):
        pl.validate_figures_config({"dpi": 0, "formats": ["png"]})
    assert pl.validate_figures_config({"dpi": 300, "formats": ["png", "svg"]}) == {"dpi": 300,
                                                                                   "formats": ["png", "svg"]}


# ------------------------------------------------------------- zero / near-zero capacity (real statuses)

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
    frames = acts[acts["criterion"] == cmp.J1][["time_s", "muscle"]].copy()
    frames["active_capacity_N"] = 1000 * capacity[(acts["criterion"] == cmp.J1).to_numpy()]
    frames["max_isometric_force_N"] = 1000.0
    return acts, frames


def test_zero_capacity_rows_are_gaps_and_low_capacity_frames_are_shaded():
    acts, frames = capacity_case()
    for kwargs in ({"frames": frames}, {}):  # capacity from the frames table, or recovered from the criteria
        fig = pl.plot_predicted_activations(acts, **kwargs)
        brachio = data_axes(fig)[1]
        k4 = brachio.get_lines()[len(CRITERIA) - 1].get_ydata()  # criterion lines come first
        t = np.round(T, 2)
        assert np.all(np.isnan(k4[(t >= 0.95) & (t <= 1.05)]))   # undetermined: gaps, not 0
        assert np.all(np.isfinite(k4[(t < 0.95) | (t > 1.05)]))
        spans = brachio.patches
        assert len(spans) == 1                                    # one run 0.90-1.10 s
        x0, x1 = spans[0].get_x(), spans[0].get_x() + spans[0].get_width()
        assert x0 == pytest.approx(0.895) and x1 == pytest.approx(1.105)
        assert not data_axes(fig)[0].patches                     # biceps has full capacity
        labels = [t.get_text() for t in fig.legends[0].get_texts()]
        assert any(lab.startswith("active capacity < 5 % of F0") and "not in metrics" in lab for lab in labels)
        assert_no_overlapping_text(fig)


def test_y_axis_is_limited_to_the_rest_and_says_so():
    acts, frames = capacity_case()
    fig = pl.plot_predicted_activations(acts, frames=frames)
    brachio = data_axes(fig)[1]
    outside = 0.02 * 5 * 2 * 1.0  # k = 4 brachioradialis peak away from the shaded frames (sin^2 <= 1)
    top = brachio.get_ylim()[1]
    assert top < 0.5 and top >= outside                          # 1.0 no longer sets the axis
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    note = [lab for lab in labels if lab.startswith("brachioradialis: y-axis cut")]
    assert note and "values up to 1.00" in note[0]
    markers = [ln for ln in brachio.get_lines() if ln.get_marker() == "^" and len(ln.get_xdata())]
    assert markers and np.allclose(markers[0].get_ydata(), top)  # every clipped point is marked
    assert len(markers[0].get_xdata()) == 10
    free = pl.plot_predicted_activations(acts, frames=frames, limit_y=False)
    assert data_axes(free)[1].get_ylim()[1] >= 1.0
    fig5 = pl.plot_prediction_vs_emg(acts, cohort_summary(), frames=frames)
    assert data_axes(fig5)[1].get_ylim()[1] < 0.5
    assert any(t.get_text().startswith("brachioradialis: y-axis cut") for t in fig5.legends[0].get_texts())
    assert_no_overlapping_text(fig5)


def test_capacity_is_recovered_from_the_criteria_without_the_frames_table():
    acts, frames = capacity_case()
    recovered = pl.active_capacity_fraction(acts).to_numpy()
    exact = pl.active_capacity_fraction(acts, frames=frames).to_numpy()
    known = np.isfinite(recovered)
    # Unidentifiable only where every criterion gives the same activation (here a = 0 at t = 0 and 2 s).
    assert (~known).sum() == 6
    assert recovered[known] == pytest.approx(exact[known], abs=1e-9)


def test_objective_functions_figure_shows_the_criteria_closed_forms():
    from elbowsim.optimise.criteria import HillLangmuir, SumSquaredActivation

    fig = pl.plot_objective_functions(half_saturation=0.4)
    corrected, printed = data_axes(fig)
    x = corrected.get_lines()[0].get_xdata()
    assert corrected.get_lines()[0].get_ydata() == pytest.approx(x**2)
    assert SumSquaredActivation().muscle_cost(x) == pytest.approx(x**2)
    for k, line in zip((1, 2, 3, 4), corrected.get_lines()[1:], strict=True):
        closed = (x / 0.4) ** k / (1 + (x / 0.4) ** k)
        assert line.get_ydata() == pytest.approx(closed)
        assert HillLangmuir(k, 0.4).muscle_cost(x) == pytest.approx(closed)
        assert line.get_ydata()[np.argmin(np.abs(x - 0.4))] == pytest.approx(0.5)
    for k, line in zip((1, 2, 3, 4), printed.get_lines()[1:], strict=True):
        assert line.get_ydata() == pytest.approx(1 / (1 + (x / 2) ** k))


def test_plots_share_the_metrics_capacity_threshold_and_fig3_states_a_equals_force():
    import inspect

    assert pl.LOW_CAPACITY_FRACTION == cmp.MIN_CAPACITY_FRACTION
    for fn in (pl.plot_predicted_activations, pl.plot_prediction_vs_emg):
        default = inspect.signature(fn).parameters["low_capacity_fraction"].default
        assert default == cmp.MIN_CAPACITY_FRACTION
    fig = pl.plot_objective_functions()
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels[0] == "J1: $a^2$ (with $a = F/F_0$)"

"""The supplementary figures have the expected axes, labels and values."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from elbowsim.report.supplementary import (
    plot_emg_quality,
    plot_kinematics_and_moment,
    plot_metrics_heatmap,
    plot_muscle_forces,
    plot_solver_comparison,
)
from tests.report.helpers import CRITERIA, MUSCLES, T, assert_no_overlapping_text, data_axes


def test_kinematics_and_moment_figure():
    frames = pd.DataFrame({"time_s": np.repeat(T, 3), "muscle": MUSCLES * T.size,
                           "angle_deg": np.repeat(65 - 65 * np.cos(np.pi * T), 3),
                           "required_moment_Nm": np.repeat(2.77 * np.sin(np.radians(65 - 65 * np.cos(np.pi * T))), 3)})
    fig = plot_kinematics_and_moment(frames)
    angle, moment = data_axes(fig)
    assert "(deg)" in angle.get_ylabel() and "(Nm)" in moment.get_ylabel() and moment.get_xlabel() == "Time (s)"
    assert angle.get_lines()[0].get_ydata() == pytest.approx(65 - 65 * np.cos(np.pi * T))
    assert len(moment.get_lines()) == 2  # the moment and the zero line
    assert_no_overlapping_text(fig)



def test_muscle_forces_figure(acts):
    fig = plot_muscle_forces(acts, method="slsqp")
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
    fig = plot_emg_quality(env, mvc, participant="P01")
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
        plot_emg_quality(env, mvc, participant="P99")
    window = data_axes(plot_emg_quality(env, mvc, participant="P01", time_window_s=(1.0, 2.0)))
    shown = window[0].get_lines()[0].get_xdata()
    assert shown.min() >= 1.0 and shown.max() <= 2.0 and len(shown) == 257



def test_metrics_heatmap_cells_hold_the_metric_values():
    rows = [{"level": "cohort", "participant": "all", "muscle": m, "criterion": c, "method": "global",
             "rmse": 0.01 * (i + 1) + 0.001 * j, "pearson_r": 0.9 - 0.1 * j}
            for i, m in enumerate(MUSCLES) for j, c in enumerate(CRITERIA)]
    fig = plot_metrics_heatmap(pd.DataFrame(rows))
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
    fig = plot_solver_comparison(acts)
    scatter, gaps = data_axes(fig)
    assert len(scatter.collections) == len(CRITERIA)
    assert len(gaps.get_lines()) == len(CRITERIA)
    assert "Global" in scatter.get_xlabel() and "SLSQP" in scatter.get_ylabel()
    assert gaps.get_lines()[0].get_ydata() == pytest.approx(np.full(T.size, 0.0002))
    assert_no_overlapping_text(fig)


"""The figure style and byte-stable saving."""

from __future__ import annotations

import matplotlib
import pytest

from elbowsim.report.figures import plot_objective_functions, plot_prediction_vs_emg
from elbowsim.report.style import apply_style, save_figure
from tests.report.helpers import cohort_summary


def test_apply_style_sets_palette_and_deterministic_svg():
    apply_style()
    colours = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    assert [c.upper() for c in colours[:5]] == ["#000000", "#E69F00", "#56B4E9", "#009E73", "#D55E00"]
    assert matplotlib.rcParams["svg.hashsalt"] == "elbowsim"
    assert matplotlib.rcParams["figure.constrained_layout.use"]



def test_save_figure_is_byte_identical_across_runs(tmp_path, monkeypatch, acts):
    monkeypatch.delenv("SOURCE_DATE_EPOCH", raising=False)
    contents = []
    for run in ("a", "b"):
        fig = plot_prediction_vs_emg(acts, cohort_summary())
        paths = save_figure(fig, tmp_path / run / "fig5", formats=("png", "svg", "pdf"), dpi=100)
        assert [p.suffix for p in paths] == [".png", ".svg", ".pdf"]
        contents.append([p.read_bytes() for p in paths])
    assert contents[0] == contents[1]
    png, svg, _ = contents[0]
    assert png.startswith(b"\x89PNG") and b"<svg" in svg
    assert b"<dc:date>" not in svg



def test_save_figure_honours_source_date_epoch(tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    (svg,) = save_figure(plot_objective_functions(), tmp_path / "fig3", formats=("svg",), dpi=72)
    assert b"<dc:date>2023-11-14T22:13:20+00:00</dc:date>" in svg.read_bytes()



def test_save_figure_refuses_formats_it_cannot_write_byte_stably(tmp_path):
    fig = plot_objective_functions()
    for bad in (("jpg",), ("png", "tiff"), ()):
        with pytest.raises(ValueError, match=r"save_figure: formats must be .*\['png', 'svg', 'pdf'\]"):
            save_figure(fig, tmp_path / "x", formats=bad)
    assert not list(tmp_path.iterdir())  # nothing half-written


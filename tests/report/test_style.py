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



def test_every_format_has_the_first_draws_layout_and_the_screen_image_is_the_saved_png_scaled(tmp_path, acts):
    import io

    import numpy as np
    from matplotlib.layout_engine import ConstrainedLayoutEngine, PlaceHolderLayoutEngine
    from PIL import Image, ImageFilter

    from elbowsim.report.style import SCREEN_DPI, screen_png

    apply_style()
    reference = plot_prediction_vs_emg(acts, cohort_summary())
    reference.savefig(io.BytesIO(), format="png", dpi=300)  # one draw's constrained layout, as the first format's
    expected = [ax.get_position().bounds for ax in reference.axes]
    fig = plot_prediction_vs_emg(acts, cohort_summary())
    paths = save_figure(fig, tmp_path / "fig5", formats=("png", "svg"), dpi=300)
    # Frozen after the first format (a placeholder that keeps the positions): the svg solved no new layout.
    assert isinstance(fig.get_layout_engine(), PlaceHolderLayoutEngine)
    assert isinstance(reference.get_layout_engine(), ConstrainedLayoutEngine)
    np.testing.assert_allclose([ax.get_position().bounds for ax in fig.axes], expected, atol=1e-12)
    scaled = Image.open(io.BytesIO(screen_png(fig, paths[0], 300))).convert("RGB")
    drawn = Image.open(io.BytesIO(screen_png(reference))).convert("RGB")
    width, height = round(fig.get_figwidth() * SCREEN_DPI), round(fig.get_figheight() * SCREEN_DPI)
    assert scaled.size == drawn.size == (width, height)
    # The same picture: a scaled 300-dpi image differs from one drawn at 150 dpi only in anti-aliasing
    # and in line widths rounded to other pixels (measured: correlation 0.958 of the blurred darkness).
    def ink(image: Image.Image) -> np.ndarray:  # darkness, blurred over 2 px: the picture, not its anti-aliasing
        return 255.0 - np.asarray(image.convert("L").filter(ImageFilter.GaussianBlur(2)), dtype=float)

    def correlation(a: Image.Image, b: Image.Image) -> float:
        return float(np.corrcoef(ink(a).ravel(), ink(b).ravel())[0, 1])

    assert correlation(scaled, drawn) > 0.9
    # A figure drawn with another layout would not match: shift one axes and compare.
    fig.axes[0].set_position([0.5, 0.5, 0.3, 0.3])
    fig.savefig(tmp_path / "moved.png", dpi=300)
    moved = Image.open(io.BytesIO(screen_png(fig, tmp_path / "moved.png", 300))).convert("RGB")
    assert correlation(moved, drawn) < 0.8

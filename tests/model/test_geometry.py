"""Muscle geometry: Pigeon polynomials, L_mt consistency with r, and the user geometry table."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import quad

from elbowsim.model.geometry import GeometryTable, GeometryTableError, pigeon_moment_arm_m, pigeon_mt_length_m

# Pigeon, Yahia & Feldman (1996) coefficients (mm, theta in degrees), as in config/config.yaml.
PIGEON = {
    "biceps": [14.660, 4.5322, 1.8047, -2.9883, 0.0, 0.0],
    "brachialis": [5.5492, 2.3080, 2.3425, -2.0530, 0.0, 0.0],
    "brachioradialis": [19.490, 1.6681, 10.084, -6.5171, 0.0, 0.0],
    "triceps": [-23.287, -3.0284, 12.886, -19.092, 13.277, -3.5171],
}
MT_AT_0 = {"biceps": 0.421, "brachialis": 0.146, "brachioradialis": 0.331, "triceps": 0.167}


def published_moment_arm_mm(c, th):
    """The published formula written out term by term, independently of the module's polyval."""
    return (c[0] + c[1] * 1e-1 * th + c[2] * 1e-3 * th**2 + c[3] * 1e-5 * th**3 + c[4] * 1e-7 * th**4
            + c[5] * 1e-9 * th**5)


@pytest.mark.parametrize("muscle", list(PIGEON))
def test_moment_arms_equal_the_pigeon_polynomials(muscle):
    angles = np.array([0.0, 45.0, 90.0, 130.0])
    expected_m = np.array([published_moment_arm_mm(PIGEON[muscle], th) for th in angles]) * 1e-3
    np.testing.assert_allclose(pigeon_moment_arm_m(angles, PIGEON[muscle]), expected_m, rtol=1e-12, atol=0)


def test_moment_arm_magnitudes_and_signs():
    # Hand-evaluated: biceps at 90 deg = 14.66 + 40.7898 + 14.61807 - 21.784707 = 48.283 mm.
    assert pigeon_moment_arm_m(90.0, PIGEON["biceps"]) == pytest.approx(0.048283, abs=1e-6)
    th = np.linspace(0, 140, 281)
    for flexor in ("biceps", "brachialis", "brachioradialis"):
        assert np.all(pigeon_moment_arm_m(th, PIGEON[flexor]) > 0)
    assert np.all(pigeon_moment_arm_m(th, PIGEON["triceps"]) < 0)


@pytest.mark.parametrize("muscle", list(PIGEON))
def test_mt_length_derivative_is_minus_moment_arm(muscle):
    c, L0 = PIGEON[muscle], MT_AT_0[muscle]
    th = np.array([5.0, 30.0, 60.0, 90.0, 120.0, 135.0])
    h = 1e-3  # deg
    dL_dth_rad = (pigeon_mt_length_m(th + h, c, L0) - pigeon_mt_length_m(th - h, c, L0)) / np.radians(2 * h)
    np.testing.assert_allclose(dL_dth_rad, -pigeon_moment_arm_m(th, c), rtol=1e-6, atol=1e-9)
    assert pigeon_mt_length_m(0.0, c, L0) == pytest.approx(L0, abs=1e-15)


@pytest.mark.parametrize("muscle", list(PIGEON))
def test_mt_length_equals_quadrature_of_moment_arm(muscle):
    c, L0 = PIGEON[muscle], MT_AT_0[muscle]
    for th in (45.0, 90.0, 130.0):
        integral_mm_deg, _ = quad(lambda x, c=c: published_moment_arm_mm(c, x), 0.0, th)
        expected = L0 - integral_mm_deg * math.pi / 180 * 1e-3
        assert pigeon_mt_length_m(th, c, L0) == pytest.approx(expected, abs=1e-12)


def test_pigeon_refuses_wrong_coefficient_count():
    with pytest.raises(ValueError, match="6 finite numbers"):
        pigeon_moment_arm_m(10.0, [1.0, 2.0])


def write_pigeon_table(path, step_deg=1.0, lo=0.0, hi=140.0, muscles=("biceps", "brachioradialis", "triceps"),
                       arm_scale=1.0):
    angles = np.arange(lo, hi + step_deg / 2, step_deg)
    rows = []
    for m in muscles:
        for th in angles:
            rows.append({"angle_deg": th, "muscle": m,
                         "moment_arm_m": arm_scale * published_moment_arm_mm(PIGEON[m], th) * 1e-3,
                         "mt_length_m": float(pigeon_mt_length_m(th, PIGEON[m], MT_AT_0[m]))})
    pd.DataFrame(rows).sample(frac=1.0, random_state=1).to_csv(path, index=False)  # unsorted on purpose
    return path


def test_table_interpolates_between_rows(tmp_path):
    table = GeometryTable.from_csv(write_pigeon_table(tmp_path / "geom.csv", step_deg=1.0))
    th = np.array([0.0, 12.3, 67.5, 129.9, 140.0])
    for m in ("biceps", "triceps"):
        # Linear interpolation error <= h^2/8 max|r''| <= 0.026/8 mm for 1-deg rows (triceps): below 4 um;
        # nearest-row lookup would be off by up to 0.25 mm.
        np.testing.assert_allclose(table.moment_arm_m(m, th), pigeon_moment_arm_m(th, PIGEON[m]), atol=4e-6)
        np.testing.assert_allclose(table.mt_length_m(m, th), pigeon_mt_length_m(th, PIGEON[m], MT_AT_0[m]),
                                   atol=1e-6)
    # Exactly at a node the table value is returned unchanged.
    assert table.moment_arm_m("biceps", np.array([90.0]))[0] == pytest.approx(
        published_moment_arm_mm(PIGEON["biceps"], 90.0) * 1e-3, abs=1e-15)
    # Midway between two nodes it is their mean (linear interpolation).
    expected = 0.5 * (published_moment_arm_mm(PIGEON["biceps"], 30.0) + published_moment_arm_mm(PIGEON["biceps"], 31.0))
    assert table.moment_arm_m("biceps", np.array([30.5]))[0] == pytest.approx(expected * 1e-3, abs=1e-15)


def test_table_refuses_angles_outside_its_range(tmp_path):
    path = write_pigeon_table(tmp_path / "short.csv", lo=0.0, hi=90.0)
    table = GeometryTable.from_csv(path)
    with pytest.raises(GeometryTableError) as info:
        table.moment_arm_m("biceps", np.array([10.0, 95.0]))
    message = str(info.value)
    assert str(path) in message and "0-90 deg" in message and "95" in message
    with pytest.raises(GeometryTableError, match="0-90 deg"):
        table.mt_length_m("triceps", np.array([-1.0]))


def test_table_refuses_unknown_muscle(tmp_path):
    table = GeometryTable.from_csv(write_pigeon_table(tmp_path / "g.csv", muscles=("biceps",)))
    with pytest.raises(GeometryTableError, match="no rows for muscle 'triceps'"):
        table.moment_arm_m("triceps", np.array([10.0]))


@pytest.mark.parametrize("arm_scale", [1000.0, -1.0])
def test_table_with_inconsistent_moment_arms_is_refused(tmp_path, arm_scale):
    # Moment arms in mm (x1000) or with the opposite sign convention disagree with the lengths.
    path = write_pigeon_table(tmp_path / "bad.csv", arm_scale=arm_scale)
    with pytest.raises(GeometryTableError, match=r"disagrees with the integral of moment_arm_m"):
        GeometryTable.from_csv(path)


def test_table_format_errors_name_the_file(tmp_path):
    missing = tmp_path / "nope.csv"
    with pytest.raises(GeometryTableError, match="nope.csv: geometry table not found"):
        GeometryTable.from_csv(missing)
    cols = tmp_path / "cols.csv"
    cols.write_text("angle,muscle,moment_arm_m,mt_length_m\n0,biceps,0.01,0.4\n")
    with pytest.raises(GeometryTableError, match=r"cols.csv: geometry table lacks columns \['angle_deg'\]"):
        GeometryTable.from_csv(cols)
    text = tmp_path / "text.csv"
    text.write_text("angle_deg,muscle,moment_arm_m,mt_length_m\n0,biceps,0.01,0.4\n10,biceps,abc,0.4\n")
    with pytest.raises(GeometryTableError, match="text.csv, line 3"):
        GeometryTable.from_csv(text)
    dup = tmp_path / "dup.csv"
    dup.write_text("angle_deg,muscle,moment_arm_m,mt_length_m\n0,biceps,0.01,0.4\n0,biceps,0.01,0.4\n")
    with pytest.raises(GeometryTableError, match="angle 0.0 deg twice"):
        GeometryTable.from_csv(dup)
    single = tmp_path / "single.csv"
    single.write_text("angle_deg,muscle,moment_arm_m,mt_length_m\n0,biceps,0.01,0.4\n")
    with pytest.raises(GeometryTableError, match="at least 2 angles"):
        GeometryTable.from_csv(single)

"""Winter-scaled forearm + hand segment: the paper cohort's numbers from model.md."""

import numpy as np
import pytest

from elbowsim.model.anthropometrics import scaled_forearm_segment
from elbowsim.model.moment import gravity_moment_Nm

WINTER = {"mass_fraction": 0.022, "forearm_length_fraction": 0.146, "com_fraction": 0.682,
          "gyration_fraction": 0.827}


def test_paper_cohort_mean_segment():
    seg = scaled_forearm_segment(72.0, 1.792, **WINTER)
    assert seg.mass_kg == pytest.approx(1.58, abs=0.005)
    assert seg.com_distance_m == pytest.approx(0.178, abs=0.0005)
    assert seg.forearm_length_m == pytest.approx(0.146 * 1.792, rel=1e-12)
    peak = gravity_moment_Nm(np.linspace(0, 130, 1301), seg.mass_kg, seg.com_distance_m, 9.81).max()
    assert peak == pytest.approx(2.77, abs=0.01)


def test_inertia_is_mass_times_radius_of_gyration_squared():
    seg = scaled_forearm_segment(80.0, 1.70, **WINTER)
    rho = 0.827 * 0.146 * 1.70
    assert seg.inertia_about_elbow_kg_m2 == pytest.approx(0.022 * 80.0 * rho**2, rel=1e-12)
    # Parallel-axis sanity: the inertia about the elbow exceeds m d^2 (a point mass at the COM).
    assert seg.inertia_about_elbow_kg_m2 > seg.mass_kg * seg.com_distance_m**2


@pytest.mark.parametrize(("mass", "height", "match"), [
    (-72.0, 1.792, "body_mass_kg"), (72.0, 0.0, "height_m"), (72.0, 179.2, "metres"),
    (float("nan"), 1.792, "body_mass_kg"),
])
def test_bad_body_measures_are_refused(mass, height, match):
    with pytest.raises(ValueError, match=match):
        scaled_forearm_segment(mass, height, **WINTER)

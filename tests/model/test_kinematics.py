"""Cosine motion of paper eq. 1: values at known phases and derivatives checked numerically."""

import numpy as np
import pytest

from elbowsim.model.kinematics import cosine_motion, frame_times

DEFAULT = {"theta_mean_deg": 65.0, "theta_amplitude_deg": -65.0, "omega_rad_s": np.pi}


def test_frame_grid_has_both_ends_and_even_spacing():
    t = frame_times(201, 2.0)
    assert len(t) == 201
    assert t[0] == 0.0 and t[-1] == 2.0
    np.testing.assert_allclose(np.diff(t), 0.01, rtol=0, atol=1e-12)


@pytest.mark.parametrize("n", [1, 0, 2.5, True])
def test_frame_grid_refuses_bad_counts(n):
    with pytest.raises(ValueError, match="n_frames"):
        frame_times(n, 2.0)


def test_cycle_goes_from_extension_to_flexion_and_back():
    m = cosine_motion(np.array([0.0, 0.5, 1.0, 1.5, 2.0]), **DEFAULT)
    np.testing.assert_allclose(m.angle_deg, [0.0, 65.0, 130.0, 65.0, 0.0], atol=1e-12)
    # Peak speed at mid-flexion: |theta_a| omega = 65 pi deg/s (about 3.56 rad/s, model.md "about 3.6").
    np.testing.assert_allclose(m.angular_velocity_deg_s, [0.0, 65 * np.pi, 0.0, -65 * np.pi, 0.0], atol=1e-9)
    assert m.angular_velocity_rad_s[1] == pytest.approx(np.radians(65) * np.pi)
    # Acceleration towards flexion at both ends of the cycle, towards extension at full flexion.
    np.testing.assert_allclose(m.angular_acceleration_deg_s2[[0, 2, 4]], [65 * np.pi**2, -65 * np.pi**2,
                                                                          65 * np.pi**2], rtol=1e-12)


def test_derivatives_match_finite_differences():
    t = np.linspace(0.0, 2.0, 20001)
    m = cosine_motion(t, theta_mean_deg=40.0, theta_amplitude_deg=-35.0, omega_rad_s=2.7)
    dt = t[1] - t[0]
    velocity = np.gradient(m.angle_deg, dt)
    acceleration = np.gradient(m.angular_velocity_deg_s, dt)
    interior = slice(1, -1)
    np.testing.assert_allclose(m.angular_velocity_deg_s[interior], velocity[interior],
                               atol=1e-5 * np.abs(velocity).max())
    np.testing.assert_allclose(m.angular_acceleration_deg_s2[interior], acceleration[interior],
                               atol=1e-5 * np.abs(acceleration).max())

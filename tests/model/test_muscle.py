"""Hill muscle curves at known points, force-velocity continuity and the fibre kinematics."""

import math

import numpy as np
import pytest

from elbowsim.model.muscle import (
    active_force_length,
    fibre_length_norm,
    fibre_shortening_velocity_norm,
    force_velocity,
)
from elbowsim.model.passive import passive_force_length

C, V0 = 4.0, 10.0


def test_active_force_length_known_points_and_clamp():
    lengths = np.array([1.0, 0.75, 1.25, 0.5, 1.5, 0.3, 1.9, 0.0])
    # 1 - ((l - 1)/0.5)^2 by hand: 1, 0.75, 0.75, 0, 0; outside (0.5, 1.5) the parabola is negative -> 0.
    np.testing.assert_allclose(active_force_length(lengths), [1.0, 0.75, 0.75, 0.0, 0.0, 0.0, 0.0, 0.0], atol=1e-15)
    assert np.all(active_force_length(np.linspace(-1, 3, 401)) >= 0.0)


def test_passive_force_length_known_points():
    assert passive_force_length(1.0) == pytest.approx(math.exp(-4.9), rel=1e-12)
    assert passive_force_length(1.5) == pytest.approx(3.375 * math.exp(-0.9), rel=1e-12)
    assert passive_force_length(0.5) == pytest.approx(0.125 * math.exp(-8.9), rel=1e-12)
    lengths = np.linspace(0.3, 1.8, 200)
    assert np.all(np.diff(passive_force_length(lengths)) > 0)  # stiffens monotonically with stretch


def test_concentric_force_velocity_is_hill_hyperbola():
    v = np.array([0.0, 1.0, 2.5, 5.0, 9.0, 10.0])
    fv = force_velocity(v, c=C, v0=V0)
    np.testing.assert_allclose(fv[[0, 3, 5]], [1.0, 5.0 / 30.0, 0.0], atol=1e-15)
    # Hill (1938): (F + a)(v + b) = (F0 + a) b with a = F0/c, b = v0/c (F0 = 1).
    a, b = 1.0 / C, V0 / C
    np.testing.assert_allclose((fv + a) * (v + b), (1.0 + a) * b, rtol=1e-12)
    # Faster than v0 the muscle cannot produce force: 0, never negative.
    np.testing.assert_array_equal(force_velocity(np.array([10.5, 30.0]), c=C, v0=V0), [0.0, 0.0])


def test_continuous_eccentric_branch_known_points():
    fv = force_velocity(np.array([-V0, -1e12]), c=C, v0=V0)
    assert fv[0] == pytest.approx(1.8, abs=1e-14)  # (1 + v/v0) = 0 at v = -v0
    # Asymptote 1.8 + 0.8 / (7.56 c) = 1.82646 (about 1.8, bounded).
    assert fv[1] == pytest.approx(1.8 + 0.8 / (7.56 * C), rel=1e-9)
    # Plain evaluation of the FitzHugh form with k = a/F0 = 0.25 as printed in model.md.
    v = -2.0
    assert force_velocity(v, c=C, v0=V0) == pytest.approx(1.8 - 0.8 * (1 + v / V0) / (1 - 7.56 * v / (0.25 * V0)))
    lengthening = -np.linspace(0, 200, 2001)
    curve = force_velocity(lengthening, c=C, v0=V0)
    assert np.all(np.diff(curve) > 0) and np.all(curve < 1.8 + 0.8 / (7.56 * C))


def test_force_velocity_continuous_at_zero():
    for eps in (1e-6, 1e-9):
        below = force_velocity(-eps, c=C, v0=V0)
        above = force_velocity(eps, c=C, v0=V0)
        assert abs(below - 1.0) < 30 * eps and abs(above - 1.0) < 6 * eps
    assert force_velocity(0.0, c=C, v0=V0) == 1.0


def test_cadova_printed_form_jumps_and_is_linear():
    b_norm = 0.01151 / 0.1157  # 11.51 mm/s in biceps L0/s
    kwargs = {"c": C, "v0": V0, "eccentric": "cadova_printed", "cadova_b_prime_norm": b_norm}
    just_lengthening = force_velocity(-1e-12, **kwargs)
    assert just_lengthening == pytest.approx((2 * V0 - b_norm) / (V0 - b_norm), rel=1e-9)
    assert just_lengthening > 1.99  # the printed misprint: a jump from 1 to about 2 at v = 0
    v = np.array([-1.0, -2.0, -4.0])
    fv = force_velocity(v, **kwargs)
    np.testing.assert_allclose(np.diff(fv) / np.diff(v), -0.284 / (V0 - b_norm), rtol=1e-12)  # linear, unbounded
    # Shortening is unaffected by the eccentric choice.
    assert force_velocity(3.0, **kwargs) == force_velocity(3.0, c=C, v0=V0)


def test_force_velocity_refuses_bad_parameters():
    with pytest.raises(ValueError, match="c and v0 must be > 0"):
        force_velocity(0.0, c=-1.0, v0=V0)
    with pytest.raises(ValueError, match="model.force_velocity.eccentric"):
        force_velocity(-1.0, c=C, v0=V0, eccentric="linear")


def test_fibre_length_uses_fibre_not_whole_musculotendon():
    # Triceps-like: L_mt 0.2, slack 0.098, 9 deg pennation, L0 0.1138.
    expected = (0.2 - 0.098) / math.cos(math.radians(9.0)) / 0.1138
    assert fibre_length_norm(0.2, 0.098, 0.1138, 9.0) == pytest.approx(expected, rel=1e-12)
    assert fibre_length_norm(0.3, 0.1, 0.2, 0.0) == pytest.approx(1.0, rel=1e-12)


def test_fibre_shortening_velocity_sign_and_size():
    # A flexor (r > 0) shortens during flexion (theta' > 0): positive; the triceps lengthens: negative.
    assert fibre_shortening_velocity_norm(0.04, 2.0, 0.1, 0.0) == pytest.approx(0.8, rel=1e-12)
    assert fibre_shortening_velocity_norm(-0.02, 2.0, 0.1, 9.0) == pytest.approx(
        -0.4 / math.cos(math.radians(9.0)), rel=1e-12)

"""The model-against-OpenSim tables (elbowsim.report.opensim) on synthetic frames with known values."""

import numpy as np
import pandas as pd
import pytest

from elbowsim.report.opensim import activations_by_angle, compare_models, geometry_by_angle


def synthetic():
    """A 0 -> 130 -> 0 deg cycle; moment arm 0.01 + 1e-4 theta, activation theta/1000 on the way up and
    0.5 on the way down (so reading the wrong half would show)."""
    t = np.linspace(0.0, 2.0, 201)
    theta = 65.0 - 65.0 * np.cos(np.pi * t)
    up = t <= 1.0
    frames = pd.DataFrame({"time_s": t, "angle_deg": theta, "muscle": "m", "head": "h",
                           "moment_arm_m": 0.01 + 1e-4 * theta, "mt_length_m": 0.3 - 1e-3 * theta,
                           "fibre_length_norm": 1.0 + 0.0 * theta, "passive_force_N": np.where(up, 1.0, 2.0)})
    acts = pd.DataFrame({"criterion": "sum_squared_activation", "method": "global", "time_s": t, "muscle": "m",
                         "activation": np.where(up, theta / 1000.0, 0.5)})
    return frames, acts


def test_geometry_and_activations_on_the_flexion_half():
    frames, acts = synthetic()
    g = geometry_by_angle(frames, heads={"h": "H"})
    assert list(g["head"].unique()) == ["H"]
    np.testing.assert_allclose(g["moment_arm_m"], 0.01 + 1e-4 * np.arange(0, 131, 10), rtol=1e-6)
    assert (g["passive_force_N"] == 1.0).all()
    a = activations_by_angle(acts, frames)
    np.testing.assert_allclose(a["m"].to_numpy(), np.arange(0, 131, 10) / 1000.0, atol=1e-6)
    assert np.isnan(activations_by_angle(acts, frames, grid_deg=[140.0])["m"].iloc[0])  # outside the motion
    with pytest.raises(ValueError, match="hill_langmuir_k2/global"):
        activations_by_angle(acts, frames, criterion="hill_langmuir_k2")


def test_compare_models_differences():
    a = pd.DataFrame({"biceps": [0.1, 0.2]})
    b = pd.DataFrame({"biceps": [0.15, 0.1]})
    table = compare_models({"elbowsim": a, "OpenSim": b}, reference="OpenSim")
    np.testing.assert_allclose(table[("elbowsim - OpenSim", "biceps")], [-0.05, 0.1])

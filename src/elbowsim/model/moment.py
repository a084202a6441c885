"""The elbow moment the muscles must produce (Nm, flexion positive).

Upper arm vertical and still, forearm hanging at theta = 0: gravity pulls the forearm towards
extension with a moment m g d sin(theta), which the flexors must balance. A hand load is a point mass
at ``hand_load_lever_m`` from the elbow.
"""

from __future__ import annotations

import numpy as np

from elbowsim.model.anthropometrics import ForearmSegment

DYNAMICS = ("quasi_static", "inverse_dynamics")


def gravity_moment_Nm(angle_deg: np.ndarray, mass_kg: float, lever_m: float, gravity_m_s2: float) -> np.ndarray:
    """Moment needed to hold a mass at ``lever_m`` from the elbow against gravity: m g d sin(theta)."""
    return mass_kg * gravity_m_s2 * lever_m * np.sin(np.radians(np.asarray(angle_deg, dtype=float)))


def required_moment_Nm(
    angle_deg: np.ndarray,
    angular_acceleration_deg_s2: np.ndarray,
    segment: ForearmSegment,
    *,
    gravity_m_s2: float,
    dynamics: str,
    hand_load_kg: float = 0.0,
    hand_load_lever_m: float = 0.0,
) -> np.ndarray:
    """Net muscle moment for the motion: gravity (quasi_static) plus ``I theta''`` (inverse_dynamics).

    The inertia about the elbow is the segment's (m rho^2) plus the hand load as a point mass
    (m_load L^2).
    """
    if dynamics not in DYNAMICS:
        raise ValueError(f"model.dynamics: must be one of {list(DYNAMICS)}, got {dynamics!r}")
    moment = gravity_moment_Nm(angle_deg, segment.mass_kg, segment.com_distance_m, gravity_m_s2)
    moment = moment + gravity_moment_Nm(angle_deg, hand_load_kg, hand_load_lever_m, gravity_m_s2)
    if dynamics == "inverse_dynamics":
        inertia = segment.inertia_about_elbow_kg_m2 + hand_load_kg * hand_load_lever_m**2
        moment = moment + inertia * np.radians(np.asarray(angular_acceleration_deg_s2, dtype=float))
    return moment

"""Elbow kinematics of the flexion-extension cycle (paper eq. 1).

theta(t) = theta_mean + theta_amplitude cos(omega t), angles in degrees, flexion positive. With
theta_amplitude < 0 the cycle starts at full extension (t = 0), reaches full flexion at t = pi/omega and
returns at t = 2 pi/omega.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Motion:
    """Joint angle and its time derivatives on a time grid (degree-based units)."""

    time_s: np.ndarray
    angle_deg: np.ndarray
    angular_velocity_deg_s: np.ndarray
    angular_acceleration_deg_s2: np.ndarray

    @property
    def angular_velocity_rad_s(self) -> np.ndarray:
        return np.radians(self.angular_velocity_deg_s)

    @property
    def angular_acceleration_rad_s2(self) -> np.ndarray:
        return np.radians(self.angular_acceleration_deg_s2)


def frame_times(n_frames: int, duration_s: float) -> np.ndarray:
    """``n_frames`` equally spaced times over ``[0, duration_s]``, both ends included."""
    if isinstance(n_frames, bool) or not isinstance(n_frames, int | np.integer) or n_frames < 2:
        raise ValueError(f"n_frames must be an integer >= 2 (both ends of the cycle), got {n_frames!r}")
    if not np.isfinite(duration_s) or duration_s <= 0:
        raise ValueError(f"duration_s must be a finite number > 0, got {duration_s!r}")
    return np.linspace(0.0, float(duration_s), int(n_frames))


def cosine_motion(
    time_s: np.ndarray, theta_mean_deg: float, theta_amplitude_deg: float, omega_rad_s: float
) -> Motion:
    """Angle, angular velocity and acceleration of the cosine motion at ``time_s``.

    ``omega_rad_s * t`` is a phase in radians, so differentiating ``theta_amplitude_deg cos(omega t)``
    gives degrees per second directly.
    """
    t = np.asarray(time_s, dtype=float)
    phase = omega_rad_s * t
    angle = theta_mean_deg + theta_amplitude_deg * np.cos(phase)
    velocity = -theta_amplitude_deg * omega_rad_s * np.sin(phase)
    acceleration = -theta_amplitude_deg * omega_rad_s**2 * np.cos(phase)
    return Motion(time_s=t, angle_deg=angle, angular_velocity_deg_s=velocity,
                  angular_acceleration_deg_s2=acceleration)

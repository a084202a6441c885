"""The elbow model: validated settings from the ``model:`` config section and the tidy frames table.

``compute_frames`` evaluates, for every frame of the cycle and every active muscle, the joint state,
the moment the muscles must produce and the muscle's capacities, such that the muscle force is
``F = active_capacity_N * a + passive_force_N`` and its moment ``moment_arm_m * F``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from elbowsim.model.anthropometrics import scaled_forearm_segment
from elbowsim.model.geometry import (
    PIGEON_VALID_RANGE_DEG,
    pigeon_moment_arm_m,
    pigeon_mt_length_m,
)
from elbowsim.model.kinematics import Motion, cosine_motion, frame_times
from elbowsim.model.moment import required_moment_Nm
from elbowsim.model.muscle import (
    active_force_length,
    fibre_length_norm,
    fibre_shortening_velocity_norm,
    force_velocity,
    passive_force_length,
)
from elbowsim.model.settings import ANGLE_RANGE_TOLERANCE_DEG, ModelConfigError, ModelSettings

FRAME_COLUMNS = (
    "time_s", "angle_deg", "angular_velocity_deg_s", "angular_acceleration_deg_s2", "required_moment_Nm",
    "muscle", "moment_arm_m", "mt_length_m", "fibre_length_norm", "fibre_velocity_norm", "f_active_length",
    "f_velocity", "f_passive", "cos_pennation", "max_isometric_force_N", "active_capacity_N", "passive_force_N",
)
# --- the model ---------------------------------------------------------------------------------------------

def model_motion(settings: ModelSettings) -> Motion:
    """The configured cosine motion on the configured frame grid."""
    m = settings.motion
    return cosine_motion(frame_times(settings.n_frames, m.duration_s), m.theta_mean_deg, m.theta_amplitude_deg,
                         m.omega_rad_s)


def muscle_geometry(settings: ModelSettings, muscle: str, angle_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Moment arm (m) and musculotendon length (m) of ``muscle`` at ``angle_deg``."""
    if settings.geometry.source == "table":
        table = settings.geometry.table
        if table is None:
            raise ModelConfigError("model.geometry.table: source is table but no table was loaded; build "
                                   "the settings with ModelSettings.from_config")
        return table.moment_arm_m(muscle, angle_deg), table.mt_length_m(muscle, angle_deg)
    lo, hi = PIGEON_VALID_RANGE_DEG
    th = np.asarray(angle_deg, dtype=float)
    # The tolerance absorbs rounding in cos(omega t) at the cycle's ends.
    if th.min() < lo - ANGLE_RANGE_TOLERANCE_DEG or th.max() > hi + ANGLE_RANGE_TOLERANCE_DEG:
        raise ModelConfigError(
            f"model.motion: the motion spans {th.min():g}-{th.max():g} deg, outside the {lo:g}-{hi:g} deg range "
            "of the Pigeon et al. (1996) fits; change theta_mean_deg/theta_amplitude_deg or use "
            "model.geometry.source: table"
        )
    p = settings.muscles[muscle]
    if p.pigeon_coefficients is None or p.mt_length_at_0_m is None:
        raise ModelConfigError(f"model.muscles.{muscle}: the pigeon geometry needs pigeon_coefficients and "
                               "mt_length_at_0_m")
    return pigeon_moment_arm_m(th, p.pigeon_coefficients), pigeon_mt_length_m(th, p.pigeon_coefficients,
                                                                              p.mt_length_at_0_m)


def compute_frames(settings: ModelSettings, body_mass_kg: float, height_m: float) -> pd.DataFrame:
    """The frames table: one row per frame and active muscle (frame-major, muscles in config order).

    Columns are ``FRAME_COLUMNS``. ``fibre_velocity_norm`` is the fibre SHORTENING speed in L0/s
    (positive = shortening, i.e. minus the time derivative of ``fibre_length_norm``), the argument of
    the force-velocity curve. ``active_capacity_N = F0 fLa fv cos(alpha)``,
    ``passive_force_N = F0 fLp cos(alpha)``.
    """
    motion = model_motion(settings)
    a = settings.anthropometrics
    segment = scaled_forearm_segment(
        body_mass_kg, height_m, mass_fraction=a.mass_fraction, forearm_length_fraction=a.forearm_length_fraction,
        com_fraction=a.com_fraction, gyration_fraction=a.gyration_fraction,
    )
    moment = required_moment_Nm(
        motion.angle_deg, motion.angular_acceleration_deg_s2, segment, gravity_m_s2=settings.gravity_m_s2,
        dynamics=settings.dynamics, hand_load_kg=a.hand_load_kg,
        hand_load_lever_m=a.hand_load_lever_fraction * segment.forearm_length_m,
    )
    n = len(motion.time_s)
    blocks = [_muscle_columns(settings, name, motion) for name in settings.active_muscles]
    k = len(blocks)
    # Frame-major layout: frame j's muscles are rows j*k .. j*k + k-1.
    columns: dict[str, Any] = {
        "time_s": np.repeat(motion.time_s, k),
        "angle_deg": np.repeat(motion.angle_deg, k),
        "angular_velocity_deg_s": np.repeat(motion.angular_velocity_deg_s, k),
        "angular_acceleration_deg_s2": np.repeat(motion.angular_acceleration_deg_s2, k),
        "required_moment_Nm": np.repeat(moment, k),
        "muscle": np.tile(np.array(settings.active_muscles, dtype=object), n),
    }
    for col in FRAME_COLUMNS[6:]:
        columns[col] = np.stack([b[col] for b in blocks], axis=1).reshape(-1)
    return pd.DataFrame(columns, columns=list(FRAME_COLUMNS))


def _muscle_columns(settings: ModelSettings, name: str, motion: Motion) -> dict[str, np.ndarray]:
    """One muscle's columns of the frames table (geometry, fibre state, force factors, capacity) per frame."""
    fvs = settings.force_velocity
    n = len(motion.time_s)
    p = settings.muscles[name]
    arm, mt_length = muscle_geometry(settings, name, motion.angle_deg)
    if np.any(mt_length <= p.tendon_slack_length_m):
        bad = motion.angle_deg[np.argmax(mt_length <= p.tendon_slack_length_m)]
        raise ModelConfigError(
            f"model.muscles.{name}: musculotendon length falls to the tendon slack length "
            f"({p.tendon_slack_length_m} m) at {bad:g} deg, leaving no fibre; check tendon_slack_length_m "
            "and mt_length_at_0_m (or the geometry table)"
        )
    length = fibre_length_norm(mt_length, p.tendon_slack_length_m, p.optimal_fibre_length_m, p.pennation_deg)
    velocity = fibre_shortening_velocity_norm(arm, motion.angular_velocity_rad_s, p.optimal_fibre_length_m,
                                              p.pennation_deg)
    f_length = active_force_length(length)
    f_velocity = force_velocity(
        velocity, c=fvs.c, v0=fvs.v0_L0_per_s, eccentric=fvs.eccentric, eccentric_max=fvs.eccentric_max,
        eccentric_curvature=fvs.eccentric_curvature, cadova_a_prime_over_F0=fvs.cadova_a_prime_over_F0,
        cadova_b_prime_norm=fvs.cadova_b_prime_m_s / p.optimal_fibre_length_m,
    )
    f_passive = passive_force_length(length)
    cos_pennation = np.full(n, np.cos(np.radians(p.pennation_deg)))
    f0 = np.full(n, p.max_isometric_force_N)
    return {
        "moment_arm_m": arm, "mt_length_m": mt_length, "fibre_length_norm": length,
        "fibre_velocity_norm": velocity, "f_active_length": f_length, "f_velocity": f_velocity,
        "f_passive": f_passive, "cos_pennation": cos_pennation, "max_isometric_force_N": f0,
        "active_capacity_N": f0 * f_length * f_velocity * cos_pennation,
        "passive_force_N": f0 * f_passive * cos_pennation,
    }

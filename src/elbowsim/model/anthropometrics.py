"""Forearm + hand segment parameters scaled from body mass and height (Winter's table 4.1 fractions).

Winter (2009, Biomechanics and Motor Control of Human Movement, 4th ed., table 4.1): forearm + hand
mass 0.022 M; forearm length 0.146 H; centre of mass 0.682 and radius of gyration about the proximal
(elbow) joint 0.827, both as fractions of the FOREARM length. The fractions are arguments so that the
configuration, not this module, holds the numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ForearmSegment:
    """The forearm + hand as one rigid segment rotating about the elbow."""

    mass_kg: float
    forearm_length_m: float
    com_distance_m: float  # elbow to centre of mass
    radius_of_gyration_m: float  # about the elbow axis

    @property
    def inertia_about_elbow_kg_m2(self) -> float:
        return self.mass_kg * self.radius_of_gyration_m**2


def _positive(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.number) or not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")
    return float(value)


def scaled_forearm_segment(
    body_mass_kg: float,
    height_m: float,
    *,
    mass_fraction: float,
    forearm_length_fraction: float,
    com_fraction: float,
    gyration_fraction: float,
) -> ForearmSegment:
    """Forearm + hand segment of a person of ``body_mass_kg`` and ``height_m``.

    Mass = mass_fraction * M; forearm length = forearm_length_fraction * H; the centre of mass and the
    radius of gyration about the elbow are fractions of the forearm length.
    """
    mass = _positive("body_mass_kg", body_mass_kg)
    height = _positive("height_m", height_m)
    if height > 3.0:
        # A height in cm would silently give a 10-m forearm.
        raise ValueError(f"height_m: {height} m is not a human height; give the height in metres, not cm")
    length = forearm_length_fraction * height
    return ForearmSegment(
        mass_kg=mass_fraction * mass,
        forearm_length_m=length,
        com_distance_m=com_fraction * length,
        radius_of_gyration_m=gyration_fraction * length,
    )

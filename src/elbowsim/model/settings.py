"""Settings of the elbow model, built from the ``model`` section of the configuration.

The values are checked once, by ``elbowsim.config.validate_config`` (schema and rules across keys);
``ModelSettings.from_config`` only builds the typed settings, and the defaults come from the schema.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from elbowsim.io.schema import with_defaults
from elbowsim.model.geometry import GeometryTable

ANGLE_RANGE_TOLERANCE_DEG = 1e-9


class ModelConfigError(ValueError):
    """A model that cannot be computed from its configuration; the message starts with the dotted key."""


@dataclass(frozen=True)
class MotionSettings:
    duration_s: float
    theta_mean_deg: float
    theta_amplitude_deg: float
    omega_rad_s: float


@dataclass(frozen=True)
class AnthropometricSettings:
    source: str  # provenance label of the fractions, e.g. "winter"
    scaling: str  # cohort_mean | per_participant (used by the pipeline, not by compute_frames)
    mass_fraction: float
    forearm_length_fraction: float
    com_fraction: float
    gyration_fraction: float
    hand_load_kg: float
    hand_load_lever_fraction: float  # hand load's distance from the elbow / forearm length


@dataclass(frozen=True)
class GeometrySettings:
    source: str  # pigeon | table
    table_path: Path | None
    table: GeometryTable | None
    table_tolerance_m: float


@dataclass(frozen=True)
class ForceVelocitySettings:
    c: float
    v0_L0_per_s: float
    eccentric: str
    eccentric_max: float
    eccentric_curvature: float
    cadova_a_prime_over_F0: float
    cadova_b_prime_m_s: float


@dataclass(frozen=True)
class MuscleParameters:
    name: str
    max_isometric_force_N: float
    optimal_fibre_length_m: float
    tendon_slack_length_m: float
    pennation_deg: float
    mt_length_at_0_m: float | None  # Pigeon geometry only
    pigeon_coefficients: tuple[float, ...] | None  # Pigeon geometry only


def _muscle(name: str, entry: Mapping[str, Any], geometry_source: str) -> MuscleParameters:
    pigeon = geometry_source == "pigeon"
    return MuscleParameters(
        name=name,
        max_isometric_force_N=float(entry["max_isometric_force_N"]),
        optimal_fibre_length_m=float(entry["optimal_fibre_length_m"]),
        tendon_slack_length_m=float(entry["tendon_slack_length_m"]),
        pennation_deg=float(entry["pennation_deg"]),
        mt_length_at_0_m=float(entry["mt_length_at_0_m"]) if pigeon else None,
        pigeon_coefficients=tuple(float(x) for x in entry["pigeon_coefficients"]) if pigeon else None,
    )


@dataclass(frozen=True)
class ModelSettings:
    """The ``model:`` section as typed settings."""

    n_frames: int
    motion: MotionSettings
    gravity_m_s2: float
    dynamics: str
    anthropometrics: AnthropometricSettings
    geometry: GeometrySettings
    force_velocity: ForceVelocitySettings
    active_muscles: tuple[str, ...]
    muscles: dict[str, MuscleParameters]

    @classmethod
    def from_config(cls, model_section: Mapping[str, Any], base_dir: str | Path | None = None) -> ModelSettings:
        """Build the settings from a ``model:`` section as checked by ``elbowsim.config.validate_config``
        (keys it omits take the schema's defaults); a relative geometry table path is taken from
        ``base_dir`` (default: the working directory, the repository root under Snakemake)."""
        model = with_defaults(model_section, "model")
        g, fv = model["geometry"], model["force_velocity"]
        table_path: Path | None = None
        table: GeometryTable | None = None
        if g["source"] == "table":
            table_path = Path(g["table"])
            if not table_path.is_absolute():
                table_path = Path(base_dir or Path.cwd()) / table_path
            table = GeometryTable.from_csv(table_path, consistency_tolerance_m=g["table_tolerance_m"])
        return cls(
            n_frames=int(model["n_frames"]),
            motion=MotionSettings(**{k: float(v) for k, v in model["motion"].items()}),
            gravity_m_s2=float(model["gravity_m_s2"]),
            dynamics=model["dynamics"],
            anthropometrics=AnthropometricSettings(**{k: v if isinstance(v, str) else float(v)
                                                      for k, v in model["anthropometrics"].items()}),
            geometry=GeometrySettings(g["source"], table_path, table, float(g["table_tolerance_m"])),
            force_velocity=ForceVelocitySettings(**{k: v if isinstance(v, str) else float(v) for k, v in fv.items()}),
            active_muscles=tuple(model["active_muscles"]),
            muscles={str(name): _muscle(str(name), entry, g["source"]) for name, entry in model["muscles"].items()},
        )

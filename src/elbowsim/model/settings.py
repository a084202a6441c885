"""Settings of the elbow model, built from the ``model`` section of the configuration."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from elbowsim.model.geometry import (
    GeometryTable,
)
from elbowsim.model.moment import DYNAMICS
from elbowsim.model.muscle import (
    ECCENTRIC_FORMS,
)

GEOMETRY_SOURCES = ("pigeon", "table")
ANGLE_RANGE_TOLERANCE_DEG = 1e-9
ANTHROPOMETRIC_SCALINGS = ("cohort_mean", "per_participant")

# Keys that config/config.yaml may omit, with their defaults (sources in the README's section "The elbow model").
OPTIONAL_DEFAULTS: dict[str, Any] = {
    "anthropometrics.hand_load_lever_fraction": 1.0,  # load at the forearm's far end (model.md: m_load g L)
    "geometry.table_tolerance_m": 0.002,
    "force_velocity.eccentric_max": 1.8,  # FitzHugh (1977)
    "force_velocity.eccentric_curvature": 7.56,  # FitzHugh (1977)
    "force_velocity.cadova_a_prime_over_F0": -0.284,  # Cadova et al. (2014)
    "force_velocity.cadova_b_prime_m_s": 0.01151,  # Cadova et al. (2014): 11.51 mm/s
}


class ModelConfigError(ValueError):
    """A bad ``model:`` configuration value; the message starts with the dotted key."""


# --- validation helpers: every error names the key, the problem and the value -------------------------

def _section(parent: Mapping[str, Any], key: str, path: str, allowed: tuple[str, ...]) -> Mapping[str, Any]:
    if key not in parent:
        raise ModelConfigError(f"{path}: missing; add the {path} section (see config/config.yaml)")
    value = parent[key]
    if not isinstance(value, Mapping):
        raise ModelConfigError(f"{path}: must be a mapping, got {type(value).__name__} {value!r}")
    unknown = sorted(set(value) - set(allowed))
    if unknown:
        raise ModelConfigError(f"{path}: unknown key(s) {unknown}; allowed keys are {list(allowed)}")
    return value


def _get(section: Mapping[str, Any], key: str, path: str) -> Any:
    full = f"{path}.{key}"
    if key in section:
        return section[key]
    short = full.removeprefix("model.")
    if short in OPTIONAL_DEFAULTS:
        return OPTIONAL_DEFAULTS[short]
    raise ModelConfigError(f"{full}: missing; add it to config/config.yaml")


def _number(section: Mapping[str, Any], key: str, path: str, *, gt: float | None = None,
            ge: float | None = None, lt: float | None = None) -> float:
    full = f"{path}.{key}"
    value = _get(section, key, path)
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
        raise ModelConfigError(f"{full}: must be a finite number, got {value!r}")
    if gt is not None and not value > gt:
        raise ModelConfigError(f"{full}: must be > {gt:g}, got {value!r}")
    if ge is not None and not value >= ge:
        raise ModelConfigError(f"{full}: must be >= {ge:g}, got {value!r}")
    if lt is not None and not value < lt:
        raise ModelConfigError(f"{full}: must be < {lt:g}, got {value!r}")
    return float(value)


def _choice(section: Mapping[str, Any], key: str, path: str, choices: tuple[str, ...]) -> str:
    value = _get(section, key, path)
    if value not in choices:
        raise ModelConfigError(f"{path}.{key}: must be one of {list(choices)}, got {value!r}")
    return str(value)


# --- settings --------------------------------------------------------------------------------------------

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


_MUSCLE_KEYS = ("max_isometric_force_N", "optimal_fibre_length_m", "tendon_slack_length_m", "pennation_deg",
                "mt_length_at_0_m", "pigeon_coefficients")


def _muscle(name: str, entry: Any, geometry_source: str) -> MuscleParameters:
    path = f"model.muscles.{name}"
    if not isinstance(entry, Mapping):
        raise ModelConfigError(f"{path}: must be a mapping of muscle parameters, got {entry!r}")
    unknown = sorted(set(entry) - set(_MUSCLE_KEYS))
    if unknown:
        raise ModelConfigError(f"{path}: unknown key(s) {unknown}; allowed keys are {list(_MUSCLE_KEYS)}")
    mt0: float | None = None
    coefficients: tuple[float, ...] | None = None
    if geometry_source == "pigeon":
        mt0 = _number(entry, "mt_length_at_0_m", path, gt=0)
        raw = _get(entry, "pigeon_coefficients", path)
        if (not isinstance(raw, list | tuple) or len(raw) != 6
                or any(isinstance(x, bool) or not isinstance(x, int | float) or not np.isfinite(x) for x in raw)):
            raise ModelConfigError(
                f"{path}.pigeon_coefficients: must be a list of 6 finite numbers c0..c5 (mm, Pigeon et al. 1996), "
                f"got {raw!r}"
            )
        coefficients = tuple(float(x) for x in raw)
    return MuscleParameters(
        name=name,
        max_isometric_force_N=_number(entry, "max_isometric_force_N", path, gt=0),
        optimal_fibre_length_m=_number(entry, "optimal_fibre_length_m", path, gt=0),
        tendon_slack_length_m=_number(entry, "tendon_slack_length_m", path, ge=0),
        pennation_deg=_number(entry, "pennation_deg", path, ge=0, lt=90),
        mt_length_at_0_m=mt0,
        pigeon_coefficients=coefficients,
    )


@dataclass(frozen=True)
class ModelSettings:
    """The validated ``model:`` section."""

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
        """Validate the ``model:`` section; a relative geometry table path is taken from ``base_dir``
        (default: the working directory, the repository root under Snakemake)."""
        root = {"model": model_section}
        top = _section(root, "model", "model", (
            "n_frames", "motion", "gravity_m_s2", "dynamics", "anthropometrics", "geometry", "force_velocity",
            "active_muscles", "muscles"))

        n_frames = _get(top, "n_frames", "model")
        if isinstance(n_frames, bool) or not isinstance(n_frames, int) or n_frames < 2:
            raise ModelConfigError(f"model.n_frames: must be an integer >= 2, got {n_frames!r}")

        m = _section(top, "motion", "model.motion", ("duration_s", "theta_mean_deg", "theta_amplitude_deg",
                                                      "omega_rad_s"))
        motion = MotionSettings(
            duration_s=_number(m, "duration_s", "model.motion", gt=0),
            theta_mean_deg=_number(m, "theta_mean_deg", "model.motion"),
            theta_amplitude_deg=_number(m, "theta_amplitude_deg", "model.motion"),
            omega_rad_s=_number(m, "omega_rad_s", "model.motion", gt=0),
        )

        a = _section(top, "anthropometrics", "model.anthropometrics", (
            "source", "scaling", "mass_fraction", "forearm_length_fraction", "com_fraction", "gyration_fraction",
            "hand_load_kg", "hand_load_lever_fraction"))
        source = _get(a, "source", "model.anthropometrics")
        if not isinstance(source, str) or not source.strip():
            raise ModelConfigError(f"model.anthropometrics.source: must name the table the fractions come from "
                                   f"(e.g. winter), got {source!r}")
        anthropometrics = AnthropometricSettings(
            source=source,
            scaling=_choice(a, "scaling", "model.anthropometrics", ANTHROPOMETRIC_SCALINGS),
            mass_fraction=_number(a, "mass_fraction", "model.anthropometrics", gt=0, lt=1),
            forearm_length_fraction=_number(a, "forearm_length_fraction", "model.anthropometrics", gt=0, lt=1),
            com_fraction=_number(a, "com_fraction", "model.anthropometrics", gt=0, lt=1),
            # The radius of gyration about the elbow may exceed 1 forearm length once the hand is included.
            gyration_fraction=_number(a, "gyration_fraction", "model.anthropometrics", gt=0),
            hand_load_kg=_number(a, "hand_load_kg", "model.anthropometrics", ge=0),
            hand_load_lever_fraction=_number(a, "hand_load_lever_fraction", "model.anthropometrics", gt=0),
        )

        g = _section(top, "geometry", "model.geometry", ("source", "table", "table_tolerance_m"))
        geometry_source = _choice(g, "source", "model.geometry", GEOMETRY_SOURCES)
        tolerance = _number(g, "table_tolerance_m", "model.geometry", gt=0)
        table_path: Path | None = None
        table: GeometryTable | None = None
        if geometry_source == "table":
            raw_path = g.get("table")
            if not isinstance(raw_path, str | Path) or not str(raw_path).strip():
                raise ModelConfigError("model.geometry.table: must be the path of a CSV (angle_deg, muscle, "
                                       f"moment_arm_m, mt_length_m) when source is table, got {raw_path!r}")
            table_path = Path(raw_path)
            if not table_path.is_absolute():
                table_path = Path(base_dir or Path.cwd()) / table_path
            table = GeometryTable.from_csv(table_path, consistency_tolerance_m=tolerance)

        fv = _section(top, "force_velocity", "model.force_velocity", (
            "c", "v0_L0_per_s", "eccentric", "eccentric_max", "eccentric_curvature", "cadova_a_prime_over_F0",
            "cadova_b_prime_m_s"))
        force_velocity_settings = ForceVelocitySettings(
            c=_number(fv, "c", "model.force_velocity", gt=0),
            v0_L0_per_s=_number(fv, "v0_L0_per_s", "model.force_velocity", gt=0),
            eccentric=_choice(fv, "eccentric", "model.force_velocity", ECCENTRIC_FORMS),
            eccentric_max=_number(fv, "eccentric_max", "model.force_velocity", gt=1),
            eccentric_curvature=_number(fv, "eccentric_curvature", "model.force_velocity", gt=0),
            cadova_a_prime_over_F0=_number(fv, "cadova_a_prime_over_F0", "model.force_velocity", lt=0),
            cadova_b_prime_m_s=_number(fv, "cadova_b_prime_m_s", "model.force_velocity", ge=0),
        )

        muscles_raw = _get(top, "muscles", "model")
        if not isinstance(muscles_raw, Mapping) or not muscles_raw:
            raise ModelConfigError(f"model.muscles: must be a non-empty mapping muscle -> parameters, got {muscles_raw!r}")
        active_raw = _get(top, "active_muscles", "model")
        if (not isinstance(active_raw, list | tuple) or not active_raw
                or not all(isinstance(x, str) for x in active_raw)):
            raise ModelConfigError(f"model.active_muscles: must be a non-empty list of muscle names, got {active_raw!r}")
        if len(set(active_raw)) != len(active_raw):
            raise ModelConfigError(f"model.active_muscles: lists a muscle twice: {list(active_raw)}")
        undefined = [x for x in active_raw if x not in muscles_raw]
        if undefined:
            raise ModelConfigError(f"model.active_muscles: {undefined} not defined under model.muscles "
                                   f"(defined: {list(muscles_raw)})")
        # Every defined muscle is checked, active or not, so a bad entry surfaces before it is activated.
        muscles = {name: _muscle(str(name), entry, geometry_source) for name, entry in muscles_raw.items()}
        if table is not None:
            absent = [x for x in active_raw if x not in table.curves]
            if absent:
                raise ModelConfigError(f"model.geometry.table: {table.path} has no rows for active muscle(s) "
                                       f"{absent} (it has {list(table.curves)}); add them or edit model.active_muscles")

        return cls(
            n_frames=n_frames,
            motion=motion,
            gravity_m_s2=_number(top, "gravity_m_s2", "model", gt=0),
            dynamics=_choice(top, "dynamics", "model", DYNAMICS),
            anthropometrics=anthropometrics,
            geometry=GeometrySettings(geometry_source, table_path, table, tolerance),
            force_velocity=force_velocity_settings,
            active_muscles=tuple(active_raw),
            muscles=muscles,
        )

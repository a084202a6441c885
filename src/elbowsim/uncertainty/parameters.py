"""The uncertain parameters of the elbow model, their distributions and the sampling designs.

Every parameter is a multiplicative factor on its nominal value (the configured one): per head F0, L0 and
tendon slack length, per muscle a moment-arm scale, and the four anthropometric fractions. A factor's
distribution is ``normal`` (mean 1, ``sd``), ``lognormal`` (median 1, log-sd ``sd``), ``uniform``
(``lower`` to ``upper``) or ``fixed`` (always 1, not sampled); ``lower``/``upper`` truncate the first two.

Designs map the unit hypercube through each factor's inverse CDF: ``propagation_design`` a scrambled,
seeded Sobol' sequence (``scipy.stats.qmc``) of ``n`` draws, ``sobol_design`` SALib's Saltelli design for
first-order and total Sobol' indices, with the factors grouped as configured.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from elbowsim.model.settings import ModelSettings

HEAD_KINDS = {"max_isometric_force": "max_isometric_force_N", "optimal_fibre_length": "optimal_fibre_length_m",
              "tendon_slack_length": "tendon_slack_length_m"}
MUSCLE_KINDS = ("moment_arm_scale",)
ANTHROPOMETRIC_KINDS = ("mass_fraction", "forearm_length_fraction", "com_fraction", "gyration_fraction")
KINDS = (*HEAD_KINDS, *MUSCLE_KINDS, *ANTHROPOMETRIC_KINDS)
DISTRIBUTIONS = ("normal", "lognormal", "uniform", "fixed")
GROUPINGS = ("kind", "muscle", "none")


class UncertaintyConfigError(ValueError):
    """An ``uncertainty:`` configuration that cannot be sampled; the message names the key and the fix."""


@dataclass(frozen=True)
class Factor:
    """One uncertain factor: ``name`` (``<head>.<kind>``, ``<muscle>.moment_arm_scale`` or
    ``anthropometrics.<fraction>``), its kind, the muscle it belongs to ("" for anthropometrics), its
    nominal value and its distribution."""

    name: str
    kind: str
    muscle: str
    nominal: float
    distribution: str
    sd: float
    lower: float | None
    upper: float | None

    def ppf(self, u: np.ndarray) -> np.ndarray:
        """The factor (multiplying the nominal value) at unit-interval quantiles ``u``."""
        from scipy import stats  # here, not at import: the workflow reads this module on every (no-op) run

        u = np.asarray(u, dtype=float)
        if self.distribution == "uniform":
            return self.lower + u * (self.upper - self.lower)
        if self.distribution == "normal":
            lo = -np.inf if self.lower is None else (self.lower - 1.0) / self.sd
            hi = np.inf if self.upper is None else (self.upper - 1.0) / self.sd
            return 1.0 + self.sd * stats.truncnorm.ppf(u, lo, hi)
        lo = -np.inf if self.lower is None else np.log(self.lower) / self.sd
        hi = np.inf if self.upper is None else np.log(self.upper) / self.sd
        return np.exp(self.sd * stats.truncnorm.ppf(u, lo, hi))


def _spec(spec: Mapping[str, Any], where: str) -> tuple[str, float, float | None, float | None]:
    """(distribution, sd, lower, upper) of one spec, checked; ``where`` is its dotted key."""
    dist = spec.get("distribution")
    if dist not in DISTRIBUTIONS:
        raise UncertaintyConfigError(f"{where}.distribution: must be one of {', '.join(DISTRIBUTIONS)}, got {dist!r}")
    sd, lower, upper = spec.get("sd"), spec.get("lower"), spec.get("upper")
    if dist == "fixed":
        return dist, 0.0, None, None
    if dist == "uniform" and (lower is None or upper is None):
        raise UncertaintyConfigError(f"{where}: a uniform distribution needs lower and upper (factors on the "
                                     "nominal value, e.g. lower: 0.9, upper: 1.1)")
    if dist != "uniform" and (sd is None or not sd > 0):
        raise UncertaintyConfigError(f"{where}.sd: a {dist} distribution needs sd > 0 (relative to the nominal "
                                     f"value), got {sd!r}; use distribution: fixed to hold it")
    if lower is not None and not lower > 0:
        raise UncertaintyConfigError(f"{where}.lower: factors must stay > 0, got {lower!r}")
    if lower is not None and upper is not None and not lower < upper:
        raise UncertaintyConfigError(f"{where}: lower ({lower}) must be below upper ({upper})")
    if dist != "uniform" and ((lower is not None and lower >= 1) or (upper is not None and upper <= 1)):
        raise UncertaintyConfigError(f"{where}: the bounds must contain the nominal factor 1, got "
                                     f"lower {lower}, upper {upper}")
    return dist, float(sd or 0.0), None if lower is None else float(lower), None if upper is None else float(upper)


def model_factors(settings: ModelSettings, section: Mapping[str, Any]) -> list[Factor]:
    """Every factor of the active muscles' heads, the muscles and the anthropometrics, in a fixed order,
    with the distribution of ``uncertainty.parameters.<kind>`` unless ``uncertainty.overrides.<head or
    muscle>.<kind>`` gives its own; ``fixed`` factors are left out."""
    if settings.geometry.source == "opensim":
        raise UncertaintyConfigError("uncertainty: model.geometry.source opensim is not supported (its geometry "
                                     "comes from the OpenSim model); use source table or pigeon, or set "
                                     "uncertainty.enabled: false")
    defaults, overrides = section["parameters"], section.get("overrides") or {}
    known = {m for m in settings.active_muscles} | {h.name for m in settings.active_muscles
                                                    for h in settings.muscles[m].heads}
    for owner, kinds in overrides.items():
        if owner not in known:
            raise UncertaintyConfigError(f"uncertainty.overrides.{owner}: not an active muscle or head; known: "
                                         f"{', '.join(sorted(known))}")
        for kind in kinds:
            if kind not in (*HEAD_KINDS, *MUSCLE_KINDS):
                raise UncertaintyConfigError(f"uncertainty.overrides.{owner}.{kind}: not a muscle parameter; "
                                             f"allowed: {', '.join((*HEAD_KINDS, *MUSCLE_KINDS))}")

    def factor(name: str, kind: str, muscle: str, nominal: float, owners: Sequence[str]) -> Factor:
        owner = next((o for o in owners if kind in overrides.get(o, {})), None)
        where = f"uncertainty.overrides.{owner}.{kind}" if owner else f"uncertainty.parameters.{kind}"
        spec = overrides[owner][kind] if owner else defaults[kind]
        return Factor(name, kind, muscle, nominal, *_spec(spec, where))

    out = []
    for m in settings.active_muscles:
        for h in settings.muscles[m].heads:
            out += [factor(f"{h.name}.{kind}", kind, m, float(getattr(h, attr)), (h.name, m))
                    for kind, attr in HEAD_KINDS.items()]
        out.append(factor(f"{m}.moment_arm_scale", "moment_arm_scale", m, 1.0, (m,)))
    a = settings.anthropometrics
    out += [factor(f"anthropometrics.{k}", k, "", float(getattr(a, k)), ()) for k in ANTHROPOMETRIC_KINDS]
    return [f for f in out if f.distribution != "fixed"]


def factor_group(factor: Factor, grouping: str) -> str:
    """The Sobol' group of a factor: its kind (``kind``), its muscle and kind (``muscle``), or itself."""
    if grouping == "none":
        return factor.name
    if factor.muscle == "" and factor.kind in ANTHROPOMETRIC_KINDS:
        return "anthropometrics"
    return factor.kind if grouping == "kind" else f"{factor.muscle}.{factor.kind}"


def _to_factors(unit: np.ndarray, factors: Sequence[Factor]) -> np.ndarray:
    return np.column_stack([f.ppf(unit[:, j]) for j, f in enumerate(factors)]) if factors else unit


def _sobol_unit(d: int, n: int, seed: int) -> np.ndarray:
    from scipy.stats import qmc

    with warnings.catch_warnings():  # n need not be a power of 2 (docs/uncertainty.md says why it helps)
        warnings.filterwarnings("ignore", message=".*balance properties.*")
        return qmc.Sobol(d=d, scramble=True, seed=seed).random(n)


def propagation_design(factors: Sequence[Factor], n: int, seed: int) -> np.ndarray:
    """``n`` draws x factors: a scrambled Sobol' sequence seeded with ``seed``, through the inverse CDFs."""
    if not factors:
        raise UncertaintyConfigError("uncertainty.parameters: every factor is fixed; nothing to sample")
    return _to_factors(_sobol_unit(len(factors), n, seed), factors)


def salib_problem(factors: Sequence[Factor], grouping: str) -> dict[str, Any]:
    """The SALib problem on the unit hypercube (the factors' inverse CDFs are applied afterwards)."""
    if grouping not in GROUPINGS:
        raise UncertaintyConfigError(f"uncertainty.sobol.groups: must be one of {', '.join(GROUPINGS)}, got {grouping!r}")
    groups = [factor_group(f, grouping) for f in factors]
    if len(set(groups)) < 2:
        raise UncertaintyConfigError("uncertainty.sobol: fewer than two factor groups; vary more parameters or "
                                     "use groups: none")
    return {"num_vars": len(factors), "names": [f.name for f in factors], "bounds": [[0.0, 1.0]] * len(factors),
            "groups": groups}


def sobol_design(factors: Sequence[Factor], base_samples: int, grouping: str, seed: int) -> np.ndarray:
    """SALib's Saltelli design for first-order and total indices: ``base_samples`` x (groups + 2) rows."""
    from SALib.sample import sobol

    problem = salib_problem(factors, grouping)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*(power of 2|balance properties).*")
        unit = sobol.sample(problem, base_samples, calc_second_order=False, scramble=True, seed=seed)
    return _to_factors(unit, factors)


def design_table(factors: Sequence[Factor], section: Mapping[str, Any]) -> pd.DataFrame:
    """The run's design: one row per draw (``draw``, ``design`` = propagation | sobol, ``chunk``) and one
    column per factor. Sobol' rows follow the propagation draws. The draws are dealt to
    ``ceil(draws / uncertainty.chunk_size)`` chunks in turn (draw ``i`` to chunk ``i mod chunks``), so
    that every chunk job has its share of the costlier propagation draws (their metrics and claims) and
    the jobs take about the same time."""
    seed = int(section["seed"])
    parts = [pd.DataFrame(propagation_design(factors, int(section["n_draws"]), seed),
                          columns=[f.name for f in factors]).assign(design="propagation")]
    sob = section["sobol"]
    if sob["enabled"]:
        rows = sobol_design(factors, int(sob["base_samples"]), sob["groups"], seed + 1)
        parts.append(pd.DataFrame(rows, columns=[f.name for f in factors]).assign(design="sobol"))
    table = pd.concat(parts, ignore_index=True)
    table.insert(0, "draw", np.arange(len(table)))
    table.insert(1, "chunk", table["draw"] % n_chunks(len(table), section))
    return table[["draw", "chunk", "design", *[f.name for f in factors]]]


def n_chunks(n_draws: int, section: Mapping[str, Any]) -> int:
    """How many chunks ``n_draws`` draws make: ``ceil(n_draws / uncertainty.chunk_size)``."""
    return -(-n_draws // int(section["chunk_size"]))


def planned_chunks(settings: ModelSettings, section: Mapping[str, Any]) -> int:
    """How many chunks the run's design has (the workflow needs it before the design is written)."""
    factors = model_factors(settings, section)
    sob = section["sobol"]
    total = int(section["n_draws"])
    if sob["enabled"]:
        groups = set(salib_problem(factors, sob["groups"])["groups"])
        total += int(sob["base_samples"]) * (len(groups) + 2)
    return n_chunks(total, section)

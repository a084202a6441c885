"""The model settings of one draw: the nominal settings with every sampled factor applied.

A moment-arm scale ``s`` of a muscle multiplies the moment arms of all its heads and, so that
``r = -dL_mt/dtheta`` still holds, the change of each head's musculotendon length from its length at
0 deg: ``L_mt'(theta) = L_mt(0) + s (L_mt(theta) - L_mt(0))`` (a table that does not reach 0 deg is
scaled about its first angle). With the Pigeon geometry the polynomial coefficients are scaled, which
is the same thing.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence

import numpy as np

from elbowsim.model.geometry import GeometryTable
from elbowsim.model.settings import HeadParameters, ModelSettings, MuscleParameters
from elbowsim.uncertainty.parameters import ANTHROPOMETRIC_KINDS, HEAD_KINDS, Factor


def _scaled_table(table: GeometryTable, settings: ModelSettings, scales: Mapping[str, float]) -> GeometryTable:
    curves = dict(table.curves)
    for muscle, s in scales.items():
        keys = {h.name if h.name in table.curves else muscle for h in settings.muscles[muscle].heads}
        for key in sorted(keys):
            c = table.curves[key]
            reference = float(np.interp(max(0.0, float(c.angle_deg[0])), c.angle_deg, c.mt_length_m))
            curves[key] = dataclasses.replace(c, moment_arm_m=c.moment_arm_m * s,
                                              mt_length_m=reference + s * (c.mt_length_m - reference))
    return GeometryTable(path=table.path, curves=curves)


def _scaled_head(head: HeadParameters, values: Mapping[str, float]) -> HeadParameters:
    changes = {attr: getattr(head, attr) * values[f"{head.name}.{kind}"]
               for kind, attr in HEAD_KINDS.items() if f"{head.name}.{kind}" in values}
    return dataclasses.replace(head, **changes)


def perturbed_settings(settings: ModelSettings, factors: Sequence[Factor], row: Sequence[float]) -> ModelSettings:
    """``settings`` with each factor's value in ``row`` (same order as ``factors``) multiplied in."""
    values = {f.name: float(v) for f, v in zip(factors, row, strict=True)}
    muscles: dict[str, MuscleParameters] = dict(settings.muscles)
    scales: dict[str, float] = {}
    for m in settings.active_muscles:
        p = settings.muscles[m]
        s = values.get(f"{m}.moment_arm_scale", 1.0)
        coefficients = p.pigeon_coefficients
        if s != 1.0:
            scales[m] = s
            if coefficients is not None:
                coefficients = tuple(c * s for c in coefficients)
        muscles[m] = dataclasses.replace(p, heads=tuple(_scaled_head(h, values) for h in p.heads),
                                         pigeon_coefficients=coefficients)
    geometry = settings.geometry
    if scales and geometry.source == "table" and geometry.table is not None:
        geometry = dataclasses.replace(geometry, table=_scaled_table(geometry.table, settings, scales))
    a = settings.anthropometrics
    anthropometrics = dataclasses.replace(a, **{k: getattr(a, k) * values[f"anthropometrics.{k}"]
                                                for k in ANTHROPOMETRIC_KINDS if f"anthropometrics.{k}" in values})
    return dataclasses.replace(settings, muscles=muscles, geometry=geometry, anthropometrics=anthropometrics)

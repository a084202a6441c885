"""Muscle moment arms and musculotendon lengths as functions of the elbow angle.

Two sources:

* Pigeon, Yahia & Feldman (1996, J Biomech 29:1365) polynomial moment arms, in mm with theta in
  degrees, ``r = c0 + c1 1e-1 th + c2 1e-3 th^2 + c3 1e-5 th^3 + c4 1e-7 th^4 + c5 1e-9 th^5``,
  valid 0-140 deg. The musculotendon length is the exact integral of the same polynomial,
  ``L_mt(theta) = L_mt(0) - integral_0^theta r dtheta`` (theta in radians), so that r = -dL_mt/dtheta
  holds exactly (virtual work) rather than approximately.
* A user table (CSV: angle_deg, muscle, moment_arm_m, mt_length_m), e.g. exported from OpenSim,
  linearly interpolated and refused outside its angle range.

Sign convention: flexion positive, so flexor moment arms are positive and the triceps' negative.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from elbowsim.io.recording import DataError

PIGEON_VALID_RANGE_DEG = (0.0, 140.0)  # range of Pigeon et al.'s fits
# Scale of each coefficient: c_k multiplies 10^-(2k-1) th^k (k >= 1).
_PIGEON_SCALE = np.array([1.0, 1e-1, 1e-3, 1e-5, 1e-7, 1e-9])
TABLE_COLUMNS = ("angle_deg", "muscle", "moment_arm_m", "mt_length_m")


class GeometryTableError(DataError):
    """A geometry table that cannot be used; the message names the file, the problem and the fix."""


def _pigeon_scaled(coefficients: Sequence[float]) -> np.ndarray:
    coef = np.asarray(coefficients, dtype=float)
    if coef.shape != (6,) or not np.all(np.isfinite(coef)):
        raise ValueError(f"Pigeon coefficients must be 6 finite numbers c0..c5, got {list(coefficients)!r}")
    return coef * _PIGEON_SCALE


def pigeon_moment_arm_m(angle_deg: np.ndarray, coefficients: Sequence[float]) -> np.ndarray:
    """Pigeon et al. (1996) moment arm (m) at ``angle_deg`` from the six published coefficients (mm)."""
    scaled = _pigeon_scaled(coefficients)
    th = np.asarray(angle_deg, dtype=float)
    return np.polynomial.polynomial.polyval(th, scaled) * 1e-3


def pigeon_mt_length_m(
    angle_deg: np.ndarray, coefficients: Sequence[float], mt_length_at_0_m: float
) -> np.ndarray:
    """Musculotendon length (m): L_mt(0) minus the exact integral of the Pigeon moment arm.

    The polynomial is in degrees, so its antiderivative (mm deg) is converted to mm rad by pi/180.
    """
    scaled = _pigeon_scaled(coefficients)
    antiderivative = np.concatenate([[0.0], scaled / np.arange(1, 7)])  # coefficients of th^1..th^6
    th = np.asarray(angle_deg, dtype=float)
    excursion_m = np.polynomial.polynomial.polyval(th, antiderivative) * np.pi / 180.0 * 1e-3
    return mt_length_at_0_m - excursion_m


@dataclass(frozen=True)
class _TableCurve:
    angle_deg: np.ndarray
    moment_arm_m: np.ndarray
    mt_length_m: np.ndarray


@dataclass(frozen=True)
class GeometryTable:
    """A user-supplied geometry table, one curve per muscle, linearly interpolated in angle."""

    path: Path
    curves: dict[str, _TableCurve]

    @property
    def muscles(self) -> tuple[str, ...]:
        return tuple(self.curves)

    @classmethod
    def from_csv(cls, path: str | Path, *, consistency_tolerance_m: float = 0.002) -> GeometryTable:
        """Read and check a table; every problem is reported with the file name and a fix.

        Beyond format checks, the table must be self-consistent: its lengths must match the integral
        of its moment arms, L(th) - L(th_min) = -integral r dth (trapezoid rule), within
        ``consistency_tolerance_m``. This catches the usual export mistakes (moment arms in mm, or
        with the opposite sign convention), which would otherwise give wrong fibre velocities.
        """
        path = Path(path)
        if not path.is_file():
            raise GeometryTableError(
                f"{path}: geometry table not found (model.geometry.table); give a CSV with columns "
                f"{', '.join(TABLE_COLUMNS)} or set model.geometry.source: pigeon"
            )
        try:
            raw = pd.read_csv(path)
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
            raise GeometryTableError(f"{path}: not a readable CSV geometry table ({exc})") from exc
        missing = [c for c in TABLE_COLUMNS if c not in raw.columns]
        if missing:
            raise GeometryTableError(
                f"{path}: geometry table lacks columns {missing} (it has {list(raw.columns)}); "
                f"the header must be {','.join(TABLE_COLUMNS)}"
            )
        numeric = raw[["angle_deg", "moment_arm_m", "mt_length_m"]].apply(pd.to_numeric, errors="coerce")
        bad = ~np.isfinite(numeric.to_numpy(dtype=float)).all(axis=1)
        if bad.any():
            line = int(np.flatnonzero(bad)[0]) + 2  # header is line 1
            raise GeometryTableError(
                f"{path}, line {line}: angle_deg, moment_arm_m and mt_length_m must be finite numbers"
            )
        curves: dict[str, _TableCurve] = {}
        for muscle, rows in numeric.groupby(raw["muscle"].astype(str), sort=False):
            order = np.argsort(rows["angle_deg"].to_numpy(), kind="stable")
            angle = rows["angle_deg"].to_numpy(dtype=float)[order]
            arm = rows["moment_arm_m"].to_numpy(dtype=float)[order]
            length = rows["mt_length_m"].to_numpy(dtype=float)[order]
            if len(angle) < 2:
                raise GeometryTableError(f"{path}: muscle {muscle!r} has {len(angle)} row; give at least 2 angles")
            if np.any(np.diff(angle) == 0):
                dup = angle[np.flatnonzero(np.diff(angle) == 0)[0]]
                raise GeometryTableError(f"{path}: muscle {muscle!r} has angle {dup} deg twice; keep one row per angle")
            if np.any(length <= 0):
                raise GeometryTableError(f"{path}: muscle {muscle!r} has a non-positive mt_length_m; lengths are in metres")
            integrated = length[0] - np.concatenate(
                [[0.0], np.cumsum(0.5 * (arm[1:] + arm[:-1]) * np.diff(np.radians(angle)))]
            )
            worst = int(np.argmax(np.abs(integrated - length)))
            mismatch = float(abs(integrated[worst] - length[worst]))
            if mismatch > consistency_tolerance_m:
                raise GeometryTableError(
                    f"{path}: muscle {muscle!r}: mt_length_m disagrees with the integral of moment_arm_m by "
                    f"{mismatch * 1e3:.1f} mm at {angle[worst]:g} deg (tolerance "
                    f"{consistency_tolerance_m * 1e3:g} mm, model.geometry.table_tolerance_m); moment arms must "
                    "be in metres with r = -dL_mt/dtheta (flexion positive, flexors > 0)"
                )
            curves[str(muscle)] = _TableCurve(angle, arm, length)
        return cls(path=path, curves=curves)

    def _curve(self, muscle: str, angle_deg: np.ndarray) -> tuple[_TableCurve, np.ndarray]:
        if muscle not in self.curves:
            raise GeometryTableError(
                f"{self.path}: no rows for muscle {muscle!r} (it has {list(self.curves)}); add them or "
                "remove the muscle from model.active_muscles"
            )
        curve = self.curves[muscle]
        th = np.asarray(angle_deg, dtype=float)
        lo, hi = float(curve.angle_deg[0]), float(curve.angle_deg[-1])
        # The tolerance absorbs rounding in cos(omega t) at the cycle's ends; np.interp then clamps.
        if th.size and (th.min() < lo - 1e-9 or th.max() > hi + 1e-9):
            raise GeometryTableError(
                f"{self.path}: muscle {muscle!r} is tabulated for {lo:g}-{hi:g} deg but the motion spans "
                f"{th.min():g}-{th.max():g} deg; extend the table or narrow model.motion (no extrapolation)"
            )
        return curve, th

    def moment_arm_m(self, muscle: str, angle_deg: np.ndarray) -> np.ndarray:
        curve, th = self._curve(muscle, angle_deg)
        return np.interp(th, curve.angle_deg, curve.moment_arm_m)

    def mt_length_m(self, muscle: str, angle_deg: np.ndarray) -> np.ndarray:
        curve, th = self._curve(muscle, angle_deg)
        return np.interp(th, curve.angle_deg, curve.mt_length_m)

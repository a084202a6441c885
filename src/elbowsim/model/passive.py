"""Passive fibre force-length curves fLp(l), l = L_fibre / L0, as a fraction of F0.

* ``vilimek`` (the paper's), Vilimek (2007): fLp = l^3 exp(8 l - 12.9).
* ``thelen``, Thelen (2003, J Biomech Eng 125:70, eq. 3): fLp = (exp(kPE (l - 1)/e0) - 1)/(exp(kPE) - 1)
  with kPE = 4 and e0 = 0.6 (young adults), 0 below l = 1 (the formula turns negative there).
* ``millard``, Millard et al. (2013, J Biomech Eng 135:021005): OpenSim's FiberForceLengthCurve, two
  C2-continuous quintic Bezier corners from (1 + e0, 0) to (1 + e1, 1) with stiffness kLow at the foot and
  kIso = 2/(e1 - e0) at one F0; defaults e0 = 0, e1 = 0.7, kLow = 0.2, curviness 0.75; zero below and
  linear (slope kIso) beyond.
* ``none``: no passive force.

The active curve of the same muscle model, ``millard_active`` (OpenSim's ActiveForceLengthCurve: five
quintic Bezier corners through (lmin, ymin), the shallow ascending plateau, (1, 1) and (lmax, ymin)),
lives here too because it is built from the same corners.
"""

from __future__ import annotations

from math import comb

import numpy as np

PASSIVE_CURVES = ("vilimek", "thelen", "millard", "none")
THELEN_K_PE, THELEN_E0 = 4.0, 0.6
MILLARD_E0, MILLARD_E1, MILLARD_K_LOW, MILLARD_CURVINESS = 0.0, 0.7, 0.2, 0.75
# OpenSim's ActiveForceLengthCurve defaults: lmin, transition, lmax, shallow ascending slope, minimum value.
MILLARD_ACTIVE = (0.4441, 0.73, 1.8123, 0.8616, 0.1)


def vilimek_passive(length: np.ndarray) -> np.ndarray:
    """Vilimek (2007) l^3 exp(8 l - 12.9)."""
    length = np.asarray(length, dtype=float)
    return length**3 * np.exp(8.0 * length - 12.9)


def thelen_passive(length: np.ndarray, k_pe: float = THELEN_K_PE, e0: float = THELEN_E0) -> np.ndarray:
    """Thelen (2003) exponential, clamped at 0 for slack fibres (l <= 1)."""
    length = np.asarray(length, dtype=float)
    value = np.expm1(k_pe * (length - 1.0) / e0) / np.expm1(k_pe)
    return np.where(length > 1.0, value, 0.0)


def _corner(x0: float, y0: float, k0: float, x1: float, y1: float, k1: float, c: float) -> np.ndarray:
    """Six control points (x, y) of a quintic Bezier corner between two tangent lines (Millard 2012)."""
    xc = (y1 - y0 - x1 * k1 + x0 * k0) / (k0 - k1)  # the tangent lines' intersection
    yc = (xc - x1) * k1 + y1
    p1 = (x0 + c * (xc - x0), y0 + c * (yc - y0))
    p4 = (x1 + c * (xc - x1), y1 + c * (yc - y1))
    return np.array([(x0, y0), p1, p1, p4, p4, (x1, y1)], dtype=float)


def _bezier(points: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x(u), y(u) of a quintic Bezier curve (Bernstein form)."""
    binom = np.array([1.0, 5.0, 10.0, 10.0, 5.0, 1.0])
    k = np.arange(6)
    basis = binom * u[:, None] ** k * (1.0 - u[:, None]) ** (5 - k)
    return basis @ points[:, 0], basis @ points[:, 1]


# The power-basis coefficients of a quintic Bezier curve: c_j = sum_k BERNSTEIN_TO_POWER[j, k] P_k.
BERNSTEIN_TO_POWER = np.array([[comb(5, j) * comb(j, k) * (-1) ** (j - k) if k <= j else 0 for k in range(6)]
                               for j in range(6)], dtype=float)


def _horner(coefficients: np.ndarray, u: np.ndarray) -> np.ndarray:
    out = np.full_like(u, coefficients[-1])
    for c in coefficients[-2::-1]:
        out = out * u + c
    return out


def _bezier_y_at_x(points: np.ndarray, x: np.ndarray) -> np.ndarray:
    """y at abscissa x inside the segment. x(u) is monotone: eight halvings bracket u, then Newton steps
    on the power-basis polynomial (a step leaving the bracket halves it instead). Each x stops on its own,
    when x(u) - x is at rounding level or u moves by at most 1e-15 (at most 60 steps), so its value does
    not depend on the other x it is evaluated with. Vectorised over x; the uncertainty stage evaluates
    many draws at once."""
    cx, cy = BERNSTEIN_TO_POWER @ points[:, 0], BERNSTEIN_TO_POWER @ points[:, 1]
    dcx = cx[1:] * np.arange(1, 6)
    lo, hi = np.zeros_like(x), np.ones_like(x)
    for _ in range(8):
        mid = 0.5 * (lo + hi)
        below = _horner(cx, mid) < x
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    u = 0.5 * (lo + hi)
    floor = 4.0 * np.finfo(float).eps * np.maximum(np.abs(x), 1.0)  # x(u) - x cannot get below rounding
    done = np.zeros(x.shape, dtype=bool)
    for _ in range(60):
        f = _horner(cx, u) - x
        done |= np.abs(f) <= floor
        if done.all():
            break
        lo, hi = np.where(f < 0, u, lo), np.where(f < 0, hi, u)
        slope = _horner(dcx, u)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = u - f / slope
        # A step onto the bracket's end is kept: at a root f = 0 makes the step u itself, which is that end.
        new = np.where(done, u, np.where((step >= lo) & (step <= hi), step, 0.5 * (lo + hi)))
        done |= np.abs(new - u) <= 1e-15
        u = new
    return _horner(cy, u)


def millard_passive(length: np.ndarray, e0: float = MILLARD_E0, e1: float = MILLARD_E1,
                    k_low: float = MILLARD_K_LOW, curviness: float = MILLARD_CURVINESS,
                    k_iso: float | None = None) -> np.ndarray:
    """Millard passive curve as OpenSim 4 builds it (SmoothSegmentedFunctionFactory); ``k_iso`` defaults
    to 2/(e1 - e0)."""
    length = np.atleast_1d(np.asarray(length, dtype=float))
    k_iso = 2.0 / (e1 - e0) if k_iso is None else k_iso
    x_zero, x_iso = 1.0 + e0, 1.0 + e1
    x_low = x_zero + min(0.1 / k_iso, 0.1 * (x_iso - x_zero))
    x_foot = x_zero + 0.5 * (x_low - x_zero)
    y_low = k_low * (x_low - x_foot)
    c = 0.1 + 0.8 * curviness  # OpenSim's scaling of the user's curviness
    foot = _corner(x_zero, 0.0, 0.0, x_low, y_low, k_low, c)
    rise = _corner(x_low, y_low, k_low, x_iso, 1.0, k_iso, c)
    out = np.where(length >= x_iso, 1.0 + k_iso * (length - x_iso), 0.0)
    for points, a, b in ((foot, x_zero, x_low), (rise, x_low, x_iso)):
        inside = (length > a) & (length < b)
        if inside.any():
            out[inside] = _bezier_y_at_x(points, length[inside])
    return out


def _piecewise(corners: list[np.ndarray], length: np.ndarray, below: float, above: np.ndarray) -> np.ndarray:
    """Evaluate consecutive Bezier corners; ``below`` left of the first, ``above`` right of the last."""
    out = np.where(length <= corners[0][0, 0], below, above)
    for points in corners:  # the ends are included: a length at a joint takes the next corner's value
        inside = (length >= points[0, 0]) & (length <= points[-1, 0])
        if inside.any():
            out[inside] = _bezier_y_at_x(points, length[inside])
    return out


def millard_active(length: np.ndarray, min_length: float = MILLARD_ACTIVE[0],
                   transition_length: float = MILLARD_ACTIVE[1], max_length: float = MILLARD_ACTIVE[2],
                   shallow_slope: float = MILLARD_ACTIVE[3], minimum: float = MILLARD_ACTIVE[4]) -> np.ndarray:
    """Millard active force-length curve as OpenSim 4 builds it (createFiberActiveForceLengthCurve with
    curviness 1, the value ActiveForceLengthCurve uses); ``minimum`` outside [min_length, max_length]."""
    length = np.atleast_1d(np.asarray(length, dtype=float))
    x0, x1, x2, x3 = min_length, transition_length, 1.0, max_length
    c = 0.1 + 0.8 * 1.0
    delta = 0.05 * x2  # half the shoulder's width
    xs = x2 - delta
    y1 = 1.0 - shallow_slope * (xs - x1)
    k01 = 1.25 * y1 / (x1 - x0)
    x01, y01 = x0 + 0.5 * (x1 - x0), 0.5 * y1
    x1s, y1s = x1 + 0.5 * (xs - x1), y1 + 0.5 * (1.0 - y1)
    x23 = (x2 + delta) + 0.5 * (x3 - (x2 + delta))
    k23 = -1.0 / ((x3 - delta) - (x2 + delta))
    corners = [_corner(x0, minimum, 0.0, x01, y01, k01, c), _corner(x01, y01, k01, x1s, y1s, shallow_slope, c),
               _corner(x1s, y1s, shallow_slope, x2, 1.0, 0.0, c), _corner(x2, 1.0, 0.0, x23, 0.5, k23, c),
               _corner(x23, 0.5, k23, x3, minimum, 0.0, c)]
    return _piecewise(corners, length, minimum, np.full(length.shape, minimum))


def passive_force_length(length: np.ndarray, curve: str = "vilimek", millard: dict[str, float] | None = None) -> np.ndarray:
    """The passive force-length factor fLp(l) of the named curve (one of ``PASSIVE_CURVES``); ``millard``:
    the Millard curve's parameters (``millard_passive``'s keyword arguments), its defaults when None."""
    if curve == "vilimek":
        return vilimek_passive(length)
    if curve == "thelen":
        return thelen_passive(length)
    if curve == "millard":
        return millard_passive(length, **(millard or {})).reshape(np.shape(length))
    if curve == "none":
        return np.zeros(np.shape(length))
    raise ValueError(f"model.passive_curve: must be one of {list(PASSIVE_CURVES)}, got {curve!r}")

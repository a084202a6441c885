"""Random static-optimisation frames shared by the solver tests."""

from __future__ import annotations

import numpy as np

from elbowsim.optimise.problem import Problem

# Biceps, brachioradialis, triceps and brachialis maximum isometric forces (N), the model's defaults.
F0 = np.array([1059.9, 261.33, 2047.1, 987.26])


def random_problem(seed: int, n: int, m: int = 3, *, beyond_fraction: float = 0.05) -> Problem:
    """Random frames: both moment signs, 8 % zero-capacity muscles, half with passive force, 10 % within
    1e-7 of the reachable limit, ``beyond_fraction`` beyond it (infeasible)."""
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.005, 0.05, (n, m)) * rng.choice([-1.0, 1.0], (n, m))
    active = rng.uniform(50.0, 1500.0, (n, m))
    active[rng.random((n, m)) < 0.08] = 0.0
    passive = rng.uniform(0.0, 400.0, (n, m)) * (rng.random((n, m)) < 0.5)
    c = r * active
    smin, smax = np.minimum(c, 0).sum(axis=1), np.maximum(c, 0).sum(axis=1)
    kind = rng.random(n)
    frac = rng.uniform(0.0, 1.0, n) ** 2
    rhs = np.where(rng.random(n) < 0.5, frac * smax, frac * smin)
    near = kind < 0.1
    rhs[near] = np.where(rng.random(near.sum()) < 0.5, smax[near], smin[near]) * (1 - 1e-7)
    beyond = (kind >= 0.1) & (kind < 0.1 + beyond_fraction)
    rhs[beyond] = smax[beyond] + rng.uniform(0.01, 5.0, beyond.sum())
    return Problem(time_s=np.arange(n) * 0.01, muscles=tuple(f"m{i}" for i in range(m)), moment_arm_m=r,
                   active_capacity_N=active, passive_force_N=passive, max_isometric_force_N=F0[:m],
                   required_moment_Nm=rhs + (r * passive).sum(axis=1))

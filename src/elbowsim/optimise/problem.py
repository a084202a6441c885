"""The per-frame static-optimisation problem shared by every criterion and solver.

Each frame j asks for activations a_j (one per muscle) with

    sum_i r_ji (A_ji a_ji + P_ji) = M_j,   lower_ji <= a_ji <= upper_ji

where r is the moment arm (m), A the active force capacity (N), P the passive force (N) and M the
moment the muscles must produce (Nm, flexion positive). The constraint is linear in a:
``coef @ a = rhs`` with ``coef = r A`` (Nm per unit activation) and ``rhs = M - sum r P``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd


@dataclass(frozen=True)
class Problem:
    """All frames of one static-optimisation problem, as arrays (frames x muscles)."""

    time_s: np.ndarray
    muscles: tuple[str, ...]
    moment_arm_m: np.ndarray
    active_capacity_N: np.ndarray
    passive_force_N: np.ndarray
    max_isometric_force_N: np.ndarray
    required_moment_Nm: np.ndarray
    lower: np.ndarray = field(default=None)  # type: ignore[assignment]
    upper: np.ndarray = field(default=None)  # type: ignore[assignment]
    owners: tuple[str, ...] | None = None  # per head: the muscle each unknown belongs to

    def __post_init__(self) -> None:
        n, m = len(self.time_s), len(self.muscles)
        for name in ("moment_arm_m", "active_capacity_N", "passive_force_N"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != (n, m):
                raise ValueError(f"Problem.{name} has shape {arr.shape}, expected (frames, muscles) = {(n, m)}")
            object.__setattr__(self, name, arr)
        f0 = np.asarray(self.max_isometric_force_N, dtype=float)
        if f0.shape != (m,) or np.any(f0 <= 0):
            raise ValueError("Problem.max_isometric_force_N must hold one positive force per muscle")
        object.__setattr__(self, "max_isometric_force_N", f0)
        moment = np.asarray(self.required_moment_Nm, dtype=float)
        if moment.shape != (n,):
            raise ValueError(f"Problem.required_moment_Nm has shape {moment.shape}, expected ({n},)")
        object.__setattr__(self, "required_moment_Nm", moment)
        object.__setattr__(self, "time_s", np.asarray(self.time_s, dtype=float))
        lower = np.zeros((n, m)) if self.lower is None else np.broadcast_to(self.lower, (n, m)).astype(float)
        upper = np.ones((n, m)) if self.upper is None else np.broadcast_to(self.upper, (n, m)).astype(float)
        if np.any(lower > upper):
            raise ValueError("Problem bounds: lower exceeds upper for some frame and muscle")
        object.__setattr__(self, "lower", lower)
        object.__setattr__(self, "upper", upper)

    @property
    def n_frames(self) -> int:
        return len(self.time_s)

    @property
    def n_muscles(self) -> int:
        return len(self.muscles)

    @property
    def coef(self) -> np.ndarray:
        """Moment per unit activation, r A (Nm), frames x muscles."""
        return self.moment_arm_m * self.active_capacity_N

    @property
    def rhs(self) -> np.ndarray:
        """Moment left for the active forces, M - sum r P (Nm), per frame."""
        return self.required_moment_Nm - np.sum(self.moment_arm_m * self.passive_force_N, axis=1)

    def forces(self, activation: np.ndarray) -> np.ndarray:
        """Muscle forces F = A a + P (N) for activations of shape frames x muscles."""
        return self.active_capacity_N * activation + self.passive_force_N

    def subset(self, frames: np.ndarray | slice) -> Problem:
        """The same problem restricted to some frames."""
        return Problem(
            time_s=self.time_s[frames],
            muscles=self.muscles,
            moment_arm_m=self.moment_arm_m[frames],
            active_capacity_N=self.active_capacity_N[frames],
            passive_force_N=self.passive_force_N[frames],
            max_isometric_force_N=self.max_isometric_force_N,
            required_moment_Nm=self.required_moment_Nm[frames],
            lower=self.lower[frames],
            upper=self.upper[frames],
            owners=self.owners,
        )

    @classmethod
    def from_frames(cls, frames: pd.DataFrame, muscles: list[str] | None = None,
                    activation: str = "shared") -> Problem:
        """Build the problem from the tidy frames table (one row per time and head).

        ``activation="per_head"`` makes every head an unknown, named by its head. ``"shared"`` gives each
        muscle one activation for all its heads: its moment arm is the F0-weighted mean r of its heads',
        and its capacity and passive force are chosen so that r A = sum r_h A_h and r P = sum r_h P_h,
        which keeps the moment balance exact (they are the sums of the heads' when, as in the Pigeon
        and OpenSim models, the heads share one moment arm); F0 is the heads' sum.
        """
        required = {"time_s", "muscle", "moment_arm_m", "active_capacity_N", "passive_force_N",
                    "max_isometric_force_N", "required_moment_Nm"}
        missing = required - set(frames.columns)
        if missing:
            raise ValueError(f"frames table lacks columns {sorted(missing)}")
        if activation not in ("shared", "per_head"):
            raise ValueError(f"model.activation: must be 'shared' or 'per_head', got {activation!r}")
        frames = frames if "head" in frames.columns else frames.assign(head=frames["muscle"])
        order = list(dict.fromkeys(frames["muscle"])) if muscles is None else list(muscles)
        absent = sorted(set(order) - set(frames["muscle"]))
        if absent:
            raise ValueError(f"frames table has no rows for muscle(s) {absent}")
        frames = frames[frames["muscle"].isin(order)]
        heads = [h for m in order for h in dict.fromkeys(frames.loc[frames["muscle"] == m, "head"])]
        times = np.sort(frames["time_s"].unique())

        def wide(col: str) -> np.ndarray:
            return frames.pivot(index="time_s", columns="head", values=col)[heads].to_numpy(dtype=float)

        moment = frames.groupby("time_s")["required_moment_Nm"].first().loc[times].to_numpy(dtype=float)
        f0 = frames.groupby("head")["max_isometric_force_N"].first().loc[heads].to_numpy(dtype=float)
        arm, active, passive = wide("moment_arm_m"), wide("active_capacity_N"), wide("passive_force_N")
        owner = frames.groupby("head")["muscle"].first().loc[heads].to_numpy()
        owners = tuple(str(o) for o in owner) if activation == "per_head" else None
        if activation == "shared":
            member = np.array([[o == m for o in owner] for m in order], dtype=float).T  # heads x muscles
            muscle_f0 = f0 @ member
            arm_eff = (arm * f0) @ member / muscle_f0
            active, passive = (arm * active) @ member / arm_eff, (arm * passive) @ member / arm_eff
            arm, f0, heads = arm_eff, muscle_f0, order
        return cls(time_s=times, muscles=tuple(heads), moment_arm_m=arm, active_capacity_N=active,
                   passive_force_N=passive, max_isometric_force_N=f0, required_moment_Nm=moment, owners=owners)

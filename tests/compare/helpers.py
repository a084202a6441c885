"""Small synthetic tables shared by the comparison tests: activations, EMG summaries, metric rows."""

from __future__ import annotations

import numpy as np
import pandas as pd

from elbowsim.compare.tables import J1

T = np.linspace(0.0, 2.0, 201)  # the model's frame grid: 0.01 s steps
MUSCLES = ("biceps", "brachioradialis", "triceps")
HILL = [f"hill_langmuir_k{k}" for k in (1, 2, 3, 4)]
ALL_CRITERIA = [J1, *HILL]
SETTINGS = {"delay_s": 0.05, "lag_search_s": 0.15, "onset_threshold": 0.5}


def bump(t: np.ndarray, centre: float = 1.0, width: float = 0.3) -> np.ndarray:
    return np.exp(-0.5 * ((t - centre) / width) ** 2)


def activation_table(curves: dict[str, dict[str, np.ndarray]], *, t: np.ndarray = T, method: str = "global",
                     status: dict[str, np.ndarray] | None = None,
                     objective: dict[str, np.ndarray] | None = None) -> pd.DataFrame:
    """Tidy activations table: curves[criterion][muscle] -> activation over t. Triceps is the extensor."""
    rows = []
    for criterion, per_muscle in curves.items():
        obj = objective[criterion] if objective else sum(a**2 for a in per_muscle.values())
        st = status[criterion] if status and criterion in status else np.full(t.size, "optimal", dtype=object)
        for muscle, a in per_muscle.items():
            arm = -0.02 if muscle == "triceps" else 0.04
            force = 1000.0 * a
            rows.append(pd.DataFrame({
                "criterion": criterion, "method": method, "time_s": t, "muscle": muscle, "activation": a,
                "force_N": force, "normalised_force": a, "moment_Nm": arm * force, "status": st,
                "objective": obj, "certified_gap": 1e-10}))
    return pd.concat(rows, ignore_index=True)


def emg_tables(curves: dict[str, np.ndarray], n_participants: int = 5, noise: float = 0.004, seed: int = 0,
               t: np.ndarray = T) -> tuple[pd.DataFrame, pd.DataFrame]:
    rng = np.random.default_rng(seed)
    parts = []
    for i in range(n_participants):
        for muscle, mean in curves.items():
            parts.append(pd.DataFrame({"participant": f"P{i:02d}", "time_s": t, "muscle": muscle,
                                       "mean": mean + rng.normal(0, noise, t.size), "sd": 0.01, "n_cycles": 10}))
    summary = pd.concat(parts, ignore_index=True)
    cohort = summary.groupby(["time_s", "muscle"], as_index=False).agg(mean=("mean", "mean"), sd=("mean", "std"))
    cohort["n_participants"] = n_participants
    return summary, cohort


def claims_curves() -> dict[str, dict[str, np.ndarray]]:
    """Five criteria built so that every claim holds (the J1-J2 differences stay below 0.05)."""
    b = bump(T)
    return {
        J1: {"biceps": 0.10 * b, "brachioradialis": 0.05 * b, "triceps": 0.004 * b},
        HILL[0]: {"biceps": 0.13 * b, "brachioradialis": 0.0 * b, "triceps": 0.001 * b},
        HILL[1]: {"biceps": 0.11 * b, "brachioradialis": 0.04 * b, "triceps": 0.003 * b},
        HILL[2]: {"biceps": 0.10 * b, "brachioradialis": 0.05 * b, "triceps": 0.005 * b},
        HILL[3]: {"biceps": 0.09 * b, "brachioradialis": 0.06 * b, "triceps": 0.008 * b},
    }


EMG_MEANS = {"biceps": 0.09 * bump(T), "brachioradialis": 0.06 * bump(T), "triceps": 0.05 + 0.0 * T}


def participant_metrics(n: int = 8, seed: int = 4) -> pd.DataFrame:
    """Per-participant metric rows: three criteria with shifted RMSE levels and participant offsets."""
    rng = np.random.default_rng(seed)
    rows = []
    for muscle in ("biceps", "triceps"):
        for i in range(n):
            offset = rng.normal(0, 0.02)
            for j, criterion in enumerate([J1, HILL[0], HILL[3]]):
                rows.append({"level": "participant", "participant": f"P{i}", "muscle": muscle,
                             "criterion": criterion, "method": "global",
                             "rmse": 0.05 + 0.01 * j + offset + rng.normal(0, 0.004),
                             "pearson_r": 0.8 - 0.05 * j + rng.normal(0, 0.05)})
    rows.append({"level": "cohort", "participant": "all", "muscle": "biceps", "criterion": J1,
                 "method": "global", "rmse": 99.0, "pearson_r": 0.0})  # must be ignored
    return pd.DataFrame(rows)


def real_status_table() -> pd.DataFrame:
    """Five frames, three muscles, global and SLSQP, with the status values solvers.solve writes.

    Frame 0.02: brachioradialis has no capacity (zero_capacity, activation 0) in both methods.
    Frame 0.03: infeasible for both (activations NaN). Frame 0.04: SLSQP failed.
    SLSQP's objective is worse by 1e-3 at 0.01 (activations differ by 0.02) and by 1e-12 at 0.00 (tie).
    """
    t = np.array([0.0, 0.01, 0.02, 0.03, 0.04])
    rows = []
    for method, solved in (("global", "optimal"), ("slsqp", "local_optimum")):
        status = {m: np.array([solved] * 3 + ["infeasible", solved if method == "global" else "slsqp_failed"],
                              dtype=object) for m in MUSCLES}
        status["brachioradialis"][2] = "zero_capacity"
        a = {"biceps": np.array([0.2, 0.3, 0.4, np.nan, 0.2]), "brachioradialis": np.array([0.1, 0.1, 0.0, np.nan, 0.1]),
             "triceps": np.array([0.0, 0.0, 0.0, np.nan, 0.0])}
        obj = np.array([0.05, 0.10, 0.16, np.nan, 0.05])
        if method == "slsqp":
            a["biceps"] = a["biceps"] + np.array([0.0, 0.02, 0.0, 0.0, 0.3])
            obj = obj + np.array([1e-12, 1e-3, 0.0, 0.0, 0.5])
        for muscle in MUSCLES:
            rows.append(pd.DataFrame({
                "criterion": HILL[3], "method": method, "time_s": t, "muscle": muscle, "activation": a[muscle],
                "force_N": 1000 * a[muscle], "normalised_force": a[muscle], "moment_Nm": 40 * a[muscle],
                "status": status[muscle], "objective": obj,
                "certified_gap": 0.0 if method == "global" else np.nan}))
    return pd.concat(rows, ignore_index=True)


def near_zero_capacity_table() -> tuple[pd.DataFrame, pd.DataFrame]:
    """Claims data where J2 drives brachioradialis to activation 1 in two frames with 1 % capacity.

    The normalised force there is a * 0.01, so the criteria barely differ in force; the activations differ
    by ~0.95 in those two frames only.
    """
    curves = claims_curves()
    acts = activation_table(curves)
    near = acts["time_s"].isin([0.9, 0.91]) & (acts["muscle"] == "brachioradialis")
    capacity = np.where(near, 0.01, 1.0)
    passive = 0.0
    for k in (2, 3, 4):
        hit = near & (acts["criterion"] == HILL[k - 1])
        acts.loc[hit, "activation"] = 1.0
    acts["normalised_force"] = acts["activation"] * capacity + passive
    acts["force_N"] = 1000 * acts["normalised_force"]
    acts["moment_Nm"] = np.where(acts["muscle"] == "triceps", -0.02, 0.04) * acts["force_N"]
    _, cohort = emg_tables(EMG_MEANS, n_participants=3)
    return acts, cohort


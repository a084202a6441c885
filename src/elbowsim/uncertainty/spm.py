"""SPM over the cycle: per criterion and muscle, a one-sample SPM{t} of the participants' EMG minus the
prediction (spm1d, the optional extra ``spm``), and the supra-threshold clusters where they differ.

The test runs on every frame of the cycle. The prediction is the certified optimum in every frame; where
it is undetermined (active capacity below ``min_capacity_fraction`` F0) the cluster table says so
(``touches_undetermined``), since a difference there says little about the criterion.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from elbowsim.compare.tables import (
    check_same_times,
    method_criterion_rows,
    predicted_activation_table,
    require_columns,
)

SPM_CLUSTER_COLUMNS = ["criterion", "muscle", "n_participants", "alpha", "threshold_t", "cluster", "start_s",
                       "end_s", "extent_s", "p_value", "sign", "touches_undetermined"]
SPM_CURVE_COLUMNS = ["criterion", "muscle", "time_s", "t", "threshold_t", "mean_difference", "undetermined"]
MIN_PARTICIPANTS = 3


def spm_available() -> bool:
    try:
        import spm1d  # noqa: F401
    except ImportError:
        return False
    return True


def _participant_emg(summary: pd.DataFrame, muscle: str, times: np.ndarray) -> np.ndarray:
    """Participants x frames of one muscle's mean EMG; participants with a missing frame are left out."""
    part = summary[summary["muscle"] == muscle].pivot(index="participant", columns="time_s", values="mean")
    part = part.sort_index(axis=1)
    if part.empty:
        return np.empty((0, len(times)))
    check_same_times(times, part.columns.to_numpy(dtype=float), f"EMG summary ({muscle})")
    values = part.to_numpy(dtype=float)
    return values[np.isfinite(values).all(axis=1)]


def spm_tests(activations: pd.DataFrame, summary: pd.DataFrame, *, alpha: float, min_capacity_fraction: float,
              frames: pd.DataFrame | None = None, method: str = "global") -> tuple[pd.DataFrame, pd.DataFrame]:
    """(clusters, curves): the supra-threshold clusters of every criterion x muscle with EMG of at least
    :data:`MIN_PARTICIPANTS` participants (two-tailed, ``alpha``; ``sign`` +1 where the EMG is above the
    prediction), and the SPM{t} curve with its critical threshold per frame."""
    import spm1d

    require_columns(summary, ("participant", "time_s", "muscle", "mean"), "EMG summary")
    clusters, curves = [], []
    for criterion in dict.fromkeys(activations.loc[activations["method"] == method, "criterion"]):
        sel = method_criterion_rows(activations, method, criterion)
        solved = sel.pivot(index="time_s", columns="muscle", values="activation").sort_index()
        determined = predicted_activation_table(activations, method=method, criterion=criterion,
                                                min_capacity_fraction=min_capacity_fraction, frames=frames)
        times = solved.index.to_numpy(dtype=float)
        for muscle in [m for m in solved.columns if m in set(summary["muscle"])]:
            emg = _participant_emg(summary, muscle, times)
            prediction = solved[muscle].to_numpy(dtype=float)
            if len(emg) < MIN_PARTICIPANTS or not np.isfinite(prediction).all():
                continue
            diff = emg - prediction[None, :]
            inference = spm1d.stats.ttest(diff, 0.0).inference(alpha=alpha, two_tailed=True, interp=True)
            undetermined = ~np.isfinite(determined[muscle].reindex(times).to_numpy(dtype=float))
            curves.append(pd.DataFrame({"criterion": criterion, "muscle": muscle, "time_s": times,
                                        "t": np.asarray(inference.z, dtype=float),
                                        "threshold_t": float(inference.zstar),
                                        "mean_difference": diff.mean(axis=0), "undetermined": undetermined}))
            dt = float(np.mean(np.diff(times)))
            for i, c in enumerate(inference.clusters, start=1):
                lo, hi = (times[0] + float(e) * dt for e in c.endpoints)
                inside = (times >= lo - 1e-12) & (times <= hi + 1e-12)
                clusters.append({"criterion": criterion, "muscle": muscle, "n_participants": len(emg),
                                 "alpha": alpha, "threshold_t": float(inference.zstar), "cluster": i,
                                 "start_s": lo, "end_s": hi, "extent_s": hi - lo, "p_value": float(c.P),
                                 "sign": int(c.csign), "touches_undetermined": bool(undetermined[inside].any())})
    return (pd.DataFrame(clusters, columns=SPM_CLUSTER_COLUMNS),
            pd.concat(curves, ignore_index=True)[SPM_CURVE_COLUMNS] if curves else pd.DataFrame(columns=SPM_CURVE_COLUMNS))

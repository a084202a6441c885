"""Out of sample: leave one participant out, fit on the others, predict the one left out.

For each criterion of the comparison (J1, each fixed k) the delay is fitted on the others (the least
pooled MSE, one gain per participant), and for "fitted k" the k and the delay together over the grid;
the held-out participant is then predicted with the others' mean gain and that delay, so no number of the
prediction comes from the participant predicted. Per muscle the held-out RMSE (in the EMG's
normalisation) and Pearson r are reported, and the repeated-measures test of the criteria is run on the
held-out errors (docs/criteria-inference.md).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from elbowsim.compare.inverse import Curves, FitSums, pooled_fit, shifted_later
from elbowsim.compare.metrics import rmse_and_r

FITTED = "fitted_k"


def _train_weights(p: int) -> np.ndarray:
    """One row per held-out participant: 1 for the others, 0 for it."""
    return 1.0 - np.eye(p)


def held_out_rows(curves: Curves, held: int, criterion: int, delay_s: float, gain: float,
                  label: str) -> list[dict]:
    """Participant ``held``'s rows (one per muscle with EMG): ``criterion``'s prediction times ``gain``
    against the EMG shifted later by ``delay_s``, labelled ``label``."""
    e = shifted_later(curves.emg[held], curves.time_s, np.array([delay_s]))[0]
    pred = gain * curves.of(held)[criterion]
    rows = []
    for j, muscle in enumerate(curves.muscles):
        if not np.isfinite(curves.emg[held, :, j]).any():
            continue
        n, rmse, r = rmse_and_r(pred[:, j], e[:, j])
        rows.append({"participant": curves.participants[held], "muscle": muscle, "criterion": label,
                     "k": float(curves.k[criterion]), "delay_s": delay_s, "gain": gain, "n_samples": n,
                     "rmse": rmse, "pearson_r": r})
    return rows


def leave_one_participant_out(curves: Curves, sums: FitSums, fixed: list[int], family: np.ndarray) -> pd.DataFrame:
    """Held-out metrics per participant, muscle and criterion (the ``fixed`` criteria by their labels and
    the family's fitted k as :data:`FITTED`), each fitted on the other participants only."""
    gain, sse, n = sums.pooled()
    p, d = len(curves.participants), len(sums.delays_s)
    if p < 2:
        raise ValueError(f"leave-one-participant-out needs >= 2 participants with EMG, have {p}")
    weights = _train_weights(p)
    rows: list[dict] = []
    for c in fixed:
        best, _ = pooled_fit(sse[:, [c]], n[:, [c]], weights)
        for held in range(p):
            j = int(best[held] % d)
            train = weights[held] > 0
            g = float(gain[train, c, j].mean())
            rows += held_out_rows(curves, held, c, float(sums.delays_s[j]), g, curves.labels[c])
    best, _ = pooled_fit(sse[:, family], n[:, family], weights)
    for held in range(p):
        c, j = int(family[best[held] // d]), int(best[held] % d)
        train = weights[held] > 0
        g = float(gain[train, c, j].mean())
        rows += held_out_rows(curves, held, c, float(sums.delays_s[j]), g, FITTED)
    return pd.DataFrame(rows)


def out_of_sample_summary(table: pd.DataFrame, order: list[str]) -> pd.DataFrame:
    """Per muscle and criterion the mean (and SD) over held-out participants of RMSE and r, and the rank
    of the mean RMSE within the muscle (1 = lowest)."""
    g = table.groupby(["muscle", "criterion"], sort=False)
    out = g.agg(n_participants=("participant", "nunique"), rmse_mean=("rmse", "mean"), rmse_sd=("rmse", "std"),
                pearson_r_mean=("pearson_r", "mean"), pearson_r_sd=("pearson_r", "std"),
                k_mean=("k", "mean"), delay_s_mean=("delay_s", "mean")).reset_index()
    out["criterion"] = pd.Categorical(out["criterion"], categories=order, ordered=True)
    out = out.sort_values(["muscle", "criterion"]).reset_index(drop=True)
    out["rmse_rank"] = out.groupby("muscle")["rmse_mean"].rank(method="min").astype(int)
    out["criterion"] = out["criterion"].astype(str)
    return out

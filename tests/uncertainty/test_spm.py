"""SPM{t} of EMG minus prediction: a known difference is found where it is, and nowhere else."""

import numpy as np
import pandas as pd
import pytest

from elbowsim.uncertainty.spm import spm_tests

spm1d = pytest.importorskip("spm1d", reason="the optional extra spm (spm1d) is not installed")

TIMES = np.round(np.linspace(0.0, 2.0, 201), 10)


def _activations(prediction: np.ndarray) -> pd.DataFrame:
    return pd.DataFrame({"criterion": "sum_squared_activation", "method": "global", "time_s": TIMES,
                         "muscle": "biceps", "activation": prediction, "status": "optimal",
                         "normalised_force": prediction, "force_N": 0.0, "moment_Nm": 0.0, "objective": 0.0,
                         "certified_gap": 0.0})


def _summary(prediction: np.ndarray, bump: np.ndarray, n: int = 12, seed: int = 4) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for p in range(n):
        # Smooth participant noise (a random mix of low-frequency sines) around prediction + bump.
        noise = sum(rng.normal(0, 0.01) * np.sin((k + 1) * np.pi * TIMES / 2 + rng.uniform(0, 6)) for k in range(4))
        rows.append(pd.DataFrame({"participant": f"P{p:02d}", "time_s": TIMES, "muscle": "biceps",
                                  "mean": prediction + bump + noise, "sd": 0.01, "n_cycles": 10}))
    return pd.concat(rows, ignore_index=True)


def test_a_known_difference_is_one_cluster_in_its_place():
    prediction = 0.2 + 0.1 * np.sin(np.pi * TIMES / 2)
    bump = 0.08 * np.exp(-0.5 * ((TIMES - 1.2) / 0.08) ** 2)
    clusters, curves = spm_tests(_activations(prediction), _summary(prediction, bump), alpha=0.05,
                                 min_capacity_fraction=0.0)
    assert len(clusters) == 1
    c = clusters.iloc[0]
    assert c["sign"] == 1 and c["p_value"] < 0.05 and c["n_participants"] == 12
    assert 1.0 < c["start_s"] < 1.2 < c["end_s"] < 1.4
    assert not c["touches_undetermined"]
    # The SPM{t} is the one-sample t statistic of the differences, frame by frame.
    diff = _summary(prediction, bump).pivot(index="participant", columns="time_s", values="mean").to_numpy() - prediction
    t = diff.mean(axis=0) / (diff.std(axis=0, ddof=1) / np.sqrt(len(diff)))
    np.testing.assert_allclose(curves["t"].to_numpy(), t, rtol=1e-9)


def test_no_difference_gives_no_cluster_and_few_participants_are_skipped():
    prediction = 0.2 + 0.1 * np.sin(np.pi * TIMES / 2)
    clusters, curves = spm_tests(_activations(prediction), _summary(prediction, 0.0 * TIMES), alpha=0.05,
                                 min_capacity_fraction=0.0)
    assert clusters.empty and len(curves) == 201
    clusters, curves = spm_tests(_activations(prediction), _summary(prediction, 0.0 * TIMES, n=2), alpha=0.05,
                                 min_capacity_fraction=0.0)
    assert clusters.empty and curves.empty

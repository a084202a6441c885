"""Leave one condition out: each condition predicted from the delays, k and gains fitted on the others."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest

from elbowsim.compare.inverse import Curves, shifted_later
from elbowsim.compare.out_of_condition import (
    curves_from_tables,
    leave_one_condition_out,
    out_of_condition_summary,
    out_of_condition_tests,
    predictions_table,
)
from elbowsim.compare.out_of_sample import FITTED
from tests.compare.inference_helpers import DELAYS, known_answer, periodic_later

J1 = "sum_squared_activation"
GAINS = np.array([0.6, 0.9, 1.3, 0.8, 1.0])
K_TRUE, DELAY_TRUE = 3.0, 0.05


@pytest.fixture(scope="module")
def two_conditions() -> dict[str, Curves]:
    """Condition "light": EMG from the certified k = 3 prediction of the default model; "heavy": another model
    (every prediction raised to the power 1.5, a different shape per muscle) with EMG from its own k = 3
    prediction, the same participants and gains."""
    light, _ = known_answer(K_TRUE, DELAY_TRUE, GAINS, noise_sd=0.01, seed=3)
    heavy_pred = np.where(np.isfinite(light.predicted), np.abs(light.predicted) ** 1.5, np.nan)
    a = np.nan_to_num(heavy_pred[light.labels.index("hill_langmuir_k3")])
    rng = np.random.default_rng(8)
    emg = np.array([g * periodic_later(a, DELAY_TRUE) + rng.normal(0.0, 0.01, a.shape) for g in GAINS])
    heavy = dataclasses.replace(light, predicted=heavy_pred, emg=emg)
    return {"light": light, "heavy": heavy}


CONFIGURED = [J1, *(f"hill_langmuir_k{k}" for k in (1, 2, 3, 4))]


def test_the_truth_is_recovered_across_conditions(two_conditions):
    held = leave_one_condition_out(two_conditions, CONFIGURED, DELAYS)
    assert set(held["condition"]) == {"light", "heavy"}
    fitted = held[held["criterion"] == FITTED]
    assert np.all(np.abs(fitted["k"] - K_TRUE) <= 0.25)
    assert np.all(np.abs(fitted["delay_s"] - DELAY_TRUE) <= 0.006)
    # Each participant's gain comes from their other condition: the truth's gain within 5 %.
    for _, row in fitted.drop_duplicates(["condition", "participant"]).iterrows():
        truth = GAINS[int(row["participant"][1:]) - 1]
        assert row["gain_from"] == "own other conditions"
        assert abs(row["gain"] - truth) <= 0.05 * truth
    summary = out_of_condition_summary(held, [*CONFIGURED, FITTED])
    # The flexors carry the moment (the triceps' prediction is about 0 for every criterion: a tie of noise).
    for (condition, muscle), part in summary[summary["muscle"] != "triceps"].groupby(["condition", "muscle"]):
        best = part.loc[part["rmse_mean"].idxmin(), "criterion"]
        assert best in {FITTED, "hill_langmuir_k3"}, (condition, muscle, part[["criterion", "rmse_mean"]])
        assert part.loc[part["criterion"] == J1, "rmse_mean"].iloc[0] > part["rmse_mean"].min()
    tests = out_of_condition_tests(held, method="friedman", alpha=0.05)
    assert set(tests["test"]) >= {"friedman", "wilcoxon"}
    assert tests.loc[tests["test"] == "friedman", "n_participants"].max() == len(GAINS)


def test_a_fixed_criterion_equals_a_brute_force_fit_on_the_other_condition(two_conditions):
    """J1: the delay minimising the pooled MSE of the other condition (a non-negative least-squares gain per
    participant), each held-out participant predicted with their gain there; RMSE and r by hand."""
    held = leave_one_condition_out(two_conditions, [J1], DELAYS)
    for target, other in (("light", "heavy"), ("heavy", "light")):
        train = two_conditions[other]
        c = train.labels.index(J1)
        a = train.predicted[c]
        mse, gains = [], []
        for d in DELAYS:
            sse = n = 0.0
            g_d = []
            for p in range(len(train.participants)):
                e = shifted_later(train.emg[p], train.time_s, np.array([d]))[0]
                ok = np.isfinite(e) & np.isfinite(a)
                g = max(0.0, float((e[ok] * a[ok]).sum() / (a[ok] ** 2).sum()))
                sse += float(((e[ok] - g * a[ok]) ** 2).sum())
                n += ok.sum()
                g_d.append(g)
            mse.append(sse / n)
            gains.append(g_d)
        j = int(np.argmin(mse))
        test = two_conditions[target]
        pred_all = test.predicted[c]
        for p, pid in enumerate(test.participants):
            e = shifted_later(test.emg[p], test.time_s, np.array([DELAYS[j]]))[0]
            pred = gains[j][p] * pred_all
            for m, muscle in enumerate(test.muscles):
                ok = np.isfinite(e[:, m]) & np.isfinite(pred[:, m])
                rmse = float(np.sqrt(np.mean((pred[ok, m] - e[ok, m]) ** 2)))
                r = float(np.corrcoef(pred[ok, m], e[ok, m])[0, 1])
                row = held[(held["condition"] == target) & (held["participant"] == pid) & (held["muscle"] == muscle)
                           & (held["criterion"] == J1)].iloc[0]
                assert row["delay_s"] == pytest.approx(DELAYS[j], abs=1e-12)
                assert row["gain"] == pytest.approx(gains[j][p], rel=1e-9)
                assert row["rmse"] == pytest.approx(rmse, rel=1e-9)
                assert row["pearson_r"] == pytest.approx(r, abs=1e-9)
                assert row["fitted_on"] == other


def test_nothing_of_the_held_out_condition_is_used_and_a_newcomer_gets_the_others_mean_gain(two_conditions):
    held = leave_one_condition_out(two_conditions, [J1, "hill_langmuir_k3"], DELAYS)
    heavy = two_conditions["heavy"]
    noise = np.random.default_rng(0).uniform(0, 2, heavy.emg.shape)
    changed = {"light": two_conditions["light"], "heavy": dataclasses.replace(heavy, emg=noise)}
    again = leave_one_condition_out(changed, [J1, "hill_langmuir_k3"], DELAYS)
    cols = ["k", "delay_s", "gain"]
    order = ["condition", "criterion", "participant", "muscle"]
    held, again = (f.sort_values(order, ignore_index=True) for f in (held, again))
    same = held["condition"] == "heavy"
    assert np.allclose(held.loc[same, cols].to_numpy(), again.loc[same, cols].to_numpy(), equal_nan=True)
    assert not np.allclose(held.loc[~same, "gain"], again.loc[~same, "gain"])
    # P06 is recorded in the heavy condition only: predicted there with the light participants' mean gain.
    extra = dataclasses.replace(heavy, participants=(*heavy.participants, "P06"),
                                emg=np.concatenate([heavy.emg, heavy.emg[:1]]))
    newcomer = leave_one_condition_out({"light": two_conditions["light"], "heavy": extra}, [J1], DELAYS)
    row = newcomer[(newcomer["participant"] == "P06")].iloc[0]
    p01 = newcomer[(newcomer["participant"] == "P01") & (newcomer["condition"] == "light")]
    assert row["gain_from"] == "others' mean"
    light_gains = newcomer[(newcomer["condition"] == "heavy") & (newcomer["participant"] != "P06")]
    assert len(p01) and row["gain"] == pytest.approx(light_gains.drop_duplicates("participant")["gain"].mean())


def test_the_predictions_table_gives_back_the_curves_and_bad_input_is_refused(two_conditions):
    light = two_conditions["light"]
    table = predictions_table(light, CONFIGURED)
    summary = pd.DataFrame([{"participant": pid, "time_s": t, "muscle": m, "mean": light.emg[p, i, j]}
                            for p, pid in enumerate(light.participants) for i, t in enumerate(light.time_s)
                            for j, m in enumerate(light.muscles)])
    back, names = curves_from_tables(table, summary, "light")
    assert names == CONFIGURED
    assert back.labels == light.labels and back.muscles == light.muscles and back.participants == light.participants
    np.testing.assert_array_equal(back.predicted, light.predicted)
    np.testing.assert_array_equal(back.k, light.k)
    np.testing.assert_array_equal(back.emg, light.emg)
    with pytest.raises(ValueError, match="needs >= 2 conditions"):
        leave_one_condition_out({"light": light}, [J1], DELAYS)
    other = dataclasses.replace(light, labels=tuple(reversed(light.labels)))
    with pytest.raises(ValueError, match="other criteria or muscles"):
        leave_one_condition_out({"light": light, "heavy": other}, [J1], DELAYS)

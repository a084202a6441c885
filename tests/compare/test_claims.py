"""The paper's claims on data built to satisfy or break each one."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from elbowsim.compare.claims import (
    claims_by_solver,
    coactivation_index,
    flexor_coactivation,
    j1_j2_differences,
    paper_claims,
)
from elbowsim.compare.metrics import comparison_metrics
from elbowsim.compare.tables import J1, MIN_CAPACITY_FRACTION
from tests.compare.helpers import (
    EMG_MEANS,
    HILL,
    MUSCLES,
    SETTINGS,
    T,
    activation_table,
    bump,
    claims_curves,
    emg_tables,
    near_zero_capacity_table,
)


def test_coactivation_index_by_hand():
    t = np.array([0.0, 0.01, 0.02])
    # moment = 0.04 * 1000 a for flexors, -0.02 * 1000 a for triceps
    curves = {J1: {"biceps": np.array([0.075, 0.05, 0.0]), "brachioradialis": np.array([0.025, 0.0, 0.0]),
                       "triceps": np.array([0.05, 0.1, 0.0])}}
    acts = activation_table(curves, t=t)
    # frame 0: +3 +1 vs -1 -> 2*1/5; frame 1: +2 vs -2 -> 1; frame 2: no moment, left out
    assert coactivation_index(acts, method="global", criterion=J1) == pytest.approx((0.4 + 1.0) / 2)



def test_paper_claims_hold_on_data_built_to_satisfy_them():
    curves = claims_curves()
    acts = activation_table(curves)
    summary, cohort = emg_tables(EMG_MEANS, n_participants=3)
    metrics = comparison_metrics(acts, None, cohort, **SETTINGS)
    claims = paper_claims(acts, cohort, metrics, method="global")
    assert list(claims["claim"]) == ["C1", "C2", "C3", "C4"]
    assert list(claims.columns) == ["claim", "statement", "quantity", "value", "holds", "method"]
    assert claims["holds"].all(), claims.to_string()
    # C1 is the worst per-muscle RMS over the cycle (here normalised force = activation in the test table).
    c1 = max(np.sqrt(np.mean((curves[h][m] - curves[J1][m]) ** 2)) for h in HILL for m in MUSCLES)
    assert claims.loc[0, "value"].startswith(f"worst RMS F/F0 {c1:.4f}")
    peak = max(np.max(np.abs(curves[h][m] - curves[J1][m])) for h in HILL for m in MUSCLES)
    assert f"max |da| {peak:.4f}" in claims.loc[0, "value"]



def test_each_claim_fails_when_its_quantity_is_broken():
    summary, cohort = emg_tables(EMG_MEANS, n_participants=3)
    b = bump(T)

    def holds_after(change):
        curves = claims_curves()
        change(curves)
        acts = activation_table(curves)
        metrics = comparison_metrics(acts, None, cohort, **SETTINGS)
        return paper_claims(acts, cohort, metrics).set_index("claim")["holds"]

    def c1(c):
        c[HILL[2]]["biceps"] = 0.2 * b              # J1 - J2,k3 differ by 0.1 > 0.05

    def c2(c):
        c[HILL[1]]["brachioradialis"] = 0.07 * b    # k = 2 now has the most brachioradialis

    def c3(c):
        c[HILL[0]]["brachioradialis"] = 0.02 * b    # brachioradialis no longer silent at k = 1

    def c4_triceps(c):
        c[HILL[3]]["biceps"] = 0.2 * b              # at k = 4 the biceps now deviates most

    def c4_mid_range(c):
        c[J1] = {m: v.copy() for m, v in EMG_MEANS.items()}  # J1 now equals the EMG: fits best

    assert not holds_after(c1)["C1"]
    assert not holds_after(c2)["C2"]
    assert not holds_after(c3)["C3"]
    assert not holds_after(c4_triceps)["C4"]
    assert not holds_after(c4_mid_range)["C4"]



def test_claims_by_solver_flags_a_changed_conclusion():
    curves = claims_curves()
    slsqp = claims_curves()
    slsqp[HILL[0]]["brachioradialis"] = 0.02 * bump(T)  # SLSQP stuck with brachioradialis on at k = 1
    acts = pd.concat([activation_table(curves), activation_table(slsqp, method="slsqp")], ignore_index=True)
    _, cohort = emg_tables(EMG_MEANS, n_participants=3)
    out = claims_by_solver(acts, cohort, **SETTINGS).set_index("claim")
    assert out["holds_global"].all()
    assert not out.loc["C3", "holds_slsqp"]
    assert list(out.index[out["conclusion_changes"]]) == ["C3"]



def test_a_claim_whose_criteria_are_not_configured_is_not_testable():
    curves = {c: v for c, v in claims_curves().items() if c != HILL[3]}
    acts = activation_table(curves)
    _, cohort = emg_tables(EMG_MEANS, n_participants=2)
    metrics = comparison_metrics(acts, None, cohort, **SETTINGS)
    out = paper_claims(acts, cohort, metrics).set_index("claim")
    assert list(out.index) == ["C1", "C2", "C3", "C4"]  # every claim compares k = 4 with the others
    assert out["holds"].isna().all()
    for value in out["value"]:
        assert value.startswith("not testable: criteria ['hill_langmuir_k4'] are not configured")
        assert "criteria list in config/config.yaml" in value


def test_a_claim_whose_muscle_has_no_emg_is_not_testable_and_the_others_are_unchanged():
    acts = activation_table(claims_curves())
    _, cohort = emg_tables(EMG_MEANS, n_participants=2)
    metrics = comparison_metrics(acts, None, cohort, **SETTINGS)
    full = paper_claims(acts, cohort, metrics).set_index("claim")
    no_triceps = cohort.assign(mean=cohort["mean"].where(cohort["muscle"] != "triceps"))
    out = paper_claims(acts, no_triceps, metrics).set_index("claim")
    assert pd.isna(out.loc["C4", "holds"]) and out.loc["C4", "value"].startswith("not testable: no triceps EMG")
    assert out.loc[["C1", "C2", "C3"], "value"].tolist() == full.loc[["C1", "C2", "C3"], "value"].tolist()
    assert out.loc[["C1", "C2", "C3"], "holds"].tolist() == full.loc[["C1", "C2", "C3"], "holds"].tolist()



def test_rows_below_the_capacity_threshold_are_left_out_of_metrics_and_claims():
    # Fails on the old rule (only zero_capacity rows left out): the two 1 %-capacity frames, where J2
    # drives brachioradialis to activation 1, decided the RMSE, the C1 activation RMS and the max |da|.
    acts, cohort = near_zero_capacity_table()
    near = np.isin(np.round(T, 2), [0.9, 0.91])
    assert MIN_CAPACITY_FRACTION == 0.05
    metrics = comparison_metrics(acts, None, cohort, **SETTINGS)
    row = metrics[(metrics["muscle"] == "brachioradialis") & (metrics["criterion"] == HILL[3])].iloc[0]
    emg = cohort[cohort["muscle"] == "brachioradialis"].sort_values("time_s")["mean"].to_numpy()
    a_k4 = claims_curves()[HILL[3]]["brachioradialis"]
    assert row["n_samples"] == T.size - 2
    assert row["rmse"] == pytest.approx(np.sqrt(np.mean((a_k4[~near] - emg[~near]) ** 2)), rel=1e-9)
    old = comparison_metrics(acts, None, cohort, min_capacity_fraction=0.0, **SETTINGS)
    old_row = old[(old["muscle"] == "brachioradialis") & (old["criterion"] == HILL[3])].iloc[0]
    assert old_row["n_samples"] == T.size and old_row["rmse"] > 2 * row["rmse"]

    table = j1_j2_differences(acts).set_index(["k", "muscle"])
    r4 = table.loc[(4, "brachioradialis")]
    a_j1 = claims_curves()[J1]["brachioradialis"]
    assert r4["n_frames"] == T.size - 2
    assert r4["rms_activation"] == pytest.approx(np.sqrt(np.mean((a_k4[~near] - a_j1[~near]) ** 2)), rel=1e-9)
    assert r4["max_activation"] < 0.05

    claims = paper_claims(acts, cohort, metrics).set_index("claim")
    assert claims.loc["C1", "holds"]
    assert "max |da| 0.95" not in claims.loc["C1", "value"] and "5 % of F0" in claims.loc["C1", "quantity"]
    # The old rule: the same frames kept, C1 fails on activation (RMS ~0.095 > 0.05).
    old_claims = paper_claims(acts, cohort, old, min_capacity_fraction=0.0).set_index("claim")
    assert not old_claims.loc["C1", "holds"]
    value = old_claims.loc["C1", "value"]
    assert "max |da| 0.95" in value and "at t = 0.9" in value and "active capacity 1.0 % of F0" in value
    # The threshold is one keyword, also for claims_by_solver, and the frames table gives the same rows.
    frames = acts[acts["criterion"] == J1][["time_s", "muscle"]].copy()
    frames["max_isometric_force_N"] = 1000.0
    frames["active_capacity_N"] = np.where(near[np.searchsorted(T, frames["time_s"].to_numpy())]
                                           & (frames["muscle"] == "brachioradialis").to_numpy(), 10.0, 1000.0)
    by_frames = comparison_metrics(acts, None, cohort, frames=frames, **SETTINGS)
    assert by_frames["rmse"].to_numpy() == pytest.approx(metrics["rmse"].to_numpy(), rel=1e-12)
    with pytest.raises(ValueError, match="min_capacity_fraction"):
        paper_claims(acts, cohort, metrics, min_capacity_fraction=1.5)



def test_c1_needs_both_force_and_activation_differences_to_be_little():
    acts, cohort = near_zero_capacity_table()
    metrics = comparison_metrics(acts, None, cohort, min_capacity_fraction=0.0, **SETTINGS)
    # Kept low-capacity frames: F/F0 differs little (RMS < 0.05), the activation does not.
    c1 = paper_claims(acts, cohort, metrics, min_capacity_fraction=0.0).set_index("claim").loc["C1"]
    table = j1_j2_differences(acts, min_capacity_fraction=0.0)
    assert table["rms_normalised_force"].max() <= 0.05 < table["rms_activation"].max()
    assert not c1["holds"]
    assert c1["value"].startswith("worst RMS F/F0") and c1["value"].endswith("holds on force, not on activation")
    by_activation = paper_claims(acts, cohort, metrics, min_capacity_fraction=0.0,
                                     c1_quantity="activation").set_index("claim").loc["C1"]
    assert by_activation["value"].startswith("worst RMS activation") and not by_activation["holds"]
    both = paper_claims(acts, cohort, metrics).set_index("claim").loc["C1"]
    assert both["holds"] and both["value"].endswith("holds on force and on activation")
    strict = paper_claims(acts, cohort, metrics, little_threshold=1e-4).set_index("claim")
    assert not strict.loc["C1", "holds"]
    with pytest.raises(ValueError, match="c1_quantity"):
        paper_claims(acts, cohort, metrics, c1_quantity="force")



def test_c1_leaves_zero_capacity_rows_out():
    acts, cohort = near_zero_capacity_table()
    hit = (acts["time_s"] == 0.5) & (acts["muscle"] == "biceps")
    acts.loc[hit & (acts["criterion"] == HILL[0]), "activation"] = 0.9  # undetermined: must not count
    acts.loc[hit, "status"] = "zero_capacity"
    table = j1_j2_differences(acts).set_index(["k", "muscle"])
    assert table.loc[(1, "biceps"), "max_activation"] < 0.05
    assert table.loc[(1, "biceps"), "n_frames"] == T.size - 1



def test_flexor_coactivation_by_hand():
    t = np.array([0.0, 0.01, 0.02, 0.03])
    curves = {J1: {"biceps": np.array([0.3, 0.1, 0.2, 0.5]), "brachioradialis": np.array([0.1, 0.2, 0.0, 0.9]),
                       "triceps": np.zeros(4)}}
    status = {J1: np.array(["optimal", "optimal", "optimal", "infeasible"], dtype=object)}
    acts = activation_table(curves, t=t, status=status)
    assert flexor_coactivation(acts, method="global", criterion=J1) == pytest.approx((0.1 + 0.1 + 0.0) / 3)



def test_c2_uses_flexor_load_sharing_and_leaves_falconer_winter_out():
    # Triceps identical under every k: the Falconer-Winter index ties across k (as on the real run) while
    # biceps + brachioradialis share the load most at k = 4. The old C2 (highest FW index) failed here;
    # the moment-based index says nothing about the criteria, so C2 no longer reports it.
    curves = claims_curves()
    for c in curves.values():
        c["triceps"] = 0.004 * bump(T)
    acts = activation_table(curves)
    _, cohort = emg_tables(EMG_MEANS, n_participants=3)
    metrics = comparison_metrics(acts, None, cohort, **SETTINGS)
    fw = [coactivation_index(acts, method="global", criterion=h) for h in HILL]
    sharing = [flexor_coactivation(acts, method="global", criterion=h) for h in HILL]
    assert np.ptp(fw) < 0.05 and int(np.argmax(sharing)) == 3
    c2 = paper_claims(acts, cohort, metrics).set_index("claim").loc["C2"]
    assert c2["holds"]
    assert "co-activation biceps+brachioradialis" in c2["value"] and "Falconer-Winter" not in c2["value"]
    assert f"k4 {sharing[3]:.4f}" in c2["value"]


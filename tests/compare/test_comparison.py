"""Comparison statistics against independent computations on small known inputs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy import integrate, stats
from statsmodels.stats.multitest import multipletests

from elbowsim.compare import comparison as cmp

T = np.linspace(0.0, 2.0, 201)  # the model's frame grid: 0.01 s steps
MUSCLES = ("biceps", "brachioradialis", "triceps")
HILL = [f"hill_langmuir_k{k}" for k in (1, 2, 3, 4)]
ALL_CRITERIA = [cmp.J1, *HILL]
SETTINGS = {"delay_s": 0.05, "lag_search_s": 0.15, "onset_threshold": 0.5}


def bump(t: np.ndarray, centre: float = 1.0, width: float = 0.3) -> np.ndarray:
    return np.exp(-0.5 * ((t - centre) / width) ** 2)


# ----------------------------------------------------------------------------------- compare_curves

def test_rmse_pearson_p_value_and_fisher_ci_match_independent_formulas():
    rng = np.random.default_rng(1)
    p = bump(T) * 0.2
    o = p + rng.normal(0, 0.03, T.size)
    out = cmp.compare_curves(p, o, T, **SETTINGS)
    n = T.size
    assert out["n_samples"] == n
    assert out["rmse"] == pytest.approx(np.sqrt(np.sum((p - o) ** 2) / n), rel=1e-12)
    ref = stats.pearsonr(p, o)
    assert out["pearson_r"] == pytest.approx(ref.statistic, rel=1e-12)
    assert out["p_value"] == pytest.approx(ref.pvalue, rel=1e-6, abs=1e-300)
    z, se = np.arctanh(ref.statistic), 1.0 / np.sqrt(n - 3)
    assert out["r_ci_low"] == pytest.approx(np.tanh(z - 1.959963984540054 * se), rel=1e-10)
    assert out["r_ci_high"] == pytest.approx(np.tanh(z + 1.959963984540054 * se), rel=1e-10)
    ci = ref.confidence_interval(0.95)
    assert (out["r_ci_low"], out["r_ci_high"]) == pytest.approx((ci.low, ci.high), rel=1e-10)


def test_weak_correlation_has_moderate_p_value_like_scipy():
    rng = np.random.default_rng(7)
    p, o = rng.normal(size=30), rng.normal(size=30)
    t = np.arange(30) * 0.01
    out = cmp.compare_curves(p, o, t, delay_s=0.0, lag_search_s=0.0, onset_threshold=0.5)
    ref = stats.pearsonr(p, o)
    assert 0.01 < ref.pvalue < 0.99  # the case is not degenerate
    assert out["p_value"] == pytest.approx(ref.pvalue, rel=1e-9)


def test_emg_leading_by_the_delay_is_aligned_by_the_delay_shift_and_gives_positive_lag():
    delay = 0.05
    p = 0.2 * bump(T)
    o = 0.2 * bump(T + delay)  # EMG peaks 50 ms before the prediction: it leads
    out = cmp.compare_curves(p, o, T, delay_s=delay, lag_search_s=0.15, onset_threshold=0.5)
    assert out["n_samples_delayed"] == T.size - 5
    assert out["rmse_delayed"] == pytest.approx(0.0, abs=1e-12)
    assert out["pearson_r_delayed"] == pytest.approx(1.0, abs=1e-12)
    assert out["rmse"] > 0.01
    assert out["lag_s"] == pytest.approx(delay, abs=1e-12)
    assert out["r_at_lag"] == pytest.approx(1.0, abs=1e-12)
    # Hand check of the shifted comparison: p[i] against o[i - 5].
    assert out["rmse_delayed"] == pytest.approx(np.sqrt(np.mean((p[5:] - o[:-5]) ** 2)), abs=1e-12)


def test_fractional_delay_interpolates_linearly():
    p = 0.2 * bump(T)
    o = 0.2 * bump(T + 0.025)
    out = cmp.compare_curves(p, o, T, delay_s=0.025, lag_search_s=0.0, onset_threshold=0.5)
    shifted = np.interp(T[3:] - 0.025, T, o)
    assert out["n_samples_delayed"] == T.size - 3
    assert out["rmse_delayed"] == pytest.approx(np.sqrt(np.mean((p[3:] - shifted) ** 2)), rel=1e-10)
    assert out["lag_s"] == 0.0


@pytest.mark.parametrize("shift", [0.07, -0.04, 0.0])
def test_lag_on_shifted_sine_recovers_known_shift(shift):
    p = np.sin(2 * np.pi * 0.7 * T)
    o = np.sin(2 * np.pi * 0.7 * (T + shift))  # o(t - shift) = p(t): EMG moved later by `shift` aligns
    out = cmp.compare_curves(p, o, T, delay_s=0.0, lag_search_s=0.15, onset_threshold=0.5)
    assert out["lag_s"] == pytest.approx(shift, abs=1e-12)
    assert out["r_at_lag"] == pytest.approx(1.0, abs=1e-12)


def test_lag_search_is_limited_to_the_window():
    p = 0.2 * bump(T)
    o = 0.2 * bump(T + 0.3)
    out = cmp.compare_curves(p, o, T, delay_s=0.0, lag_search_s=0.1, onset_threshold=0.5)
    assert out["lag_s"] == pytest.approx(0.1, abs=1e-12)  # best allowed, not the true 0.3
    assert out["lag_at_bound"]                             # no interior maximum: "at least 0.1 s"
    back = cmp.compare_curves(o, p, T, delay_s=0.0, lag_search_s=0.1, onset_threshold=0.5)
    assert back["lag_s"] == pytest.approx(-0.1, abs=1e-12) and back["lag_at_bound"]
    inside = cmp.compare_curves(p, 0.2 * bump(T + 0.05), T, delay_s=0.0, lag_search_s=0.1, onset_threshold=0.5)
    assert inside["lag_s"] == pytest.approx(0.05, abs=1e-12) and not inside["lag_at_bound"]
    assert inside["note"] == ""


def test_sprague_geers_matches_closed_form_for_scaled_and_phase_shifted_sine():
    t = np.linspace(0, 2, 401)
    amp, phi = 1.3, 0.4
    m = np.sin(np.pi * t)
    c = amp * np.sin(np.pi * t - phi)
    out = cmp.compare_curves(c, m, t, delay_s=0.0, lag_search_s=0.0, onset_threshold=0.5)
    # Over a full period: int c^2 / int m^2 = amp^2 and the normalised cross term = cos(phi).
    assert out["sg_magnitude"] == pytest.approx(amp - 1.0, abs=1e-9)
    assert out["sg_phase"] == pytest.approx(phi / np.pi, abs=1e-9)
    assert out["sg_combined"] == pytest.approx(np.hypot(amp - 1.0, phi / np.pi), abs=1e-9)


def test_sprague_geers_matches_the_published_formula_on_arbitrary_curves():
    rng = np.random.default_rng(3)
    m = 0.1 * bump(T) + rng.uniform(0, 0.02, T.size)
    c = 0.15 * bump(T, 1.1, 0.25)
    mm, cc, mc = (integrate.trapezoid(a * b, T) for a, b in ((m, m), (c, c), (m, c)))
    magnitude = np.sqrt(cc / mm) - 1
    phase = np.arccos(mc / np.sqrt(mm * cc)) / np.pi
    out = cmp.compare_curves(c, m, T, **SETTINGS)
    assert out["sg_magnitude"] == pytest.approx(magnitude, rel=1e-12)
    assert out["sg_phase"] == pytest.approx(phase, rel=1e-12)
    assert out["sg_combined"] == pytest.approx(np.sqrt(magnitude**2 + phase**2), rel=1e-12)


def test_onset_and_offset_of_triangles_are_the_exact_crossings():
    p = np.maximum(0.0, 1.0 - np.abs(T - 1.0) / 0.5)  # level 0.5 crossed at 0.75 and 1.25
    o = 0.3 * np.maximum(0.0, 1.0 - np.abs(T - 0.9) / 0.4)  # crossed at 0.7 and 1.1
    out = cmp.compare_curves(p, o, T, delay_s=0.0, lag_search_s=0.0, onset_threshold=0.5)
    assert out["onset_predicted_s"] == pytest.approx(0.75, abs=1e-12)
    assert out["offset_predicted_s"] == pytest.approx(1.25, abs=1e-12)
    assert out["onset_observed_s"] == pytest.approx(0.7, abs=1e-12)
    assert out["offset_observed_s"] == pytest.approx(1.1, abs=1e-12)
    assert out["onset_difference_s"] == pytest.approx(0.05, abs=1e-12)
    assert out["offset_difference_s"] == pytest.approx(0.15, abs=1e-12)
    out25 = cmp.compare_curves(p, o, T, delay_s=0.0, lag_search_s=0.0, onset_threshold=0.25)
    assert out25["onset_predicted_s"] == pytest.approx(0.625, abs=1e-12)


def test_curve_above_threshold_at_the_start_has_onset_at_the_first_sample():
    p = np.cos(np.pi * T) ** 2  # high at both ends, zero at t = 0.5 and 1.5
    out = cmp.compare_curves(p, p, T, delay_s=0.0, lag_search_s=0.0, onset_threshold=0.5)
    assert out["onset_predicted_s"] == 0.0
    assert out["offset_predicted_s"] == 2.0


def test_silent_prediction_gives_undefined_correlation_not_a_number():
    o = 0.1 * bump(T)
    out = cmp.compare_curves(np.zeros_like(T), o, T, **SETTINGS)
    assert out["rmse"] == pytest.approx(np.sqrt(np.mean(o**2)), rel=1e-12)
    for key in ("pearson_r", "r_ci_low", "r_ci_high", "p_value", "pearson_r_delayed", "lag_s", "sg_phase",
                "onset_predicted_s", "onset_difference_s"):
        assert np.isnan(out[key]), key
    assert out["sg_magnitude"] == -1.0
    assert not out["lag_at_bound"]
    assert out["note"] == "prediction constant: r, CI, lag, Sprague-Geers, onset/offset undefined"


def test_metrics_table_has_lag_at_bound_and_a_note_on_undefined_rows():
    acts = activation_table(claims_curves())  # brachioradialis at k = 1 is constant 0
    _, cohort = emg_tables(EMG_MEANS, n_participants=3)
    table = cmp.comparison_metrics(acts, None, cohort, **SETTINGS)
    assert table["lag_at_bound"].dtype == bool
    assert (table["lag_at_bound"] == (table["lag_s"].abs() >= SETTINGS["lag_search_s"] - 1e-9)).all()
    silent = table[(table["muscle"] == "brachioradialis") & (table["criterion"] == HILL[0])].iloc[0]
    assert np.isnan(silent["pearson_r"]) and silent["note"].startswith("prediction constant")
    assert (table.loc[table["pearson_r"].notna() & table["sg_combined"].notna()
                      & table["onset_difference_s"].notna(), "note"] == "").all()


def test_nan_frames_are_left_out_of_every_metric():
    rng = np.random.default_rng(5)
    p = 0.2 * bump(T)
    o = p + rng.normal(0, 0.01, T.size)
    p_nan = p.copy()
    p_nan[[10, 50, 120]] = np.nan
    keep = np.isfinite(p_nan)
    out = cmp.compare_curves(p_nan, o, T, **SETTINGS)
    assert out["n_samples"] == T.size - 3
    assert out["rmse"] == pytest.approx(np.sqrt(np.mean((p[keep] - o[keep]) ** 2)), rel=1e-12)
    assert out["pearson_r"] == pytest.approx(stats.pearsonr(p[keep], o[keep]).statistic, rel=1e-12)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"delay_s": -0.01}, "emg_delay_s"),
    ({"lag_search_s": -1}, "comparison.lag_search_s"),
    ({"onset_threshold": 1.5}, "comparison.onset_threshold"),
])
def test_bad_settings_are_refused_naming_the_key(kwargs, message):
    settings = {**SETTINGS, **kwargs}
    with pytest.raises(ValueError, match=message):
        cmp.compare_curves(bump(T), bump(T), T, **settings)


def test_bad_curves_are_refused():
    with pytest.raises(ValueError, match="equal length"):
        cmp.compare_curves(bump(T), bump(T)[:-1], T, **SETTINGS)
    t_bad = T.copy()
    t_bad[100] += 0.004
    with pytest.raises(ValueError, match="uniformly spaced"):
        cmp.compare_curves(bump(T), bump(T), t_bad, **SETTINGS)


def test_config_section_validation():
    config_path = Path(__file__).resolve().parents[2] / "config" / "config.yaml"
    section = yaml.safe_load(config_path.read_text())["comparison"]
    assert cmp.validate_comparison_config(section)["repeated_measures"] in ("friedman", "mixedlm")
    with pytest.raises(ValueError, match=r"comparison\.lag_search_s: must be >= 0, got -1"):
        cmp.validate_comparison_config({**section, "lag_search_s": -1})
    with pytest.raises(ValueError, match=r"comparison\.repeated_measures: must be one of"):
        cmp.validate_comparison_config({**section, "repeated_measures": "anova"})
    with pytest.raises(ValueError, match=r"comparison\.alpha: missing"):
        cmp.validate_comparison_config({k: v for k, v in section.items() if k != "alpha"})


# ---------------------------------------------------------------------------------- synthetic tables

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
        cmp.J1: {"biceps": 0.10 * b, "brachioradialis": 0.05 * b, "triceps": 0.004 * b},
        HILL[0]: {"biceps": 0.13 * b, "brachioradialis": 0.0 * b, "triceps": 0.001 * b},
        HILL[1]: {"biceps": 0.11 * b, "brachioradialis": 0.04 * b, "triceps": 0.003 * b},
        HILL[2]: {"biceps": 0.10 * b, "brachioradialis": 0.05 * b, "triceps": 0.005 * b},
        HILL[3]: {"biceps": 0.09 * b, "brachioradialis": 0.06 * b, "triceps": 0.008 * b},
    }


EMG_MEANS = {"biceps": 0.09 * bump(T), "brachioradialis": 0.06 * bump(T), "triceps": 0.05 + 0.0 * T}


# --------------------------------------------------------------------------------- comparison_metrics

def test_comparison_metrics_rows_and_values_match_compare_curves_by_hand():
    curves = {c: v for c, v in claims_curves().items() if c in (cmp.J1, HILL[3])}
    acts = activation_table(curves)
    summary, cohort = emg_tables(EMG_MEANS, n_participants=4)
    table = cmp.comparison_metrics(acts, summary, cohort, method="global", **SETTINGS)
    assert len(table) == (1 + 4) * 3 * 2
    required = {"level", "participant", "muscle", "criterion", "rmse", "pearson_r", "r_ci_low", "r_ci_high",
                "p_value", "lag_s", "rmse_delayed", "pearson_r_delayed", "sg_combined", "onset_difference_s"}
    assert required <= set(table.columns)
    assert set(table.loc[table["level"] == "cohort", "participant"]) == {"all"}
    row = table[(table["level"] == "participant") & (table["participant"] == "P02")
                & (table["muscle"] == "biceps") & (table["criterion"] == HILL[3])].iloc[0]
    emg = summary[(summary["participant"] == "P02") & (summary["muscle"] == "biceps")]["mean"].to_numpy()
    pred = curves[HILL[3]]["biceps"]
    assert row["rmse"] == pytest.approx(np.sqrt(np.mean((pred - emg) ** 2)), rel=1e-12)
    assert row["pearson_r"] == pytest.approx(stats.pearsonr(pred, emg).statistic, rel=1e-12)
    cohort_row = table[(table["level"] == "cohort") & (table["muscle"] == "triceps")
                       & (table["criterion"] == cmp.J1)].iloc[0]
    cohort_emg = cohort[cohort["muscle"] == "triceps"]["mean"].to_numpy()
    assert cohort_row["rmse"] == pytest.approx(np.sqrt(np.mean((curves[cmp.J1]["triceps"] - cohort_emg) ** 2)))


def test_per_participant_model_predictions_are_compared_with_that_participants_emg():
    curves = {c: v for c, v in claims_curves().items() if c in (cmp.J1, HILL[3])}
    acts = activation_table(curves)
    summary, cohort = emg_tables(EMG_MEANS, n_participants=2)
    scaled = {c: {m: 1.5 * v for m, v in per_muscle.items()} for c, per_muscle in curves.items()}
    own = {"P00": activation_table(scaled), "P01": acts}
    table = cmp.comparison_metrics(acts, summary, cohort, method="global", participant_activations=own, **SETTINGS)
    row = table[(table["participant"] == "P00") & (table["muscle"] == "biceps") & (table["criterion"] == cmp.J1)]
    emg = summary[(summary["participant"] == "P00") & (summary["muscle"] == "biceps")]["mean"].to_numpy()
    expected = np.sqrt(np.mean((1.5 * curves[cmp.J1]["biceps"] - emg) ** 2))
    assert row["rmse"].iloc[0] == pytest.approx(expected, rel=1e-12)
    cohort_row = table[(table["level"] == "cohort") & (table["muscle"] == "biceps") & (table["criterion"] == cmp.J1)]
    cohort_emg = cohort[cohort["muscle"] == "biceps"]["mean"].to_numpy()
    assert cohort_row["rmse"].iloc[0] == pytest.approx(np.sqrt(np.mean((curves[cmp.J1]["biceps"] - cohort_emg) ** 2)))
    with pytest.raises(ValueError, match=r"missing for participants \['P00'\]"):
        cmp.comparison_metrics(acts, summary, cohort, participant_activations={"P01": acts}, **SETTINGS)


def test_infeasible_frames_are_excluded_from_the_metrics():
    curves = {cmp.J1: claims_curves()[cmp.J1]}
    status = np.full(T.size, "optimal", dtype=object)
    status[[0, 1, 2]] = "infeasible"
    acts = activation_table(curves, status={cmp.J1: status})
    acts.loc[acts["status"] == "infeasible", "activation"] = 5.0  # a violating value must never be used
    _, cohort = emg_tables(EMG_MEANS, n_participants=3)
    table = cmp.comparison_metrics(acts, None, cohort, **SETTINGS)
    row = table[table["muscle"] == "biceps"].iloc[0]
    assert row["n_samples"] == T.size - 3
    emg = cohort[cohort["muscle"] == "biceps"]["mean"].to_numpy()
    expected = np.sqrt(np.mean((curves[cmp.J1]["biceps"][3:] - emg[3:]) ** 2))
    assert row["rmse"] == pytest.approx(expected, rel=1e-12)


def test_comparison_metrics_refuses_emg_on_another_time_grid_and_missing_columns():
    acts = activation_table({cmp.J1: claims_curves()[cmp.J1]})
    t101 = np.linspace(0, 2, 101)
    _, cohort = emg_tables({m: np.zeros(101) for m in MUSCLES}, n_participants=2, t=t101)
    with pytest.raises(ValueError, match="cohort summary table time_s .*resampled"):
        cmp.comparison_metrics(acts, None, cohort, **SETTINGS)
    _, cohort = emg_tables(EMG_MEANS, n_participants=2)
    with pytest.raises(ValueError, match=r"activations table lacks columns \['status'\]"):
        cmp.comparison_metrics(acts.drop(columns="status"), None, cohort, **SETTINGS)
    with pytest.raises(ValueError, match="no rows for method 'slsqp'"):
        cmp.comparison_metrics(acts, None, cohort, method="slsqp", **SETTINGS)


# --------------------------------------------------------------------------------- repeated measures

def test_holm_adjustment_by_hand_and_against_statsmodels():
    p = [0.01, 0.04, 0.03, 0.005]
    # sorted: 0.005*4 = 0.02, 0.01*3 = 0.03, 0.03*2 = 0.06, max(0.04*1, 0.06) = 0.06
    assert cmp.holm_adjust(p) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    rng = np.random.default_rng(2)
    q = rng.uniform(0, 0.2, 9)
    assert cmp.holm_adjust(q) == pytest.approx(multipletests(q, method="holm")[1], rel=1e-12)
    with_nan = cmp.holm_adjust([0.02, np.nan, 0.01])
    assert np.isnan(with_nan[1]) and with_nan[[0, 2]] == pytest.approx([0.02, 0.02])


def participant_metrics(n: int = 8, seed: int = 4) -> pd.DataFrame:
    """Per-participant metric rows: three criteria with shifted RMSE levels and participant offsets."""
    rng = np.random.default_rng(seed)
    rows = []
    for muscle in ("biceps", "triceps"):
        for i in range(n):
            offset = rng.normal(0, 0.02)
            for j, criterion in enumerate([cmp.J1, HILL[0], HILL[3]]):
                rows.append({"level": "participant", "participant": f"P{i}", "muscle": muscle,
                             "criterion": criterion, "method": "global",
                             "rmse": 0.05 + 0.01 * j + offset + rng.normal(0, 0.004),
                             "pearson_r": 0.8 - 0.05 * j + rng.normal(0, 0.05)})
    rows.append({"level": "cohort", "participant": "all", "muscle": "biceps", "criterion": cmp.J1,
                 "method": "global", "rmse": 99.0, "pearson_r": 0.0})  # must be ignored
    return pd.DataFrame(rows)


def test_friedman_and_pairwise_wilcoxon_with_holm_match_scipy():
    metrics = participant_metrics()
    out = cmp.criteria_tests(metrics, method="friedman", alpha=0.05)
    block = out[(out["muscle"] == "biceps") & (out["metric"] == "rmse")]
    wide = metrics[metrics["level"] == "participant"].query("muscle == 'biceps'").pivot(
        index="participant", columns="criterion", values="rmse")
    ref = stats.friedmanchisquare(wide[cmp.J1], wide[HILL[0]], wide[HILL[3]])
    omnibus = block[block["test"] == "friedman"].iloc[0]
    assert omnibus["statistic"] == pytest.approx(ref.statistic, rel=1e-12)
    assert omnibus["p_value"] == pytest.approx(ref.pvalue, rel=1e-12)
    assert omnibus["df"] == 2 and omnibus["n_participants"] == 8
    pairs = block[block["test"] == "wilcoxon"]
    assert len(pairs) == 3
    raw = []
    for _, row in pairs.iterrows():
        w = stats.wilcoxon(wide[row["criterion_b"]], wide[row["criterion_a"]])
        assert row["p_value"] == pytest.approx(w.pvalue, rel=1e-12)
        assert row["estimate"] == pytest.approx(np.median(wide[row["criterion_b"]] - wide[row["criterion_a"]]))
        raw.append(w.pvalue)
    order = np.argsort(raw)
    holm = np.empty(3)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (3 - rank) * raw[i]))
        holm[i] = running
    assert pairs["p_holm"].to_numpy() == pytest.approx(holm)
    assert (pairs["significant"] == (pairs["p_holm"] < 0.05)).all()
    # RMSE rises by 0.01 per criterion in every participant: the omnibus test must see it.
    assert omnibus["significant"]


def test_two_criteria_give_a_single_wilcoxon_comparison():
    metrics = participant_metrics()
    metrics = metrics[metrics["criterion"] != HILL[3]]
    out = cmp.criteria_tests(metrics, method="friedman", metric_columns=("rmse",))
    block = out[out["muscle"] == "biceps"]
    assert np.isnan(block[block["test"] == "friedman"]["p_value"].iloc[0])
    pair = block[block["test"] == "wilcoxon"].iloc[0]
    wide = metrics[metrics["level"] == "participant"].query("muscle == 'biceps'").pivot(
        index="participant", columns="criterion", values="rmse")
    assert pair["p_holm"] == pytest.approx(stats.wilcoxon(wide[HILL[0]], wide[cmp.J1]).pvalue)


def test_friedman_with_incomplete_participant_uses_complete_cases():
    metrics = participant_metrics()
    drop = (metrics["participant"] == "P3") & (metrics["criterion"] == HILL[0]) & (metrics["muscle"] == "biceps")
    metrics.loc[drop, "rmse"] = np.nan
    out = cmp.criteria_tests(metrics, method="friedman")
    omnibus = out[(out["muscle"] == "biceps") & (out["metric"] == "rmse") & (out["test"] == "friedman")].iloc[0]
    assert omnibus["n_participants"] == 7


def test_criterion_undefined_for_everyone_is_left_out_not_every_participant():
    metrics = participant_metrics()
    metrics.loc[metrics["criterion"] == HILL[0], "pearson_r"] = np.nan  # e.g. a silent muscle at k = 1
    out = cmp.criteria_tests(metrics, method="friedman", metric_columns=("pearson_r",))
    block = out[out["muscle"] == "biceps"]
    assert block["n_participants"].eq(8).all()
    assert (block["test"] == "wilcoxon").sum() == 1
    assert block["note"].str.contains("left out .*hill_langmuir_k1").all()


def test_mixedlm_fixed_effects_equal_mean_differences_in_a_balanced_design():
    metrics = participant_metrics(n=10)
    out = cmp.criteria_tests(metrics, method="mixedlm", metric_columns=("rmse",), alpha=0.05)
    block = out[out["muscle"] == "triceps"]
    wide = metrics[metrics["level"] == "participant"].query("muscle == 'triceps'").pivot(
        index="participant", columns="criterion", values="rmse")
    coefs = block[block["test"] == "mixedlm"].set_index("criterion_b")
    assert set(coefs["criterion_a"]) == {cmp.J1}
    for criterion in (HILL[0], HILL[3]):
        # Balanced, complete data with a random intercept: GLS = OLS, the coefficient is the mean difference.
        assert coefs.loc[criterion, "estimate"] == pytest.approx((wide[criterion] - wide[cmp.J1]).mean(), abs=1e-6)
    lrt = block[block["test"] == "mixedlm_lrt"].iloc[0]
    assert lrt["df"] == 2 and lrt["significant"]
    assert coefs["p_holm"].to_numpy() == pytest.approx(cmp.holm_adjust(coefs["p_value"].to_numpy()))


def test_criteria_tests_refuses_unknown_method_and_cohort_only_tables():
    metrics = participant_metrics()
    with pytest.raises(ValueError, match="comparison.repeated_measures"):
        cmp.criteria_tests(metrics, method="anova")
    with pytest.raises(ValueError, match="no level == 'participant' rows"):
        cmp.criteria_tests(metrics[metrics["level"] == "cohort"], method="friedman")


# --------------------------------------------------------------------------------- solver comparison

def test_solver_comparison_counts_differing_frames_and_gaps_by_hand():
    t = np.linspace(0, 0.2, 21)
    a = {m: np.full(t.size, 0.1) for m in MUSCLES}
    obj = np.full(t.size, 0.03)
    global_rows = activation_table({HILL[1]: a}, t=t, objective={HILL[1]: obj})
    a_s = {m: v.copy() for m, v in a.items()}
    a_s["biceps"][[2, 5]] += 0.01          # activation differs in frames 2 and 5
    a_s["triceps"][7] += 5e-5              # below the 1e-4 tolerance: same
    obj_s = obj.copy()
    obj_s[[2, 5]] += [0.002, 0.004]
    obj_s[9] += 1e-6                       # objective worse by more than 1e-9: differs
    obj_s[11] += 1e-12                     # within tolerance: same
    status = np.full(t.size, "optimal", dtype=object)
    status[15] = "iteration_limit"         # SLSQP failed: differs
    slsqp_rows = activation_table({HILL[1]: a_s}, t=t, method="slsqp", status={HILL[1]: status},
                                  objective={HILL[1]: obj_s})
    out = cmp.solver_comparison(pd.concat([global_rows, slsqp_rows]))
    row = out.iloc[0]
    assert row["criterion"] == HILL[1]
    assert row["n_frames_compared"] == 21
    assert row["n_frames_differ"] == 4
    assert row["share_differ"] == pytest.approx(4 / 21)
    assert row["n_slsqp_failed"] == 1
    assert row["n_both_solved"] == 20
    gaps = np.delete(obj_s - obj, 15)
    assert row["median_objective_gap"] == pytest.approx(np.median(gaps), abs=1e-15)
    assert row["max_objective_gap"] == pytest.approx(0.004)
    assert row["max_activation_difference"] == pytest.approx(0.01)


def test_solver_comparison_needs_both_methods():
    acts = activation_table({cmp.J1: claims_curves()[cmp.J1]})
    with pytest.raises(ValueError, match="both methods 'global' and 'slsqp'"):
        cmp.solver_comparison(acts)


# ------------------------------------------------------------------------------------------ claims

def test_coactivation_index_by_hand():
    t = np.array([0.0, 0.01, 0.02])
    # moment = 0.04 * 1000 a for flexors, -0.02 * 1000 a for triceps
    curves = {cmp.J1: {"biceps": np.array([0.075, 0.05, 0.0]), "brachioradialis": np.array([0.025, 0.0, 0.0]),
                       "triceps": np.array([0.05, 0.1, 0.0])}}
    acts = activation_table(curves, t=t)
    # frame 0: +3 +1 vs -1 -> 2*1/5; frame 1: +2 vs -2 -> 1; frame 2: no moment, left out
    assert cmp.coactivation_index(acts, method="global", criterion=cmp.J1) == pytest.approx((0.4 + 1.0) / 2)


def test_paper_claims_hold_on_data_built_to_satisfy_them():
    curves = claims_curves()
    acts = activation_table(curves)
    summary, cohort = emg_tables(EMG_MEANS, n_participants=3)
    metrics = cmp.comparison_metrics(acts, None, cohort, **SETTINGS)
    claims = cmp.paper_claims(acts, cohort, metrics, method="global")
    assert list(claims["claim"]) == ["C1", "C2", "C3", "C4"]
    assert list(claims.columns) == ["claim", "statement", "quantity", "value", "holds", "method"]
    assert claims["holds"].all(), claims.to_string()
    # C1 is the worst per-muscle RMS over the cycle (here normalised force = activation in the test table).
    c1 = max(np.sqrt(np.mean((curves[h][m] - curves[cmp.J1][m]) ** 2)) for h in HILL for m in MUSCLES)
    assert claims.loc[0, "value"].startswith(f"worst RMS F/F0 {c1:.4f}")
    peak = max(np.max(np.abs(curves[h][m] - curves[cmp.J1][m])) for h in HILL for m in MUSCLES)
    assert f"max |da| {peak:.4f}" in claims.loc[0, "value"]


def test_each_claim_fails_when_its_quantity_is_broken():
    summary, cohort = emg_tables(EMG_MEANS, n_participants=3)
    b = bump(T)

    def holds_after(change):
        curves = claims_curves()
        change(curves)
        acts = activation_table(curves)
        metrics = cmp.comparison_metrics(acts, None, cohort, **SETTINGS)
        return cmp.paper_claims(acts, cohort, metrics).set_index("claim")["holds"]

    def c1(c):
        c[HILL[2]]["biceps"] = 0.2 * b              # J1 - J2,k3 differ by 0.1 > 0.05

    def c2(c):
        c[HILL[1]]["brachioradialis"] = 0.07 * b    # k = 2 now has the most brachioradialis

    def c3(c):
        c[HILL[0]]["brachioradialis"] = 0.02 * b    # brachioradialis no longer silent at k = 1

    def c4_triceps(c):
        c[HILL[3]]["biceps"] = 0.2 * b              # at k = 4 the biceps now deviates most

    def c4_mid_range(c):
        c[cmp.J1] = {m: v.copy() for m, v in EMG_MEANS.items()}  # J1 now equals the EMG: fits best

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
    out = cmp.claims_by_solver(acts, cohort, **SETTINGS).set_index("claim")
    assert out["holds_global"].all()
    assert not out.loc["C3", "holds_slsqp"]
    assert list(out.index[out["conclusion_changes"]]) == ["C3"]


def test_paper_claims_name_the_missing_criterion():
    curves = {c: v for c, v in claims_curves().items() if c != HILL[3]}
    acts = activation_table(curves)
    _, cohort = emg_tables(EMG_MEANS, n_participants=2)
    metrics = cmp.comparison_metrics(acts, None, cohort, **SETTINGS)
    with pytest.raises(ValueError, match="hill_langmuir_k4.*criteria list in config"):
        cmp.paper_claims(acts, cohort, metrics)


def test_criterion_order_puts_j1_first_and_sorts_by_k():
    names = ["hill_langmuir_k10", "hill_langmuir_k2", "other", cmp.J1, "hill_langmuir_k1"]
    assert cmp.criterion_order(names) == [cmp.J1, "hill_langmuir_k1", "hill_langmuir_k2", "hill_langmuir_k10",
                                          "other"]


# ---------------------------------------------------------------- real solver statuses (solvers.py)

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


def test_solved_statuses_are_defined_once_and_cover_the_solver_outputs():
    assert cmp.SOLVED_STATUSES == {"optimal", "optimal_inaccurate", "local_optimum", "zero_capacity"}
    status = pd.Series(["optimal", "optimal_inaccurate", "local_optimum", "zero_capacity", "slsqp_failed",
                        "infeasible", "no_candidate", "cvxpy_infeasible"])
    assert cmp.solved_rows(status).tolist() == [True] * 4 + [False] * 4


def test_zero_capacity_rows_are_gaps_but_their_frame_stays_solved():
    acts = real_status_table()
    wide = cmp.predicted_activation_table(acts, method="global", criterion=HILL[3])
    assert np.isnan(wide.loc[0.02, "brachioradialis"])      # undetermined
    assert wide.loc[0.02, "biceps"] == pytest.approx(0.4)   # the frame is solved: other muscles kept
    assert wide.loc[[0.03]].isna().all(axis=None)            # infeasible frame
    slsqp = cmp.predicted_activation_table(acts, method="slsqp", criterion=HILL[3])
    assert slsqp.loc[0.01, "biceps"] == pytest.approx(0.32)  # local_optimum is solved
    assert slsqp.loc[[0.04]].isna().all(axis=None)           # slsqp_failed is not
    assert cmp.solved_frames(acts[acts["method"] == "global"]).tolist() == [True, True, True, False, True]


def test_solver_comparison_on_real_status_values():
    out = cmp.solver_comparison(real_status_table()).iloc[0]
    assert out["n_frames"] == 5
    assert out["n_infeasible"] == 1
    assert out["n_global_not_solved"] == 1        # the infeasible frame only, not the zero-capacity one
    assert out["n_frames_compared"] == 4
    assert out["n_both_solved"] == 3              # local_optimum counts as solved
    assert out["n_slsqp_failed"] == 1             # frame 0.04
    assert out["n_slsqp_worse"] == 1              # 1e-3 at 0.01; 1e-12 at 0.00 is within 1e-9
    assert out["share_slsqp_worse"] == pytest.approx(1 / 3)
    assert out["n_slsqp_better"] == 0
    assert out["median_objective_gap"] == pytest.approx(1e-12, abs=1e-15)
    assert out["max_objective_gap"] == pytest.approx(1e-3)
    assert out["median_objective_gap_worse"] == pytest.approx(1e-3)
    assert out["max_activation_difference"] == pytest.approx(0.02)
    assert out["n_frames_activation_differ"] == 1
    assert out["n_frames_differ"] == 2            # 0.01 (worse) and 0.04 (failed)
    assert out["share_differ"] == pytest.approx(2 / 4)


def test_objective_tolerance_is_relative_for_large_objectives():
    acts = real_status_table()
    acts["objective"] = acts["objective"] * 1e7     # objectives ~1e6: tolerance 1e-9 * |J| ~ 1e-3
    is_global, at = acts["method"] == "global", acts["time_s"] == 0.01
    acts.loc[~is_global & at, "objective"] = acts.loc[is_global & at, "objective"].iloc[0] + 1e-4
    out = cmp.solver_comparison(acts).iloc[0]
    # Gaps of 1e-5 (t = 0) and 1e-4 (t = 0.01) exceed 1e-9 absolute but not 1e-9 relative: not worse.
    assert out["n_slsqp_worse"] == 0
    assert out["max_objective_gap"] == pytest.approx(1e-4, rel=1e-3)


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


def test_rows_below_the_capacity_threshold_are_left_out_of_metrics_and_claims():
    # Fails on the old rule (only zero_capacity rows left out): the two 1 %-capacity frames, where J2
    # drives brachioradialis to activation 1, decided the RMSE, the C1 activation RMS and the max |da|.
    acts, cohort = near_zero_capacity_table()
    near = np.isin(np.round(T, 2), [0.9, 0.91])
    assert cmp.MIN_CAPACITY_FRACTION == 0.05
    metrics = cmp.comparison_metrics(acts, None, cohort, **SETTINGS)
    row = metrics[(metrics["muscle"] == "brachioradialis") & (metrics["criterion"] == HILL[3])].iloc[0]
    emg = cohort[cohort["muscle"] == "brachioradialis"].sort_values("time_s")["mean"].to_numpy()
    a_k4 = claims_curves()[HILL[3]]["brachioradialis"]
    assert row["n_samples"] == T.size - 2
    assert row["rmse"] == pytest.approx(np.sqrt(np.mean((a_k4[~near] - emg[~near]) ** 2)), rel=1e-9)
    old = cmp.comparison_metrics(acts, None, cohort, min_capacity_fraction=0.0, **SETTINGS)
    old_row = old[(old["muscle"] == "brachioradialis") & (old["criterion"] == HILL[3])].iloc[0]
    assert old_row["n_samples"] == T.size and old_row["rmse"] > 2 * row["rmse"]

    table = cmp.j1_j2_differences(acts).set_index(["k", "muscle"])
    r4 = table.loc[(4, "brachioradialis")]
    a_j1 = claims_curves()[cmp.J1]["brachioradialis"]
    assert r4["n_frames"] == T.size - 2
    assert r4["rms_activation"] == pytest.approx(np.sqrt(np.mean((a_k4[~near] - a_j1[~near]) ** 2)), rel=1e-9)
    assert r4["max_activation"] < 0.05

    claims = cmp.paper_claims(acts, cohort, metrics).set_index("claim")
    assert claims.loc["C1", "holds"]
    assert "max |da| 0.95" not in claims.loc["C1", "value"] and "5 % of F0" in claims.loc["C1", "quantity"]
    # The old rule: the same frames kept, C1 fails on activation (RMS ~0.095 > 0.05).
    old_claims = cmp.paper_claims(acts, cohort, old, min_capacity_fraction=0.0).set_index("claim")
    assert not old_claims.loc["C1", "holds"]
    value = old_claims.loc["C1", "value"]
    assert "max |da| 0.95" in value and "at t = 0.9" in value and "active capacity 1.0 % of F0" in value
    # The threshold is one keyword, also for claims_by_solver, and the frames table gives the same rows.
    frames = acts[acts["criterion"] == cmp.J1][["time_s", "muscle"]].copy()
    frames["max_isometric_force_N"] = 1000.0
    frames["active_capacity_N"] = np.where(near[np.searchsorted(T, frames["time_s"].to_numpy())]
                                           & (frames["muscle"] == "brachioradialis").to_numpy(), 10.0, 1000.0)
    by_frames = cmp.comparison_metrics(acts, None, cohort, frames=frames, **SETTINGS)
    assert by_frames["rmse"].to_numpy() == pytest.approx(metrics["rmse"].to_numpy(), rel=1e-12)
    with pytest.raises(ValueError, match="min_capacity_fraction"):
        cmp.paper_claims(acts, cohort, metrics, min_capacity_fraction=1.5)


def test_c1_needs_both_force_and_activation_differences_to_be_little():
    acts, cohort = near_zero_capacity_table()
    metrics = cmp.comparison_metrics(acts, None, cohort, min_capacity_fraction=0.0, **SETTINGS)
    # Kept low-capacity frames: F/F0 differs little (RMS < 0.05), the activation does not.
    c1 = cmp.paper_claims(acts, cohort, metrics, min_capacity_fraction=0.0).set_index("claim").loc["C1"]
    table = cmp.j1_j2_differences(acts, min_capacity_fraction=0.0)
    assert table["rms_normalised_force"].max() <= 0.05 < table["rms_activation"].max()
    assert not c1["holds"]
    assert c1["value"].startswith("worst RMS F/F0") and c1["value"].endswith("holds on force, not on activation")
    by_activation = cmp.paper_claims(acts, cohort, metrics, min_capacity_fraction=0.0,
                                     c1_quantity="activation").set_index("claim").loc["C1"]
    assert by_activation["value"].startswith("worst RMS activation") and not by_activation["holds"]
    both = cmp.paper_claims(acts, cohort, metrics).set_index("claim").loc["C1"]
    assert both["holds"] and both["value"].endswith("holds on force and on activation")
    strict = cmp.paper_claims(acts, cohort, metrics, little_threshold=1e-4).set_index("claim")
    assert not strict.loc["C1", "holds"]
    with pytest.raises(ValueError, match="c1_quantity"):
        cmp.paper_claims(acts, cohort, metrics, c1_quantity="force")


def test_c1_leaves_zero_capacity_rows_out():
    acts, cohort = near_zero_capacity_table()
    hit = (acts["time_s"] == 0.5) & (acts["muscle"] == "biceps")
    acts.loc[hit & (acts["criterion"] == HILL[0]), "activation"] = 0.9  # undetermined: must not count
    acts.loc[hit, "status"] = "zero_capacity"
    table = cmp.j1_j2_differences(acts).set_index(["k", "muscle"])
    assert table.loc[(1, "biceps"), "max_activation"] < 0.05
    assert table.loc[(1, "biceps"), "n_frames"] == T.size - 1


def test_flexor_coactivation_by_hand():
    t = np.array([0.0, 0.01, 0.02, 0.03])
    curves = {cmp.J1: {"biceps": np.array([0.3, 0.1, 0.2, 0.5]), "brachioradialis": np.array([0.1, 0.2, 0.0, 0.9]),
                       "triceps": np.zeros(4)}}
    status = {cmp.J1: np.array(["optimal", "optimal", "optimal", "infeasible"], dtype=object)}
    acts = activation_table(curves, t=t, status=status)
    assert cmp.flexor_coactivation(acts, method="global", criterion=cmp.J1) == pytest.approx((0.1 + 0.1 + 0.0) / 3)


def test_c2_uses_flexor_load_sharing_and_leaves_falconer_winter_out():
    # Triceps identical under every k: the Falconer-Winter index ties across k (as on the real run) while
    # biceps + brachioradialis share the load most at k = 4. The old C2 (highest FW index) failed here;
    # the moment-based index says nothing about the criteria, so C2 no longer reports it.
    curves = claims_curves()
    for c in curves.values():
        c["triceps"] = 0.004 * bump(T)
    acts = activation_table(curves)
    _, cohort = emg_tables(EMG_MEANS, n_participants=3)
    metrics = cmp.comparison_metrics(acts, None, cohort, **SETTINGS)
    fw = [cmp.coactivation_index(acts, method="global", criterion=h) for h in HILL]
    sharing = [cmp.flexor_coactivation(acts, method="global", criterion=h) for h in HILL]
    assert np.ptp(fw) < 0.05 and int(np.argmax(sharing)) == 3
    c2 = cmp.paper_claims(acts, cohort, metrics).set_index("claim").loc["C2"]
    assert c2["holds"]
    assert "co-activation biceps+brachioradialis" in c2["value"] and "Falconer-Winter" not in c2["value"]
    assert f"k4 {sharing[3]:.4f}" in c2["value"]

"""The frames table from the default configuration, the joint moment, and the model's own checks (the
configuration's are in tests/test_config_validation.py)."""

import copy
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from elbowsim.model.anthropometrics import scaled_forearm_segment
from elbowsim.model.frames import FRAME_COLUMNS, compute_frames
from elbowsim.model.geometry import GeometryTableError, pigeon_mt_length_m
from elbowsim.model.moment import required_moment_Nm
from elbowsim.model.settings import ModelConfigError, ModelSettings
from elbowsim.optimise.problem import Problem
from tests.model.paper_model import paper_config

REPO = Path(__file__).resolve().parents[2]
MASS, HEIGHT = 72.0, 1.792


@pytest.fixture(scope="module")
def model_section():
    return paper_config()["model"]  # these tests pin the paper's Pigeon model


@pytest.fixture(scope="module")
def frames(model_section):
    return compute_frames(ModelSettings.from_config(model_section), MASS, HEIGHT)


def edited(section, dotted, value):
    """A deep copy of the model section with ``dotted`` (relative to model.) set to ``value``."""
    out = copy.deepcopy(section)
    *parents, last = dotted.split(".")
    node = out
    for key in parents:
        node = node[key]
    if value is KeyError:
        del node[last]
    else:
        node[last] = value
    return out


def test_frames_table_shape_columns_and_order(frames, model_section):
    assert tuple(frames.columns) == FRAME_COLUMNS
    assert len(frames) == 201 * 3
    muscles = model_section["active_muscles"]
    assert list(frames["muscle"].iloc[:6]) == muscles + muscles
    times = frames["time_s"].unique()
    assert len(times) == 201 and times[0] == 0.0 and times[-1] == 2.0
    assert frames.notna().all().all()


def test_capacities_recomputed_from_first_principles(frames, model_section):
    """Re-derive every column for one lengthening and one shortening frame with plain formulas."""
    seg_mass, length = 0.022 * MASS, 0.146 * HEIGHT
    for t in (0.37, 1.42):
        theta = 65.0 - 65.0 * math.cos(math.pi * t)
        theta_dot = math.radians(65.0 * math.pi * math.sin(math.pi * t))
        rows = frames[np.isclose(frames["time_s"], t)]
        assert rows["angle_deg"].iloc[0] == pytest.approx(theta, rel=1e-12)
        assert rows["required_moment_Nm"].iloc[0] == pytest.approx(
            seg_mass * 9.81 * 0.682 * length * math.sin(math.radians(theta)), rel=1e-12)
        for name in model_section["active_muscles"]:
            p = model_section["muscles"][name]
            c = p["pigeon_coefficients"]
            powers = [theta**k for k in range(6)]
            scale = [1, 1e-1, 1e-3, 1e-5, 1e-7, 1e-9]
            r = sum(ck * s * pk for ck, s, pk in zip(c, scale, powers, strict=True)) * 1e-3
            excursion = sum(ck * s * theta ** (k + 1) / (k + 1) for k, (ck, s) in enumerate(zip(c, scale, strict=True)))
            mt = p["mt_length_at_0_m"] - excursion * math.pi / 180 * 1e-3
            cos_a = math.cos(math.radians(p["pennation_deg"]))
            lf = (mt - p["tendon_slack_length_m"]) / cos_a / p["optimal_fibre_length_m"]
            v = r * theta_dot / cos_a / p["optimal_fibre_length_m"]
            fla = max(0.0, 1 - ((lf - 1) / 0.5) ** 2)
            if v >= 0:
                fv = (10 - v) / (10 + 4 * v)
            else:
                fv = 1.8 - 0.8 * (1 + v / 10) / (1 - 7.56 * v / (0.25 * 10))
            flp = lf**3 * math.exp(8 * lf - 12.9)
            f0 = p["max_isometric_force_N"]
            row = rows[rows["muscle"] == name].iloc[0]
            expected = {"moment_arm_m": r, "mt_length_m": mt, "fibre_length_norm": lf, "fibre_velocity_norm": v,
                        "f_active_length": fla, "f_velocity": fv, "f_passive": flp, "cos_pennation": cos_a,
                        "max_isometric_force_N": f0, "active_capacity_N": f0 * fla * fv * cos_a,
                        "passive_force_N": f0 * flp * cos_a}
            for col, value in expected.items():
                assert row[col] == pytest.approx(value, rel=1e-9, abs=1e-12), (t, name, col)


def test_fibre_velocity_is_minus_derivative_of_fibre_length(model_section):
    fine = compute_frames(ModelSettings.from_config(edited(model_section, "n_frames", 8001)), MASS, HEIGHT)
    for name, rows in fine.groupby("muscle"):
        t = rows["time_s"].to_numpy()
        numeric = -np.gradient(rows["fibre_length_norm"].to_numpy(), t)
        v = rows["fibre_velocity_norm"].to_numpy()
        np.testing.assert_allclose(v[1:-1], numeric[1:-1], atol=1e-5 * np.abs(v).max(), err_msg=name)
        # Flexors shorten during flexion (first second), the triceps lengthens.
        flexing = (t > 0.05) & (t < 0.95)
        assert np.all(np.sign(v[flexing]) == (-1 if name == "triceps" else 1)), name


def test_shape_of_the_default_cycle(frames):
    wide = frames.pivot(index="time_s", columns="muscle", values="f_active_length")
    # Brachioradialis fibres pass l = 0.5 near full flexion: no active capacity there, clamped at 0.
    assert wide["brachioradialis"].min() == 0.0
    assert (frames["f_active_length"] >= 0).all() and (frames["active_capacity_N"] >= 0).all()
    # Lengthening muscles get fv > 1, shortening ones fv < 1.
    v, fv = frames["fibre_velocity_norm"], frames["f_velocity"]
    assert (fv[v < -1e-9] > 1).all() and (fv[v > 1e-9] < 1).all()
    # Near full extension the biceps' passive moment exceeds gravity: the triceps must act (rhs < 0).
    problem = Problem.from_frames(frames)
    assert problem.rhs[0] < 0 and problem.required_moment_Nm[0] == pytest.approx(0.0, abs=1e-12)
    assert problem.required_moment_Nm.max() == pytest.approx(2.77, abs=0.01)
    assert problem.muscles == ("biceps", "brachioradialis", "triceps")
    assert np.all(problem.moment_arm_m[:, 2] < 0) and np.all(problem.moment_arm_m[:, :2] > 0)


def test_inverse_dynamics_adds_inertial_moment(model_section):
    quasi = compute_frames(ModelSettings.from_config(model_section), MASS, HEIGHT)
    dyn = compute_frames(ModelSettings.from_config(edited(model_section, "dynamics", "inverse_dynamics")), MASS, HEIGHT)
    inertia = 0.022 * MASS * (0.827 * 0.146 * HEIGHT) ** 2
    added = dyn["required_moment_Nm"] - quasi["required_moment_Nm"]
    np.testing.assert_allclose(added, inertia * np.radians(quasi["angular_acceleration_deg_s2"]), rtol=1e-12,
                               atol=1e-12)
    # model.md: the inertial term is about 30 % of the gravity peak for this motion.
    ratio = np.abs(added).max() / quasi["required_moment_Nm"].max()
    assert 0.25 < ratio < 0.35
    # Muscle columns do not depend on the dynamics choice.
    pd.testing.assert_series_equal(quasi["active_capacity_N"], dyn["active_capacity_N"])


def test_hand_load_adds_gravity_and_inertia_at_forearm_length():
    seg = scaled_forearm_segment(MASS, HEIGHT, mass_fraction=0.022, forearm_length_fraction=0.146,
                                 com_fraction=0.682, gyration_fraction=0.827)
    theta, acc = np.array([30.0, 90.0]), np.array([100.0, -50.0])
    lever = seg.forearm_length_m
    base = required_moment_Nm(theta, acc, seg, gravity_m_s2=9.81, dynamics="inverse_dynamics")
    loaded = required_moment_Nm(theta, acc, seg, gravity_m_s2=9.81, dynamics="inverse_dynamics",
                                hand_load_kg=2.0, hand_load_lever_m=lever)
    expected = 2.0 * 9.81 * lever * np.sin(np.radians(theta)) + 2.0 * lever**2 * np.radians(acc)
    np.testing.assert_allclose(loaded - base, expected, rtol=1e-12)
    with pytest.raises(ValueError, match="model.dynamics"):
        required_moment_Nm(theta, acc, seg, gravity_m_s2=9.81, dynamics="static")


def test_hand_load_from_config(model_section, frames):
    loaded = compute_frames(ModelSettings.from_config(edited(model_section, "anthropometrics.hand_load_kg", 1.0)),
                            MASS, HEIGHT)
    extra = loaded["required_moment_Nm"] - frames["required_moment_Nm"]
    np.testing.assert_allclose(extra, 9.81 * 0.146 * HEIGHT * np.sin(np.radians(frames["angle_deg"])), atol=1e-12)


def test_brachialis_can_be_activated(model_section):
    section = edited(model_section, "active_muscles", ["biceps", "brachialis", "brachioradialis", "triceps"])
    four = compute_frames(ModelSettings.from_config(section), MASS, HEIGHT)
    assert len(four) == 201 * 4
    assert list(four["muscle"].iloc[:4]) == ["biceps", "brachialis", "brachioradialis", "triceps"]
    assert (four.loc[four["muscle"] == "brachialis", "moment_arm_m"] > 0).all()


def test_cadova_printed_changes_only_lengthening_frames(model_section, frames):
    printed = compute_frames(ModelSettings.from_config(edited(model_section, "force_velocity.eccentric",
                                                              "cadova_printed")), MASS, HEIGHT)
    lengthening = frames["fibre_velocity_norm"] < 0
    np.testing.assert_array_equal(printed.loc[~lengthening, "f_velocity"], frames.loc[~lengthening, "f_velocity"])
    assert (printed.loc[lengthening, "f_velocity"] > 1.9).all()  # the printed jump to about 2
    # b' = 11.51 mm/s is converted to each muscle's L0/s, like v.
    for name, rows in printed[lengthening].groupby("muscle"):
        b = 0.01151 / model_section["muscles"][name]["optimal_fibre_length_m"]
        v = rows["fibre_velocity_norm"]
        np.testing.assert_allclose(rows["f_velocity"], (2 * 10 - b - 0.284 * v) / (10 - b), rtol=1e-12)


def test_table_geometry_reproduces_pigeon(model_section, frames, tmp_path):
    angles = np.arange(0.0, 140.01, 0.25)
    rows = []
    for name in model_section["active_muscles"]:
        p = model_section["muscles"][name]
        mt = pigeon_mt_length_m(angles, p["pigeon_coefficients"], p["mt_length_at_0_m"])
        arm = -np.gradient(mt, np.radians(angles), edge_order=2)  # the table's own r = -dL/dtheta, as an export would be
        rows.append(pd.DataFrame({"angle_deg": angles, "muscle": name, "moment_arm_m": arm, "mt_length_m": mt}))
    pd.concat(rows).to_csv(tmp_path / "geometry.csv", index=False)
    section = edited(model_section, "geometry", {"source": "table", "table": "geometry.csv"})
    from_table = compute_frames(ModelSettings.from_config(section, base_dir=tmp_path), MASS, HEIGHT)
    np.testing.assert_allclose(from_table["moment_arm_m"], frames["moment_arm_m"], atol=2e-6)
    np.testing.assert_allclose(from_table["mt_length_m"], frames["mt_length_m"], atol=1e-6)
    np.testing.assert_allclose(from_table["active_capacity_N"], frames["active_capacity_N"], rtol=1e-3, atol=0.05)

    short = pd.concat(rows)
    short[short["angle_deg"] <= 90].to_csv(tmp_path / "short.csv", index=False)
    section = edited(model_section, "geometry", {"source": "table", "table": "short.csv"})
    settings = ModelSettings.from_config(section, base_dir=tmp_path)
    with pytest.raises(GeometryTableError, match=r"short.csv: muscle 'biceps' is tabulated for 0-90 deg"):
        compute_frames(settings, MASS, HEIGHT)


def test_missing_table_file_names_the_file(model_section, tmp_path):
    section = edited(model_section, "geometry", {"source": "table", "table": "absent.csv"})
    with pytest.raises(GeometryTableError, match="absent.csv: geometry table not found"):
        ModelSettings.from_config(section, base_dir=tmp_path)


def test_motion_beyond_pigeon_validity_is_refused(model_section):
    section = edited(model_section, "motion.theta_amplitude_deg", -80.0)  # reaches -15 and 145 deg
    settings = ModelSettings.from_config(section)
    with pytest.raises(ModelConfigError, match=r"model.motion: the motion spans -15-145 deg, outside the 0-140"):
        compute_frames(settings, MASS, HEIGHT)


def test_tendon_longer_than_musculotendon_is_refused(model_section):
    section = edited(model_section, "muscles.brachioradialis.tendon_slack_length_m", 0.30)
    with pytest.raises(ModelConfigError, match="model.muscles.brachioradialis: musculotendon length falls"):
        compute_frames(ModelSettings.from_config(section), MASS, HEIGHT)


def test_body_measures_are_checked(model_section):
    settings = ModelSettings.from_config(model_section)
    with pytest.raises(ValueError, match="height_m"):
        compute_frames(settings, MASS, 179.2)

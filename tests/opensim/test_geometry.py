"""The OpenSim evaluation on MoBL-ARMS 4.1 and arm26: virtual work, the heads' parameters read from the
model files themselves, and the project's default (Pigeon) geometry measured against both."""

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from elbowsim.model.geometry import pigeon_moment_arm_m, pigeon_mt_length_m
from elbowsim.model.opensim_model import evaluate_opensim
from elbowsim.model.settings import OpenSimSettings

MOBL_POSTURE = {"elv_angle": 90.0, "shoulder_elv": 0.0, "shoulder_rot": 0.0, "pro_sup": 0.0, "deviation": 0.0,
                "flexion": 0.0}
MODELS = {
    "MOBL_ARMS_fixed_41.osim": ("elbow_flexion", MOBL_POSTURE, {
        "biceps": ("BIClong", "BICshort"), "brachialis": ("BRA",), "brachioradialis": ("BRD",),
        "triceps": ("TRIlong", "TRIlat", "TRImed")}),
    "arm26.osim": ("r_elbow_flex", {"r_shoulder_elev": 0.0}, {
        "biceps": ("BIClong", "BICshort"), "brachialis": ("BRA",), "triceps": ("TRIlong", "TRIlat", "TRImed")}),
}
ANGLES = np.linspace(0.0, 130.0, 261)


@pytest.fixture(scope="module", params=sorted(MODELS))
def evaluated(request, osim, models_dir):
    coordinate, posture, heads = MODELS[request.param]
    cfg = OpenSimSettings(models_dir / request.param, coordinate, posture, heads, ("CoordinateLimitForce",))
    zeros = np.zeros_like(ANGLES)
    return request.param, cfg, evaluate_opensim(cfg, ANGLES / 100.0, ANGLES, zeros, zeros)


def test_moment_arm_is_minus_dL_dtheta(evaluated):
    _, _, table = evaluated
    for head, rows in table.groupby("head"):
        length = rows["mt_length_m"].to_numpy()
        derivative = -np.gradient(length, np.radians(ANGLES))
        # Central differences on a 0.5-deg grid: O(h^2), well below 0.2 mm; the ends are one-sided.
        np.testing.assert_allclose(rows["moment_arm_m"].to_numpy()[2:-2], derivative[2:-2], atol=2e-4, err_msg=head)


def test_head_parameters_are_those_of_the_file(evaluated):
    name, cfg, table = evaluated
    root = ET.parse(cfg.file).getroot()
    first = table.groupby("head").first()
    for head in first.index:
        node = next(e for e in root.iter() if e.get("name") == head and e.find("max_isometric_force") is not None)
        assert first.loc[head, "max_isometric_force_N"] == pytest.approx(float(node.findtext("max_isometric_force")))
        assert first.loc[head, "optimal_fibre_length_m"] == pytest.approx(float(node.findtext("optimal_fiber_length")))
        assert first.loc[head, "tendon_slack_length_m"] == pytest.approx(float(node.findtext("tendon_slack_length")))
        pennation = float(node.findtext("pennation_angle_at_optimal"))
        assert first.loc[head, "pennation_deg"] == pytest.approx(np.degrees(pennation), abs=1e-6)
    # The heads of a muscle share their elbow moment arm (within 0.1 mm) in both models.
    for heads in cfg.heads.values():
        arms = [table.loc[table["head"] == h, "moment_arm_m"].to_numpy() for h in heads]
        for arm in arms[1:]:
            np.testing.assert_allclose(arm, arms[0], atol=1e-4)


def test_pigeon_geometry_against_holzbaur(evaluated):
    """The paper's (Pigeon) geometry's deviations from Holzbaur's, as docs/model.md states them."""
    from tests.model.paper_model import lumped, paper_config

    name, _, table = evaluated
    muscles = {m: lumped(e) for m, e in paper_config()["model"]["muscles"].items()}
    arm = {h: rows["moment_arm_m"].to_numpy() for h, rows in table.groupby("head")}
    length = {h: rows["mt_length_m"].to_numpy() for h, rows in table.groupby("head")}

    def pigeon(muscle):
        p = muscles[muscle]
        return (pigeon_moment_arm_m(ANGLES, p["pigeon_coefficients"]),
                pigeon_mt_length_m(ANGLES, p["pigeon_coefficients"], p["mt_length_at_0_m"]))

    r, _ = pigeon("triceps")
    assert np.sqrt(np.mean((r - arm["TRIlat"]) ** 2)) < 3e-3
    r, _ = pigeon("brachialis")
    assert 0 < np.max(r - arm["BRA"]) < 9e-3  # Pigeon's brachialis arm is up to 8 mm longer
    r, bic_length = pigeon("biceps")
    excursion_pigeon = bic_length[0] - bic_length[-1]
    excursion = length["BIClong"][0] - length["BIClong"][-1]
    # Pigeon's biceps shortens more over 0-130 deg: 86 mm against MoBL's 78 and arm26's 84.
    assert excursion_pigeon - excursion > (0.006 if name.startswith("MOBL") else 0.001)
    if "BRD" in arm:
        r, _ = pigeon("brachioradialis")
        beyond = ANGLES > 90
        assert np.max(arm["BRD"][beyond] - r[beyond]) > 0.015  # Holzbaur's arm is up to 21 mm longer
    # L_mt(0) within 4 mm, except MoBL's biceps long head (13 mm longer than arm26's).
    for muscle, head in (("biceps", "BIClong"), ("triceps", "TRIlat"), ("brachialis", "BRA"),
                         ("brachioradialis", "BRD")):
        if head in length:
            tolerance = 0.014 if (name, head) == ("MOBL_ARMS_fixed_41.osim", "BIClong") else 0.004
            assert abs(muscles[muscle]["mt_length_at_0_m"] - length[head][0]) < tolerance, (name, muscle)


def test_project_curves_on_opensim_geometry(osim, models_dir):
    """The project's curves on the MoBL geometry and head parameters: the same fibre lengths as OpenSim's
    for the unpennated heads (constant pennation angle here, constant fibre height in OpenSim), and the
    Millard curve with MoBL's own fitted parameters (shared by its muscles) gives OpenSim's passive
    multiplier."""
    import yaml

    from elbowsim.model.frames import compute_frames, model_motion
    from elbowsim.model.passive import millard_passive
    from elbowsim.model.settings import ModelSettings

    model = yaml.safe_load((Path(__file__).resolve().parents[2] / "config" / "config.yaml").read_text())["model"]
    model.update(geometry={"source": "opensim"}, passive_curve="millard", activation="per_head",
                 active_muscles=["biceps", "brachialis", "brachioradialis"])
    coordinate, posture, heads = MODELS["MOBL_ARMS_fixed_41.osim"]
    model["opensim"] = {"file": str(models_dir / "MOBL_ARMS_fixed_41.osim"), "coordinate": coordinate,
                        "posture_deg": posture, "heads": {m: list(heads[m]) for m in model["active_muscles"]}}
    settings = ModelSettings.from_config(model)
    motion = model_motion(settings)
    table = evaluate_opensim(settings.opensim, motion.time_s, motion.angle_deg, motion.angular_velocity_deg_s,
                             motion.angular_acceleration_deg_s2)
    frames = compute_frames(settings, 72.0, 1.792, opensim_table=table)
    # OpenSim keeps a fibre no shorter than its minimum length (0.433 L0 for BRD beyond ~120 deg).
    free = table["fibre_length_norm"].to_numpy() > 0.44
    assert 0 < (~free).sum() < 0.05 * len(free)
    np.testing.assert_allclose(frames["fibre_length_norm"][free], table["fibre_length_norm"][free], rtol=1e-9)
    mobl = osim.Model(str(settings.opensim.file))  # kept alive: the curve below belongs to it
    curve = osim.Millard2012EquilibriumMuscle.safeDownCast(mobl.getMuscles().get("BIClong")).getFiberForceLengthCurve()
    fitted = millard_passive(table["fibre_length_norm"].to_numpy(), e0=curve.getStrainAtZeroForce(),
                             e1=curve.getStrainAtOneNormForce(), k_low=curve.getStiffnessAtLowForceInUse(),
                             k_iso=curve.getStiffnessAtOneNormForceInUse(), curviness=curve.getCurvinessInUse())
    np.testing.assert_allclose(fitted, table["f_passive"], atol=1e-9)
    assert table["f_passive"].max() > 0.1  # the long head near extension

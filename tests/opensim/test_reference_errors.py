"""A bad comparison.opensim_reference is refused with a message naming that key (not model.opensim)."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from elbowsim.config import validate_config
from elbowsim.model.settings import ModelConfigError
from elbowsim.report.opensim import reference_frames

REPO = Path(__file__).resolve().parents[2]
CONFIG = validate_config(yaml.safe_load((REPO / "config" / "config.yaml").read_text()), base_dir=REPO)
MODEL = CONFIG["model"] | {"active_muscles": ["biceps", "triceps"]}


def run_frames(n: int = CONFIG["model"]["n_frames"]) -> pd.DataFrame:
    duration = CONFIG["model"]["motion"]["duration_s"]
    return pd.DataFrame({"time_s": np.linspace(0.0, duration, n), "required_moment_Nm": 1.0})


@pytest.fixture
def reference(osim, models_dir):
    return {"file": str(models_dir / "MOBL_ARMS_fixed_41.osim"), "coordinate": "elbow_flexion", "posture_deg": {},
            "heads": {"biceps": ["BIClong"], "triceps": ["TRIlong"]}, "remove_force_types": ["CoordinateLimitForce"]}


@pytest.mark.parametrize(("change", "message"), [
    ({"heads": {"biceps": ["BIClong"], "triceps": ["TRInone"]}},
     r"comparison.opensim_reference.heads: .* has no muscles \['TRInone'\]"),
    ({"coordinate": "knee"}, r"comparison.opensim_reference.coordinate: .* has no coordinate 'knee'"),
    ({"posture_deg": {"hip": 10.0}}, r"comparison.opensim_reference.posture_deg: .* has no coordinates \['hip'\]"),
    ({"file": "no/such/model.osim"}, r"comparison.opensim_reference.file: .*model.osim not found"),
])
def test_bad_reference_names_the_key(reference, change, message):
    with pytest.raises(ModelConfigError, match=message):
        reference_frames(MODEL, reference | change, run_frames())


def test_frames_of_another_motion_are_refused(reference):
    other = CONFIG["model"]["n_frames"] + 10  # not the configured motion's frames
    message = rf"comparison.opensim_reference: the run's frames table .*\({other} frames"
    with pytest.raises(ModelConfigError, match=message):
        reference_frames(MODEL, reference, run_frames(other))

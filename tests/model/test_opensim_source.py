"""The OpenSim source without OpenSim: the missing extra and a missing table are clear errors."""

import sys
from pathlib import Path

import pytest
import yaml

from elbowsim.model.frames import compute_frames
from elbowsim.model.opensim_model import import_opensim
from elbowsim.model.settings import ModelConfigError, ModelSettings

REPO = Path(__file__).resolve().parents[2]


def test_missing_extra_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "opensim", None)  # makes `import opensim` fail
    with pytest.raises(ModelConfigError, match=r"pip install 'elbowsim\[opensim\]'"):
        import_opensim()


def test_opensim_source_needs_its_table():
    model = yaml.safe_load((REPO / "config" / "config.yaml").read_text())["model"]
    model["geometry"] = {"source": "opensim"}
    model["opensim"] = {"file": "model.osim", "heads": {m: [m] for m in model["active_muscles"]}}
    settings = ModelSettings.from_config(model, base_dir=REPO)
    with pytest.raises(ModelConfigError, match="model.geometry.source: opensim needs the table.*model_opensim rule"):
        compute_frames(settings, 72.0, 1.792)

"""The OpenSim tests need the `opensim` extra and the models in ../shared/models (never copied here)."""

from pathlib import Path

import pytest

MODELS = Path(__file__).resolve().parents[2].parent / "shared" / "models"


@pytest.fixture(scope="session")
def osim():
    pytest.importorskip("opensim", reason="needs the opensim extra: pip install 'elbowsim[opensim]'")
    from elbowsim.model.opensim_model import import_opensim

    return import_opensim()  # also keeps OpenSim from writing opensim.log into the working directory


@pytest.fixture(scope="session")
def models_dir():
    if not MODELS.is_dir():
        pytest.skip(f"OpenSim test models not found in {MODELS}")
    return MODELS

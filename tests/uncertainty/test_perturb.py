"""A draw's settings: factors multiplied into heads, geometry and anthropometrics (elbowsim.uncertainty.perturb)."""

import numpy as np
import pytest

from elbowsim.model.frames import compute_frames, muscle_geometry
from elbowsim.uncertainty.parameters import model_factors
from elbowsim.uncertainty.perturb import perturbed_settings
from tests.model.paper_model import paper_config
from tests.uncertainty.helpers import REPO, settings_of, shipped_config

ANGLES = np.linspace(0.0, 130.0, 27)


def _row(factors, **values):
    return [values.get(f.name, 1.0) for f in factors]


@pytest.fixture(scope="module")
def config():
    return shipped_config()


def test_head_parameters_and_fractions_are_scaled(config):
    settings = settings_of(config)
    factors = model_factors(settings, config["uncertainty"])
    out = perturbed_settings(settings, factors, _row(factors, **{"BICshort.max_isometric_force": 1.2,
                                                                 "TRImed.tendon_slack_length": 0.95,
                                                                 "anthropometrics.mass_fraction": 1.1}))
    heads = {h.name: h for m in out.muscles.values() for h in m.heads}
    assert heads["BICshort"].max_isometric_force_N == pytest.approx(316.8 * 1.2)
    assert heads["TRImed"].tendon_slack_length_m == pytest.approx(0.0908 * 0.95)
    assert heads["BIClong"].max_isometric_force_N == 525.1
    assert out.anthropometrics.mass_fraction == pytest.approx(0.022 * 1.1)
    assert settings.anthropometrics.mass_fraction == 0.022  # the nominal settings are untouched


def test_moment_arm_scale_keeps_lengths_consistent_on_the_table(config):
    settings = settings_of(config)
    factors = model_factors(settings, config["uncertainty"])
    out = perturbed_settings(settings, factors, _row(factors, **{"biceps.moment_arm_scale": 1.2}))
    for head in ("BIClong", "BICshort"):
        r0, l0 = muscle_geometry(settings, "biceps", ANGLES, head=head)
        r1, l1 = muscle_geometry(out, "biceps", ANGLES, head=head)
        np.testing.assert_allclose(r1, 1.2 * r0)
        np.testing.assert_allclose(l1 - l1[0], 1.2 * (l0 - l0[0]))
        assert l1[0] == pytest.approx(l0[0])
    r_tri, _ = muscle_geometry(out, "triceps", ANGLES, head="TRIlong")
    np.testing.assert_allclose(r_tri, muscle_geometry(settings, "triceps", ANGLES, head="TRIlong")[0])
    # r = -dL/dtheta still holds on the scaled curves (trapezoid of the tabulated degrees).
    frames = compute_frames(out, 72.0, 1.792)
    assert np.isfinite(frames["active_capacity_N"]).all()


def test_moment_arm_scale_on_the_pigeon_geometry():
    from elbowsim.config import validate_config
    from elbowsim.model.settings import ModelSettings

    cfg = validate_config(paper_config(), base_dir=REPO)
    settings = ModelSettings.from_config(cfg["model"], base_dir=REPO)
    factors = model_factors(settings, cfg["uncertainty"])
    out = perturbed_settings(settings, factors, _row(factors, **{"brachioradialis.moment_arm_scale": 0.8}))
    r0, l0 = muscle_geometry(settings, "brachioradialis", ANGLES)
    r1, l1 = muscle_geometry(out, "brachioradialis", ANGLES)
    np.testing.assert_allclose(r1, 0.8 * r0)
    np.testing.assert_allclose(l1 - l1[0], 0.8 * (l0 - l0[0]))

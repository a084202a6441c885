"""Factors, their distributions and the designs (elbowsim.uncertainty.parameters)."""

import numpy as np
import pytest
from scipy import stats

from elbowsim.uncertainty.parameters import (
    Factor,
    UncertaintyConfigError,
    design_table,
    model_factors,
    planned_chunks,
    salib_problem,
)
from tests.uncertainty.helpers import settings_of, shipped_config, small_section


@pytest.fixture(scope="module")
def config():
    return shipped_config()


def test_factors_cover_every_active_head_muscle_and_fraction(config):
    factors = model_factors(settings_of(config), config["uncertainty"])
    names = [f.name for f in factors]
    # 6 active heads x 3 + 3 muscles + 4 fractions; brachialis (not active) is not sampled.
    assert len(names) == 25 and "BIClong.max_isometric_force" in names and "triceps.moment_arm_scale" in names
    assert not any(n.startswith("BRA.") for n in names)
    f0 = next(f for f in factors if f.name == "TRIlat.max_isometric_force")
    assert f0.nominal == 717.5 and f0.muscle == "triceps" and f0.distribution == "lognormal"


def test_inverse_cdfs_are_the_distributions():
    u = np.array([0.05, 0.5, 0.95])
    normal = Factor("x", "k", "m", 1.0, "normal", 0.1, None, None)
    np.testing.assert_allclose(normal.ppf(u), 1 + 0.1 * stats.norm.ppf(u))
    lognormal = Factor("x", "k", "m", 1.0, "lognormal", 0.25, None, None)
    np.testing.assert_allclose(lognormal.ppf(u), np.exp(0.25 * stats.norm.ppf(u)))
    uniform = Factor("x", "k", "m", 1.0, "uniform", 0.0, 0.8, 1.4)
    np.testing.assert_allclose(uniform.ppf(u), [0.83, 1.1, 1.37])
    bounded = Factor("x", "k", "m", 1.0, "normal", 0.5, 0.9, 1.1)
    v = bounded.ppf(np.linspace(0, 1, 101))
    assert v.min() == pytest.approx(0.9) and v.max() == pytest.approx(1.1)


def test_overrides_and_fixed_factors(config):
    section = small_section(config)
    section["overrides"] = {"BRD": {"max_isometric_force": {"distribution": "uniform", "lower": 0.5, "upper": 1.5}},
                            "biceps": {"moment_arm_scale": {"distribution": "fixed"}}}
    factors = {f.name: f for f in model_factors(settings_of(config), section)}
    assert factors["BRD.max_isometric_force"].distribution == "uniform"
    assert "biceps.moment_arm_scale" not in factors
    assert factors["BIClong.max_isometric_force"].distribution == "lognormal"


@pytest.mark.parametrize(("overrides", "key"), [
    ({"deltoid": {"max_isometric_force": {"distribution": "fixed"}}}, "uncertainty.overrides.deltoid"),
    ({"BRD": {"mass_fraction": {"distribution": "fixed"}}}, "uncertainty.overrides.BRD.mass_fraction"),
    ({"BRD": {"max_isometric_force": {"distribution": "uniform", "lower": 0.5}}},
     "uncertainty.overrides.BRD.max_isometric_force"),
    ({"BRD": {"max_isometric_force": {"distribution": "normal", "sd": 0.1, "lower": 1.1}}},
     "uncertainty.overrides.BRD.max_isometric_force"),
])
def test_bad_distributions_are_refused_naming_the_key(config, overrides, key):
    section = small_section(config)
    section["overrides"] = overrides
    with pytest.raises(UncertaintyConfigError, match=key.replace(".", r"\.")):
        model_factors(settings_of(config), section)


def test_design_is_seeded_chunked_and_in_the_distributions(config):
    settings = settings_of(config)
    section = small_section(config)
    factors = model_factors(settings, section)
    design = design_table(factors, section)
    again = design_table(factors, section)
    assert design.equals(again)
    groups = len(set(salib_problem(factors, "kind")["groups"]))
    assert groups == 5
    assert (design["design"] == "propagation").sum() == 3 and (design["design"] == "sobol").sum() == 2 * (groups + 2)
    # 17 draws in chunks of at most 2: 9 chunks, dealt in turn, each with at most 2 draws and the three
    # propagation draws in three chunks.
    assert list(design["chunk"]) == [i % 9 for i in range(len(design))]
    assert design["chunk"].value_counts().max() == 2
    assert design.loc[design["design"] == "propagation", "chunk"].nunique() == 3
    assert planned_chunks(settings, section) == design["chunk"].nunique() == 9
    ts = design["BIClong.tendon_slack_length"]
    assert ts.between(0.91, 1.09).all() and ts.std() > 0
    other = design_table(factors, {**section, "seed": section["seed"] + 7})
    assert not np.allclose(other["BIClong.tendon_slack_length"], ts)

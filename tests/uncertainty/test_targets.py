"""The uncertainty stage's files and report figures follow the configuration."""

from elbowsim.uncertainty import targets
from elbowsim.uncertainty.parameters import design_table, model_factors
from tests.uncertainty.helpers import settings_of, shipped_config


def test_chunk_ids_are_the_designs_chunks():
    config = shipped_config()
    design = design_table(model_factors(settings_of(config), config["uncertainty"]), config["uncertainty"])
    assert targets.chunk_ids(config) == [f"{c:03d}" for c in sorted(design["chunk"].unique())]


def test_disabled_parts_leave_their_files_and_figures_out():
    config = shipped_config()
    assert "uncertainty_spm_curves" in targets.report_inputs(config, "demo")
    assert targets.report_figures(config)[-1] == "figU4_spm"
    config["uncertainty"]["spm"]["enabled"] = False
    config["uncertainty"]["sobol"]["enabled"] = False
    assert "uncertainty_spm_curves" not in targets.report_inputs(config, "demo")
    assert targets.report_figures(config) == ["figU1_predicted_activations_bands", "figU2_prediction_vs_emg_bands"]
    config["uncertainty"]["enabled"] = False
    assert targets.report_inputs(config, "demo") == {} and targets.default_targets(config, ["demo"]) == []


def test_an_opensim_geometry_source_is_not_sampled():
    config = shipped_config()
    config["model"]["geometry"]["source"] = "opensim"
    assert not targets.enabled(config) and targets.report_figures(config) == []


def test_check_refuses_a_bad_override_naming_its_key():
    import pytest

    from elbowsim.uncertainty.parameters import UncertaintyConfigError

    config = shipped_config()
    config["uncertainty"]["overrides"] = {"BRD": {"max_isometric_force": {"distribution": "normal"}}}
    with pytest.raises(UncertaintyConfigError, match=r"uncertainty\.overrides\.BRD\.max_isometric_force\.sd"):
        targets.check(config)
    config["uncertainty"]["enabled"] = False
    targets.check(config)  # not sampled, not checked

"""Parameter validation: every error names the muscle, the parameter, the value and the range."""

import math

import pytest

from muscle_ros.core import MuscleBank, ParameterError, validate_muscle

BASE = {"model": "3b", "max_isometric_force": 1000.0, "optimal_fiber_length": 0.1, "tendon_slack_length": 0.2}


@pytest.mark.parametrize(
    "key, value, fragment",
    [
        ("max_isometric_force", 0.0, "(0, inf)"),
        ("max_isometric_force", -5.0, "(0, inf)"),
        ("optimal_fiber_length", 0.0, "(0, inf)"),
        ("tendon_slack_length", -0.1, "[0, inf)"),
        ("pennation_angle_at_optimal", math.pi / 2, "[0, 1.5708)"),
        ("pennation_angle_at_optimal", -0.1, "[0, 1.5708)"),
        ("max_contraction_velocity", 0.0, "(0, inf)"),
        ("activation_time_constant", 0.0, "(0, inf)"),
        ("deactivation_time_constant", -1.0, "(0, inf)"),
        ("min_activation", 0.0, "(0, 1)"),
        ("min_activation", 1.0, "(0, 1)"),
        ("max_isometric_force", float("nan"), "(0, inf)"),
        ("max_isometric_force", float("inf"), "(0, inf)"),
    ],
)
def test_out_of_range_names_muscle_parameter_value_and_range(key, value, fragment):
    with pytest.raises(ParameterError) as e:
        validate_muscle("soleus_r", {**BASE, key: value})
    msg = str(e.value)
    assert "soleus_r" in msg and key in msg and repr(value) in msg and fragment in msg


def test_unknown_model_and_curves():
    with pytest.raises(ParameterError, match=r"model = '4c' is not one of"):
        validate_muscle("m", {**BASE, "model": "4c"})
    with pytest.raises(ParameterError, match=r"curves = 'hill' is not one of"):
        validate_muscle("m", {**BASE, "curves": "hill"})


def test_missing_required_and_unknown_keys_and_types():
    with pytest.raises(ParameterError, match=r"'m': tendon_slack_length \[m\] is required for model 3b"):
        validate_muscle("m", {"model": "3b", "max_isometric_force": 1.0, "optimal_fiber_length": 0.1})
    with pytest.raises(ParameterError, match=r"unknown parameter\(s\) \['max_force'\]"):
        validate_muscle("m", {**BASE, "max_force": 3.0})
    with pytest.raises(ParameterError, match=r"must be a number"):
        validate_muscle("m", {**BASE, "max_isometric_force": "1000"})
    with pytest.raises(ParameterError, match=r"must be a number"):
        validate_muscle("m", {**BASE, "max_isometric_force": True})


def test_integers_accepted_for_doubles_and_defaults_documented():
    p = validate_muscle(
        "m", {"model": "3b", "max_isometric_force": 1000, "optimal_fiber_length": 0.1, "tendon_slack_length": 0.2}
    )
    assert p["max_isometric_force"] == 1000.0 and isinstance(p["max_isometric_force"], float)
    assert p["fmax_tendon_strain"] == pytest.approx(32e6 / 1.2e9)  # Eq 35 (E = 1.2 GPa, sigma_o = 32 MPa)
    assert validate_muscle("m", {**BASE, "curves": "thelen2003"})["fmax_tendon_strain"] == 0.04  # OpenSim's default
    assert p["min_activation"] == 0.01 and p["max_contraction_velocity"] == 10.0
    assert p["activation_time_constant"] == 0.015 and p["deactivation_time_constant"] == 0.05


def test_model_1a_needs_only_max_isometric_force():
    assert validate_muscle("m", {"model": "1a", "max_isometric_force": 10.0})["model"] == "1a"


def test_bank_rejects_bad_input_mode_and_step():
    with pytest.raises(ParameterError, match="input_mode"):
        MuscleBank({"m": BASE}, input_mode="torque")
    with pytest.raises(ParameterError, match="max_step"):
        MuscleBank({"m": BASE}, max_step=0.0)
    with pytest.raises(ParameterError, match="at least one muscle"):
        MuscleBank({})


def test_elastic_tendon_needs_positive_slack_length():
    with pytest.raises(ParameterError, match=r"'m': tendon_slack_length = 0.0 \[m\] must be > 0 for an elastic tendon"):
        validate_muscle("m", {**BASE, "tendon_slack_length": 0.0})
    assert validate_muscle("m", {**BASE, "model": "2b", "tendon_slack_length": 0.0})["tendon_slack_length"] == 0.0


@pytest.mark.parametrize(
    "key, value, constant",
    [
        ("fmax_tendon_strain", 5e-324, "toe_rate"),  # in (0, 1), but 3/eToe overflows
        ("kshape_active", 1e-320, "inv_kshape_active"),
        ("af", 1e-320, "fv_inv_af"),
        ("fmax_muscle_strain", 1e-320, "passive_rate"),
    ],
)
def test_a_value_in_range_that_the_curves_cannot_represent_is_rejected(key, value, constant):
    """A subnormal strain or shape factor passes its range check, but a constant the curves derive
    from it overflows: rejected, naming the parameter, the value and the constant (the property
    test of runtime changes found the first one as a ZeroDivisionError)."""
    with pytest.raises(ParameterError, match=rf"muscle 'm0': .*{key} = {value!r}.* non-finite {constant}"):
        MuscleBank({"m0": {"model": "3a", "max_isometric_force": 100.0, "optimal_fiber_length": 0.1,
                           "tendon_slack_length": 0.2, "curves": "thelen2003", key: value}})  # fmt: skip
    bank = MuscleBank({"m0": {"model": "1a", "max_isometric_force": 100.0}})
    with pytest.raises(ParameterError, match=key):
        bank.set_parameters({"m0": {key: value}})
    assert bank.params["m0"][key] != value  # nothing changed


def test_the_torque_tracker_rejects_what_the_curves_cannot_represent_too():
    """TorqueTracker builds its own parameter rows: the same check as the bank's."""
    from muscle_ros.tracking import TorqueTracker

    muscle = {"model": "1a", "max_isometric_force": 100.0, "kshape_active": 1e-320}
    with pytest.raises(ParameterError, match="non-finite inv_kshape_active"):
        TorqueTracker({"m0": muscle}, ["q"], ["predicted"])

"""Kinematics: the duty cycles a real Duckiebot gets for a car command, the clamps, the
calibration merge, and forward kinematics undoing inverse kinematics."""
import pytest

from city_rescue.common.params import from_dict
from city_rescue.duckiebot.kinematics import METADATA_KEYS, KinematicsParams, forward, inverse


def test_straight_ahead_at_0_3_m_s():
    left, right = inverse(0.3, 0.0)
    assert left == pytest.approx(0.3 / 0.0318 / 27.0) == pytest.approx(0.34940, abs=1e-5)
    assert right == pytest.approx(left)


def test_reversing_while_turning_left():
    left, right = inverse(-0.3, 2.0)
    assert left == pytest.approx(-0.4 / 0.0318 / 27.0)    # -0.46587
    assert right == pytest.approx(-0.2 / 0.0318 / 27.0)   # -0.23294


def test_duty_cycles_saturate_at_the_limit():
    assert inverse(1.0, 8.0) == (pytest.approx(0.6 / 0.0318 / 27.0), 1.0)
    assert inverse(-1.0, -8.0) == (pytest.approx(-0.6 / 0.0318 / 27.0), -1.0)


def test_car_command_is_clamped_to_v_max_and_omega_max():
    assert inverse(5.0, 0.0) == inverse(1.0, 0.0)
    assert inverse(0.0, 20.0) == inverse(0.0, 8.0)
    assert inverse(0.0, -20.0) == inverse(0.0, -8.0)


@pytest.mark.parametrize("v,omega", [(0.3, 0.0), (-0.3, 2.0), (0.19, -1.5), (0.0, 4.0)])
@pytest.mark.parametrize("params", [KinematicsParams(), KinematicsParams(gain=1.2, trim=0.05)])
def test_forward_inverts_inverse_within_the_limits(v, omega, params):
    assert forward(*inverse(v, omega, params), params) == (pytest.approx(v), pytest.approx(omega))


def test_trim_speeds_up_the_right_wheel():
    left, right = inverse(0.2, 0.0, KinematicsParams(trim=0.1))
    assert right > left


def test_calibration_keeps_defaults_for_missing_keys_and_ignores_metadata():
    base = from_dict(KinematicsParams, {"baseline": 0.102}, "kinematics.yaml")
    params = from_dict(KinematicsParams, {"gain": 0.9, "calibration_time": "2019-12-01"},
                       "autobot05.yaml", base=base, ignore=METADATA_KEYS)
    assert (params.gain, params.baseline, params.trim, params.k) == (0.9, 0.102, 0.0, 27.0)


@pytest.mark.parametrize("values,problem", [
    ({"gian": 1.0}, "unknown keys"), ({"radius": "big"}, "radius must be a number"),
    ({"gain": float("inf")}, "gain must be finite"), ({"baseline": float("inf")}, "baseline must be finite"),
    ({"radius": 0.0}, "radius must be > 0"),
    ({"gain": 0.5, "trim": 0.6}, "need gain > |trim|")])
def test_bad_calibration_is_refused_naming_the_file(values, problem):
    with pytest.raises(ValueError, match=problem) as err:
        from_dict(KinematicsParams, values, "autobot05.yaml", ignore=METADATA_KEYS)
    assert "autobot05.yaml" in str(err.value)

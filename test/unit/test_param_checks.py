"""Config typos and bad ranges are refused with the source named (param_checks)."""
from dataclasses import dataclass

import pytest

from city_rescue.common.param_checks import finite_number, reject_unknown_keys, value_range


@dataclass
class Example:
    rate_hz: tuple = (15.0, 20.0)
    gain: float = 1.0


def test_unknown_key_names_the_source_and_the_known_keys():
    with pytest.raises(ValueError, match=r"sim.yaml: unknown keys \['gian'\] \(known: \['gain', 'rate_hz'\]\)"):
        reject_unknown_keys(Example, {"gian": 2.0}, "sim.yaml")
    reject_unknown_keys(Example, {"gain": 2.0, "note": "x"}, "sim.yaml", also_allowed={"note"})


@pytest.mark.parametrize("value", [[2.0, 1.0], [-1.0, 1.0], [1.0], "fast", None])
def test_bad_ranges_are_refused(value):
    with pytest.raises(ValueError, match="sim.yaml: rate_hz must be"):
        value_range(value, "rate_hz", "sim.yaml")


def test_ranges_may_start_at_zero_unless_positive():
    assert value_range([0, 2], "lag_s", "x") == (0.0, 2.0)
    with pytest.raises(ValueError, match="0 < low"):
        value_range([0, 2], "rate_hz", "x", positive=True)


@pytest.mark.parametrize("value, problem", [(float("inf"), "must be finite"), (float("nan"), "must be finite"),
                                            ("1.0", "must be a number"), (True, "must be a number"),
                                            (-1.0, "must be >= 0")])
def test_numbers_must_be_finite_real_numbers_in_range(value, problem):
    with pytest.raises(ValueError, match="kinematics.yaml: gain " + problem):
        finite_number(value, "gain", "kinematics.yaml", low=0.0)
    assert finite_number(2, "gain", "kinematics.yaml", low=0.0) == 2.0

"""Output signs of the Table I PI controller, for both delta_d sign rules."""
import math

import pytest

from city_rescue.common.angles import wrap_angle
from city_rescue.common.params import from_dict
from city_rescue.common.pose import Pose2D
from city_rescue.rescue.stuck_controller import StuckController, StuckControllerParams, distance_error


def command(controller, x, y, heading_deg, desired_x, desired_y, desired_heading_deg):
    """The controller's command between two poses given in the degrees of these expectations."""
    return controller.command(Pose2D(x, y, math.radians(heading_deg)),
                              Pose2D(desired_x, desired_y, math.radians(desired_heading_deg)))


def test_defaults_are_table_1():
    p = StuckControllerParams()
    assert (p.v_ref, p.c1, p.c2, p.k_p, p.k_i, p.dt, p.distance_sign) == \
        (0.3, -5.0, 1.0, 6.0, 0.1, 0.3, "coordinate_sum")


def test_always_reverses_at_v_ref():
    v, _ = command(StuckController(), 1.0, 1.0, 30.0, 0.5, 2.0, 90.0)
    assert v == -0.3


def test_on_the_desired_pose_there_is_nothing_to_correct():
    assert command(StuckController(), 1.0, 2.0, 90.0, 1.0, 2.0, 90.0) == (-0.3, 0.0)


def test_2019_rule_desired_point_with_smaller_coordinate_sum():
    # desired 0.1 m to the west: x + y smaller -> delta_d = -0.1, err = 0.5, omega = 3.0
    v, omega = command(StuckController(), 0.5, 1.0, 90.0, 0.4, 1.0, 90.0)
    assert omega == pytest.approx(6 * (-5) * (-0.1))
    assert omega > 0


def test_2019_rule_desired_point_with_larger_coordinate_sum():
    _, omega = command(StuckController(), 0.4, 1.0, 90.0, 0.5, 1.0, 90.0)
    assert omega == pytest.approx(-3.0)


def test_heading_error_counter_clockwise_gives_positive_omega():
    # desired heading 20 deg CCW of the current one
    _, omega = command(StuckController(), 1.0, 1.0, 70.0, 1.0, 1.0, 90.0)
    assert omega == pytest.approx(6 * math.radians(20))


def test_heading_error_clockwise_gives_negative_omega():
    _, omega = command(StuckController(), 1.0, 1.0, 110.0, 1.0, 1.0, 90.0)
    assert omega == pytest.approx(-6 * math.radians(20))


def test_heading_error_is_wrapped():
    _, omega = command(StuckController(), 1.0, 1.0, 170.0, 1.0, 1.0, -170.0)
    assert omega == pytest.approx(6 * math.radians(20))


def test_integral_accumulates_dt_ki_err_and_resets():
    controller = StuckController()
    _, first = command(controller, 1.0, 1.0, 70.0, 1.0, 1.0, 90.0)
    err = math.radians(20)
    assert controller.integral == pytest.approx(0.3 * 0.1 * err)
    _, second = command(controller, 1.0, 1.0, 70.0, 1.0, 1.0, 90.0)
    assert second == pytest.approx(first + 0.3 * 0.1 * err)
    controller.reset()
    assert command(controller, 1.0, 1.0, 70.0, 1.0, 1.0, 90.0)[1] == pytest.approx(first)


LATERAL = StuckControllerParams(distance_sign="signed_lateral")


@pytest.mark.parametrize("lane_heading", [0.0, 90.0, 180.0, -90.0, 45.0])
def test_signed_lateral_bot_left_of_its_lane_turns_ccw(lane_heading):
    # Reversing, a CCW turn moves the tail to the right of the lane direction.
    psi = math.radians(lane_heading)
    left = (-math.sin(psi) * 0.1, math.cos(psi) * 0.1)
    controller = StuckController(LATERAL)
    _, omega = command(controller, 1.0 + left[0], 1.0 + left[1], lane_heading, 1.0, 1.0, lane_heading)
    assert omega == pytest.approx(30 * 0.1)


@pytest.mark.parametrize("lane_heading", [0.0, 90.0, 180.0, -90.0])
def test_signed_lateral_bot_right_of_its_lane_turns_cw(lane_heading):
    psi = math.radians(lane_heading)
    right = (math.sin(psi) * 0.1, -math.cos(psi) * 0.1)
    _, omega = command(StuckController(LATERAL), 1.0 + right[0], 1.0 + right[1], lane_heading,
                                                1.0, 1.0, lane_heading)
    assert omega == pytest.approx(-3.0)


def test_signed_lateral_ignores_offset_along_the_lane():
    assert distance_error(Pose2D(1.0, 1.5, 0.0), Pose2D(1.0, 1.0, math.pi / 2),
                          "signed_lateral") == pytest.approx(0.0)


def reverse_in_closed_loop(params, start, lane_x=0.4387, lane_heading=90.0, steps=40):
    """Integrate unicycle kinematics under the controller, one 0.3 s hold per command."""
    x, y, heading = start
    controller = StuckController(params)
    for _ in range(steps):
        v, omega = command(controller, x, y, heading, lane_x, y, lane_heading)
        for _ in range(30):
            x += v * math.cos(math.radians(heading)) * 0.01
            y += v * math.sin(math.radians(heading)) * 0.01
            heading += math.degrees(omega * 0.01)
    return x, heading


def test_signed_lateral_converges_to_the_lane_line_while_reversing():
    x, heading = reverse_in_closed_loop(LATERAL, (0.55, 3.0, 90.0))
    assert abs(x - 0.4387) < 0.02
    assert abs(wrap_angle(math.radians(heading - 90.0))) < math.radians(5)


def test_params_validation():
    assert from_dict(StuckControllerParams, {"k_p": 3}, "rescue_agent.yaml").k_p == 3.0
    with pytest.raises(ValueError, match="distance_sign"):
        from_dict(StuckControllerParams, {"distance_sign": "magic"}, "rescue_agent.yaml")
    with pytest.raises(ValueError, match="kp"):
        from_dict(StuckControllerParams, {"kp": 1}, "rescue_agent.yaml")
    with pytest.raises(ValueError, match="c1"):
        from_dict(StuckControllerParams, {"c1": float("nan")}, "rescue_agent.yaml")

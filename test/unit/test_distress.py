"""Every distress class is reached from a constructed pose history (report §III-D)."""
import math
import os

import numpy as np
import pytest

from city_rescue.common.angles import heading_difference_deg
from city_rescue.rescue import distress
from city_rescue.common.city_map import CityMap
from city_rescue.common.params import from_dict
from city_rescue.rescue.distress import DistressParams, PoseHistory, classify
from city_rescue.common.pose import Pose2D
from fake_city_map import TS, FakeCityMap


def add(history, x, y, heading_deg, stamp, received=None):
    """A pose from the degrees these expectations are written in."""
    history.add(Pose2D(x, y, math.radians(heading_deg), stamp), received)

MAP = FakeCityMap()
PARAMS = DistressParams()
IN_LANE = (0.75 * TS, 0.3, 90.0)          # north-bound lane of the straight
ON_INTERSECTION = (0.5 * TS, 1.5 * TS, 0.0)
ON_ASPHALT = (1.5 * TS, 0.3, 90.0)


def history_at(pose, since=0.0, params=PARAMS):
    history = PoseHistory(params.movement_threshold)
    add(history, *pose, since)
    return history


def test_defaults_are_2019():
    assert (PARAMS.stuck_time, PARAMS.intersection_wait_time,
            PARAMS.max_heading_error_deg, PARAMS.movement_threshold) == (10.0, 30.0, 70.0, 0.5)


def test_empty_history_is_normal_and_raises_nothing():
    assert classify(PoseHistory(0.5), None, 100.0, MAP, PARAMS) == distress.NORMAL_OPERATION


def test_manual_trigger_wins_even_without_pose():
    assert classify(PoseHistory(0.5), None, 0.0, MAP, PARAMS, manual_trigger=True) == distress.DEBUG
    assert classify(history_at(ON_ASPHALT), None, 1.0, MAP, PARAMS, True) == distress.DEBUG


def test_moving_bot_in_lane_is_normal():
    assert classify(history_at(IN_LANE), "LANE_FOLLOWING", 1.0, MAP, PARAMS) == \
        distress.NORMAL_OPERATION


@pytest.mark.parametrize("x, y", [(1.5 * TS, 0.3), (-0.2, 0.3), (0.3, -0.1), (10.0, 10.0)])
def test_asphalt_and_off_map_are_out_of_lane(x, y):
    assert classify(history_at((x, y, 0.0)), None, 1.0, MAP, PARAMS) == distress.OUT_OF_LANE


@pytest.mark.parametrize("heading, expected", [
    (90.0 + 69.0, distress.NORMAL_OPERATION),
    (90.0 - 69.0, distress.NORMAL_OPERATION),
    (90.0 + 71.0, distress.WRONG_HEADING),
    (-90.0, distress.WRONG_HEADING),
    (90.0 - 71.0, distress.WRONG_HEADING),
])
def test_wrong_heading_beyond_70_deg_on_a_straight(heading, expected):
    assert classify(history_at((IN_LANE[0], IN_LANE[1], heading)), None, 1.0, MAP, PARAMS) == expected


def test_heading_is_not_judged_on_an_intersection():
    pose = (ON_INTERSECTION[0], ON_INTERSECTION[1], 180.0)
    assert classify(history_at(pose), None, 1.0, MAP, PARAMS) == distress.NORMAL_OPERATION


def test_stuck_general_only_after_10_s():
    history = history_at(IN_LANE, since=0.0)
    assert classify(history, "LANE_FOLLOWING", 9.9, MAP, PARAMS) == distress.NORMAL_OPERATION
    assert classify(history, "LANE_FOLLOWING", 10.1, MAP, PARAMS) == distress.STUCK_GENERAL


def test_stuck_in_intersection_after_10_s_on_a_4way():
    history = history_at(ON_INTERSECTION)
    assert classify(history, "LANE_FOLLOWING", 10.1, MAP, PARAMS) == distress.STUCK_IN_INTERSECTION


@pytest.mark.parametrize("state", ["INTERSECTION_COORDINATION", "INTERSECTION_CONTROL"])
def test_waiting_at_an_intersection_is_allowed_30_s(state):
    history = history_at(IN_LANE)
    assert classify(history, state, 29.9, MAP, PARAMS) == distress.NORMAL_OPERATION
    assert classify(history, state, 30.1, MAP, PARAMS) == distress.STUCK_AT_INTERSECTION


def test_small_motions_do_not_reset_the_stuck_timer():
    history = history_at(IN_LANE, since=0.0)
    for step in range(1, 12):
        add(history, IN_LANE[0], IN_LANE[1] + 0.04 * (step % 2), 90.0, float(step))
    assert history.last_moved == 0.0
    assert classify(history, None, 11.0, MAP, PARAMS) == distress.STUCK_GENERAL


def test_moving_more_than_the_threshold_resets_the_stuck_timer():
    history = history_at(IN_LANE, since=0.0)
    add(history, IN_LANE[0], IN_LANE[1] + 0.51, 90.0, 8.0)
    assert history.last_moved == 8.0
    assert classify(history, None, 15.0, MAP, PARAMS) == distress.NORMAL_OPERATION


def test_mark_moved_restarts_the_timer():
    history = history_at(IN_LANE, since=0.0)
    history.mark_moved(20.0)
    assert classify(history, None, 25.0, MAP, PARAMS) == distress.NORMAL_OPERATION


def test_params_from_dict_rejects_unknown_and_negative():
    assert from_dict(DistressParams, {"stuck_time": 5}, "rescue_center.yaml").stuck_time == 5.0
    with pytest.raises(ValueError, match="stuk_time"):
        from_dict(DistressParams, {"stuk_time": 5}, "rescue_center.yaml")
    with pytest.raises(ValueError, match="movement_threshold"):
        from_dict(DistressParams, {"movement_threshold": -1}, "rescue_center.yaml")
    with pytest.raises(ValueError):
        from_dict(DistressParams, {"stuck_time": "soon"}, "rescue_center.yaml")


def test_heading_difference_wraps():
    assert heading_difference_deg(179.0, -179.0) == pytest.approx(-2.0)
    assert heading_difference_deg(-179.0, 179.0) == pytest.approx(2.0)
    assert heading_difference_deg(0.0, 180.0) == pytest.approx(180.0)


LAB_MAP_FILE = os.path.join(os.path.dirname(__file__), "..", "..", "maps", "ethz_amod_lab_k31.yaml")


@pytest.mark.parametrize("pose, fsm_state, still_for, expected", [
    ((0.4387, 2.3, 90.0), "LANE_FOLLOWING", 0.0, distress.NORMAL_OPERATION),
    ((0.4387, 2.3, -90.0), "LANE_FOLLOWING", 0.0, distress.WRONG_HEADING),
    ((0.877, 2.3, 90.0), "LANE_FOLLOWING", 0.0, distress.OUT_OF_LANE),
    ((0.4387, 2.3, 90.0), "LANE_FOLLOWING", 11.0, distress.STUCK_GENERAL),
    ((1.4625, 1.4625, 0.0), "LANE_FOLLOWING", 11.0, distress.STUCK_IN_INTERSECTION),
    ((0.4387, 2.3, 90.0), "INTERSECTION_COORDINATION", 29.0, distress.NORMAL_OPERATION),
    ((0.4387, 2.3, 90.0), "INTERSECTION_COORDINATION", 31.0, distress.STUCK_AT_INTERSECTION),
])
def test_classes_on_the_lab_map(pose, fsm_state, still_for, expected):
    lab = CityMap.load(LAB_MAP_FILE)
    assert classify(history_at(pose), fsm_state, still_for, lab, PARAMS) == expected


# ---------------------------------------------------------------- stuck rule "motion"

MOTION = DistressParams()          # stuck_rule motion is the default
RULE_2019 = DistressParams(stuck_rule="2019")


def longest_still(params, poses):
    """Largest now - last_moved over a pose stream [(t, x, y)]: what the stuck timer sees."""
    history = PoseHistory.for_params(params)
    longest = 0.0
    for t, x, y in poses:
        add(history, x, y, 90.0, t)
        longest = max(longest, t - history.last_moved)
    return longest


def noisy(stamps, positions, sigma=0.01, seed=3):
    rng = np.random.default_rng(seed)
    return [(t, x + rng.normal(0.0, sigma), y + rng.normal(0.0, sigma))
            for t, (x, y) in zip(stamps, positions)]


def slow_drive(speed, duration=300.0, rate=15.0):
    stamps = np.arange(0.0, duration, 1.0 / rate)
    return noisy(stamps, [(0.0, speed * t) for t in stamps])


def stop_and_go(stop=8.0, go=4.0, speed=0.07, duration=300.0, rate=15.0):
    """Stands `stop` s, crawls `go` s at `speed`, again and again (the real lab log's bot)."""
    stamps = np.arange(0.0, duration, 1.0 / rate)
    period = stop + go
    travelled = [speed * ((t // period) * go + max(0.0, (t % period) - stop)) for t in stamps]
    return noisy(stamps, [(0.0, y) for y in travelled])


@pytest.mark.parametrize("speed", [0.05, 0.06, 0.07])
def test_motion_rule_never_times_out_a_slow_bot(speed):
    assert longest_still(MOTION, slow_drive(speed)) < MOTION.stuck_time / 2


def test_motion_rule_never_times_out_a_stop_and_go_bot():
    assert longest_still(MOTION, stop_and_go()) < MOTION.stuck_time


def test_2019_rule_times_out_the_same_bots():
    """The false rescue of the real lab log, kept for the faithful mode."""
    assert longest_still(RULE_2019, slow_drive(0.045)) > RULE_2019.stuck_time
    assert longest_still(RULE_2019, stop_and_go()) > RULE_2019.stuck_time


def test_motion_rule_times_out_a_still_bot_despite_noise():
    stamps = np.arange(0.0, 12.0, 1.0 / 15.0)
    history = PoseHistory.for_params(MOTION)
    for t, x, y in noisy(stamps, [IN_LANE[:2]] * len(stamps), sigma=0.015):
        add(history, x, y, 90.0, t)
    assert history.last_moved < 0.5
    assert classify(history, "LANE_FOLLOWING", 11.0, MAP, MOTION) == distress.STUCK_GENERAL


def test_stuck_rule_is_checked():
    assert from_dict(DistressParams, {"stuck_rule": "2019"}, "x.yaml").stuck_rule == "2019"
    with pytest.raises(ValueError, match="stuck_rule"):
        from_dict(DistressParams, {"stuck_rule": "fast"}, "x.yaml")


def test_motion_rule_does_not_count_pose_delay_as_standstill():
    """A loaded localization delivers poses 2 s late: a bot that stood 9 s is not stuck."""
    history = PoseHistory.for_params(MOTION)
    for k in range(0, 91):
        add(history, IN_LANE[0], IN_LANE[1], 90.0, 0.1 * k, 0.1 * k + 2.0)
    assert classify(history, "LANE_FOLLOWING", 11.0, MAP, MOTION) == distress.NORMAL_OPERATION
    assert classify(history, "LANE_FOLLOWING", 11.0, MAP, RULE_2019) == distress.STUCK_GENERAL

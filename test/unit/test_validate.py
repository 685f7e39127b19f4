"""Input validation (common.validate): every malformed kind the fault campaign of issue 15
used is refused with a reason, well-formed input passes unchanged, and fuzzed input fed
through the centre's validation and bookkeeping never raises anything but Rejected and
never creates a bot, a rescue or a command."""
import math
import random

import pytest

from city_rescue.common import validate
from city_rescue.common.validate import MapBounds, Rejected, StampLimits, WarningLimiter
from city_rescue.rescue.distress import DistressParams
from city_rescue.rescue.rescue_monitor import CSLAM, SIMPLE_LOC, MonitoredSet, RescueMonitor
from city_rescue.ros.conversions import simple_loc_bots_pose
from fake_city_map import TS, FakeCityMap

NOW = 1000.0
LIMITS = StampLimits(2.0, 0.5)
CSLAM_LIMITS = StampLimits(10.0, 0.5)
BOUNDS = MapBounds(2 * TS, 2 * TS, 0.3)
GOOD = [26, 0.75 * TS, 0.3, 90.0, 999, 900000000]        # a healthy pose 0.1 s old
INT32_MAX = 2 ** 31 - 1


def test_a_well_formed_pose_passes():
    pose = validate.simple_loc_pose(GOOD, NOW, LIMITS, BOUNDS)
    assert (pose.bot, pose.x, pose.y, pose.heading_deg) == (26, GOOD[1], 0.3, 90.0)
    assert pose.stamp == pytest.approx(999.9)


@pytest.mark.parametrize("index, value, reason", [
    (0, 1e10, "bad_bot_id"), (0, INT32_MAX, "bad_bot_id"), (0, -1, "bad_bot_id"), (0, 2.5, "bad_bot_id"),
    (0, math.nan, "non_finite"), (1, math.inf, "non_finite"), (2, -5.0, "outside_map"),
    (1, 1e6, "outside_map"), (3, 1e300, "bad_heading"), (3, math.nan, "non_finite"),
    (4, 0, "zero_stamp"), (4, 997, "stale"), (4, 4e9, "future"), (4, 990, "stale"),
    (5, 2e9, "bad_stamp"), (5, -1, "bad_stamp"), (4, -3, "bad_stamp"), (4, True, "not_a_number"),
])
def test_each_malformed_field_is_refused_with_its_reason(index, value, reason):
    data = list(GOOD)
    data[index] = value
    if (index, value) == (4, 0):
        data[5] = 0
    with pytest.raises(Rejected) as rejection:
        validate.simple_loc_pose(data, NOW, LIMITS, BOUNDS)
    assert rejection.value.reason == reason


def test_wrong_length_and_unstarted_clock_are_refused():
    with pytest.raises(Rejected, match="6|got 5"):
        validate.simple_loc_pose(GOOD[:5], NOW, LIMITS, BOUNDS)
    with pytest.raises(Rejected) as rejection:
        validate.simple_loc_pose(GOOD, 0.0, LIMITS, BOUNDS)
    assert rejection.value.reason == "no_clock"


@pytest.mark.parametrize("quaternion", [(0, 0, 0, 0), (1, 2, 3, 4), (math.nan, 0, 0, 1), (0, 0, 0.5, 0.5)])
def test_non_unit_and_non_finite_quaternions_are_refused(quaternion):
    with pytest.raises(Rejected):
        validate.unit_quaternion(*quaternion)


def test_cslam_marker_checks_id_map_and_quaternion():
    q = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))
    bot, pose = validate.cslam_bot_pose(26, 0.4, 0.3, q, NOW - 3.0, NOW, CSLAM_LIMITS, BOUNDS)
    assert (bot, pose.heading_rad) == (26, pytest.approx(math.pi / 2))
    for marker_id, x, quaternion in ((INT32_MAX, 0.4, q), (10 ** 6, 0.4, q), (26, 50.0, q),
                                     (26, 0.4, (3.0, 1.0, 0.0, 0.0))):
        with pytest.raises(Rejected):
            validate.cslam_bot_pose(marker_id, x, 0.3, quaternion, NOW - 3.0, NOW, CSLAM_LIMITS, BOUNDS)


def test_warnings_are_rate_limited_per_topic_and_reason_and_count_every_drop():
    lines = []
    limiter = WarningLimiter(lines.append, period=5.0)
    for k in range(100):
        limiter.reject("/simple_loc_bots", Rejected("stale", "old"), 10.0 + 0.01 * k)
    limiter.reject("/cslam_markers", Rejected("stale", "old"), 10.5)
    limiter.reject("/simple_loc_bots", Rejected("stale", "old"), 16.0)
    assert len(lines) == 3 and "/simple_loc_bots" in lines[0] and "[stale]" in lines[0]
    assert "dropped 100 message(s)" in lines[2]   # 99 held back + this one
    assert limiter.total("/simple_loc_bots") == 101 and limiter.total() == 102


# ------------------------------------------------------------------ fuzz

def _malformed_poses(rng, count):
    """(kind, data) pairs: one field of a good pose replaced by garbage of that kind."""
    kinds = {
        "bot_id_huge": lambda d: d.__setitem__(0, rng.choice([1e10, 2.0 ** 31 - 1, 2.0 ** 63, 1e300])),
        "bot_id_negative_or_fractional": lambda d: d.__setitem__(0, rng.choice([-1, -1e9, 3.5, 26.000001])),
        "non_finite_value": lambda d: d.__setitem__(rng.randrange(6), rng.choice([math.nan, math.inf, -math.inf])),
        "stamp_zero": lambda d: (d.__setitem__(4, 0), d.__setitem__(5, 0)),
        "stamp_far_future": lambda d: d.__setitem__(4, rng.uniform(NOW + 1.0, 4e9) // 1),
        "stamp_too_old": lambda d: d.__setitem__(4, rng.uniform(1.0, NOW - 3.0) // 1),
        "nsecs_garbage": lambda d: d.__setitem__(5, rng.choice([-1, 1e9, 1e12, -0.5])),
        "outside_map": lambda d: d.__setitem__(rng.choice([1, 2]), rng.choice([-1.0, 1e3, -1e12, 50.0])),
        "heading_garbage": lambda d: d.__setitem__(3, rng.choice([1e4, -1e20, 1e308])),
        "wrong_length": lambda d: d.extend([0.0] * rng.randint(1, 5)),
    }
    for kind, spoil in sorted(kinds.items()):
        for _ in range(count):
            data = list(GOOD)
            data[0] = rng.randint(1, 99)
            spoil(data)
            yield kind, data


def test_fuzzed_poses_are_all_rejected_and_start_nothing():
    rng = random.Random(15)
    monitor = RescueMonitor(FakeCityMap(), DistressParams(), MonitoredSet.parse("all"))
    kinds = set()
    for kind, data in _malformed_poses(rng, 200):
        kinds.add(kind)
        with pytest.raises(Rejected):
            bot, pose = simple_loc_bots_pose(data, NOW, LIMITS, BOUNDS)
            monitor.on_pose(bot, pose, NOW, SIMPLE_LOC)
    assert len(kinds) == 10
    assert monitor.bots == {}


def test_fuzzed_cslam_markers_are_all_rejected_and_start_nothing():
    rng = random.Random(16)
    monitor = RescueMonitor(FakeCityMap(), DistressParams(), MonitoredSet.parse("all"))
    for _ in range(2000):
        marker_id = rng.choice([rng.randint(BOUNDS_ID_MIN, 2 ** 31 - 1), -rng.randint(1, 2 ** 31)])
        quaternion = tuple(rng.uniform(-10, 10) for _ in range(4))
        x, y = rng.uniform(-1e3, 1e3), rng.uniform(-1e3, 1e3)
        garbage = rng.random() < 0.5
        with pytest.raises(Rejected):
            bot, pose = validate.cslam_bot_pose(marker_id if garbage else 26, x if garbage else 0.4, 0.3,
                                                quaternion, NOW - 3.0, NOW, CSLAM_LIMITS, BOUNDS)
            monitor.on_pose(bot, pose, NOW, CSLAM)
    assert monitor.bots == {}


BOUNDS_ID_MIN = validate.BOT_NUMBER_MAX + 1

"""Rescue centre bookkeeping: monitoring, rescue start / end, holds after failure."""
import pytest

from city_rescue.rescue import distress
from city_rescue.rescue.distress import DistressParams
from city_rescue.rescue.rescue_monitor import CSLAM, MonitoredSet, RescueMonitor
from fake_city_map import TS, FakeCityMap

IN_LANE = (0.75 * TS, 0.3, 90.0)
ON_ASPHALT = (1.1 * TS, 0.3, 90.0)


def monitor(spec="all"):
    return RescueMonitor(FakeCityMap(), DistressParams(), MonitoredSet.parse(spec))


def pose(m, bot, p, t):
    return m.on_pose(bot, p[0], p[1], p[2], t, t)


@pytest.mark.parametrize("spec, inside, outside", [
    ("all", [1, 26], []), ([26, 27], [26, 27], [1]), (26, [26], [27]), ("26, 27", [26, 27], [5]), ([], [], [26]),
])
def test_monitored_set_parsing(spec, inside, outside):
    monitored = MonitoredSet.parse(spec)
    assert all(b in monitored for b in inside)
    assert not any(b in monitored for b in outside)


@pytest.mark.parametrize("bad", ["some", [1.5], ["x"], 7.5, True, [-1], [float("inf")], [1e10], [True]])
def test_monitored_set_rejects_garbage(bad):
    with pytest.raises(ValueError, match="monitored"):
        MonitoredSet.parse(bad)


def test_add_and_remove_with_all():
    monitored = MonitoredSet.parse("all")
    monitored.remove(5)
    assert 5 not in monitored and 6 in monitored
    monitored.add(5)
    assert 5 in monitored


def test_first_pose_creates_a_record_and_asks_for_an_agent():
    m = monitor()
    actions = pose(m, 26, IN_LANE, 1.0)
    assert actions.new_bot and actions.pose_updated and actions.recovery_mode is None
    assert m.record(26).veh == "autobot26" and m.record(26).monitored


def test_out_of_lane_starts_a_rescue_once():
    m = monitor()
    pose(m, 26, IN_LANE, 1.0)
    actions = pose(m, 26, ON_ASPHALT, 2.0)
    assert actions.recovery_mode is True and actions.classification == distress.OUT_OF_LANE
    record = m.record(26)
    assert record.in_rescue and record.rescue_since == 2.0
    again = pose(m, 26, ON_ASPHALT, 2.1)
    assert again.recovery_mode is None and again.pose_updated


def test_unmonitored_bot_is_never_rescued():
    m = monitor([5])
    for t in range(30):
        actions = pose(m, 26, ON_ASPHALT, float(t))
        assert actions.recovery_mode is None
    assert not m.record(26).in_rescue


def test_rescue_done_releases_and_restarts_the_stuck_timer():
    m = monitor()
    pose(m, 26, IN_LANE, 0.0)
    assert pose(m, 26, IN_LANE, 10.5).classification == distress.STUCK_GENERAL
    done = m.on_rescue_done(26, 11.0)
    assert done.recovery_mode is False
    assert not m.record(26).in_rescue
    assert pose(m, 26, IN_LANE, 15.0).recovery_mode is None


def test_stopped_rescue_holds_the_bot_until_it_is_normal_again():
    m = monitor()
    pose(m, 26, ON_ASPHALT, 1.0)
    m.on_rescue_stopped(26, 61.0)
    record = m.record(26)
    assert record.held and record.rescue_failed and not record.in_rescue
    assert "rescue failed" in record.distress_name
    assert pose(m, 26, ON_ASPHALT, 62.0).recovery_mode is None      # no automatic retry
    assert pose(m, 26, IN_LANE, 63.0).recovery_mode is False         # put back by hand
    assert not m.record(26).held


def test_manual_trigger_retries_a_failed_rescue_as_debug():
    m = monitor()
    pose(m, 26, ON_ASPHALT, 1.0)
    m.on_rescue_stopped(26, 61.0)
    m.set_trigger(26, True)
    assert pose(m, 26, ON_ASPHALT, 62.0).classification == distress.DEBUG


def test_manual_trigger_gives_a_debug_rescue_and_is_cleared_at_the_end():
    m = monitor()
    pose(m, 26, IN_LANE, 1.0)
    m.set_trigger(26, True)
    assert pose(m, 26, IN_LANE, 1.1).classification == distress.DEBUG
    m.on_rescue_done(26, 5.0)
    assert not m.record(26).trigger


def test_removing_a_bot_in_rescue_keeps_the_rescue_until_its_agent_stops():
    m = monitor()
    pose(m, 26, ON_ASPHALT, 1.0)
    m.set_monitored(26, False)
    assert m.record(26).in_rescue and not m.record(26).monitored
    m.on_rescue_stopped(26, 2.0)
    assert m.record(26).held and not m.record(26).rescue_failed
    m.set_monitored(26, True)
    assert pose(m, 26, ON_ASPHALT, 3.0).classification == distress.OUT_OF_LANE


def test_fsm_state_allows_30_s_at_an_intersection():
    m = monitor()
    m.on_fsm_state(26, "INTERSECTION_COORDINATION")
    pose(m, 26, IN_LANE, 0.0)
    assert pose(m, 26, IN_LANE, 20.0).recovery_mode is None
    assert pose(m, 26, IN_LANE, 31.0).classification == distress.STUCK_AT_INTERSECTION


def test_cslam_is_only_a_fallback():
    m = monitor()
    pose(m, 26, IN_LANE, 1.0)
    assert not m.on_pose(26, *ON_ASPHALT, 1.5, 1.5, source=CSLAM).pose_updated
    assert m.on_pose(26, *ON_ASPHALT, 4.0, 4.0, source=CSLAM).classification == \
        distress.OUT_OF_LANE


def test_old_and_non_finite_poses_are_dropped():
    m = monitor()
    pose(m, 26, IN_LANE, 5.0)
    assert not pose(m, 26, ON_ASPHALT, 4.0).pose_updated
    assert not m.on_pose(26, float("nan"), 0.3, 90.0, 6.0, 6.0).pose_updated
    assert not m.record(26).in_rescue


def test_a_bot_left_in_recovery_by_a_dead_centre_is_picked_up():
    m = monitor()
    m.on_fsm_state(26, "LANE_RECOVERY")          # latched FSM state, before any pose
    first = pose(m, 26, IN_LANE, 1.0)
    assert first.recovery_mode is False          # normal again: released to lane following
    assert pose(m, 26, IN_LANE, 1.1).recovery_mode is None
    m.on_fsm_state(27, "LANE_RECOVERY")
    assert pose(m, 27, ON_ASPHALT, 1.0).recovery_mode is True   # still in distress: rescued again
    assert m.record(27).in_rescue

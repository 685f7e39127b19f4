"""Rescue centre bookkeeping: monitoring, rescue start / end, holds after failure."""
import math

import pytest

from city_rescue.rescue import distress
from city_rescue.rescue.distress import DistressParams
from city_rescue.rescue.rescue_monitor import CSLAM, MonitoredSet, RescueMonitor
from city_rescue.common.pose import Pose2D
from fake_city_map import TS, FakeCityMap


def at(x, y, heading_deg, stamp):
    """A stamped Pose2D from the degrees these expectations are written in."""
    return Pose2D(x, y, math.radians(heading_deg), stamp)

IN_LANE = (0.75 * TS, 0.3, 90.0)
ON_ASPHALT = (1.1 * TS, 0.3, 90.0)


def monitor(spec="all"):
    return RescueMonitor(FakeCityMap(), DistressParams(), MonitoredSet.parse(spec))


def pose(m, bot, p, t):
    return m.on_pose(bot, at(*p, t), t)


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
    assert not m.on_pose(26, at(*ON_ASPHALT, 1.5), 1.5, source=CSLAM).pose_updated
    assert m.on_pose(26, at(*ON_ASPHALT, 4.0), 4.0, source=CSLAM).classification == \
        distress.OUT_OF_LANE


def test_old_and_non_finite_poses_are_dropped():
    m = monitor()
    pose(m, 26, IN_LANE, 5.0)
    assert not pose(m, 26, ON_ASPHALT, 4.0).pose_updated
    assert not m.on_pose(26, at(float("nan"), 0.3, 90.0, 6.0), 6.0).pose_updated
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
# ---- OUT_OF_SIGHT ---------------------------------------------------------------------

MAP_CENTRE = (0.75 * TS, 0.9 * TS, 90.0)      # on the straight, far from every map edge
AT_EDGE = (0.75 * TS, 0.05, -90.0)            # driving out over the south edge


def sight_monitor(action="stop"):
    return RescueMonitor(FakeCityMap(), DistressParams(out_of_sight_time=3.0), MonitoredSet.parse("all"),
                         out_of_sight_action=action)


def test_a_bot_unseen_for_out_of_sight_time_is_stopped_then_released_when_seen_again():
    m = sight_monitor()
    pose(m, 26, MAP_CENTRE, 1.0)
    assert m.tick(3.9) == {}
    actions = m.tick(4.1)[26]
    record = m.record(26)
    assert record.distress_class == distress.OUT_OF_SIGHT and record.out_of_sight
    assert not record.left_map and "lost inside the map" in record.distress_name
    assert actions.recovery_mode is True and actions.emergency_stop is True and actions.stop_now
    assert not record.in_rescue
    assert m.tick(10.0) == {}                      # reported once
    back = pose(m, 26, MAP_CENTRE, 20.0)
    assert back.recovery_mode is False and back.emergency_stop is False
    assert m.record(26).distress_class == distress.NORMAL_OPERATION
    assert pose(m, 26, MAP_CENTRE, 29.0).recovery_mode is None      # stuck timer restarted


def test_a_bot_last_seen_at_the_map_edge_left_the_map():
    m = sight_monitor()
    pose(m, 26, AT_EDGE, 1.0)
    m.on_rescue_done(26, 1.0)       # (its OUT_OF_LANE-free pose is on the straight)
    m.tick(5.0)
    assert m.record(26).left_map and "left the map" in m.record(26).distress_name


def test_alert_only_reports_out_of_sight_without_stopping():
    m = sight_monitor("alert")
    pose(m, 26, MAP_CENTRE, 1.0)
    actions = m.tick(5.0)[26]
    assert m.record(26).distress_class == distress.OUT_OF_SIGHT
    assert actions.recovery_mode is None and actions.emergency_stop is None
    back = pose(m, 26, MAP_CENTRE, 6.0)
    assert back.recovery_mode is None and m.record(26).distress_class == distress.NORMAL_OPERATION


def test_a_bot_lost_during_its_rescue_stays_stopped_even_in_alert_mode():
    m = sight_monitor("alert")
    pose(m, 26, ON_ASPHALT, 1.0)
    assert m.record(26).in_rescue
    actions = m.tick(5.0)[26]
    assert not m.record(26).in_rescue and actions.recovery_mode is True
    assert pose(m, 26, IN_LANE, 6.0).recovery_mode is False


def test_never_localized_or_unmonitored_bots_are_never_out_of_sight():
    m = RescueMonitor(FakeCityMap(), DistressParams(out_of_sight_time=3.0), MonitoredSet.parse([5]))
    pose(m, 26, MAP_CENTRE, 1.0)
    m.on_fsm_state(7, "LANE_FOLLOWING")
    assert m.tick(100.0) == {}


def test_bad_out_of_sight_action_is_refused():
    with pytest.raises(ValueError, match="out_of_sight_action"):
        sight_monitor("ignore")


# ---- CRASHED --------------------------------------------------------------------------

LANE_X = 0.75 * TS
FACING_NORTH = (LANE_X, 0.25, 90.0)      # 0.10 m of free path behind it (map edge)
FACING_SOUTH = (LANE_X, 0.39, -90.0)     # noses 8 mm apart; 0.30 m free behind it


def crash(m, t0=0.0, until=1.2):
    """Both bots report touching poses every 0.1 s; returns the Actions that started the pair."""
    started, t = None, t0
    while t <= t0 + until + 1e-9:
        for actions in (pose(m, 1, FACING_NORTH, t), pose(m, 2, FACING_SOUTH, t)):
            if started is None and actions.classification == distress.CRASHED:
                started = actions
        t += 0.1
    return started


def test_touching_bots_become_a_crash_pair_and_the_freer_one_is_rescued_first():
    m = monitor()
    assert crash(m, until=0.8) is None               # touching for less than 1 s
    assert m.record(2).distress_class == distress.NORMAL_OPERATION    # not WRONG_HEADING meanwhile
    actions = crash(m, 0.9, 0.3)
    one, two = m.record(1), m.record(2)
    assert one.distress_class == two.distress_class == distress.CRASHED
    assert two.in_rescue and not one.in_rescue and one.held          # 2 has the free path
    assert one.crash_partner == 2 and two.crash_partner == 1
    assert "after autobot02" in one.distress_name
    (partner,) = actions.others.values()            # the other bot's actions ride along
    assert actions.classification == partner.classification == distress.CRASHED
    assert actions.recovery_mode is True and partner.recovery_mode is True


def test_a_crash_pair_member_the_planner_finds_no_path_for_goes_second():
    """Ranked by free reverse path alone, a pinned first member found no path, stood until
    max_rescue_time and only then let its partner go (60 s)."""
    asked = []

    def path_check(p, others):
        asked.append((round(p.y, 2), len(others)))
        return p.y < 0.3                        # only bot 1 (FACING_NORTH) has a path
    m = RescueMonitor(FakeCityMap(), DistressParams(), MonitoredSet.parse("all"), path_check=path_check)
    crash(m)
    assert m.record(1).in_rescue and m.record(2).held          # bot 2 has the longer free path
    assert sorted(asked) == [(FACING_NORTH[1], 1), (FACING_SOUTH[1], 1)]


def test_the_pair_is_rescued_one_at_a_time_and_released_together():
    m = monitor()
    crash(m)
    rescued = m.on_rescue_done(2, 5.0)
    assert rescued.recovery_mode is None                  # held until its partner is back
    assert m.record(1).in_rescue and rescued.others[1].classification == distress.CRASHED
    assert m.record(2).held and "rescued, waiting for autobot01" in m.record(2).distress_name
    pose(m, 2, (LANE_X, 0.75, -90.0), 5.5)                # not classified while held in the pair
    assert not m.record(2).in_rescue
    pose(m, 1, IN_LANE, 9.0)
    finished = m.on_rescue_done(1, 10.0)
    assert finished.recovery_mode is False and finished.others[2].recovery_mode is False
    for bot in (1, 2):
        record = m.record(bot)
        assert record.distress_class == distress.NORMAL_OPERATION and not record.held
        assert record.crash_partner is None


def test_a_failed_first_rescue_still_rescues_the_partner():
    m = monitor()
    crash(m)
    stopped = m.on_rescue_stopped(2, 61.0)
    assert m.record(1).in_rescue and stopped.others[1].recovery_mode is True
    m.on_rescue_done(1, 70.0)
    assert m.record(2).held and m.record(2).rescue_failed


def test_a_first_member_that_makes_no_progress_hands_the_turn_to_its_partner():
    """One ranked first with the map edge just behind it wriggled for the whole max_rescue_time
    while its partner, which had room, waited: after crash_swap_after the partner goes first."""
    m = monitor()
    crash(m)
    two = m.record(2)
    since, after = two.rescue_since, m.params.crash_swap_after
    t, swapped = since, None
    while swapped is None and t < since + after + 1.0:
        t += 0.1
        pose(m, 1, FACING_NORTH, t)
        actions = pose(m, 2, FACING_SOUTH, t)
        if not two.in_rescue:
            swapped = t, actions
    assert swapped is not None and swapped[0] >= since + after
    assert two.held and "after autobot01" in two.distress_name and swapped[1].stop_now
    assert swapped[1].note.startswith("autobot02 made no progress") and "autobot01 goes first" in swapped[1].note
    assert m.record(1).in_rescue and swapped[1].others[1].recovery_mode is True
    m.on_rescue_stopped(2, t + 0.2)            # its agent ends the rescue it stopped
    assert two.held and not two.rescue_failed and m.record(1).in_rescue
    for k in range(1, 150):                    # no swap back while 1's rescue takes its time
        pose(m, 1, FACING_NORTH, t + 0.1 * k)
    assert m.record(1).in_rescue and not two.in_rescue
    m.on_rescue_done(1, t + 20.0)
    assert two.in_rescue and m.record(1).held
    finished = m.on_rescue_done(2, t + 30.0)
    assert finished.recovery_mode is False and finished.others[1].recovery_mode is False


def test_a_first_member_that_backs_away_keeps_its_turn():
    m = monitor()
    crash(m)
    since = m.record(2).rescue_since
    for k in range(1, 120):
        t = since + 0.1 * k
        pose(m, 1, FACING_NORTH, t)
        pose(m, 2, (LANE_X, FACING_SOUTH[1] + min(0.1, 0.01 * k), -90.0), t)
    assert m.record(2).in_rescue and m.record(1).held and not m.record(1).in_rescue


def nose_to_nose(gap):
    """Bot 2 facing bot 1 (FACING_NORTH) with `gap` m between their footprints."""
    return (LANE_X, FACING_SOUTH[1] - 0.008 + gap, -90.0)


def test_bots_stopped_about_the_margin_apart_are_crashed_although_their_poses_flicker():
    m = monitor()
    started = None
    for k in range(16):                           # the gap seen 4.5 or 6 cm, by turns
        t = 0.1 * k
        for actions in (pose(m, 1, FACING_NORTH, t),
                        pose(m, 2, nose_to_nose(0.045 if k % 2 == 0 else 0.06), t)):
            if started is None and actions.classification == distress.CRASHED:
                started = t
    assert started is not None and 1.0 <= started <= 1.2


def test_bots_passing_just_outside_the_margin_are_not_crashed():
    m = monitor()
    for k in range(30):
        pose(m, 1, FACING_NORTH, 0.1 * k)
        pose(m, 2, nose_to_nose(0.06), 0.1 * k)
    assert m.record(1).crash_partner is None and not m.record(2).contacts


def test_a_bot_crashed_into_an_unmonitored_one_is_rescued_alone():
    m = monitor([1])
    crash(m)
    assert m.record(1).in_rescue and m.record(1).distress_class == distress.CRASHED
    assert m.record(1).crash_partner is None
    assert not m.record(2).in_rescue and m.record(2).distress_class == distress.NORMAL_OPERATION


def test_bots_queued_a_follow_distance_apart_are_not_crashed():
    m = monitor()
    for k in range(30):
        pose(m, 1, (LANE_X, 0.25, 90.0), 0.1 * k)
        pose(m, 2, (LANE_X, 0.55, 90.0), 0.1 * k)        # axis to axis 0.30 m
    assert m.record(1).crash_partner is None and not m.record(1).in_rescue


def test_the_last_pose_of_a_bot_no_tower_sees_is_no_crash_partner():
    """A bot hidden from every tower (not OUT_OF_SIGHT yet) has driven on: the bot behind it
    reaching its last pose touches nothing."""
    m = monitor()
    pose(m, 2, FACING_SOUTH, 0.0)                 # last seen at 0 s
    for k in range(20, 45):
        assert pose(m, 1, FACING_NORTH, 0.1 * k).classification != distress.CRASHED
    assert m.record(1).crash_partner is None and m.record(1).distress_class != distress.CRASHED


def test_a_bot_hidden_just_after_touching_another_is_no_crash_partner():
    """Hidden from every tower 0.5 s into a contact: its last pose is not seen touching for
    crash_contact_time, so no pair (a hidden bot was CRASHED and rescued)."""
    m = monitor()
    for k in range(30):
        t = 0.1 * k
        if k <= 5:
            pose(m, 2, FACING_SOUTH, t)           # then no tower sees it
        assert pose(m, 1, FACING_NORTH, t).classification != distress.CRASHED
    assert m.record(1).crash_partner is None


def test_a_crash_partner_out_of_sight_leaves_the_pair():
    m = RescueMonitor(FakeCityMap(), DistressParams(out_of_sight_time=3.0), MonitoredSet.parse("all"))
    crash(m)
    pose(m, 1, FACING_NORTH, 3.0)
    actions = m.tick(4.5)                       # 2 unseen since 1.2
    assert m.record(2).out_of_sight and m.record(1).in_rescue
    assert actions[2].others[1].classification == distress.CRASHED


def test_a_bot_already_in_rescue_that_touches_another_joins_a_crash_pair():
    m = monitor()
    pose(m, 2, (LANE_X, 0.39, 90.0), 0.0)
    pose(m, 1, ON_ASPHALT, 0.0)                   # OUT_OF_LANE rescue ...
    assert m.record(1).in_rescue
    crash(m, 0.1)                                 # ... reversing into the bot behind it
    assert m.record(1).distress_class == m.record(2).distress_class == distress.CRASHED
    assert m.record(1).crash_partner == 2 and [m.record(b).in_rescue for b in (1, 2)].count(True) == 1


def test_a_third_bot_touching_a_crash_pair_is_classified_on_its_own():
    """A bot that drove into a pair already formed can join no pair: left unclassified while
    it touched, it waited for the pair's whole rescue (50 s) in three-bot tangles."""
    m = monitor()
    crash(m)
    beside = (LANE_X + 0.16, 0.39, -90.0)          # off its lane, its side against bot 2's
    for k in range(15):
        pose(m, 3, beside, 1.3 + 0.1 * k)
        pose(m, 2, FACING_SOUTH, 1.3 + 0.1 * k)
    assert m.record(3).contacts                    # it does touch
    assert m.record(3).crash_partner is None
    assert m.record(3).distress_class == distress.OUT_OF_LANE


def test_a_bot_that_drove_into_the_back_of_a_crash_pair_member_is_crashed_and_rescued_alone():
    """A bot stopped against a pair member it cannot pair with stood 'queued' behind it, never
    classified (bench_rescue crash plans, robotarium1 seeds 5102 and 5103: not detected in 90 s,
    and the pair member pinned by it failed its rescue)."""
    m = monitor()
    pair_one, pair_two = (LANE_X, 0.45, 90.0), (LANE_X, 0.59, -90.0)     # noses 8 mm apart
    rear_ender = (LANE_X, 0.26, 90.0)                                     # 1 cm behind bot 1
    for k in range(220):        # bot 2, standing, hands its turn to bot 1 after crash_swap_after
        t = 0.1 * k
        pose(m, 1, pair_one, t)
        pose(m, 2, pair_two, t)
        pose(m, 3, rear_ender if t >= 1.3 else (LANE_X, 0.05, 90.0), t)   # arrives after the pair formed
        if t == pytest.approx(3.0):
            three = m.record(3)
            assert m.record(1).crash_partner == 2 and three.crash_partner is None
            assert three.distress_class == distress.CRASHED and three.waiting_for is not None
    assert m.record(1).in_rescue and m.record(2).crash_turn == "next"
    assert three.distress_class == distress.CRASHED and three.in_rescue     # after rescue_wait_max
    m.on_rescue_done(3, 22.0)
    for k in range(30):                              # released still touching: not crashed again
        pose(m, 3, rear_ender, 22.1 + 0.1 * k)
    assert not three.in_rescue and three.distress_class == distress.NORMAL_OPERATION


def test_a_pair_released_while_still_touching_is_not_crashed_again_until_apart():
    m = monitor()
    crash(m)
    m.on_rescue_done(2, 5.0)
    m.on_rescue_done(1, 6.0)
    assert crash(m, 6.1, 3.0) is None             # still touching: left alone
    pose(m, 2, (LANE_X, 0.8, -90.0), 9.5)          # apart ...
    assert crash(m, 10.0) is not None              # ... and into each other again


def test_a_bot_queued_behind_a_stopped_one_is_not_stuck_but_the_one_ahead_is():
    """The healthy bot waiting behind a stalled (or stop-line-held) one is no false alarm."""
    m = monitor()
    for k in range(120):
        pose(m, 1, (LANE_X, 0.55, 90.0), 0.1 * k)      # stalled
        pose(m, 2, (LANE_X, 0.25, 90.0), 0.1 * k)      # 0.12 m gap behind it, waiting
    assert m.record(1).distress_class == distress.STUCK_GENERAL
    assert m.record(2).distress_class == distress.NORMAL_OPERATION


def test_a_bot_waiting_at_a_stop_line_with_a_bot_ahead_in_the_crossing_is_no_queue():
    """Held at its stop line (INTERSECTION_COORDINATION) while another stands frozen in the
    crossing just ahead: STUCK_AT_INTERSECTION once intersection_wait_time has passed."""
    m = monitor()
    m.on_fsm_state(2, "INTERSECTION_COORDINATION")
    for k in range(320):
        pose(m, 1, (LANE_X, 0.55, 90.0), 0.1 * k)      # frozen in the crossing
        pose(m, 2, (LANE_X, 0.25, 90.0), 0.1 * k)      # 0.12 m behind it, at the line
    assert m.record(2).distress_class == distress.STUCK_AT_INTERSECTION


@pytest.mark.parametrize("front", [(LANE_X, 0.55, 90.0),     # 0.32 m ahead: not the reason
                                   (LANE_X, 0.35, -90.0)])    # nose to nose: no queue
def test_a_still_bot_with_no_queue_ahead_is_stuck(front):
    m = monitor([2])                # (bot 1 not in rescue: a bot waits for a rescue in front of it)
    for k in range(120):
        pose(m, 1, front, 0.1 * k)
        pose(m, 2, (LANE_X, 0.05, 90.0), 0.1 * k)
    assert m.record(2).distress_class == distress.STUCK_GENERAL


def test_a_follower_seen_touching_a_slow_bot_while_both_drive_on_is_no_crash():
    """Lane followers behind a slow bot (0.07 m/s) were seen 4-6 cm apart on a curve and were
    CRASHED although both drove on."""
    m = monitor()
    for k in range(45):
        t, gap = 0.1 * k, 0.12 if k < 15 else (0.04 if k % 2 else 0.06)    # closing up at 1.5 s
        pose(m, 2, (LANE_X, 0.30 + 0.06 * t, 90.0), t)
        pose(m, 1, (LANE_X, 0.30 + 0.06 * t - 0.18 - gap, 90.0), t)
    assert m.record(1).contacts                    # seen touching ...
    assert m.record(1).crash_partner is None       # ... but driving on
    assert m.record(1).distress_class == m.record(2).distress_class == distress.NORMAL_OPERATION


def test_a_bot_driving_into_a_standing_one_is_crashed():
    m = monitor()
    started = None
    for k in range(30):
        t = 0.1 * k
        stand = pose(m, 2, (LANE_X, 0.50, 90.0), t)
        drive = pose(m, 1, (LANE_X, min(0.10 + 0.1 * t, 0.30), 90.0), t)    # stops against it at 2 s
        if started is None and distress.CRASHED in (stand.classification, drive.classification):
            started = t
    assert started is not None and started <= 2.8      # touching from 1.7 s


def test_a_bot_waiting_behind_a_bot_stopped_out_of_sight_is_not_stuck():
    """The bot behind one hidden from every tower (stopped by the centre for 30 s) waits in
    the queue: it is not STUCK_GENERAL (its rescue found nothing to do, again every 10 s)."""
    m = sight_monitor()
    pose(m, 1, (LANE_X, 0.50, 90.0), 0.0)             # last seen here, then hidden
    for k in range(1, 300):
        t = 0.1 * k
        m.tick(t)
        pose(m, 2, (LANE_X, 0.30, 90.0), t)           # stands behind it
    assert m.record(1).out_of_sight and m.record(1).sight_stopped
    assert m.record(2).distress_class == distress.NORMAL_OPERATION and not m.record(2).in_rescue


def test_a_bot_waiting_in_a_crossing_for_a_rescue_in_front_of_it_is_not_stuck():
    """Standing in the crossing (INTERSECTION_CONTROL) beside a long rescue in its way: it
    waits for that rescue, not STUCK_AT_INTERSECTION after intersection_wait_time."""
    m = monitor()
    m.on_fsm_state(2, "INTERSECTION_CONTROL")
    for k in range(400):
        t = 0.1 * k
        pose(m, 1, (LANE_X, 0.55, -90.0), t)          # WRONG_HEADING, in rescue for 40 s
        pose(m, 2, (LANE_X, 0.25, 90.0), t)
    assert m.record(1).in_rescue
    assert m.record(2).distress_class == distress.NORMAL_OPERATION
    m.on_rescue_done(1, 40.0)
    for k in range(400, 720):
        pose(m, 2, (LANE_X, 0.25, 90.0), 0.1 * k)     # the way is free: its wait counts again
    assert m.record(2).distress_class == distress.STUCK_AT_INTERSECTION


def test_a_short_rescue_in_front_of_a_frozen_bot_pauses_its_wait_without_restarting_it():
    """A bot frozen in the crossing is STUCK_AT_INTERSECTION after intersection_wait_time plus the
    time a rescue in front of it ran (0.2 s), not 30 s after that rescue (detected 15 s late)."""
    m = monitor()
    m.on_fsm_state(2, "INTERSECTION_CONTROL")
    detected = None
    for k in range(360):
        t = 0.1 * k
        if 150 <= k <= 152:                             # triggered, rescued in 0.2 s ...
            pose(m, 1, (LANE_X, 1.00, 90.0), t)
            m.set_trigger(1, k == 150)
            if k == 152:
                assert m.record(1).in_rescue
                m.on_rescue_done(1, t)
        elif k > 152:
            pose(m, 1, (0.25 * TS, 0.3, -90.0), t)      # ... and gone
        pose(m, 2, (LANE_X, 0.70, 90.0), t)             # 0.12 m behind it, in the crossing
        if detected is None and m.record(2).distress_class == distress.STUCK_AT_INTERSECTION:
            detected = t
    assert detected is not None and 30.0 < detected <= 30.6


def test_the_2019_stuck_rule_knows_no_queues():
    m = RescueMonitor(FakeCityMap(), DistressParams(stuck_rule="2019"), MonitoredSet.parse("all"))
    for k in range(120):
        pose(m, 1, (LANE_X, 0.55, 90.0), 0.1 * k)
        pose(m, 2, (LANE_X, 0.25, 90.0), 0.1 * k)
    assert m.record(2).distress_class == distress.STUCK_GENERAL


# ---- one rescue at a time among close bots (rescue_spacing) ---------------------------

TURNED_IN_LANE = (LANE_X, 0.3, -90.0)        # WRONG_HEADING
NEAR_ASPHALT = (0.70, 0.3, 90.0)            # OUT_OF_LANE, 0.11 m beside the turned bot's footprint
FAR_ASPHALT = (1.10, 0.3, 90.0)             # OUT_OF_LANE, 0.51 m away (beyond two body lengths)


def test_a_bot_in_distress_next_to_one_in_rescue_is_held_stopped_until_that_rescue_is_over():
    """Two bots that crash but are detected separately must not be driven at once."""
    m = monitor()
    first = pose(m, 1, NEAR_ASPHALT, 1.0)
    assert first.recovery_mode is True and m.record(1).in_rescue
    second = pose(m, 2, TURNED_IN_LANE, 1.05)
    two = m.record(2)
    assert second.recovery_mode is True and second.stop_now            # stopped at once ...
    assert second.classification == distress.WRONG_HEADING
    assert not two.in_rescue and two.waiting_for == 1                    # ... but not driven
    assert "waiting for the rescue of autobot01" in two.distress_name
    for k in range(1, 40):                                               # 1's rescue runs on
        again = pose(m, 2, TURNED_IN_LANE, 1.05 + 0.1 * k)
        assert not m.record(2).in_rescue and again.recovery_mode is None
    assert m.record(2).distress_class == distress.WRONG_HEADING          # not STUCK meanwhile
    m.on_rescue_done(1, 5.5)
    started = pose(m, 2, TURNED_IN_LANE, 5.6)
    assert m.record(2).in_rescue and m.record(2).waiting_for is None
    assert started.recovery_mode is True and started.classification == distress.WRONG_HEADING


def test_a_nearby_rescue_that_runs_too_long_holds_the_waiting_bot_no_longer():
    m = monitor()
    pose(m, 1, NEAR_ASPHALT, 1.0)
    pose(m, 2, TURNED_IN_LANE, 1.1)
    pose(m, 2, TURNED_IN_LANE, 10.9)
    assert not m.record(2).in_rescue
    pose(m, 2, TURNED_IN_LANE, 11.1)                 # 1's rescue has run for rescue_wait_max
    assert m.record(2).in_rescue and m.record(1).in_rescue


def test_a_failed_nearby_rescue_also_lets_the_waiting_bot_go():
    m = monitor()
    pose(m, 1, NEAR_ASPHALT, 1.0)
    pose(m, 2, TURNED_IN_LANE, 1.1)
    m.on_rescue_stopped(1, 61.0)
    pose(m, 2, TURNED_IN_LANE, 61.1)
    assert m.record(2).in_rescue and m.record(1).held


def test_a_waiting_bot_found_normal_when_the_rescue_nearby_ends_is_released():
    m = monitor()
    pose(m, 1, NEAR_ASPHALT, 1.0)
    pose(m, 2, TURNED_IN_LANE, 1.1)
    pose(m, 2, (LANE_X, 0.3, 90.0), 1.2)                   # put back by hand meanwhile
    m.on_rescue_done(1, 3.0)
    released = pose(m, 2, (LANE_X, 0.3, 90.0), 3.1)
    assert released.recovery_mode is False and m.record(2).waiting_for is None
    assert m.record(2).distress_class == distress.NORMAL_OPERATION


@pytest.mark.parametrize("spacing, second_at, at_once", [
    (0.36, FAR_ASPHALT, True),          # farther than two body lengths: rescued at once
    (0.0, NEAR_ASPHALT, True),          # rescue_spacing 0: no hold (2019)
    (0.36, NEAR_ASPHALT, False),
])
def test_only_bots_within_rescue_spacing_wait(spacing, second_at, at_once):
    m = RescueMonitor(FakeCityMap(), DistressParams(rescue_spacing=spacing), MonitoredSet.parse("all"))
    pose(m, 1, TURNED_IN_LANE, 1.0)
    pose(m, 2, second_at, 1.1)
    assert m.record(2).in_rescue is at_once and m.record(1).in_rescue


def test_a_waiting_bot_lost_from_sight_stays_stopped_and_stops_waiting():
    m = RescueMonitor(FakeCityMap(), DistressParams(out_of_sight_time=3.0), MonitoredSet.parse("all"))
    pose(m, 1, NEAR_ASPHALT, 1.0)
    pose(m, 2, TURNED_IN_LANE, 1.1)
    pose(m, 1, NEAR_ASPHALT, 4.0)
    actions = m.tick(4.5)
    assert m.record(2).out_of_sight and m.record(2).waiting_for is None
    assert actions[2].recovery_mode is True


# ---------------------------------------------------------------- yielding to a rescue

def follower_monitor(**params):
    m = RescueMonitor(FakeCityMap(), DistressParams(**params), MonitoredSet.parse("all"))
    m.on_fsm_state(2, "LANE_FOLLOWING")
    return m


def approach(m, rescued, until_y, start=0.05, speed=0.1):
    """Bot 2 lane-follows north from y `start` toward `until_y` while bot 1 (in rescue) stands at
    `rescued`; returns the y at which the centre held it (None: never) and the time."""
    t, y = 0.0, start
    while y <= until_y:
        pose(m, 1, rescued, t)
        actions = pose(m, 2, (LANE_X, y, 90.0), t + 0.01)
        if actions.recovery_mode is True:
            return y, t
        t, y = t + 0.05, y + speed * 0.05
    return None, t


def test_a_lane_follower_yields_to_a_rescue_in_its_lane_ahead_until_it_is_over():
    """A bot under rescue standing across the lane ahead: the follower is held stopped (the
    override crash partners are held with) short of it, never classified meanwhile, and
    released as soon as the rescue is over."""
    m = follower_monitor()
    rescued = (LANE_X, 0.55, -90.0)                         # WRONG_HEADING: in rescue at once
    held_at, t = approach(m, rescued, 0.5)
    assert m.record(1).in_rescue
    assert held_at is not None and 0.55 - held_at > 0.18 + 0.15    # a body length and 0.15 m short
    two = m.record(2)
    assert two.yielding_to == 1 and "yielding to the rescue of autobot01" in two.distress_name
    m.on_fsm_state(2, "LANE_RECOVERY")
    for k in range(1, 140):                                  # 7 s standing: not STUCK, still held
        pose(m, 1, rescued, t + 0.05 * k)
        again = pose(m, 2, (LANE_X, held_at, 90.0), t + 0.05 * k + 0.01)
        assert again.recovery_mode is None and not again.stop_now
    assert two.distress_class == distress.NORMAL_OPERATION and not two.in_rescue
    m.on_rescue_done(1, t + 7.0)
    released = pose(m, 2, (LANE_X, held_at, 90.0), t + 7.05)
    assert released.recovery_mode is False and two.yielding_to is None
    assert two.distress_class == distress.NORMAL_OPERATION


def test_a_follower_yields_no_longer_than_rescue_wait_max_and_not_again_to_that_rescue():
    """Held-out demo seed 4: the follower yielding in a frozen bot's only way out left its
    rescue without a path for 60 s; a rescue that long may be blocked by the yielding bot,
    which drives on (as a bot held for a rescue nearby does after rescue_wait_max)."""
    m = follower_monitor(rescue_wait_max=5.0)
    rescued = (LANE_X, 0.55, -90.0)
    held_at, t = approach(m, rescued, 0.5)
    two = m.record(2)
    assert held_at is not None and two.yielding_to == 1
    m.on_fsm_state(2, "LANE_RECOVERY")
    released_at = None
    for k in range(1, 200):
        pose(m, 1, rescued, t + 0.05 * k)
        actions = pose(m, 2, (LANE_X, held_at, 90.0), t + 0.05 * k + 0.01)
        if actions.recovery_mode is False:
            released_at = t + 0.05 * k
            break
    assert released_at is not None and 4.9 <= released_at <= 5.3 and two.yielding_to is None
    m.on_fsm_state(2, "LANE_FOLLOWING")
    y = held_at
    for k in range(1, 40):                                   # drives on: not held again
        y += 0.1 * 0.05
        pose(m, 1, rescued, released_at + 0.05 * k)
        assert pose(m, 2, (LANE_X, y, 90.0), released_at + 0.05 * k + 0.01).recovery_mode is not True
    assert two.yielding_to is None


def test_a_follower_yields_until_the_rescued_bot_has_left_its_lane():
    m = follower_monitor()
    held_at, t = approach(m, (LANE_X + 0.05, 0.5, 0.0), 0.45)
    assert held_at is not None
    released = []
    for k, x in enumerate((LANE_X + 0.10, LANE_X + 0.14, 0.75, 0.85)):   # drives east off the lane
        pose(m, 1, (x, 0.5, 0.0), t + 0.1 * (k + 1))
        if pose(m, 2, (LANE_X, held_at, 90.0), t + 0.1 * (k + 1) + 0.01).recovery_mode is False:
            released.append(x)
    assert released == [0.75] and m.record(2).yielding_to is None
    assert m.record(1).in_rescue


@pytest.mark.parametrize("rescued, start", [
    ((0.25 * TS, 0.55, 90.0), 0.05),     # in the south-bound lane beside, facing north (WRONG_HEADING)
    ((LANE_X, 0.10, -90.0), 0.35),       # behind the follower
])
def test_a_rescue_beside_or_behind_a_follower_does_not_hold_it(rescued, start):
    m = follower_monitor()
    pose(m, 1, rescued, 0.0)
    assert m.record(1).in_rescue
    held_at, _ = approach(m, rescued, 0.5, start=start)
    assert held_at is None and m.record(2).yielding_to is None


def test_yield_reach_zero_never_holds_a_follower():
    m = follower_monitor(yield_reach=0.0)
    held_at, _ = approach(m, (LANE_X, 0.55, -90.0), 0.3)
    assert held_at is None


def test_a_follower_at_a_stop_line_or_in_distress_does_not_yield():
    """Only a bot lane following on its own yields: one waiting at its stop line (the coordinator's
    wait) or itself in distress is the classifier's."""
    m = follower_monitor()
    m.on_fsm_state(2, "INTERSECTION_COORDINATION")
    held_at, _ = approach(m, (LANE_X, 0.55, -90.0), 0.3)
    assert held_at is None


def test_a_bot_turned_off_its_lane_toward_a_rescue_does_not_yield():
    """Turned 40 deg off its lane (the simulator's crash fault drives a bot at another so): not a bot
    driving its lane, the classifier's case; held by a yield it was never classified."""
    m = follower_monitor()
    for k in range(25):
        t = 0.05 * k
        pose(m, 1, (LANE_X, 0.55, -90.0), t)
        step = 0.005 * k
        out = pose(m, 2, (LANE_X - 0.1 + step * 0.643, 0.1 + step * 0.766, 50.0), t + 0.01)
        assert out.recovery_mode is None
    assert m.record(2).history.moving and m.record(2).yielding_to is None


def test_a_standing_bot_with_a_rescue_ahead_does_not_yield_and_is_stuck_after_stuck_time():
    """A stalled bot 0.6 m behind a rescue in its lane (rescue_classes.test): it drives into nothing,
    so it is not held, and is STUCK_GENERAL after stuck_time as anywhere."""
    m = follower_monitor()
    for k in range(115):
        t = 0.1 * k
        pose(m, 1, (LANE_X, 0.55, -90.0), t)
        pose(m, 2, (LANE_X, 0.0 + 0.1, 90.0), t + 0.01)
    assert m.record(2).yielding_to is None
    assert m.record(2).distress_class == distress.STUCK_GENERAL


def test_a_yielding_bot_that_leaves_its_lane_is_rescued_itself():
    m = follower_monitor()
    held_at, t = approach(m, (LANE_X, 0.55, -90.0), 0.5)
    assert m.record(2).yielding_to == 1
    m.on_fsm_state(2, "LANE_RECOVERY")
    pose(m, 2, FAR_ASPHALT, t + 0.1)                         # pushed off the road meanwhile
    two = m.record(2)
    assert two.distress_class == distress.OUT_OF_LANE and two.yielding_to is None
    assert two.in_rescue or two.waiting_for is not None


def test_the_lane_ahead_follows_the_lane_and_keeps_its_heading_in_intersections():
    m = monitor()
    ahead = m.lane_ahead(at(LANE_X, 0.40, 80.0, None), 0.35)
    assert len(ahead) == 7
    assert ahead[0].heading_rad == pytest.approx(math.pi / 2)       # turned onto the lane's heading
    assert ahead[-1].y == pytest.approx(0.40 + 0.35) and ahead[-1].x == pytest.approx(LANE_X)
    across = m.lane_ahead(at(LANE_X, 0.7, 0.0, None), 0.2)           # in the 4-way: straight on
    assert [round(p.y, 3) for p in across] == [0.7] * 4

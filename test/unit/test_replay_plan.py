"""How a bag is played into a fresh server: warm-up, manual triggers, server effects."""
from types import SimpleNamespace

from city_rescue.monitoring import replay_plan as rp


def test_warm_up_plays_to_the_last_first_pose_then_in_steps():
    plan = rp.warmup_segments([4.58, 0.26])
    end = 4.58 + rp.WARMUP_MARGIN
    assert plan[0] == rp.Segment(0.0, end)
    assert plan[1] == rp.Segment(end, end + rp.WARMUP_STEP)
    assert len(plan) == 1 + rp.MAX_WARMUP_STEPS
    assert all(a.end == b.start for a, b in zip(plan, plan[1:]))
    assert rp.warmup_segments([])[0] == rp.Segment(0.0, rp.DEFAULT_WARMUP)


def test_without_triggers_the_rest_plays_at_once_after_a_wait_for_the_agents():
    assert rp.segments(2.0, []) == [rp.Segment(2.0, None, wait_for_agents=True)]


def test_a_debug_rescue_gets_its_trigger_set_just_before_it():
    plan = rp.segments(2.0, [(10.0, 1), (30.0, 5)])
    assert plan == [
        rp.Segment(2.0, 10.0 - rp.TRIGGER_LEAD, wait_for_agents=True),
        rp.Segment(10.0 - rp.TRIGGER_LEAD, 30.0 - rp.TRIGGER_LEAD, triggers=(1,)),
        rp.Segment(30.0 - rp.TRIGGER_LEAD, None, triggers=(5,)),
    ]


def test_triggers_at_the_same_time_or_during_the_warm_up_are_set_together():
    plan = rp.segments(5.0, [(3.0, 1), (12.0, 2), (12.0, 3)])
    assert plan == [
        rp.Segment(5.0, 12.0 - rp.TRIGGER_LEAD, wait_for_agents=True, triggers=(1,)),
        rp.Segment(12.0 - rp.TRIGGER_LEAD, None, triggers=(2, 3)),
    ]


def test_only_the_bots_lane_recovery_is_a_server_effect():
    assert rp.is_server_effect("/autobot01/fsm_mode", SimpleNamespace(state="LANE_RECOVERY"))
    assert not rp.is_server_effect("/autobot01/fsm_mode",
                                   SimpleNamespace(state="INTERSECTION_COORDINATION"))
    assert not rp.is_server_effect("/simple_loc_bots", SimpleNamespace(data=[1.0]))

"""The rescue agent's loop: timing, readiness checks, special cases and safety stops."""
import math
from dataclasses import replace

import pytest

from city_rescue.common.params import from_dict
from city_rescue.common.pose import Pose2D
from city_rescue.rescue import distress
from city_rescue.rescue.rescue_agent_logic import (DONE, FAILED, check_agent_config, STOP, STOPPED, BotView,
                                            RescueAgentLogic, RescueAgentParams)
from city_rescue.rescue.stuck_controller import StuckController
from fake_city_map import TS, FakeCityMap

TICK = 0.05
LANE_X = 0.75 * TS      # north-bound lane of the fake straight


def at(x, y, heading_deg, stamp=0.0):
    """A stamped Pose2D from the degrees these expectations are written in."""
    return Pose2D(x, y, math.radians(heading_deg), stamp)


class Harness:
    """Agent plus a bot that holds its pose still unless told otherwise; records commands."""

    def __init__(self, pose, distress_class=distress.OUT_OF_LANE, mode="faithful_2019", **params):
        self.agent = RescueAgentLogic(FakeCityMap(), RescueAgentParams(mode=mode, **params),
                                      StuckController())
        self.now = 0.0
        self.view = BotView(monitored=True, in_rescue=True, distress_class=distress_class,
                            rescue_since=0.0, pose=at(*pose))
        self.fresh_poses = True
        self.log = []      # (time, command, outcome)

    def run(self, seconds):
        for _ in range(int(round(seconds / TICK))):
            if self.fresh_poses:
                self.view.pose = replace(self.view.pose, stamp=self.now)
                self.view.pose_received = self.now
            self.agent.update(self.view)
            step = self.agent.step(self.now)
            if step.command is not None or step.outcome is not None:
                self.log.append((round(self.now, 3), step.command, step.outcome))
            self.now += TICK

    def moves(self):
        return [(t, c) for t, c, _ in self.log if c is not None and c != STOP]

    def outcomes(self):
        return [o for _, _, o in self.log if o is not None]


def test_idle_until_the_centre_reports_a_rescue():
    h = Harness((LANE_X, 0.3, 90.0))
    h.view.in_rescue = False
    h.run(2.0)
    assert h.log == [] and not h.agent.active


def test_stops_first_then_holds_each_command_and_stops_one_second():
    h = Harness((LANE_X + 0.1, 0.3, 90.0))
    h.run(4.2)
    assert h.log[0] == (0.0, STOP, None)
    moves = h.moves()
    assert len(moves) == 3
    assert all(c[0] == pytest.approx(-0.3) for _, c in moves)
    starts = [t for t, _ in moves]
    assert starts[1] - starts[0] == pytest.approx(1.3, abs=TICK + 1e-6)
    stops_after_first = [t for t, c, _ in h.log if c == STOP and t > starts[0]]
    assert stops_after_first[0] - starts[0] == pytest.approx(0.3, abs=TICK + 1e-6)


def test_ready_bot_finishes_after_three_commands():
    h = Harness((LANE_X + 0.05, 0.3, 95.0))
    h.run(6.0)
    assert len(h.moves()) == 3
    assert h.outcomes() == [DONE]
    assert not h.agent.active


def test_bot_not_ready_gets_more_commands():
    h = Harness((LANE_X + 0.2, 0.3, 90.0))      # 0.2 m > quarter tile 0.146 m
    h.run(8.0)
    assert len(h.moves()) > 3
    assert h.outcomes() == []


def test_heading_beyond_30_deg_is_not_ready():
    h = Harness((LANE_X, 0.3, 125.0))
    h.run(8.0)
    assert h.outcomes() == []


def test_a_finished_rescue_is_not_restarted_by_the_same_stale_record():
    h = Harness((LANE_X, 0.3, 90.0))
    h.run(6.0)
    assert h.outcomes() == [DONE]
    h.run(3.0)
    assert h.outcomes() == [DONE]
    h.view.rescue_since = h.now                  # the centre starts a new rescue
    h.run(1.0)
    assert h.agent.active


def test_monitoring_removed_stops_the_bot_and_reports_stopped():
    h = Harness((LANE_X + 0.2, 0.3, 90.0))
    h.run(1.0)
    h.view.monitored = False
    h.run(0.1)
    assert h.log[-1][1:] == (STOP, STOPPED)
    assert not h.agent.active


def test_stale_pose_stops_the_bot_and_waits():
    h = Harness((LANE_X + 0.2, 0.3, 90.0))
    h.run(0.1)                                   # first command is being held
    h.fresh_poses = False
    h.run(3.0)
    stale_at = h.view.pose.stamp
    after = [(t, c) for t, c, _ in h.log if t > stale_at + 0.4]
    assert after and after[0][1] == STOP
    assert all(c == STOP for _, c in after)
    h.fresh_poses = True
    before = len(h.moves())
    h.run(0.2)
    assert len(h.moves()) == before + 1          # resumes with a new command


@pytest.mark.parametrize("poses_end_after", [k * TICK for k in range(1, 30)])
def test_the_bot_is_stopped_within_the_budget_of_the_last_pose(poses_end_after):
    """Wherever in the command / pause cycle the poses stop, the last motion ends (a STOP
    is sent) at most pose_timeout + one tick after the last pose's stamp (budget 0.5 s)."""
    h = Harness((LANE_X + 0.2, 0.3, 90.0))
    h.run(poses_end_after)
    h.fresh_poses = False
    last_pose = h.view.pose.stamp
    h.run(3.0)
    timeout = RescueAgentParams().pose_timeout
    moving = [t for t, c, _ in h.log if c is not None and c != STOP]
    assert all(t <= last_pose + timeout for t in moving)
    if moving:
        stop = min(t for t, c, _ in h.log if c == STOP and t > moving[-1])
        assert stop <= last_pose + timeout + TICK + 1e-9 <= last_pose + 0.5


def test_poses_that_keep_coming_but_are_too_old_stop_the_bot():
    h = Harness((LANE_X + 0.2, 0.3, 90.0))
    h.run(0.1)
    h.fresh_poses = False
    for _ in range(40):                          # new poses every tick, 1.2 s after their image
        h.view.pose, h.view.pose_received = replace(h.view.pose, stamp=h.now - 1.2), h.now
        h.run(TICK)
    assert h.log[-1][1] == STOP and h.agent.phase == "wait_pose"


def test_time_limit_stops_the_bot_and_reports_failure():
    h = Harness((LANE_X + 0.25, 0.3, 90.0), max_rescue_time=5.0)
    h.run(7.0)
    assert h.outcomes() == [FAILED]
    assert h.log[-1][1] == STOP
    assert not h.agent.active


def test_no_desired_pose_reverses_straight_with_the_2019_fallback():
    h = Harness((1.8 * TS, 0.3, 0.0))            # far on asphalt: the fake map has no answer
    h.run(1.0)
    assert h.moves()[0][1] == (-0.3, 0.0)


def test_no_desired_pose_steers_to_the_nearest_lane_when_asked():
    h = Harness((1.8 * TS, 0.3, 0.0), no_pose_fallback="nearest_lane")
    h.agent.map.nearest_lane_pose = lambda x, y, heading: Pose2D(LANE_X, y, math.pi / 2)
    h.run(1.0)
    assert h.agent.desired_pose == Pose2D(LANE_X, 0.3, math.pi / 2)
    assert h.moves()[0][1][1] != 0.0             # a PI command toward it, not a straight reverse


def test_entering_an_intersection_relabels_and_never_finishes_there():
    h = Harness((LANE_X, 1.5 * TS, 0.0))         # on the 4-way, distress OUT_OF_LANE
    h.run(8.0)
    assert h.agent.distress_class == distress.STUCK_IN_INTERSECTION
    assert h.outcomes() == []


def test_intersection_finishes_when_ready_for_the_previous_desired_pose():
    h = Harness((LANE_X, TS - 0.02, 90.0))
    h.run(0.1)                                   # one command computed on the straight
    h.view.pose = at(LANE_X, TS + 0.02, 90.0, h.now)   # then the bot is seen on the 4-way
    h.run(1.5)
    assert h.outcomes() == [DONE]


def test_everything_ok_forces_ready():
    h = Harness((LANE_X + 0.25, 0.3, 180.0), everything_ok=True)
    h.run(6.0)
    assert h.outcomes() == [DONE]


def test_params_validation():
    assert from_dict(RescueAgentParams, {"pose_timeout": 2}, "rescue_agent.yaml").pose_timeout == 2.0
    with pytest.raises(ValueError, match="pose_timout"):
        from_dict(RescueAgentParams, {"pose_timout": 2}, "rescue_agent.yaml")
    with pytest.raises(ValueError, match="everything_ok"):
        from_dict(RescueAgentParams, {"everything_ok": "yes"}, "rescue_agent.yaml")
    with pytest.raises(ValueError, match="commands_per_check"):
        from_dict(RescueAgentParams, {"commands_per_check": 0}, "rescue_agent.yaml")
    assert from_dict(RescueAgentParams, {"mode": "closed_loop"}, "rescue_agent.yaml").mode == "closed_loop"
    with pytest.raises(ValueError, match="mode must be one of faithful_2019, closed_loop"):
        from_dict(RescueAgentParams, {"mode": "closed-loop"}, "rescue_agent.yaml")
    with pytest.raises(ValueError, match="no_pose_fallback"):
        from_dict(RescueAgentParams, {"no_pose_fallback": "straight"}, "rescue_agent.yaml")


def test_closed_loop_mode_is_the_default_and_needs_its_controller():
    assert RescueAgentParams().mode == "closed_loop"
    with pytest.raises(ValueError, match="closed-loop controller"):
        RescueAgentLogic(FakeCityMap(), RescueAgentParams(), StuckController())


def test_desired_heading_on_a_4way_comes_from_the_same_lane_as_the_position():
    # In the lab 4-way the projection of (1.44, 1.44) onto the arc about the NE corner
    # lies nearer another corner; its heading must still be that arc's (135 deg).
    import os
    from city_rescue.common.city_map import CityMap
    lab = CityMap.load(os.path.join(os.path.dirname(__file__), "..", "..", "maps",
                                    "ethz_amod_lab_k31.yaml"))
    agent = RescueAgentLogic(lab, RescueAgentParams(mode="faithful_2019"), StuckController())
    agent.update(BotView(monitored=True, in_rescue=True, distress_class=distress.DEBUG,
                         rescue_since=0.0, pose=at(1.44, 1.44, 135.0)))
    now = 0.0
    while agent.desired_pose is None and now < 5.0:
        agent.step(now)
        now += TICK
    assert agent.desired_pose.heading_rad == pytest.approx(lab.ideal_pose(1.44, 1.44).heading_rad)
    assert math.degrees(agent.desired_pose.heading_rad) == pytest.approx(135.0, abs=1.0)


@pytest.mark.parametrize("config, problem", [
    ({"rescue": {"pose_timeout": "soon"}}, "rescue: pose_timeout must be a number"),
    ({"rescue": {"stop_time": float("inf")}}, "rescue: stop_time must be finite"),
    ({"controller": {"k_p": float("nan")}}, "controller: k_p must be finite"),
    ({"tick_rate": 0}, "tick_rate must be > 0"), ({"rescue": "fast"}, "rescue must be a mapping"),
    ({"tickrate": 20}, "unknown keys"), ("agent", "must be a mapping"),
    ({"rescue": {"mode": "closed"}}, "rescue: mode must be one of"),
    ({"closed_loop": {"lookahead": -1}}, "closed_loop: lookahead must be > 0"),
    ({"closed_loop": "fast"}, "closed_loop must be a mapping")])
def test_a_bad_agent_config_is_refused_naming_the_key(config, problem):
    with pytest.raises(ValueError, match=problem) as error:
        check_agent_config(config, "rescue_agent.yaml")
    assert str(error.value).startswith("rescue_agent.yaml")

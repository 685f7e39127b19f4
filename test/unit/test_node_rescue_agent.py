"""The rescue agent node's callbacks, driven through city_rescue.nodes.rescue_agent without a
master: a BotStatus of a bot in rescue (heading in degrees, the message's unit) in -> recovery
commands and the desired pose (theta in rad) out, in both rescue modes."""
import math
import os

import pytest

from city_rescue.common import topics
from city_rescue.common.city_map import CityMap
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.msg import BotStatus
from city_rescue.nodes import rescue_agent
from city_rescue.rescue import distress
from city_rescue.rescue.closed_loop import ClosedLoopParams
from city_rescue.rescue.rescue_agent_logic import RescueAgentParams
from city_rescue.rescue.stuck_controller import StuckControllerParams
from fake_rospy import FakeRos
import rospy

LAB_MAP = os.path.join(PACKAGE_ROOT, "maps", "ethz_amod_lab_k31.yaml")
VEH = "autobot05"
BESIDE_LANE = (0.55, 2.0, 80.0)     # east of column 0's north-bound lane (x 0.4387), turned 10 deg


@pytest.mark.parametrize("mode", ["faithful_2019", "closed_loop"])
def test_a_status_in_rescue_gives_commands_and_a_desired_pose_on_the_lane(monkeypatch, mode):
    ros = FakeRos(now=100.0).install(monkeypatch, "/rescue/rescue_center")
    city_map = CityMap.load(LAB_MAP)
    logic = rescue_agent.make_logic(city_map, RescueAgentParams(mode=mode), StuckControllerParams(),
                                    ClosedLoopParams())
    agent = rescue_agent.RescueAgent(VEH, logic, 20.0, standalone=False)
    status = BotStatus(veh=VEH, bot_number=5, monitored=True, in_rescue=True, pose_valid=True,
                       distress_class=distress.OUT_OF_LANE, x=BESIDE_LANE[0], y=BESIDE_LANE[1],
                       heading_deg=BESIDE_LANE[2])
    status.rescue_since = status.header.stamp = rospy.Time.from_sec(ros.now - 0.1)
    for _ in range(10):
        agent.on_status(status)
        agent.on_tick(None)
        ros.now += 0.05
    commands = [(m.v, m.omega) for m in ros.published(topics.recovery_car_cmd(VEH))]
    assert any(command != (0.0, 0.0) for command in commands)
    desired = ros.published("%s/%s/desired_pose" % (rescue_agent.AGENTS_NS, VEH))[-1]
    assert desired.x == pytest.approx(0.4387, abs=0.01)
    assert desired.theta == pytest.approx(math.pi / 2, abs=1e-6)     # north-bound, in rad

"""The rescue centre node's callbacks, driven through city_rescue.nodes.rescue_center without a
master: a pose in on /simple_loc_bots (or a frame of them on /simple_loc_bots_batch) -> what a
bot and its agent see on their topics."""
import os

import pytest
import rospy
import yaml
from std_msgs.msg import Float64MultiArray, Header
from visualization_msgs.msg import Marker, MarkerArray

from city_rescue.common import topics
from city_rescue.common.city_map import CityMap
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.msg import BotStatus, BotStatusArray, SimpleLocBotsBatch
from city_rescue.nodes import rescue_center
from city_rescue.rescue import distress
from city_rescue.rescue.distress import DistressParams
from city_rescue.rescue.rescue_monitor import InputParams, MonitoredSet, RescueMonitor
from fake_rospy import FakeRos

LAB_MAP = os.path.join(PACKAGE_ROOT, "maps", "ethz_amod_lab_k31.yaml")
OFF_ROAD = (0.3, 0.3)          # a floor tile of the lab map
ON_LANE = (0.4387, 2.0, 90.0)  # the north-bound lane of column 0


@pytest.fixture
def centre(monkeypatch):
    ros = FakeRos(now=100.0).install(monkeypatch, "/rescue/rescue_center")
    city_map = CityMap.load(LAB_MAP)
    monitor = RescueMonitor(city_map, DistressParams(), MonitoredSet.parse("all"))
    return ros, rescue_center.RescueCenter(city_map, monitor, None, InputParams())


def pose(bot, x, y, heading_deg, stamp):
    secs = int(stamp)
    return Float64MultiArray(data=[bot, x, y, heading_deg, secs, round((stamp - secs) * 1e9)])


def test_an_off_road_pose_starts_a_rescue_of_that_bot(centre):
    ros, _ = centre
    ros.deliver(topics.SIMPLE_LOC_BOTS, pose(5, *OFF_ROAD, 0.0, 100.0))
    veh = "autobot05"
    assert [m.data for m in ros.published(topics.recovery_mode(veh))] == [True]
    assert [m.data for m in ros.published(topics.distress_classification(veh))] == \
        [str(distress.OUT_OF_LANE)]
    stop = ros.published(topics.recovery_car_cmd(veh))
    assert [(m.v, m.omega) for m in stop] == [(0.0, 0.0)]
    info = ros.published(topics.autobot_info(veh))[-1]
    assert (info.in_rescue, info.distress_class) == (True, distress.OUT_OF_LANE)
    assert (info.x, info.y) == pytest.approx(OFF_ROAD)


def test_a_bot_on_its_lane_is_reported_normal_and_not_rescued(centre):
    ros, _ = centre
    ros.deliver(topics.SIMPLE_LOC_BOTS, pose(26, *ON_LANE, 100.0))
    assert ros.published(topics.recovery_mode("autobot26")) == []
    info = ros.published(topics.autobot_info("autobot26"))[-1]
    assert (info.in_rescue, info.distress_class, info.pose_valid) == \
        (False, distress.NORMAL_OPERATION, True)


@pytest.mark.parametrize("data", [[5, 0.3, 0.3, 0.0, 100], [5, float("nan"), 0.3, 0.0, 100, 0],
                                  [-1, 0.3, 0.3, 0.0, 100, 0], [5.5, 0.3, 0.3, 0.0, 100, 0]])
def test_a_malformed_pose_is_dropped_with_a_warning_and_starts_nothing(centre, data):
    ros, _ = centre
    ros.deliver(topics.SIMPLE_LOC_BOTS, Float64MultiArray(data=data))
    assert not any(ros.published(name) for name in ros.publishers if name != topics.RESCUE_STATUS)
    assert any(topics.SIMPLE_LOC_BOTS in text for text in ros.warnings())


def test_a_cslam_marker_with_a_zero_quaternion_is_dropped(centre):
    ros, _ = centre
    marker = Marker(ns="duckiebots", id=5)
    marker.pose.position.x, marker.pose.position.y = OFF_ROAD
    ros.deliver(topics.CSLAM_MARKERS, MarkerArray(markers=[marker]))
    assert ros.published(topics.recovery_mode("autobot05")) == []
    assert any(topics.CSLAM_MARKERS in text for text in ros.warnings())


def test_a_typo_in_the_centre_config_stops_it_naming_the_file_and_key(monkeypatch):
    FakeRos(params={"config_file": "rescue_center.yaml", "map_file": LAB_MAP,
                    "distress": {"stuk_time": 3.0}}).install(monkeypatch)
    with pytest.raises(SystemExit):
        rescue_center.load_config()


def batch(*poses):
    """A /simple_loc_bots_batch of (bot, x, y, heading_deg, stamp) poses."""
    return SimpleLocBotsBatch(rows=[value for p in poses for value in pose(*p).data])


def test_a_batch_is_taken_like_its_rows_one_by_one(centre):
    ros, _ = centre
    ros.deliver(topics.SIMPLE_LOC_BOTS_BATCH, batch((5, *OFF_ROAD, 0.0, 100.0), (26, *ON_LANE, 100.0)))
    assert [m.data for m in ros.published(topics.recovery_mode("autobot05"))] == [True]
    assert ros.published(topics.recovery_mode("autobot26")) == []
    info = ros.published(topics.autobot_info("autobot26"))[-1]
    assert (info.in_rescue, info.distress_class, info.pose_valid) == \
        (False, distress.NORMAL_OPERATION, True)


def test_a_bad_row_of_a_batch_is_dropped_alone_with_a_warning(centre):
    ros, _ = centre
    ros.deliver(topics.SIMPLE_LOC_BOTS_BATCH, batch((-1, *OFF_ROAD, 0.0, 100.0), (26, *ON_LANE, 100.0)))
    assert ros.published(topics.autobot_info("autobot26"))
    assert any(topics.SIMPLE_LOC_BOTS_BATCH in text for text in ros.warnings())


def test_a_batch_not_made_of_whole_rows_is_dropped_with_a_warning(centre):
    ros, _ = centre
    ros.deliver(topics.SIMPLE_LOC_BOTS_BATCH, SimpleLocBotsBatch(rows=pose(26, *ON_LANE, 100.0).data[:5]))
    assert ros.published(topics.autobot_info("autobot26")) == []
    assert any(topics.SIMPLE_LOC_BOTS_BATCH in text for text in ros.warnings())


def test_the_single_poses_of_a_node_that_sends_batches_are_not_taken_twice(centre):
    ros, _ = centre
    frame, single = batch((26, *ON_LANE, 100.0)), pose(26, *ON_LANE, 100.0)
    frame._connection_header = single._connection_header = {"callerid": "/localization"}
    ros.deliver(topics.SIMPLE_LOC_BOTS_BATCH, frame)
    ros.deliver(topics.SIMPLE_LOC_BOTS, single)
    assert len(ros.published(topics.autobot_info("autobot26"))) == 1
    other = pose(26, *ON_LANE, 100.0)
    other._connection_header = {"callerid": "/replay"}
    ros.deliver(topics.SIMPLE_LOC_BOTS, other)
    assert len(ros.published(topics.autobot_info("autobot26"))) == 2


def test_simple_loc_bots_is_taken_unless_all_its_publishers_send_batches():
    wanted = rescue_center.per_pose_input_wanted
    localization = [(topics.SIMPLE_LOC_BOTS, ["/loc"]), (topics.SIMPLE_LOC_BOTS_BATCH, ["/loc"])]
    assert wanted([], set())
    assert wanted([(topics.SIMPLE_LOC_BOTS, ["/replay"])], set())
    assert not wanted(localization, {"/loc"})
    assert wanted(localization, set())          # registered, but no batch has come yet
    assert wanted([(topics.SIMPLE_LOC_BOTS, ["/loc", "/replay"]),
                   (topics.SIMPLE_LOC_BOTS_BATCH, ["/loc"])], {"/loc"})


class RecordingPool:
    def __init__(self):
        self.calls = []

    def call(self, bot, method, msg):
        self.calls.append((bot, method, msg.header.stamp.to_sec() if method == "on_all_status" else None))
        return True


def test_hosted_agents_get_rescue_status_in_a_rescue_and_the_last_second_of_it_when_one_starts(monkeypatch):
    FakeRos().install(monkeypatch, "/rescue/rescue_center")
    with open(os.path.join(PACKAGE_ROOT, "config", "rescue_agent.yaml")) as stream:
        agent_params = yaml.safe_load(stream)
    host = rescue_center.AgentHost(agent_params, LAB_MAP, None, lambda bot: "autobot%02d" % bot, 0.5)
    host.pool = RecordingPool()
    for stamp in (100.0, 100.5, 101.5):
        host.on_all_status(BotStatusArray(header=Header(stamp=rospy.Time.from_sec(stamp))))
    assert host.pool.calls == []
    host.on_status(7, BotStatus(in_rescue=True))
    host.on_all_status(BotStatusArray(header=Header(stamp=rospy.Time.from_sec(102.0))))
    assert host.pool.calls == [(7, "on_all_status", 100.5), (7, "on_all_status", 101.5),
                               (7, "on_status", None), (7, "on_all_status", 102.0)]

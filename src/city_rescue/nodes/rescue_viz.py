"""rviz view of the city and every rescue: latched MarkerArrays in frame `map`.

Parameters: VizSettings (config/rescue_viz.yaml, ~map and ~watchtowers from the launch file).
Inputs: /rescue/status (BotStatusArray: who is where in which state), /simple_loc_bots
(fresher poses than the status, and the rescue paths at the localization rate),
/rescue/rescue_agents/<veh>/desired_pose (Pose2DStamped, theta in rad) of each bot in rescue.
Outputs: /rescue/viz/map, /rescue/viz/watchtowers, /rescue/viz/watchtower_views,
/rescue/viz/bots, /rescue/viz/rescues.
"""
import math
import os
import threading
from dataclasses import dataclass

import rospkg
import rospy
from std_msgs.msg import Float64MultiArray
from visualization_msgs.msg import MarkerArray

from city_rescue.monitoring import viz_markers as viz
from city_rescue.common.city_map import CityMap, MapError
from city_rescue.msg import BotStatusArray, Pose2DStamped
from city_rescue.common.watchtowers import WatchtowerConfigError, load_watchtowers
from city_rescue.ros.markers import marker_array
from city_rescue.common import topics
from city_rescue.common.params import param
from city_rescue.ros.params import private_params


def to_bot_state(status):
    return viz.BotState(
        bot_number=status.bot_number, monitored=status.monitored, fsm_state=status.fsm_state,
        pose_valid=status.pose_valid and math.isfinite(status.x) and math.isfinite(status.y)
        and math.isfinite(status.heading_deg),
        x=status.x, y=status.y, heading_deg=status.heading_deg,
        distress_class=status.distress_class, distress_name=status.distress_name,
        in_rescue=status.in_rescue, rescue_since=status.rescue_since.to_sec(), name=status.veh,
        last_seen=status.last_seen.to_sec())


@dataclass(frozen=True)
class VizSettings:
    """rescue_viz's private parameters (config/rescue_viz.yaml; map and watchtowers from
    launch/rviz.launch)."""
    map: str = ""                        # gd1 map file (required)
    watchtowers: str = ""                # empty: config/watchtowers/<map name>.yaml if it exists
    frame_id: str = "map"
    publish_rate: float = param(10.0, low=0.0, low_open=True)   # Hz: bots and rescues
    trail_min_step: float = param(0.01, low=0.0)                # m
    trail_keep_after: float = param(30.0, low=0.0)              # s
    desired_pose_from_map: bool = True


class RescueVizNode:
    def __init__(self):
        settings = self.settings = private_params(VizSettings)
        self.frame_id = settings.frame_id
        map_path = settings.map
        try:
            self.city_map = CityMap.load(map_path)
        except MapError as error:
            rospy.logfatal("rescue_viz: %s", error)
            raise SystemExit(1)
        self.towers = self._load_towers(settings.watchtowers)
        self.desired_from_map = settings.desired_pose_from_map
        self.trails = viz.RescueTrails(settings.trail_min_step, settings.trail_keep_after)
        self.lock = threading.Lock()     # callbacks run on several threads
        self.bots = []
        self.pose_stamps = {}            # bot number -> image stamp (s) of the pose shown
        self.changed = False
        self.agent_desired = {}        # bot number -> (x, y, heading_deg) from its agent
        self.desired_subscribers = {}

        self.map_pub = rospy.Publisher(topics.VIZ_MAP, MarkerArray, queue_size=1, latch=True)
        self.tower_pub = rospy.Publisher(topics.VIZ_WATCHTOWERS, MarkerArray, queue_size=1,
                                         latch=True)
        self.view_pub = rospy.Publisher(topics.VIZ_WATCHTOWER_VIEWS, MarkerArray,
                                        queue_size=1, latch=True)
        self.bot_pub = rospy.Publisher(topics.VIZ_BOTS, MarkerArray, queue_size=1, latch=True)
        self.rescue_pub = rospy.Publisher(topics.VIZ_RESCUES, MarkerArray, queue_size=1,
                                          latch=True)
        self._publish(self.map_pub, viz.map_markers(self.city_map))
        self._publish(self.tower_pub, viz.watchtower_markers(self.towers))
        self._publish(self.view_pub, viz.watchtower_view_markers(
            self.towers, viz.map_area(self.city_map)))
        self._publish(self.bot_pub, [viz.delete_all()])
        self._publish(self.rescue_pub, [viz.delete_all()])
        rospy.Subscriber(topics.RESCUE_STATUS, BotStatusArray, self._on_status, queue_size=1)
        rospy.Subscriber(topics.SIMPLE_LOC_BOTS, Float64MultiArray, self._on_pose, queue_size=50)
        rospy.Timer(rospy.Duration(1.0 / settings.publish_rate), self._on_timer)
        rospy.loginfo("rescue_viz: map %s (%d x %d tiles), %d watchtowers", map_path,
                      self.city_map.width, self.city_map.height, len(self.towers))

    def _load_towers(self, path):
        if not path:
            package = rospkg.RosPack().get_path("city_rescue")
            path = os.path.join(package, "config", "watchtowers", self.city_map.name + ".yaml")
            if not os.path.exists(path):
                rospy.logwarn("rescue_viz: no watchtower file %s: showing no towers", path)
                return []
        try:
            return list(load_watchtowers(path))
        except WatchtowerConfigError as error:
            rospy.logfatal("rescue_viz: %s", error)
            raise SystemExit(1)

    def _publish(self, publisher, specs):
        publisher.publish(marker_array(specs, self.frame_id))

    def _on_status(self, message):
        with self.lock:
            previous = {bot.bot_number: bot for bot in self.bots}
            self.bots = []
            for status in message.bots:
                bot = to_bot_state(status)
                number, stamp = bot.bot_number, status.header.stamp.to_sec()
                kept = previous.get(number)
                if kept is not None and kept.pose_valid and self.pose_stamps.get(number, 0.0) > stamp:
                    bot.x, bot.y, bot.heading_deg, bot.pose_valid = (
                        kept.x, kept.y, kept.heading_deg, True)   # /simple_loc_bots is newer
                elif bot.pose_valid:
                    self.pose_stamps[number] = stamp
                self.bots.append(bot)
            self.trails.update(self.bots, rospy.get_time())
            self.changed = True
            in_rescue = [(bot.bot_number, bot.veh) for bot in self.bots if bot.in_rescue]
        for number, veh in in_rescue:
            if number not in self.desired_subscribers:
                self.desired_subscribers[number] = rospy.Subscriber(
                    topics.desired_pose(veh), Pose2DStamped,
                    self._on_desired_pose, callback_args=number, queue_size=1)

    def _on_pose(self, message):
        """[bot, x, y, heading_deg, secs, nsecs] from simple_localization."""
        data = message.data
        if len(data) < 6 or not all(math.isfinite(v) for v in data[:6]):
            rospy.logwarn_throttle(10.0, "rescue_viz: malformed /simple_loc_bots %r dropped",
                                   list(data))
            return
        stamp = data[4] + 1e-9 * data[5]
        with self.lock:
            for bot in self.bots:
                if bot.bot_number == int(data[0]) and \
                        stamp > self.pose_stamps.get(bot.bot_number, 0.0):
                    self.pose_stamps[bot.bot_number] = stamp
                    bot.x, bot.y, bot.heading_deg = data[1], data[2], data[3]
                    bot.pose_valid = True
                    self.trails.update([bot], rospy.get_time())
                    self.changed = True

    def _on_desired_pose(self, message, bot_number):
        if not all(math.isfinite(v) for v in (message.x, message.y, message.theta)):
            rospy.logwarn_throttle(10.0, "rescue_viz: non-finite desired pose for bot %d dropped",
                                   bot_number)
            return
        with self.lock:
            self.agent_desired[bot_number] = (message.x, message.y, math.degrees(message.theta))
            self.changed = True

    def _desired_poses(self):
        poses = {}
        for bot in self.bots:
            if not bot.in_rescue:
                self.agent_desired.pop(bot.bot_number, None)
            elif bot.bot_number in self.agent_desired:
                poses[bot.bot_number] = self.agent_desired[bot.bot_number]
            elif self.desired_from_map and bot.pose_valid:
                pose = viz.map_desired_pose(self.city_map, bot)
                if pose is not None:
                    poses[bot.bot_number] = pose
        return poses

    def _on_timer(self, _event):
        with self.lock:
            if not self.changed:
                return
            self.changed = False
            bots = viz.bot_markers(self.bots, rospy.Time.now().to_sec())
            rescues = viz.rescue_markers(self.bots, self.trails, self._desired_poses())
        self._publish(self.bot_pub, bots)
        self._publish(self.rescue_pub, rescues)


def main():
    rospy.init_node("rescue_viz")
    RescueVizNode()
    rospy.spin()

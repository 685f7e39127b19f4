"""Simulated watchtowers and cslam: the localization inputs of a lab, made from /sim/ground_truth.

Publishes what a real autolab's server receives (city_rescue.sim.tower_observer and
cslam_emulator do the maths):
- /<tower>/apriltag_detector_node/detections (AprilTagDetectionArray, one message per tower
  frame, as a 2020+ tower sends it; frame_id = tower hostname, stamp = image time, transform =
  T_cam_tag in the AprilTag C library's tag frame: x right, y down, z into the tag; a roof
  tag's z points down, its x to the bot's right, its top forward:
  city_rescue.localization.bot_pose.TagMount's default mount), 0.15 to 0.25 s after the
  image time, 15 to 20 Hz per tower, when ~publish_detection_arrays;
- /poses_acquisition/poses (AprilTagExtended, the 2019 stream: the same detections one message
  per tag) when ~publish_tag_messages; the localizer takes either (a copy on both is dropped);
  neither of these two when ~publish_detections is false (the rendered cameras and the
  AprilTag processor of watchtower_cameras.launch publish them instead);
- /cslam_markers (MarkerArray, frame map): ns `watchtowers` id = tower number with the
  tower's camera optical frame pose as cslam estimated it (a few cm / deg off), ns
  `duckiebots` id = bot number with the latest optimised, 2 to 4 s stale bot pose;
- /tf_static map -> <tower>/camera_optical_frame: the lab's calibration of its towers (the true
  poses plus the seeded ~calibration_error, as scripts/calibrate_towers publishes a real one),
  which simple_localization prefers to its watchtower file, when ~publish_calibration.
Bots whose ground-truth fault is `hide` are seen by no tower and by no cslam.
"""
import threading
from dataclasses import dataclass

import rospy
import tf2_ros
from geometry_msgs.msg import Quaternion, Vector3
from std_msgs.msg import Header, Time
from visualization_msgs.msg import Marker, MarkerArray

from city_rescue.common.city_map import CityMap, MapError
from city_rescue.common.duckiebot_body import BOT_LENGTH
from city_rescue.msg import AprilTagDetection, AprilTagDetectionArray, AprilTagExtended, SimGroundTruth
from city_rescue.common.pose_math import matrix_to_quaternion, yaw_quaternion
from city_rescue.sim.cslam_emulator import CslamEmulator, CslamParams
from city_rescue.sim.tower_observer import ObserverParams, TowerObserver
from city_rescue.common.watchtowers import WatchtowerConfigError, load_watchtowers
from city_rescue.localization.tag_mapping import TagMappingError, load_tag_mapping
from city_rescue.ros.conversions import fill_tag_detection, tower_transform
from city_rescue.common import topics
from city_rescue.common.params import param
from city_rescue.ros.params import private_params
from city_rescue.ros.profiling import profile_threads
from city_rescue.sim.calibration_error import CalibrationError, miscalibrated

HIDDEN_FAULT = "hide"


@dataclass(frozen=True)
class SimWatchtowersSettings:
    """sim_watchtowers' private parameters (config/sim_watchtowers.yaml; the files and the seed
    from the launch file)."""
    watchtowers_file: str = ""           # config/watchtowers/<map>.yaml (required)
    map_file: str = ""                   # its floor tags, with floor_tags
    seed: int = 0
    publish_detections: bool = True
    publish_detection_arrays: bool = True
    publish_tag_messages: bool = False
    marker_rate_hz: float = param(10.0, low=0.0, low_open=True)
    delivery_rate_hz: float = param(100.0, low=0.0, low_open=True)
    floor_tags: bool = True              # the map's floor tags in the same frames (a real lab's stream)
    tag_database: str = ""               # each bot's tag and mount (config/sim_fleet.yaml); "": tag 399+N, DB19
    observer: ObserverParams = ObserverParams(floor_model="linear")   # the lab's floor tags cheap (ObserverParams'
    # own default, ippe, is bench_localization_lab's)
    cslam: CslamParams = CslamParams()
    publish_calibration: bool = True     # the towers' calibration (true poses + calibration_error) on TF
    calibration_error: CalibrationError = CalibrationError()


class SimWatchtowersNode:
    def __init__(self):
        settings = private_params(SimWatchtowersSettings)
        path = settings.watchtowers_file
        if not path:
            rospy.logfatal("sim_watchtowers: ~watchtowers_file is not set (config/watchtowers/<map>.yaml)")
            raise SystemExit(1)
        try:
            self.towers = load_watchtowers(path)
        except WatchtowerConfigError as error:
            rospy.logfatal("sim_watchtowers: %s", error)
            raise SystemExit(1)
        self.observer_params = settings.observer
        self.cslam_params = settings.cslam
        self.seed = settings.seed
        try:
            self.fleet = load_tag_mapping(settings.tag_database)
        except TagMappingError as error:
            rospy.logfatal("sim_watchtowers: %s", error)
            raise SystemExit(1)
        self.floor_tags = []
        if settings.floor_tags and settings.map_file:
            try:
                self.floor_tags = CityMap.load(settings.map_file).floor_tags
            except MapError as error:
                rospy.logfatal("sim_watchtowers: %s", error)
                raise SystemExit(1)
        if settings.publish_calibration:
            # Latched: the lab server localizes with these poses however late it starts.
            self.tf_broadcaster = tf2_ros.StaticTransformBroadcaster()
            stamp = rospy.Time.now()
            self.tf_broadcaster.sendTransform([
                tower_transform(tower, tower.map_from_camera, stamp)
                for tower in miscalibrated(self.towers, settings.calibration_error, self.seed)])
        self.publish_detections = settings.publish_detections
        self.publish_arrays = self.publish_detections and settings.publish_detection_arrays
        self.publish_tags = self.publish_detections and settings.publish_tag_messages
        self.observer = None
        self.cslam = None
        self.lock = threading.Lock()   # truth callback and delivery timer share the observer
        self.pose_pub = None
        if self.publish_tags:
            self.pose_pub = rospy.Publisher(topics.TAG_DETECTIONS, AprilTagExtended, queue_size=200)
        self.array_pubs = {}
        if self.publish_arrays:
            for tower in self.towers:
                self.array_pubs[tower.name] = rospy.Publisher(
                    topics.tower_detections(tower.name), AprilTagDetectionArray,
                    queue_size=20)
        self.marker_pub = rospy.Publisher(topics.CSLAM_MARKERS, MarkerArray, queue_size=2)
        # Every snapshot, in order (a queue of one would drop them by wall-clock luck and change
        # the seeded noise sequence with the machine's load); 20 = 1 s of truth at 20 Hz.
        # city_sim waits for this before its next truth: a fast run cannot outpace the towers.
        self.done_pub = rospy.Publisher(topics.SIM_GROUND_TRUTH_DONE, Time, queue_size=5, tcp_nodelay=True)
        rospy.Subscriber(topics.SIM_GROUND_TRUTH, SimGroundTruth, self.on_truth, queue_size=20)
        rospy.Timer(rospy.Duration(1.0 / settings.marker_rate_hz),
                    self.publish_markers)
        if self.publish_detections:
            # Ground truth comes at ~20 Hz; delivering only then would add up to 50 ms of latency.
            rospy.Timer(rospy.Duration(1.0 / settings.delivery_rate_hz),
                        self.on_delivery_tick)
        rospy.loginfo("sim_watchtowers: %d towers from %s, seed %d, %s", len(self.towers), path, self.seed,
                      "detections and cslam markers" if self.publish_detections else "cslam markers only")

    def on_truth(self, msg):
        now = msg.header.stamp.to_sec()
        bots = [(b.bot_number, b.x, b.y, b.theta) for b in msg.bots if b.fault != HIDDEN_FAULT]
        with self.lock:
            if self.cslam is None:
                # Seeds are split so cslam draws never change the tower noise sequence.
                if self.publish_detections:
                    self.observer = TowerObserver(self.towers, self.observer_params, seed=self.seed,
                                                  start_time=now, floor_tags=self.floor_tags,
                                                  fleet=self.fleet)
                self.cslam = CslamEmulator(self.towers, self.cslam_params, seed=self.seed + 1, start_time=now)
            self.cslam.step(now, bots)
            delivered = []
            if self.observer is not None:
                self.observer.capture(now, bots)
                delivered = self.observer.deliver(now)
        self.publish(delivered)
        self.done_pub.publish(Time(data=msg.header.stamp))

    def on_delivery_tick(self, _event):
        with self.lock:
            if self.observer is None:
                return
            delivered = self.observer.deliver(rospy.Time.now().to_sec())
        self.publish(delivered)

    def publish(self, delivered):
        """One AprilTagDetectionArray per tower frame (a frame's detections are delivered
        together), and with ~publish_tag_messages one AprilTagExtended per tag."""
        frames = {}
        for detection in delivered:
            frames.setdefault((detection.tower, detection.stamp), []).append(detection)
        for (tower, stamp), detections in frames.items():
            header = Header(stamp=rospy.Time.from_sec(stamp), frame_id=tower)
            if self.pose_pub is not None:
                for detection in detections:
                    tag = fill_tag_detection(AprilTagExtended(), detection)
                    tag.header = header
                    self.pose_pub.publish(tag)
            if tower in self.array_pubs:
                self.array_pubs[tower].publish(AprilTagDetectionArray(
                    header=header, detections=[fill_tag_detection(AprilTagDetection(), d) for d in detections]))

    def publish_markers(self, _event):
        with self.lock:
            if self.cslam is None:
                return
            towers, bots = list(self.cslam.towers), list(self.cslam.bots)
        stamp = rospy.Time.now()
        markers = MarkerArray()
        for tower in towers:
            marker = self._marker("watchtowers", tower.number, stamp, Marker.CUBE, (0.06, 0.06, 0.06),
                                  (0.9, 0.8, 0.1))
            marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = tower.position
            marker.pose.orientation = Quaternion(*matrix_to_quaternion(tower.rotation))
            markers.markers.append(marker)
        for bot in bots:
            marker = self._marker("duckiebots", bot.bot_number, rospy.Time.from_sec(bot.stamp), Marker.ARROW,
                                  (BOT_LENGTH, 0.05, 0.05), (0.2, 0.4, 1.0))
            marker.pose.position.x, marker.pose.position.y = bot.x, bot.y
            marker.pose.orientation = Quaternion(*yaw_quaternion(bot.theta))
            markers.markers.append(marker)
        self.marker_pub.publish(markers)

    @staticmethod
    def _marker(namespace, number, stamp, kind, scale, colour):
        marker = Marker()
        marker.header.frame_id = "map"
        marker.header.stamp = stamp
        marker.ns = namespace
        marker.id = number
        marker.type = kind
        marker.action = Marker.ADD
        marker.scale = Vector3(*scale)
        marker.color.r, marker.color.g, marker.color.b = colour
        marker.color.a = 1.0
        return marker


def main():
    profile_threads("sim_watchtowers")
    rospy.init_node("sim_watchtowers")
    SimWatchtowersNode()
    rospy.spin()

"""simple_localization (/simple_localization/loc_node): bot poses from watchtower tag detections.

Inputs: /poses_acquisition/poses (AprilTagExtended, frame_id = tower), per tower
/<tower>/apriltag_detector_node/detections (AprilTagDetectionArray), /cslam_markers
(tower poses of last resort, bot poses for the offset calibration), /tf_static (tower
poses). Outputs per estimator output, stamped with the image time: /simple_loc_bots
[bot, x, y, heading_deg, secs, nsecs] (and those of one frame together on
/simple_loc_bots_batch), /<veh>/simple_loc/pose, /<veh>/simple_loc/pose2d,
/<veh>/simple_loc/velocity (TwistStamped, map frame; estimator kalman only),
TF map -> <veh>/simple_loc, /simple_loc markers. The maths is city_rescue.localization.localizer;
a detection that arrives on both tag inputs is processed once there.
"""
import json
import math
import os
import threading
import time
from dataclasses import dataclass

import rospkg
import rospy
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseWithCovarianceStamped, TransformStamped, TwistStamped
from std_msgs.msg import ColorRGBA, Float64MultiArray, Header, String
from std_srvs.srv import Trigger, TriggerResponse
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import Marker, MarkerArray

from city_rescue.common.city_map import CityMap, MapError
from city_rescue.localization.estimator import BotState
from city_rescue.localization.drop_log import DropLog
from city_rescue.localization.input_accounting import InputAccounting
from city_rescue.monitoring.callback_profile import Profile
from city_rescue.monitoring.input_health import from_accounting
from city_rescue.ros.conversions import diagnostic_array, simple_loc_bots_data
from city_rescue.localization.localizer import (
    MALFORMED, InputRejected, Localizer, LocalizerParams, heading_sigma)
from city_rescue.msg import AprilTagDetectionArray, AprilTagExtended, Pose2DStamped, SimpleLocBotsBatch
from city_rescue.common import topics
from city_rescue.common.naming import tower_name, tower_number
from city_rescue.common.params import param
from city_rescue.common.pose import Pose2D
from city_rescue.localization.offset_calibration import OffsetFileError, load_offsets, save_offsets
from city_rescue.common.pose_math import (
    quaternion_to_matrix, transform_from_translation_quaternion, yaw_of, yaw_quaternion)
from city_rescue.srv import StartOffsetCalibration, StartOffsetCalibrationResponse
from city_rescue.localization.tag_mapping import TagMappingError, load_tag_mapping
from city_rescue.common.watchtowers import WatchtowerConfigError, load_watchtowers
from city_rescue.ros.params import live_params, private_params
from city_rescue.ros.profiling import profile_threads

CALIBRATING = ColorRGBA(1.0, 1.0, 0.0, 1.0)
CALIBRATED = ColorRGBA(0.0, 1.0, 0.0, 1.0)
UNCALIBRATED = ColorRGBA(0.6, 0.6, 0.6, 1.0)
MISFIT = ColorRGBA(1.0, 0.4, 0.0, 1.0)       # its floor tags disagree with its pose
BOT = ColorRGBA(1.0, 0.0, 0.0, 1.0)
TAG_TOPIC = topics.TAG_DETECTIONS
TOWER_MARKER_ID_OFFSET = 1000  # towers and bots share ns simple_loc: keep ids apart


@dataclass(frozen=True)
class NodeSettings:
    """The node's own parameters (config/simple_localization.yaml; the files from the launch
    file); the localization maths takes LocalizerParams."""
    watchtowers_file: str = ""           # empty: tower poses from TF / cslam only
    tag_mapping_file: str = ""           # empty: tag 399 + N is autobotN
    offsets_file: str = ""               # empty: $ROS_HOME/city_rescue/simple_localization_offsets.yaml
    map_file: str = ""                   # floor tags that check each tower's pose; empty: no check
    queue_size: int = param(200, low=1)
    input_stats_period: float = param(1.0, low=0.0, low_open=True)    # s
    map_frame: str = "map"
    tower_frame_format: str = "{tower}/camera_optical_frame"
    tf_dynamic: bool = False
    tf_refresh_period: float = param(1.0, low=0.0, low_open=True)     # s
    towers: tuple = ()                   # extra towers to subscribe detections of
    detections_topic_format: str = "/{tower}/apriltag_detector_node/detections"
    offset_match_window: float = param(0.25, low=0.0, low_open=True)  # s
    cslam_latency: float = param(3.0, low=0.0)                        # s
    calibration_poll_period: float = param(1.0, low=0.0, low_open=True)   # s
    tf_child_suffix: str = "simple_loc"
    publish_tf: bool = True
    publish_markers: bool = True
    tower_marker_period: float = param(1.0, low=0.0, low_open=True)   # s
    warn_period: float = param(10.0, low=0.0, low_open=True)          # s
    profile: bool = False


@dataclass(frozen=True)
class OffsetRequest:
    """The 2019 rosparam procedure of the offset calibration, read again while running."""
    measuring_offset: bool = False
    offset_tower_id: int = -1            # tower number (101, 5); -1: none
    offset_bot_id: int = param(26, low=0)


def load_or_stop(what, loader, path):
    """Load a config file; a bad one stops the node with a message naming it."""
    try:
        return loader(path)
    except (WatchtowerConfigError, TagMappingError, OffsetFileError, MapError) as error:
        rospy.logfatal("simple_localization: bad %s: %s", what, error)
        raise SystemExit(1)


class SimpleLocalizationNode:
    def __init__(self):
        self.lock = threading.Lock()
        self.calibration_lock = threading.Lock()   # param poll vs services
        settings, _request, params = private_params(NodeSettings, OffsetRequest, LocalizerParams)
        self.settings = settings
        self.map_frame = settings.map_frame
        self.tower_frame_format = settings.tower_frame_format
        self.tf_suffix = settings.tf_child_suffix
        self.publish_tf = settings.publish_tf
        self.publish_markers = settings.publish_markers
        self.cslam_latency = settings.cslam_latency
        self.match_window = settings.offset_match_window
        self.drops = DropLog(settings.warn_period, rospy.get_time, rospy.logwarn)
        rospy.Timer(rospy.Duration(self.drops.period / 2.0), self.drops.summarise)
        self.profile = Profile() if settings.profile else None

        self.towers_config = None
        if settings.watchtowers_file:
            self.towers_config = load_or_stop("watchtower config", load_watchtowers,
                                              settings.watchtowers_file)
        mapping = load_or_stop("tag mapping", load_tag_mapping, settings.tag_mapping_file)
        self.offsets_file = settings.offsets_file or os.path.join(
            rospkg.get_ros_home(), "city_rescue", "simple_localization_offsets.yaml")
        offsets = load_or_stop("offsets file", load_offsets, self.offsets_file)
        floor_tags = []
        if settings.map_file:
            floor_tags = load_or_stop("map", CityMap.load, settings.map_file).floor_tags
        self.localizer = Localizer(params, mapping, offsets, floor_tags)
        rospy.Timer(rospy.Duration(self.drops.period), self.warn_floor_misfits)
        for tower in self.towers_config or []:
            self.localizer.set_tower_pose(tower.name, "config", tower.map_from_camera)
        self.towers = [t.name for t in self.towers_config or []]
        for name in settings.towers:
            if tower_name(str(name)) != name:
                rospy.logfatal("simple_localization: ~towers: %r is not a watchtower name", name)
                raise SystemExit(1)
            if name not in self.towers:
                self.towers.append(name)
        self.unposed_towers = set()

        self.bots_pub = rospy.Publisher(topics.SIMPLE_LOC_BOTS, Float64MultiArray, queue_size=100)
        self.batch_pub = rospy.Publisher(topics.SIMPLE_LOC_BOTS_BATCH, SimpleLocBotsBatch, queue_size=100)
        self.marker_pub = rospy.Publisher(topics.LOCALIZATION_MARKERS, Marker, queue_size=100)
        # tf2_ros.TransformBroadcaster's publisher, kept to ask whether anyone listens.
        self.tf_pub = rospy.Publisher("/tf", TFMessage, queue_size=100)
        self.bot_pubs = {}
        self.last_tf_stamp = {}

        self.inputs = InputAccounting()
        self.input_stats_pub = rospy.Publisher("~input_stats", String, queue_size=1, latch=True)
        self.diagnostics_pub = rospy.Publisher(topics.DIAGNOSTICS, DiagnosticArray, queue_size=2)
        rospy.Timer(rospy.Duration(settings.input_stats_period),
                    self.publish_input_stats)
        queue = settings.queue_size
        buff = 1 << 22
        rospy.Subscriber(TAG_TOPIC, AprilTagExtended, self.on_tag,
                         queue_size=queue, buff_size=buff)
        topic_format = self.detections_topic_format = settings.detections_topic_format
        for tower in self.towers:
            rospy.Subscriber(topic_format.format(tower=tower), AprilTagDetectionArray,
                             self.on_detections, callback_args=tower, queue_size=queue,
                             buff_size=buff)
        # Always: besides tower poses, cslam gives the bot poses the offset calibration needs.
        rospy.Subscriber(topics.CSLAM_MARKERS, MarkerArray, self.on_cslam, queue_size=10)
        self.tf_buffer = None
        if "tf" in params.pose_sources:
            self.tf_buffer = tf2_ros.Buffer()
            if settings.tf_dynamic:
                self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
            else:
                rospy.Subscriber("/tf_static", TFMessage, self.on_tf_static, queue_size=100)
            rospy.Timer(rospy.Duration(settings.tf_refresh_period),
                        self.refresh_tf_poses)

        rospy.Service("~start_offset_calibration", StartOffsetCalibration, self.srv_start)
        rospy.Service("~commit_offset_calibration", Trigger, self.srv_commit)
        if self.profile is not None:
            rospy.Service("~profile_stats", Trigger, self.srv_profile)
        rospy.Timer(rospy.Duration(settings.calibration_poll_period),
                    self.poll_calibration_params)
        if self.publish_markers:
            rospy.Timer(rospy.Duration(settings.tower_marker_period),
                        self.publish_tower_markers)
        rospy.loginfo("simple_localization: mode %s (tag position %s), %d towers with a "
                      "configured pose, tags: %s, offsets: %s (%d calibrated)", params.mode,
                      self.tag_position_in_use(params), len(self.towers_config or []),
                      mapping.source, self.offsets_file, len(offsets.calibrated(params.mode)))

    @staticmethod
    def tag_position_in_use(params):
        if params.mode == "legacy":
            return "2019 planar recipe"
        return params.tag_position if params.upright else "pnp (upright is false)"

    # ------------------------------------------------------------------ detections

    def on_tag(self, msg):
        self.account(TAG_TOPIC, msg)
        self.handle(msg.header.frame_id, msg.header.stamp, (msg,))

    def on_detections(self, msg, tower):
        self.account(self.detections_topic_format.format(tower=tower), msg)
        self.handle(tower, msg.header.stamp, msg.detections)

    def account(self, topic, msg):
        header = getattr(msg, "_connection_header", None) or {}
        self.inputs.on_message(topic, header.get("callerid", ""), msg.header.seq)

    def publish_input_stats(self, _event):
        """Per input: received and lost before the callback (queue overflow: the oldest go),
        as JSON on ~input_stats, and a warning while messages are being lost."""
        report = self.inputs.report(rospy.get_time())
        self.input_stats_pub.publish(String(data=json.dumps(report, sort_keys=True)))
        self.diagnostics_pub.publish(diagnostic_array(
            from_accounting(rospy.get_name(), report), rospy.Time.now()))
        lossy = {topic: entry for topic, entry in report.items() if entry.get("lost_per_s")}
        if lossy:
            rospy.logwarn_throttle(self.drops.period, "simple_localization: overloaded, dropping the "
                                   "oldest detections: %s" % ", ".join(
                                       "%s %.0f/s of %.0f/s lost" % (topic, e["lost_per_s"],
                                                                     e["lost_per_s"] + e["received_per_s"])
                                       for topic, e in sorted(lossy.items())))

    def handle(self, frame_id, stamp, detections):
        """One frame's detections under one hold of the lock (a lock per detection had the
        towers' receive threads queueing on it), then the poses they gave published: the
        frame's batch first (the centre's input), then each pose (its cost is counted with
        the frame's first pose)."""
        with self.lock:
            results = [self._timed(self.localize, frame_id, stamp, detection) for detection in detections]
        poses = [fused for fused, _, _ in results if fused is not None]
        batch_cpu = batch_wall = 0.0
        if poses:
            _, batch_cpu, batch_wall = self._timed(self.publish_batch, poses, stamp)
        for fused, cpu, wall in results:
            if fused is not None:
                _, publish_cpu, publish_wall = self._timed(self.publish, fused, stamp)
                cpu, wall = cpu + publish_cpu + batch_cpu, wall + publish_wall + batch_wall
                batch_cpu = batch_wall = 0.0
            if self.profile is not None:
                self.profile.add(cpu, wall)

    def _timed(self, call, *args):
        """(call(*args), thread CPU s, wall s), timed only when profiling."""
        if self.profile is None:
            return call(*args), 0.0, 0.0
        cpu_start, wall_start = time.thread_time(), time.perf_counter()
        result = call(*args)
        return result, time.thread_time() - cpu_start, time.perf_counter() - wall_start

    def localize(self, frame_id, stamp, detection):
        """The fused pose a detection gives, or None (caller holds the lock)."""
        t, q = detection.transform.translation, detection.transform.rotation
        if self.localizer.is_floor_tag(detection.tag_id):
            # Most of the stream: the cheap path, no rejection built (it is only counted).
            tower = tower_name(frame_id)
            if tower is not None:
                self.localizer.floor_tag(tower, int(detection.tag_id), stamp.to_sec(), (t.x, t.y, t.z),
                                         (q.x, q.y, q.z, q.w))
                self.drops.drop("floor_tag", "")
                return None
        try:
            result = self.localizer.process(
                frame_id, detection.tag_id, stamp.to_sec(), (t.x, t.y, t.z),
                (q.x, q.y, q.z, q.w), detection.pose_error, rospy.get_time())
        except InputRejected as rejection:
            if rejection.reason == "no_tower_pose":
                self.unposed_towers.add(tower_name(frame_id))
            self.drops.drop(rejection.reason, str(rejection))
            return None
        if result.fused is None:
            self.drops.drop(result.dropped, "%s: tag %d" % (frame_id, detection.tag_id))
        return result.fused

    def publish_batch(self, poses, stamp):
        rows = []
        for fused in poses:
            rows += simple_loc_bots_data(fused.bot, Pose2D(fused.x, fused.y, fused.heading, stamp.to_sec()),
                                         stamp)
        self.batch_pub.publish(SimpleLocBotsBatch(header=Header(stamp=stamp, frame_id=self.map_frame),
                                                  rows=rows))

    def publish(self, fused, stamp):
        pose = Pose2D(fused.x, fused.y, fused.heading, stamp.to_sec())
        self.bots_pub.publish(Float64MultiArray(data=simple_loc_bots_data(fused.bot, pose, stamp)))
        veh = self.localizer.tag_mapping.name_for_number(fused.bot)
        pose_pub, pose2d_pub, velocity_pub = self.publishers_for(veh)
        header = Header(stamp=stamp, frame_id=self.map_frame)
        quaternion = yaw_quaternion(fused.heading)
        pose = PoseWithCovarianceStamped(header=header)
        pose.pose.pose.position.x, pose.pose.pose.position.y = fused.x, fused.y
        (pose.pose.pose.orientation.x, pose.pose.pose.orientation.y,
         pose.pose.pose.orientation.z, pose.pose.pose.orientation.w) = quaternion
        variance = fused.sigma ** 2
        covariance = [0.0] * 36
        covariance[0] = covariance[7] = variance
        covariance[14] = covariance[21] = covariance[28] = 1e-6   # z, roll, pitch: on the floor
        covariance[35] = heading_sigma(fused.sigma) ** 2
        pose.pose.covariance = covariance
        pose_pub.publish(pose)
        pose2d_pub.publish(Pose2DStamped(header=header, x=fused.x, y=fused.y, theta=fused.heading))
        if isinstance(fused, BotState):
            velocity = TwistStamped(header=header)
            velocity.twist.linear.x, velocity.twist.linear.y = fused.vx, fused.vy
            velocity.twist.angular.z = fused.yaw_rate
            velocity_pub.publish(velocity)
        # TF takes each frame's stamps in increasing order only: a second tower's detection of
        # the same frame, or a late one, would be TF_REPEATED_DATA (or too old) in every listener.
        # TF and the markers are built only while someone listens (neither is latched: nothing
        # is lost; the simulated lab runs without rviz).
        if self.publish_tf and stamp > self.last_tf_stamp.get(fused.bot, rospy.Time(0)):
            self.last_tf_stamp[fused.bot] = stamp
            if self.tf_pub.get_num_connections():
                transform = TransformStamped(header=header)
                transform.child_frame_id = "%s/%s" % (veh, self.tf_suffix)
                transform.transform.translation.x = fused.x
                transform.transform.translation.y = fused.y
                (transform.transform.rotation.x, transform.transform.rotation.y,
                 transform.transform.rotation.z, transform.transform.rotation.w) = quaternion
                self.tf_pub.publish(TFMessage([transform]))
        if self.publish_markers and self.marker_pub.get_num_connections():
            marker = self.marker(fused.bot, Marker.ARROW, BOT, (0.15, 0.06, 0.06), stamp)
            marker.pose.position.x, marker.pose.position.y = fused.x, fused.y
            (marker.pose.orientation.x, marker.pose.orientation.y,
             marker.pose.orientation.z, marker.pose.orientation.w) = quaternion
            self.marker_pub.publish(marker)

    def publishers_for(self, veh):
        known = self.bot_pubs.get(veh)
        if known is not None:
            return known
        with self.lock:
            if veh not in self.bot_pubs:
                # Latched: created on a bot's first pose, before anyone could connect.
                self.bot_pubs[veh] = (
                    rospy.Publisher(topics.bot_pose(veh), PoseWithCovarianceStamped,
                                    queue_size=50, latch=True),
                    rospy.Publisher(topics.bot_pose2d(veh), Pose2DStamped, queue_size=50,
                                    latch=True),
                    rospy.Publisher("/%s/simple_loc/velocity" % veh, TwistStamped, queue_size=50,
                                    latch=True))
            return self.bot_pubs[veh]

    def marker(self, marker_id, kind, colour, scale, stamp):
        marker = Marker(header=Header(stamp=stamp, frame_id=self.map_frame), ns="simple_loc",
                        id=marker_id, type=kind, action=Marker.ADD, color=colour)
        marker.scale.x, marker.scale.y, marker.scale.z = scale
        marker.pose.orientation.w = 1.0
        return marker

    # ------------------------------------------------------------------ tower poses

    def tower_for_number(self, number):
        tower = self.towers_config.by_number(number) if self.towers_config else None
        return tower.name if tower else "watchtower%02d" % int(number)

    def on_cslam(self, msg):
        now = rospy.get_time()
        for marker in msg.markers:
            if marker.action not in (Marker.ADD, Marker.MODIFY):
                continue
            p, q = marker.pose.position, marker.pose.orientation
            try:
                if marker.ns == "watchtowers":
                    with self.lock:
                        self.localizer.set_cslam_tower_pose(self.tower_for_number(marker.id),
                                                            (p.x, p.y, p.z), (q.x, q.y, q.z, q.w))
                elif marker.ns == "duckiebots":
                    stamp = (marker.header.stamp.to_sec() if not marker.header.stamp.is_zero()
                             else now - self.cslam_latency)
                    heading = yaw_of(quaternion_to_matrix((q.x, q.y, q.z, q.w)))
                    with self.lock:
                        self.localizer.add_reference(marker.id, stamp, p.x, p.y, heading)
            except ValueError as error:
                self.drops.drop("bad_transform", "/cslam_markers %s %d: %s"
                                % (marker.ns, marker.id, error))

    def on_tf_static(self, msg):
        """Static tower poses are used at once (the refresh timer only notices removals)."""
        for transform in msg.transforms:
            self.tf_buffer.set_transform_static(transform, "simple_localization")
        self.refresh_tf_poses()

    def refresh_tf_poses(self, _event=None):
        with self.lock:
            towers = set(self.towers) | set(self.localizer.known_towers()) | self.unposed_towers
        for tower in sorted(towers):
            frame = self.tower_frame_format.format(tower=tower)
            try:
                stamped = self.tf_buffer.lookup_transform(self.map_frame, frame, rospy.Time(0))
                t, q = stamped.transform.translation, stamped.transform.rotation
                transform = transform_from_translation_quaternion(
                    (t.x, t.y, t.z), (q.x, q.y, q.z, q.w))
            except (tf2_ros.LookupException, tf2_ros.ConnectivityException,
                    tf2_ros.ExtrapolationException):
                with self.lock:
                    self.localizer.forget_tower_pose(tower, "tf")
                continue
            except ValueError as error:
                self.drops.drop("bad_transform", "TF %s -> %s: %s" % (self.map_frame, frame, error))
                continue
            with self.lock:
                self.localizer.set_tower_pose(tower, "tf", transform)

    def warn_floor_misfits(self, _event=None):
        """Towers whose floor tags (the map's) disagree with their pose: drifted or bumped."""
        with self.lock:
            check = self.localizer.floor_check
            misfits = [(t, check.misfit(t)) for t in self.localizer.known_towers()
                       if check.disagrees(t)]
        for tower, misfit in misfits:
            rospy.logwarn("simple_localization: %s sees the map's floor tags %.1f cm (median) from "
                          "where the map has them: its pose (calibration) is off, its bot poses "
                          "too; recalibrate it (scripts/calibrate_towers)", tower, 100.0 * misfit)

    def publish_tower_markers(self, _event):
        stamp = rospy.Time.now()
        with self.lock:
            measuring = self.localizer.measurement.tower if self.localizer.measurement else None
            towers = [(t, self.localizer.tower_pose(t), self.localizer.is_calibrated(t),
                       self.localizer.publishes(t), self.localizer.floor_check.disagrees(t))
                      for t in self.localizer.known_towers()]
        for tower, pose, calibrated, publishes, misfit in towers:
            number = tower_number(tower)
            colour = (CALIBRATING if tower == measuring else MISFIT if misfit
                      else CALIBRATED if calibrated else UNCALIBRATED)
            marker = self.marker(TOWER_MARKER_ID_OFFSET + number, Marker.CUBE, colour,
                                 (0.1, 0.1, 0.1), stamp)
            if tower != measuring and not publishes:
                marker.action = Marker.DELETE   # as 2019: unused towers are not shown
            marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = \
                pose.map_from_camera[:3, 3]
            self.marker_pub.publish(marker)

    # ------------------------------------------------------------------ offset calibration

    def poll_calibration_params(self, _event=None):
        """The 2019 rosparam procedure: ~measuring_offset, ~offset_tower_id, ~offset_bot_id."""
        with self.calibration_lock:
            self._apply_calibration_params()

    def _apply_calibration_params(self):
        request = live_params(OffsetRequest)
        if request is None:
            return
        measuring, tower_id, bot = request.measuring_offset, request.offset_tower_id, request.offset_bot_id
        with self.lock:
            current = self.localizer.measurement
            running = (current.tower, current.bot) if current else None
        if measuring and tower_id >= 0:
            wanted = (self.tower_for_number(tower_id), bot)
            if running != wanted:
                if running:
                    self.commit()
                with self.lock:
                    self.localizer.start_measurement(wanted[0], bot, self.match_window)
                rospy.loginfo("simple_localization: measuring the offset of %s with %s",
                              wanted[0], self.localizer.tag_mapping.name_for_number(bot))
        elif running:
            self.commit()
            rospy.set_param("~offset_tower_id", -1)

    def commit(self):
        with self.lock:
            measurement = self.localizer.measurement
            offset = self.localizer.commit_measurement()
        if measurement is None:
            return False, "no offset measurement running"
        if offset is None:
            message = ("no cslam pose of %s was paired with an estimate of %s: nothing stored"
                       % (self.localizer.tag_mapping.name_for_number(measurement.bot), measurement.tower))
            rospy.logwarn("simple_localization: %s", message)
            return False, message
        try:
            save_offsets(self.localizer.offsets, self.offsets_file)
            saved = "saved to %s" % self.offsets_file
        except OSError as error:
            saved = "NOT saved (%s)" % error
            rospy.logerr("simple_localization: offsets %s", saved)
        message = ("offset of %s: dx %.3f m, dy %.3f m, dtheta %.1f deg from %d pairs, %s"
                   % (measurement.tower, offset.dx, offset.dy, math.degrees(offset.dtheta),
                      offset.samples, saved))
        rospy.loginfo("simple_localization: %s", message)
        return True, message

    def srv_start(self, request):
        text = request.tower.strip()
        if text.isdigit():
            tower_id = int(text)
        elif tower_name(text) == text:
            tower_id = tower_number(text)
        else:
            return StartOffsetCalibrationResponse(False, "%r is not a watchtower" % text)
        if request.bot > 0:
            rospy.set_param("~offset_bot_id", int(request.bot))
        with self.calibration_lock:
            rospy.set_param("~offset_tower_id", tower_id)
            rospy.set_param("~measuring_offset", True)
            self._apply_calibration_params()
        with self.lock:
            measurement = self.localizer.measurement
        return StartOffsetCalibrationResponse(True, "measuring %s with %s" % (
            measurement.tower, self.localizer.tag_mapping.name_for_number(measurement.bot)))

    def srv_commit(self, _request):
        with self.calibration_lock:
            rospy.set_param("~measuring_offset", False)
            rospy.set_param("~offset_tower_id", -1)
            success, message = self.commit()
        return TriggerResponse(success, message)

    def srv_profile(self, _request):
        summary = self.profile.summary()
        summary["dropped"] = dict(self.drops.counts)
        return TriggerResponse(True, json.dumps(summary))


def main():
    profile_threads("loc_node")
    rospy.init_node("loc_node")
    SimpleLocalizationNode()
    rospy.spin()

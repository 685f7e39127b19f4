"""apriltag_processor: the server-side AprilTag detector of a lab, one tower image at a time.

For each tower (~towers: 'all' towers of ~watchtowers_file, or a list of hostnames) it
subscribes /<tower>/camera_node/image/compressed and .../camera_info, runs
city_rescue.cameras.apriltag_pipeline (decode, rectify, detect with python3-apriltag, IPPE_SQUARE
PnP) and publishes, for an image with tags:
- /poses_acquisition/poses: one AprilTagExtended per tag (frame_id = tower hostname,
  stamp = image stamp, transform = tag pose in the camera optical frame, AprilTag
  library tag frame: x right, y down, z into the tag);
- /<tower>/apriltag_detector_node/detections: AprilTagDetectionArray of the frame.
An image without tags publishes nothing; an undecodable image or one without a
camera_info is dropped with a throttled warning.
"""
import threading

import rospy
from sensor_msgs.msg import CameraInfo, CompressedImage

from city_rescue.cameras.apriltag_pipeline import (AprilTagPipeline, camera_for_image, camera_from_info,
                                           decode_image, pipeline_settings)
from city_rescue.cameras.camera_render import select_towers
from city_rescue.msg import AprilTagDetection, AprilTagDetectionArray, AprilTagExtended
from city_rescue.common.naming import tower_name
from city_rescue.common.watchtowers import WatchtowerConfigError, load_watchtowers
from city_rescue.ros.conversions import fill_tag_detection
from city_rescue.common import topics
from city_rescue.cameras.cameras_config import CamerasSettings
from city_rescue.ros.params import private_params


class TowerProcessor:
    """One tower's subscriptions and pipeline (rebuilt when its camera_info changes)."""

    def __init__(self, name, settings, pose_pub):
        self.name = name
        self.settings = settings
        self.pose_pub = pose_pub
        self.pipeline = None
        self.info_camera = None   # camera_info's model (the pipeline's may be rescaled)
        self.lock = threading.Lock()
        self.array_pub = rospy.Publisher(topics.tower_detections(name),
                                         AprilTagDetectionArray, queue_size=5)
        rospy.Subscriber(topics.camera_info(name), CameraInfo, self.on_info,
                         queue_size=1)
        rospy.Subscriber(topics.camera_image(name), CompressedImage,
                         self.on_image, queue_size=1, buff_size=2 ** 24)

    def on_info(self, msg):
        try:
            camera = camera_from_info(msg.width, msg.height, msg.K, msg.D, msg.distortion_model)
        except ValueError as error:
            rospy.logwarn_throttle(10.0, "apriltag_processor: %s: camera_info dropped: %s"
                                   % (self.name, error))
            return
        with self.lock:
            if self.info_camera != camera:
                self.info_camera = camera
                self.pipeline = AprilTagPipeline(camera, **self.settings)

    def rescaled(self, pipeline, image):
        """A pipeline for an image whose size differs from camera_info's: K scaled when the
        aspect ratio is the same (a calibration at 640 x 480 for 1296 x 972 images), else
        None (dropped)."""
        height, width = image.shape[:2]
        camera = self.info_camera
        scaled = camera_for_image(camera, width, height)
        if scaled is None:
            rospy.logwarn_throttle(5.0, "apriltag_processor: %s: %dx%d image but camera_info is "
                                   "%dx%d, dropped" % (self.name, width, height, camera.width,
                                                       camera.height))
            return None
        rospy.logwarn_throttle(60.0, "apriltag_processor: %s: %dx%d images, camera_info %dx%d: "
                               "K scaled to the image size" % (self.name, width, height,
                                                              camera.width, camera.height))
        with self.lock:
            if self.pipeline is pipeline:
                self.pipeline = AprilTagPipeline(scaled, **self.settings)
            return self.pipeline

    def on_image(self, msg):
        with self.lock:
            pipeline = self.pipeline
        if pipeline is None:
            rospy.logwarn_throttle(10.0, "apriltag_processor: %s: image before any camera_info, "
                                   "dropped" % self.name)
            return
        image = decode_image(msg.data)
        if image is None:
            rospy.logwarn_throttle(5.0, "apriltag_processor: %s: undecodable %r image dropped"
                                   % (self.name, msg.format))
            return
        if not pipeline.fits(image):
            pipeline = self.rescaled(pipeline, image)
            if pipeline is None:
                return
        detections = pipeline.process(image)
        if not detections:
            return
        array = AprilTagDetectionArray()
        array.header.stamp = msg.header.stamp
        array.header.frame_id = self.name
        for detection in detections:
            tag = fill_tag_detection(AprilTagExtended(), detection, detection.camera_from_tag)
            tag.header = array.header
            self.pose_pub.publish(tag)
            array.detections.append(fill_tag_detection(AprilTagDetection(), detection,
                                                         detection.camera_from_tag))
        self.array_pub.publish(array)


def tower_names(config):
    """~towers as hostnames: selected from ~watchtowers_file when given (names, numbers or
    'all'), else the hostnames listed in ~towers (a real lab without a tower file)."""
    selection = config.towers
    if config.watchtowers_file:
        return [tower.name for tower in select_towers(load_watchtowers(config.watchtowers_file), selection)]
    items = selection if isinstance(selection, list) else str(selection).replace(",", " ").split()
    names = [tower_name(str(item)) for item in items]
    if not names or None in names:
        raise ValueError("~towers %r: without ~watchtowers_file list the tower hostnames"
                         % selection)
    return names


def main():
    rospy.init_node("apriltag_processor")
    config = private_params(CamerasSettings)
    try:
        settings = pipeline_settings(config.processor)
        settings["options"].make()   # an unknown family stops the node here, not per image
        names = tower_names(config)
    except (WatchtowerConfigError, ValueError, TypeError, RuntimeError) as error:
        rospy.logfatal("apriltag_processor: bad configuration: %s", error)
        raise SystemExit(1)
    pose_pub = rospy.Publisher(topics.TAG_DETECTIONS, AprilTagExtended, queue_size=200)
    processors = [TowerProcessor(name, settings, pose_pub) for name in names]
    rospy.loginfo("apriltag_processor: towers %s", ", ".join(names))
    rospy.spin()

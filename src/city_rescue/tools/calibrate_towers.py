"""calibrate_towers: each watchtower's map pose from the ground tags in its images.

Subscribes /<tower>/camera_node/image/compressed and camera_info of the selected towers
(~towers, default all of ~watchtowers_file), detects tags with the same pipeline as the
apriltag_processor, averages each ground tag's corners over ~calibration/frames images
and solves one PnP per tower against the tags' poses in ~map
(city_rescue.cameras.tower_calibration). Then it
- writes the calibrated tower file (format of config/watchtowers/<map>.yaml) to ~output,
  which is required and must not be ~watchtowers_file itself unless ~overwrite is true;
- publishes map -> <tower>/camera_optical_frame as static TF for every calibrated tower,
  and keeps running so that the latched transforms stay available.
A tower with fewer than ~calibration/min_tags ground tags keeps its configured pose.
"""
import os
import threading
import time

import rospy
import tf2_ros
from sensor_msgs.msg import CameraInfo, CompressedImage

from city_rescue.cameras.apriltag_pipeline import (AprilTagPipeline, camera_from_info, decode_image,
                                           pipeline_settings)
from city_rescue.cameras.camera_render import select_towers
from city_rescue.common.city_map import CityMap, MapError
from city_rescue.cameras.tower_calibration import GroundTagAccumulator, calibrated_config, config_yaml
from city_rescue.common.watchtowers import WatchtowerConfigError, load_watchtowers
from city_rescue.common import topics
from city_rescue.cameras.cameras_config import CamerasSettings
from city_rescue.ros.conversions import tower_transform
from city_rescue.ros.params import private_params


class TowerCollector:
    """Frames of one tower until it has enough."""

    def __init__(self, tower, city, settings, frames):
        self.tower = tower
        self.settings = settings
        self.frames = frames
        self.accumulator = GroundTagAccumulator(city.floor_tags, settings["tag_size"])
        self.pipeline = None
        self.lock = threading.Lock()
        self.info_sub = rospy.Subscriber(topics.camera_info(tower.name), CameraInfo,
                                         self.on_info, queue_size=1)
        self.image_sub = rospy.Subscriber(topics.camera_image(tower.name),
                                          CompressedImage, self.on_image, queue_size=1,
                                          buff_size=2 ** 24)

    @property
    def done(self):
        return self.accumulator.frames >= self.frames

    def on_info(self, msg):
        try:
            camera = camera_from_info(msg.width, msg.height, msg.K, msg.D, msg.distortion_model)
        except ValueError as error:
            rospy.logwarn_throttle(10.0, "calibrate_towers: %s: camera_info dropped: %s"
                                   % (self.tower.name, error))
            return
        with self.lock:
            if self.pipeline is None or self.pipeline.camera != camera:
                self.pipeline = AprilTagPipeline(camera, **self.settings)

    def on_image(self, msg):
        with self.lock:
            if self.pipeline is None or self.done:
                return
            image = decode_image(msg.data)
            if image is None or not self.pipeline.fits(image):
                rospy.logwarn_throttle(5.0, "calibrate_towers: %s: unusable image dropped"
                                       % self.tower.name)
                return
            self.accumulator.add(self.pipeline.process(image))

    def stop(self):
        self.info_sub.unregister()
        self.image_sub.unregister()


def main():
    rospy.init_node("calibrate_towers")
    config = private_params(CamerasSettings)
    towers_file, output, section = config.watchtowers_file, config.output, config.calibration
    try:
        if not output:
            raise ValueError("~output (path of the calibrated tower file) is required")
        if os.path.exists(output) and os.path.samefile(output, towers_file) and not config.overwrite:
            raise ValueError("~output %s is the shipped tower file; set ~overwrite to replace it"
                             % output)
        base = load_watchtowers(towers_file)
        city = CityMap.load(config.map)
        towers = select_towers(base, config.towers)
        settings = pipeline_settings(config.processor)
        settings["options"].make()
    except (WatchtowerConfigError, MapError, ValueError, TypeError, RuntimeError) as error:
        rospy.logfatal("calibrate_towers: %s", error)
        raise SystemExit(1)
    frames, min_tags = section.frames, section.min_tags
    collectors = [TowerCollector(tower, city, settings, frames) for tower in towers]
    rospy.loginfo("calibrate_towers: %d towers, %d frames each", len(collectors), frames)
    # Under /use_sim_time the clock reads zero until /clock arrives: a deadline taken then
    # would be long past at the first tick.
    while not rospy.is_shutdown() and rospy.Time.now().is_zero():
        time.sleep(0.05)
    deadline = rospy.Time.now() + rospy.Duration(section.timeout)
    rate = rospy.Rate(10.0)
    while not rospy.is_shutdown() and rospy.Time.now() < deadline:
        if all(collector.done for collector in collectors):
            break
        rate.sleep()
    if rospy.is_shutdown():
        return
    estimates = {}
    for collector in collectors:
        collector.stop()
        focal = collector.pipeline.camera.matrix[0, 0] if collector.pipeline else 1.0
        estimate = collector.accumulator.estimate(focal_px=focal, min_tags=min_tags)
        if estimate is None:
            rospy.logwarn("calibrate_towers: %s: %d frames, ground tags %s: not calibrated",
                          collector.tower.name, collector.accumulator.frames,
                          collector.accumulator.tag_ids)
            continue
        estimates[collector.tower.name] = estimate
        position = estimate.map_from_camera[:3, 3]
        rospy.loginfo("calibrate_towers: %s from tags %s over %d frames: (%.3f, %.3f, %.3f) m, "
                      "rms %.2f px", collector.tower.name, estimate.tag_ids, estimate.frames,
                      position[0], position[1], position[2], estimate.rms_px)
    config = calibrated_config(base, estimates)
    with open(output, "w") as stream:
        stream.write(config_yaml(config, estimates))
    broadcaster = tf2_ros.StaticTransformBroadcaster()
    stamp = rospy.Time.now()
    broadcaster.sendTransform([tower_transform(config.get(name), estimate.map_from_camera, stamp)
                               for name, estimate in estimates.items()])
    rospy.loginfo("calibrate_towers: %d of %d towers calibrated, written to %s",
                  len(estimates), len(collectors), output)
    rospy.spin()

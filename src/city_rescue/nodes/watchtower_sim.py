"""watchtower_sim: rendered camera images of simulated watchtowers, from /sim/ground_truth.

For each selected tower (~towers: 'all' or a list) it renders, ~sim/fps times a second,
the tower's grayscale view of the floor, the ground tags and every bot's roof tag at
the latest ground truth (city_rescue.cameras.camera_render), and publishes
/<tower>/camera_node/image/compressed (jpeg or png) and /<tower>/camera_node/camera_info,
both stamped with the ground-truth time the frame shows (the image time).
A tower that sees no bot sends frames at ~sim/static_fps only (the 2019 bridge forwarded
nothing while the image did not change), which keeps a 17-tower lab affordable.
Bots whose fault is `hide` have their tag covered: they are drawn without it.
"""
from dataclasses import replace

import cv2
import numpy as np
import rospy
from sensor_msgs.msg import CameraInfo, CompressedImage

from city_rescue.cameras.camera_render import FloorTexture, TowerRenderer, select_towers
from city_rescue.cameras.cameras_config import CamerasSettings
from city_rescue.common.city_map import CityMap, MapError
from city_rescue.msg import SimGroundTruth
from city_rescue.common.naming import tag_for_bot
from city_rescue.common.watchtowers import WatchtowerConfigError, load_watchtowers
from city_rescue.common import topics
from city_rescue.ros.params import private_params

HIDDEN_FAULT = "hide"


def camera_info_message(camera, frame_id):
    info = CameraInfo()
    info.header.frame_id = frame_id
    info.width, info.height = camera.width, camera.height
    info.distortion_model = "plumb_bob"
    info.D = list(camera.D)
    info.K = list(camera.K)
    info.R = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    k = camera.matrix
    info.P = [k[0, 0], 0.0, k[0, 2], 0.0, 0.0, k[1, 1], k[1, 2], 0.0, 0.0, 0.0, 1.0, 0.0]
    return info


class WatchtowerSim:
    def __init__(self):
        config = private_params(CamerasSettings)
        settings = config.sim
        try:
            towers_config = load_watchtowers(config.watchtowers_file)
            city = CityMap.load(config.map)
            towers = select_towers(towers_config, config.towers)
        except (WatchtowerConfigError, MapError, ValueError) as error:
            rospy.logfatal("watchtower_sim: %s", error)
            raise SystemExit(1)
        width, height = settings.resolution
        encoding = settings.encoding
        self.extension = ".jpg" if encoding == "jpeg" else ".png"
        self.format = encoding
        self.encode_params = [cv2.IMWRITE_JPEG_QUALITY, settings.jpeg_quality] if encoding == "jpeg" else []
        self.noise_sigma = settings.noise_sigma
        self.rng = np.random.default_rng(settings.seed)
        self.static_period = rospy.Duration(1.0 / settings.static_fps) if settings.static_fps > 0 else None
        texture = FloorTexture(city)
        self.cameras = []
        self.last_sent = {}
        for tower in towers:
            tower = replace(tower, camera=tower.camera.scaled(width, height))
            self.cameras.append((
                tower.name,
                TowerRenderer(tower, city, texture),
                camera_info_message(tower.camera, tower.optical_frame),
                rospy.Publisher(topics.camera_image(tower.name), CompressedImage,
                                queue_size=1),
                rospy.Publisher(topics.camera_info(tower.name), CameraInfo,
                                queue_size=1)))
        self.truth = None
        self.rendered_stamp = None
        rospy.Subscriber(topics.SIM_GROUND_TRUTH, SimGroundTruth, self.on_truth, queue_size=1)
        rospy.Timer(rospy.Duration(1.0 / settings.fps), self.on_frame)
        rospy.loginfo("watchtower_sim: %d towers (%s) at %dx%d, %s", len(towers),
                      ", ".join(t.name for t in towers), width, height, encoding)

    def on_truth(self, msg):
        self.truth = msg

    def on_frame(self, _event):
        truth = self.truth
        if truth is None or truth.header.stamp == self.rendered_stamp:
            return
        self.rendered_stamp = truth.header.stamp
        bots = [(b.x, b.y, b.theta, None if b.fault == HIDDEN_FAULT else tag_for_bot(b.bot_number))
                for b in truth.bots]
        for name, renderer, info, image_pub, info_pub in self.cameras:
            if not self.due(name, renderer, bots, truth.header.stamp):
                continue
            self.last_sent[name] = truth.header.stamp
            frame = renderer.render(bots, self.noise_sigma, self.rng)
            ok, data = cv2.imencode(self.extension, frame, self.encode_params)
            if not ok:
                rospy.logwarn_throttle(5.0, "watchtower_sim: %s: encoding failed" % name)
                continue
            image = CompressedImage(format=self.format, data=data.tobytes())
            image.header.stamp = truth.header.stamp
            image.header.frame_id = info.header.frame_id
            info.header.stamp = truth.header.stamp
            info_pub.publish(info)
            image_pub.publish(image)

    def due(self, name, renderer, bots, stamp):
        """Every frame while a bot is in view, else one per static period (never: 0 fps)."""
        if renderer.shows_any(bots):
            return True
        last = self.last_sent.get(name)
        if self.static_period is None:
            return False
        return last is None or stamp - last >= self.static_period or stamp < last


def main():
    rospy.init_node("watchtower_sim")
    WatchtowerSim()
    rospy.spin()

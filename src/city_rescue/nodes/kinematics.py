"""kinematics_node: car command (v, omega) -> wheel duty cycles, with the robot's calibration.

Parameters: config/kinematics.yaml as private params (every key checked), overridden key by
key by the YAML file ~calibration_file (empty: no calibration file). A missing or invalid file
stops the node: a bot must not drive on a calibration nobody chose.
"""
import math
from dataclasses import dataclass

import rospy
import yaml

from city_rescue.common.params import ParamError, from_dict
from city_rescue.duckiebot.kinematics import METADATA_KEYS, KinematicsParams, inverse
from city_rescue.msg import Twist2DStamped, WheelsCmdStamped
from city_rescue.ros.params import private_params


@dataclass(frozen=True)
class KinematicsFiles:
    calibration_file: str = ""     # the robot's calibration; empty: config/kinematics.yaml alone


def load_calibration(path, base):
    """`base` overridden by the calibration file at `path`; ParamError naming the file."""
    try:
        with open(path) as stream:
            calibration = yaml.safe_load(stream) or {}
    except (OSError, yaml.YAMLError) as err:
        raise ParamError("calibration file %s: %s" % (path, err))
    return from_dict(KinematicsParams, calibration, "calibration file %s" % path, base=base,
                     ignore=METADATA_KEYS)


def load_params():
    """(params, their source): config/kinematics.yaml < the calibration file. A typo or a bad
    value in either stops the node naming the file and the key."""
    files, params = private_params(KinematicsFiles, KinematicsParams)
    if not files.calibration_file:
        return params, "no calibration file"
    try:
        return load_calibration(files.calibration_file, params), files.calibration_file
    except ParamError as err:
        rospy.logfatal("kinematics: refusing to start: %s", err)
        raise SystemExit(1)


class KinematicsNode:
    def __init__(self, params):
        self.params = params
        self.wheels_pub = rospy.Publisher("wheels_driver_node/wheels_cmd", WheelsCmdStamped, queue_size=1)
        self.cmd_sub = rospy.Subscriber("car_cmd_switch_node/cmd", Twist2DStamped, self.on_car_cmd, queue_size=1)

    def on_car_cmd(self, msg):
        if not (math.isfinite(msg.v) and math.isfinite(msg.omega)):
            rospy.logwarn_throttle(5.0, "kinematics: dropping non-finite car command v=%r omega=%r"
                                   % (msg.v, msg.omega))
            return
        wheels = WheelsCmdStamped()
        wheels.header.stamp = msg.header.stamp
        wheels.vel_left, wheels.vel_right = inverse(msg.v, msg.omega, self.params)
        self.wheels_pub.publish(wheels)


def main():
    rospy.init_node("kinematics_node")
    params, source = load_params()
    KinematicsNode(params)
    rospy.loginfo("kinematics: started (%s): gain %.3f trim %.3f baseline %.3f radius %.4f k %.1f limit %.2f",
                  source, params.gain, params.trim, params.baseline, params.radius, params.k, params.limit)
    rospy.spin()

"""kinematics_node: car command (v, omega) -> wheel duty cycles, with the robot's calibration.

Parameters: the defaults of config/kinematics.yaml as private params, overridden key by key
by the YAML file ~calibration_file (empty: no calibration file). A missing or invalid file
stops the node: a bot must not drive on a calibration nobody chose.
"""
import math
import sys

import rospy
import yaml

from city_rescue.duckiebot.kinematics import KinematicsParams, inverse
from city_rescue.msg import Twist2DStamped, WheelsCmdStamped


def load_params():
    """Defaults < private params < calibration file; raises ValueError naming the source."""
    private = {key: value for key, value in rospy.get_param("~", {}).items()
               if key in KinematicsParams.__dataclass_fields__}
    params = KinematicsParams.from_dict(private, "private params of %s" % rospy.get_name())
    path = rospy.get_param("~calibration_file", "")
    if not path:
        return params, "no calibration file"
    try:
        with open(path) as stream:
            calibration = yaml.safe_load(stream) or {}
    except (OSError, yaml.YAMLError) as err:
        raise ValueError("calibration file %s: %s" % (path, err))
    if not isinstance(calibration, dict):
        raise ValueError("calibration file %s: expected a mapping of parameters" % path)
    return KinematicsParams.from_dict(calibration, "calibration file %s" % path, base=params), path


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
    try:
        params, source = load_params()
    except ValueError as err:
        rospy.logfatal("kinematics: refusing to start: %s", err)
        sys.exit(1)
    KinematicsNode(params)
    rospy.loginfo("kinematics: started (%s): gain %.3f trim %.3f baseline %.3f radius %.4f k %.1f limit %.2f",
                  source, params.gain, params.trim, params.baseline, params.radius, params.k, params.limit)
    rospy.spin()

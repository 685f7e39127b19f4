"""car_cmd_switch_node: forwards the car command of the source selected by the FSM mode on
~cmd, with City Rescue's stop-on-recovery-entry, recovery watchdog and unmapped-state stop."""
import math
import threading

import rospy

from city_rescue.common.params import ParamError
from city_rescue.duckiebot.car_cmd_switch import CarCmdSwitch, SwitchConfigError, load_switch_file
from city_rescue.msg import FSMState, Twist2DStamped
from city_rescue.ros.params import private_mapping


class CarCmdSwitchNode:
    def __init__(self, switch, watchdog_period):
        self.switch = switch
        self.lock = threading.Lock()
        self.cmd_pub = rospy.Publisher("~cmd", Twist2DStamped, queue_size=1)
        self.subscribers = [rospy.Subscriber(topic, Twist2DStamped, self.on_command, callback_args=name,
                                             queue_size=1)
                            for name, topic in switch.config.source_topics.items()]
        self.subscribers.append(rospy.Subscriber(switch.config.mode_topic, FSMState, self.on_mode, queue_size=1))
        if switch.recovery_timeout > 0:
            self.timer = rospy.Timer(rospy.Duration(watchdog_period), self.on_watchdog)

    def publish_zero(self, why):
        cmd = Twist2DStamped(v=0.0, omega=0.0)
        cmd.header.stamp = rospy.Time.now()
        self.cmd_pub.publish(cmd)
        rospy.logdebug("car_cmd_switch: zero command (%s)", why)

    def on_mode(self, msg):
        with self.lock:
            result = self.switch.on_mode(msg.state, rospy.Time.now().to_sec())
            if result.warning:
                rospy.logwarn("car_cmd_switch: %s", result.warning)
            else:
                rospy.loginfo("car_cmd_switch: %s -> source %s", msg.state, self.switch.source)
            if result.publish_zero:
                self.publish_zero("entered %s" % msg.state)

    def on_command(self, msg, source):
        if not (math.isfinite(msg.v) and math.isfinite(msg.omega)):
            # dropped, and not counted as activity: the watchdog stops the bot if nothing valid follows
            rospy.logwarn_throttle(5.0, "car_cmd_switch: dropping a non-finite command on %s: v=%r omega=%r"
                                   % (self.switch.config.source_topics[source], msg.v, msg.omega))
            return
        with self.lock:
            moving = msg.v != 0.0 or msg.omega != 0.0
            if self.switch.on_command(source, rospy.Time.now().to_sec(), moving):
                self.cmd_pub.publish(msg)

    def on_watchdog(self, _event):
        with self.lock:
            if self.switch.watchdog(rospy.Time.now().to_sec()):
                if self.switch.watchdog_stopped_motion:
                    rospy.logwarn_throttle(5.0, "car_cmd_switch: no recovery command for %.2f s in "
                                           "LANE_RECOVERY while moving: stopping the bot"
                                           % self.switch.recovery_timeout)
                self.publish_zero("recovery source silent")


def load_config():
    """(SwitchConfig, SwitchOptions) from the private parameters; a typo or a bad value stops
    the node naming the file and the key."""
    source, values = private_mapping()
    try:
        return load_switch_file(values, source)
    except (SwitchConfigError, ParamError) as err:
        rospy.logfatal("car_cmd_switch: refusing to start: %s", err)
        raise SystemExit(1)


def main():
    rospy.init_node("car_cmd_switch_node")
    config, options = load_config()
    switch = CarCmdSwitch(config, stop_on_recovery_entry=options.stop_on_recovery_entry,
                          recovery_timeout=options.recovery_timeout,
                          stop_on_unmapped=options.stop_on_unmapped)
    CarCmdSwitchNode(switch, options.watchdog_period)
    rospy.loginfo("car_cmd_switch: started, sources %s, recovery timeout %.2f s checked every %.3f s",
                  ", ".join(sorted(config.source_topics)), options.recovery_timeout,
                  options.watchdog_period)
    rospy.spin()

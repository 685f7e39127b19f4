"""Helpers of the simple_localization rostests: a test-driven /clock, exact synthetic
detections from a known bot pose, and collectors for the node's outputs and warnings."""
import threading
import time

import rospy
from rosgraph_msgs.msg import Clock, Log
from std_msgs.msg import Float64MultiArray

from city_rescue.localization.bot_pose import TagMount, camera_from_tag_for
from city_rescue.msg import AprilTagExtended
from city_rescue.ros.conversions import set_transform
from city_rescue.common import topics


class SimClock:
    """Publishes /clock from a thread: sim time runs at `speed` x real time."""

    def __init__(self, start=1000.0, speed=1.0, step=0.01):
        self.pub = rospy.Publisher(topics.CLOCK, Clock, queue_size=10)
        self.now = start
        self.speed = speed
        self.step = step
        self.running = True
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        while self.running and not rospy.is_shutdown():
            self.pub.publish(Clock(clock=rospy.Time.from_sec(self.now)))
            time.sleep(self.step)   # wall-clock pacing of the simulated clock itself
            self.now += self.step * self.speed

    def stop(self):
        self.running = False


def tag_message(tower, x, y, heading, stamp, tag_id=425, frame_id=None, mount=TagMount()):
    """AprilTagExtended a perfect detector in `tower` publishes for a bot at (x, y, heading)."""
    camera_from_tag = camera_from_tag_for(tower.map_from_camera, x, y, heading, mount)
    msg = AprilTagExtended()
    msg.header.stamp = stamp
    msg.header.frame_id = tower.name if frame_id is None else frame_id
    msg.tag_id = tag_id
    msg.tag_family = "tag36h11"
    set_transform(msg.transform, camera_from_tag)
    msg.pose_error = 1e-7
    return msg


class Collector:
    """Keeps every message of a topic; wait() polls a condition with a (wall) timeout."""

    def __init__(self, topic, msg_type):
        self.messages = []
        self.lock = threading.Lock()
        rospy.Subscriber(topic, msg_type, self._on_message, queue_size=1000)

    def _on_message(self, msg):
        with self.lock:
            self.messages.append(msg)

    def snapshot(self):
        with self.lock:
            return list(self.messages)

    def wait(self, condition, timeout=10.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not rospy.is_shutdown():
            found = [m for m in self.snapshot() if condition(m)]
            if found:
                return found[-1]
            time.sleep(0.02)
        return None


def bot_outputs():
    return Collector(topics.SIMPLE_LOC_BOTS, Float64MultiArray)


def node_warnings():
    return Collector("/rosout", Log)

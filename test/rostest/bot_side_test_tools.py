"""Helpers shared by the Duckiebot-side rostest scripts: record a topic, drive /clock, find a
node's executable (waiting: city_rescue.ros.waiting)."""
import os
import threading
import time

import rospy


class Recorder:
    """Keeps every message of a topic; wait_for() blocks until one satisfies a predicate."""

    def __init__(self, topic, msg_class, **subscriber_args):
        self.messages = []
        self.received = []      # ROS time of arrival of each message
        self.condition = threading.Condition()
        self.subscriber = rospy.Subscriber(topic, msg_class, self._on_message, **subscriber_args)

    def _on_message(self, msg):
        with self.condition:
            self.received.append(rospy.get_time())
            self.messages.append(msg)
            self.condition.notify_all()

    def mark(self):
        """Index to pass to wait_for(since=...) so only later messages count."""
        with self.condition:
            return len(self.messages)

    def wait_for(self, predicate=lambda msg: True, timeout=5.0, since=0):
        """The first message from index `since` on satisfying `predicate`, or None on timeout."""
        deadline = time.monotonic() + timeout
        with self.condition:
            while True:
                for msg in self.messages[since:]:
                    if predicate(msg):
                        return msg
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return None
                self.condition.wait(remaining)


class SimClock:
    """Drives /clock from the test (needs /use_sim_time): sim time runs at `rate` x wall time,
    so timing checks made on ROS stamps hold even on a loaded machine."""

    def __init__(self, step=0.005, rate=0.5, start=100.0):
        from rosgraph_msgs.msg import Clock
        self._clock_class = Clock
        self.step, self.rate, self.now = step, rate, start
        self.publisher = rospy.Publisher("/clock", Clock, queue_size=10)
        self._stop = threading.Event()
        self._publish()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _publish(self):
        self.publisher.publish(self._clock_class(clock=rospy.Time.from_sec(self.now)))

    def _run(self):
        while not self._stop.wait(self.step / self.rate):
            self.now += self.step
            self._publish()

    def stop(self):
        self._stop.set()
        self.thread.join()


def package_script(name):
    """Path of one of our node entry points (nodes/) or tools (scripts/); rosrun is ambiguous
    once the workspace installs wrappers."""
    import rospkg
    package = rospkg.RosPack().get_path("city_rescue")
    nodes = os.path.join(package, "nodes", name)
    return nodes if os.path.exists(nodes) else os.path.join(package, "scripts", name)

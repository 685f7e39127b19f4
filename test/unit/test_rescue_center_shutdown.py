"""Ctrl-C on the lab server ends the rescue centre and the agents it started.

The centre once hung on SIGINT (its signal handler shut rospy down on the main thread
while that thread held the master proxy's lock), so roslaunch escalated to SIGKILL after
15 s and left the agents to die alone. Runs roslaunch on a free port, as a user would, with
agent_mode processes (in-process agents end with the centre itself).
"""
import os
import shutil
import signal
import subprocess
import time

import pytest

from city_rescue.ros.processes import alive, descendants, free_port
from city_rescue.ros.waiting import wait_until
from city_rescue.common import topics

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ROS = os.path.join(REPO, "scripts", "ros")
BOTS = (26, 27)

pytestmark = pytest.mark.skipif(
    not os.path.exists(os.path.join(REPO, ".ws", "devel", "setup.bash")) or
    shutil.which("roslaunch", path="/usr/bin") is None,
    reason="workspace not built (scripts/setup) or ROS not installed")


def test_sigint_ends_centre_and_agents_within_10_s(tmp_path):
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port,
               ROS_HOME=str(tmp_path))
    launch = subprocess.Popen(
        [ROS, "roslaunch", "-p", str(port), "city_rescue", "rescue_server.launch",
         "monitored:=all", "with_localization:=false", "agent_mode:=processes"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    processes = []
    try:
        def agents_running():
            nodes = subprocess.run([ROS, "rosnode", "list"], env=env, capture_output=True,
                                   text=True).stdout
            return all("/rescue/rescue_agents/autobot%02d" % bot in nodes for bot in BOTS)

        def centre_up():
            nodes = subprocess.run([ROS, "rosnode", "list"], env=env, capture_output=True,
                                   text=True).stdout
            return "/rescue/rescue_center" in nodes

        assert wait_until(centre_up, 30.0), "rescue_center did not start"
        for bot in BOTS:   # a pose off the road: the centre starts a rescue agent per bot
            subprocess.run([ROS, "rostopic", "pub", "-1", topics.SIMPLE_LOC_BOTS,
                            "std_msgs/Float64MultiArray",
                            "{data: [%d, 0.3, 0.3, 0.0, %d, 0]}" % (bot, int(time.time()) + 1)],
                           env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           timeout=20)
        assert wait_until(agents_running, 60.0), "the centre did not start both agents"
        processes = sorted(descendants([launch.pid]))
        launch.send_signal(signal.SIGINT)

        def running():
            return ([launch.pid] if launch.poll() is None else []) + \
                [p for p in processes if alive(p)]
        assert wait_until(lambda: not running(), 10.0), \
            "still running 10 s after SIGINT: %s" % running()
    finally:
        # A failure before the SIGINT must not orphan the master, the centre and its agents.
        leftovers = set(processes) | (set(descendants([launch.pid])) if launch.poll() is None else set())
        if launch.poll() is None:
            launch.kill()
        for pid in leftovers:
            if alive(pid):
                os.kill(pid, signal.SIGKILL)
        launch.wait(timeout=5)

"""The shared ROS helpers: a private master comes up on a free port and goes with its whole
process tree; waits end on the condition, on the timeout or when a watched process exits."""
import os
import subprocess
import sys
import time

import pytest

from city_rescue.ros import processes
from city_rescue.ros.master import PrivateMaster, master_answers
from city_rescue.ros.waiting import WaitTimeout, require, wait_until

# A child that starts a grandchild in a session of its own (as roslaunch does with its nodes).
SPAWNER = ("import subprocess, sys, time\n"
           "subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)'],"
           " start_new_session=True)\n"
           "time.sleep(60)\n")


def test_free_ports_can_be_bound():
    port = processes.free_port()
    assert 1024 <= port <= 65535


def test_wait_until_returns_the_first_true_value_and_the_last_false_one():
    values = iter([0, 0, 7])
    assert wait_until(lambda: next(values), timeout=5.0, period=0.0) == 7
    assert wait_until(lambda: None, timeout=0.1) is None


def test_require_names_what_it_waited_for():
    with pytest.raises(WaitTimeout, match="waiting for the answer"):
        require(lambda: False, timeout=0.1, what="the answer")


def test_a_watched_process_that_exits_ends_the_wait_at_once():
    process = subprocess.Popen([sys.executable, "-c", "pass"])
    process.wait()
    started = time.monotonic()
    with pytest.raises(WaitTimeout, match="child exited"):
        require(lambda: False, timeout=30.0, what="x", watch=[("child", process)])
    assert time.monotonic() - started < 5.0


def test_stop_group_escalates_when_sigint_is_ignored():
    process = processes.start([sys.executable, "-c",
                               "import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN);"
                               " print('ready', flush=True); time.sleep(60)"],
                              log=subprocess.PIPE)
    assert process.stdout.readline().strip() == b"ready"
    processes.stop_group(process, grace=0.2)
    assert process.poll() is not None
    process.stdout.close()


def test_stop_tree_reaches_a_grandchild_in_another_session():
    process = processes.start([sys.executable, "-c", SPAWNER])
    grandchildren = wait_until(lambda: processes.descendants([process.pid]), timeout=10.0)
    assert grandchildren
    processes.stop_tree(process, grace=2.0)
    assert not any(processes.alive(pid) for pid in grandchildren | {process.pid})


def test_private_master_answers_on_its_own_port_and_leaves_nothing_behind():
    with PrivateMaster(("rosmaster", "--core")) as master:
        assert master.env["ROS_MASTER_URI"] == master.uri
        assert master.uri != os.environ.get("ROS_MASTER_URI")
        assert master_answers(master.uri)
        tree = processes.descendants([master.process.pid]) | {master.process.pid}
    assert not master_answers(master.uri)
    assert not any(processes.alive(pid) for pid in tree)


def test_marker_specs_become_markers_one_way():
    import math
    from visualization_msgs.msg import Marker
    from city_rescue.monitoring import viz_markers as viz
    from city_rescue.ros.markers import marker_message
    arrow = marker_message(viz.MarkerSpec("bots", 26, viz.ARROW, position=(1.0, 2.0, 0.0),
                                          yaw=math.pi / 2), "map")
    assert (arrow.type, arrow.action, arrow.ns, arrow.id) == (Marker.ARROW, Marker.ADD, "bots", 26)
    assert (arrow.pose.orientation.z, arrow.pose.orientation.w) == \
        (math.sin(math.pi / 4), math.cos(math.pi / 4))
    gone = marker_message(viz.MarkerSpec("towers", 1005, viz.DELETE), "map")
    assert (gone.action, gone.id) == (Marker.DELETE, 1005)
    assert marker_message(viz.delete_all(), "map").action == Marker.DELETEALL

"""Tools that attach to a running lab (rescue_status, record, inject_fault): with no master
at ROS_MASTER_URI they stop at once with exit 2 and a message naming the URI instead of
hanging; Ctrl-C while they wait ends them without a traceback."""
import os
import pathlib
import signal
import subprocess
import time

import pytest

from city_rescue.common import topics
from city_rescue.ros.master import PrivateMaster, master_answers
from city_rescue.ros.processes import free_port
from city_rescue.ros.waiting import wait_until

REPO = pathlib.Path(__file__).resolve().parents[2]
ATTACH_LIMIT_S = 30.0     # wall s a tool may take to give up (its --timeout is 2 s)


def unused_uri():
    return "http://localhost:%d" % free_port()


@pytest.mark.parametrize("command", [
    ["rescue_status", "--timeout", "2"],
    ["rescue_status", "--watch", "--timeout", "2"],
    ["record", "OUT.bag", "--timeout", "2"],
    ["inject_fault", "1", "off_road", "--timeout", "2"],
])
def test_without_a_master_the_tool_stops_at_once_naming_the_uri(command, tmp_path):
    uri = unused_uri()
    env = dict(os.environ, ROS_MASTER_URI=uri)
    started = time.monotonic()
    result = subprocess.run([str(REPO / "scripts" / command[0])] + command[1:], env=env, cwd=tmp_path,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stdout + result.stderr
    assert "no ROS master answers at %s" % uri in result.stderr
    assert "export ROS_MASTER_URI" in result.stderr
    assert time.monotonic() - started < ATTACH_LIMIT_S
    assert not list(tmp_path.iterdir())          # record wrote no bag


def test_an_unroutable_master_does_not_hang_the_probe():
    started = time.monotonic()
    assert not master_answers("http://10.255.255.1:11311", timeout=0.5)   # no route: silent drop
    assert time.monotonic() - started < 5.0


@pytest.fixture
def roscore(tmp_path):
    with PrivateMaster(env=dict(os.environ, ROS_HOME=str(tmp_path)), timeout=60.0) as core:
        yield core.env


def test_ctrl_c_while_waiting_for_the_centre_ends_without_a_traceback(roscore):
    # A background job (nohup ... &, some CI runners) starts with SIGINT ignored, and Python then
    # never raises KeyboardInterrupt: give the tool the terminal's default, as a user's shell does.
    tool = subprocess.Popen([str(REPO / "scripts" / "rescue_status"), "--timeout", "120"], env=roscore,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        # The tool is waiting once it has registered its subscription with the master.
        wait_until(lambda: _subscribed(roscore["ROS_MASTER_URI"], topics.RESCUE_STATUS), 60.0)
        tool.send_signal(signal.SIGINT)
        _, err = tool.communicate(timeout=30)
    finally:
        if tool.poll() is None:
            tool.kill()
            tool.wait()
    assert tool.returncode == 130, err
    assert "Traceback" not in err
    assert "rescue_status: interrupted" in err


def _subscribed(uri, topic):
    import rosgraph
    _, subscribers, _ = rosgraph.Master("/test", master_uri=uri).getSystemState()
    return any(name == topic for name, _ in subscribers)

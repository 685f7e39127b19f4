"""calibrate_towers on a simulated lab's clock: its deadline (~calibration/timeout) counts
from the first /clock, not from the zero time before it, so it does not give up at once
with no tower calibrated when the lab's clock starts at 100 s."""
import os
import pathlib
import subprocess
import time

import pytest

from city_rescue.ros.master import PrivateMaster
from city_rescue.ros.processes import stop_group

REPO = pathlib.Path(__file__).resolve().parents[2]
TIMEOUT_S = 20.0            # the tool's ~calibration/timeout, sim s


def stop(process):
    stop_group(process, grace=20.0)


@pytest.fixture
def sim_time_master(tmp_path):
    with PrivateMaster(env=dict(os.environ, ROS_HOME=str(tmp_path)), timeout=60.0) as core:
        subprocess.run(["rosparam", "set", "/use_sim_time", "true"], env=core.env, check=True,
                       timeout=30)
        yield core.env


def publish_clock(env, secs):
    return subprocess.Popen(["rostopic", "pub", "-r", "20", "/clock", "rosgraph_msgs/Clock",
                             "clock: {secs: %d, nsecs: 0}" % secs], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)


def test_the_deadline_starts_with_the_first_clock(sim_time_master, tmp_path):
    env = sim_time_master
    output = tmp_path / "towers.yaml"
    tool = subprocess.Popen(
        [str(REPO / "scripts" / "calibrate_towers"),
         "_watchtowers_file:=%s" % (REPO / "config" / "watchtowers" / "ethz_amod_lab_k31.yaml"),
         "_map:=%s" % (REPO / "maps" / "ethz_amod_lab_k31.yaml"), "_towers:=watchtower104",
         "_output:=%s" % output, "_calibration/timeout:=%s" % TIMEOUT_S],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    clock = None
    try:
        time.sleep(3.0)                         # the tool is up and waits: no /clock yet
        clock = publish_clock(env, 100)         # the lab's clock starts at 100 s
        time.sleep(5.0)
        assert tool.poll() is None and not output.exists(), "gave up at the first /clock"
        stop(clock)
        clock = publish_clock(env, 100 + int(TIMEOUT_S) + 2)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not output.exists():
            time.sleep(0.2)
        assert output.exists(), "did not give up after its timeout"
    finally:
        if clock is not None:
            stop(clock)
        stop(tool)

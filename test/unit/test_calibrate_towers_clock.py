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
GIVE_UP_WAIT_S = 240.0      # wall s for rostopic and the tool to react on a loaded machine


def stop(process):
    stop_group(process, grace=20.0)


@pytest.fixture
def sim_time_master(tmp_path):
    with PrivateMaster(env=dict(os.environ, ROS_HOME=str(tmp_path)), timeout=60.0) as core:
        subprocess.run(["rosparam", "set", "/use_sim_time", "true"], env=core.env, check=True,
                       timeout=30)
        yield core.env


def publish_clock(env, tmp_path):
    """One publisher of the lab's clock: 100 s for 10 s of wall time (20 Hz), then past the
    tool's deadline (rostopic pub -f plays the documents in turn)."""
    script = tmp_path / "clock.yaml"
    script.write_text("\n---\n".join(["clock: {secs: 100, nsecs: 0}"] * 200 +
                                      ["clock: {secs: %d, nsecs: 0}" % (100 + int(TIMEOUT_S) + 2)] * 6000))
    return subprocess.Popen(["rostopic", "pub", "-r", "20", "-f", str(script), "/clock", "rosgraph_msgs/Clock"],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)


def _output_of(tool):
    stop(tool)
    return tool.stdout.read()[-2000:]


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
        clock = publish_clock(env, tmp_path)    # the lab's clock starts at 100 s
        time.sleep(5.0)                         # within the 10 s at 100 s
        assert tool.poll() is None and not output.exists(), "gave up at the first /clock"
        deadline = time.monotonic() + GIVE_UP_WAIT_S
        while time.monotonic() < deadline and not output.exists():
            time.sleep(0.2)
        assert output.exists(), "did not give up after its timeout: %s" % _output_of(tool)
    finally:
        if clock is not None:
            stop(clock)
        stop(tool)

"""The rviz view, end to end: a roscore on a free port with a /rescue/status of four bots
(one per colour state) and no viz node, as a running lab without rviz.launch;
scripts/rviz_screenshot starts rviz and the viz node under Xvfb, and its screenshot must
show the map tiles and every bot colour. Takes about half a minute; every process is
stopped at the end."""
import os
import pathlib
import shutil
import subprocess
import time

import cv2
import pytest
import rosgraph

from city_rescue.monitoring import screenshot
from city_rescue.monitoring import viz_markers as viz
from city_rescue.ros.master import master_answers
from city_rescue.ros.processes import ProcessSet, free_port
from city_rescue.ros.waiting import require
from city_rescue.common import topics

REPO = pathlib.Path(__file__).resolve().parents[2]
STATUS = """
header: {frame_id: map}
bots:
  - {veh: autobot01, bot_number: 1, monitored: true, fsm_state: LANE_FOLLOWING, pose_valid: true,
     x: 1.0, y: 3.07, heading_deg: 0.0, distress_class: 0, distress_name: NORMAL_OPERATION}
  - {veh: autobot05, bot_number: 5, monitored: true, fsm_state: LANE_RECOVERY, pose_valid: true,
     x: 2.75, y: 1.62, heading_deg: 150.0, distress_class: 1, distress_name: OUT_OF_LANE,
     in_rescue: true, rescue_since: {secs: 1, nsecs: 0}}
  - {veh: autobot26, bot_number: 26, monitored: true, fsm_state: LANE_FOLLOWING, pose_valid: true,
     x: 0.44, y: 1.2, heading_deg: -90.0, distress_class: 2, distress_name: WRONG_HEADING}
  - {veh: autobot27, bot_number: 27, monitored: false, fsm_state: LANE_FOLLOWING, pose_valid: true,
     x: 3.36, y: 0.6, heading_deg: 90.0, distress_class: 0, distress_name: NORMAL_OPERATION}
"""
# A bot body is 0.18 x 0.15 m, about 800 px at the config's 190 px/m besides its arrow;
# the legend's outlined swatches stay well below this.
MIN_BOT_PIXELS = 400
MIN_TILE_PIXELS = 5000

pytestmark = pytest.mark.skipif(not (shutil.which("Xvfb") and shutil.which("rviz")
                                     and shutil.which("import")),
                                reason="needs Xvfb, rviz and ImageMagick (scripts/setup)")


def status_published(uri):
    published = {name for name, _ in rosgraph.Master("/test", master_uri=uri).getPublishedTopics("")}
    return topics.RESCUE_STATUS in published


@pytest.fixture
def lab_view(tmp_path):
    port = free_port()
    uri = "http://localhost:%d" % port
    env = dict(os.environ, ROS_MASTER_URI=uri, ROS_HOME=str(tmp_path / "ros_home"))
    status_file = tmp_path / "status.yaml"
    status_file.write_text(STATUS)
    processes = ProcessSet(env, tmp_path)
    try:
        processes.start("roscore", ["roscore", "-p", str(port)])
        require(lambda: master_answers(uri), 30, "the roscore")
        processes.start("status", ["rostopic", "pub", "-l", "-f", str(status_file),
                                   topics.RESCUE_STATUS, "city_rescue/BotStatusArray"])
        require(lambda: status_published(uri), 60, "the status")
        yield env, tmp_path
    finally:
        processes.stop_all()


def test_rviz_shows_the_map_and_every_bot_colour(lab_view):
    env, tmp_path = lab_view
    shot = tmp_path / "rviz.png"
    result = subprocess.run([str(REPO / "scripts" / "rviz_screenshot"), str(shot),
                             "--timeout", "120"], env=env, capture_output=True, text=True,
                            timeout=180)
    assert result.returncode == 0, result.stdout + result.stderr
    image = cv2.imread(str(shot))[:, :, ::-1]
    assert not screenshot.is_blank(image)
    tiles = screenshot.tile_colour_counts(image)
    for kind in ("straight", "curve_left", "3way_left", "4way", "asphalt"):
        assert tiles[kind] > MIN_TILE_PIXELS, (kind, tiles)
    bots = screenshot.bot_colour_counts(image)
    for state in viz.BOT_STATES:
        assert bots[state] > MIN_BOT_PIXELS, (state, bots)


def test_without_a_master_it_stops_at_once_naming_it(tmp_path):
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % free_port())
    started = time.monotonic()
    result = subprocess.run([str(REPO / "scripts" / "rviz_screenshot"), str(tmp_path / "x.png"),
                             "--timeout", "3"], env=env, capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert "no ROS master answers at %s" % env["ROS_MASTER_URI"] in result.stderr
    assert time.monotonic() - started < 30
    assert not (tmp_path / "x.png").exists()


def test_the_demo_opens_rviz_on_the_lab_and_its_bots(tmp_path):
    """./scripts/demo --rviz end to end: the demo, on a private X server, opens rviz on
    its own master; the screenshot shows the map and driving bots; Ctrl-C ends it all."""
    shot = tmp_path / "demo.png"
    result = subprocess.run(
        [str(REPO / "scripts" / "rviz_screenshot"), str(shot), "--timeout", "300",
         "--wait-for", viz.NORMAL, "--", str(REPO / "scripts" / "demo"), "--rviz",
         "--bots", "2", "--duration", "300"],
        capture_output=True, text=True, timeout=420)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    image = cv2.imread(str(shot))[:, :, ::-1]
    tiles = screenshot.tile_colour_counts(image)
    assert all(tiles[kind] > MIN_TILE_PIXELS for kind in ("straight", "curve_left", "asphalt"))
    assert screenshot.bot_colour_counts(image)[viz.NORMAL] > MIN_BOT_PIXELS

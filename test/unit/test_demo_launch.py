"""demo.launch cameras:=true: the tags must come from the rendered cameras, not the fast path;
the lab server localizes with calibrated tower poses unless exact_towers:=true.

Checked on the launch file's resolved nodes and parameters (roslaunch --nodes /
--dump-params need no master), so a wrong `if` or a missing parameter shows up in a second.
"""
import subprocess

import pytest
import yaml


def roslaunch(option, *args):
    result = subprocess.run(["roslaunch", option, "city_rescue", "demo.launch", "bots:=2", *args],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    return result.stdout


@pytest.mark.parametrize("cameras", ["true", "false"])
def test_camera_nodes_run_only_with_cameras(cameras):
    nodes = roslaunch("--nodes", "cameras:=" + cameras).split()
    assert "/sim_watchtowers" in nodes, "cslam markers are needed either way"
    assert ("/watchtower_sim" in nodes) == (cameras == "true")
    assert ("/apriltag_processor" in nodes) == (cameras == "true")


def test_with_cameras_the_fast_path_publishes_no_detections():
    params = yaml.safe_load(roslaunch("--dump-params", "cameras:=true", "camera_fps:=3"))
    assert params["/sim_watchtowers/publish_detections"] is False
    assert params["/watchtower_sim/sim/fps"] == 3.0
    assert params["/watchtower_sim/towers"] == "all"


def test_without_cameras_the_fast_path_publishes_detections():
    params = yaml.safe_load(roslaunch("--dump-params"))
    assert params["/sim_watchtowers/publish_detections"] is True


@pytest.mark.parametrize("exact", [None, "true"])
def test_the_server_gets_the_towers_calibration_unless_exact_towers(exact):
    """Like scripts/demo: sim_watchtowers publishes the calibration (config/sim_watchtowers.yaml's
    publish_calibration, its one default) unless exact_towers:=true; the server reads the true file."""
    params = yaml.safe_load(roslaunch("--dump-params", *(["exact_towers:=" + exact] if exact else [])))
    assert params["/sim_watchtowers/publish_calibration"] is (exact is None)
    assert params["/simple_localization/loc_node/watchtowers_file"] == params["/sim_watchtowers/watchtowers_file"]

"""Paths given to the launch files are the user's: `roslaunch ... map:=maps/l_loop.yaml` means
the file below the directory roslaunch runs in (roslaunch starts nodes in ROS_HOME, where a
relative path would not be found), and the watchtower file follows the map
(config/watchtowers/<map name>.yaml) unless one is given. Checked on the resolved
parameters (roslaunch --dump-params needs no master)."""
import os
import pathlib
import shutil
import subprocess

import pytest
import yaml

REPO = pathlib.Path(__file__).resolve().parents[2]


def dump_params(launch, cwd, *args):
    # A shell keeps PWD in step with the directory; subprocess's cwd= does not.
    result = subprocess.run(["roslaunch", "--dump-params", "city_rescue", launch, *args], cwd=cwd,
                            env=dict(os.environ, PWD=str(cwd)), capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    return yaml.safe_load(result.stdout)


@pytest.fixture
def user_dir(tmp_path):
    (tmp_path / "maps").mkdir()
    shutil.copy(REPO / "maps" / "l_loop.yaml", tmp_path / "maps" / "l_loop.yaml")
    return tmp_path


def test_a_relative_map_is_the_one_below_the_current_directory(user_dir):
    params = dump_params("rescue_server.launch", user_dir, "map:=maps/l_loop.yaml")
    assert params["/rescue/rescue_center/map_file"] == str(user_dir / "maps" / "l_loop.yaml")


def test_the_watchtower_file_follows_the_map(user_dir):
    params = dump_params("rescue_server.launch", user_dir, "map:=maps/l_loop.yaml")
    towers = params["/simple_localization/loc_node/watchtowers_file"]
    assert towers.endswith("/config/watchtowers/l_loop.yaml") and os.path.isfile(towers)
    default = dump_params("rescue_server.launch", user_dir)
    assert default["/simple_localization/loc_node/watchtowers_file"].endswith(
        "/config/watchtowers/ethz_amod_lab_k31.yaml")


def test_a_given_watchtower_file_wins_and_is_relative_to_the_current_directory(user_dir):
    params = dump_params("rescue_server.launch", user_dir, "map:=maps/l_loop.yaml", "watchtowers:=lab.yaml")
    assert params["/simple_localization/loc_node/watchtowers_file"] == str(user_dir / "lab.yaml")


@pytest.mark.parametrize("launch, keys", [
    ("demo.launch", ["/rescue/rescue_center/map_file", "/city_sim/map"]),
    ("rviz.launch", ["/rescue/rescue_viz/map"]),
    ("sim_lab.launch", ["/city_sim/map"]),
])
def test_every_launch_file_resolves_the_map_alike(user_dir, launch, keys):
    params = dump_params(launch, user_dir, "map:=maps/l_loop.yaml")
    for key in keys:
        assert params[key] == str(user_dir / "maps" / "l_loop.yaml"), key


def test_demo_towers_follow_the_map(user_dir):
    params = dump_params("demo.launch", user_dir, "map:=maps/l_loop.yaml")
    assert params["/sim_watchtowers/watchtowers_file"].endswith("/config/watchtowers/l_loop.yaml")


def test_the_demo_blames_a_missing_map_as_a_missing_map(tmp_path):
    result = subprocess.run([str(REPO / "scripts" / "sim_lab_session"), "demo", "--map", "maps/nope.yaml",
                             "--duration", "5"], cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert result.returncode != 0
    assert "no map file %s" % (tmp_path / "maps" / "nope.yaml") in result.stderr
    assert "watchtower" not in result.stderr

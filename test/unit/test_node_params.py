"""Every node stops at start on a typo or a bad value in its config file, naming the file and
the key (ros/params.private_params and the duckiebot cores' loaders), without a master."""
import os
import re

import pytest
import rospy
import yaml

from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.nodes import (acquisition_bridge, apriltag_processor, car_cmd_switch, city_sim, fsm,
                               kinematics, rescue_viz, sim_watchtowers, watchtower_sim)
from city_rescue.tools import calibrate_towers
from fake_rospy import FakeRos


def shipped(name):
    with open(os.path.join(PACKAGE_ROOT, "config", name)) as stream:
        return yaml.safe_load(stream)


NODES = {   # name: (config file, start its loading)
    "kinematics": ("kinematics.yaml", kinematics.load_params),
    "car_cmd_switch": ("car_cmd_switch.yaml", car_cmd_switch.load_config),
    "fsm": ("fsm/lane_following_recovery.yaml", fsm.main),
    "bridge": ("bridge.yaml", acquisition_bridge.bot_side_main),
    "city_sim": ("sim.yaml", city_sim.CitySim),
    "sim_watchtowers": ("sim_watchtowers.yaml", sim_watchtowers.SimWatchtowersNode),
    "rescue_viz": ("rescue_viz.yaml", rescue_viz.RescueVizNode),
    "watchtower_sim": ("watchtower_cameras.yaml", watchtower_sim.WatchtowerSim),
    "apriltag_processor": ("watchtower_cameras.yaml", apriltag_processor.main),
    "calibrate_towers": ("watchtower_cameras.yaml", calibrate_towers.main),
}
TYPOS = [
    ("kinematics", {"gian": 1.0}, "unknown keys \\['gian'\\]"),
    ("kinematics", {"baseline": 0.0}, "baseline must be > 0"),
    ("car_cmd_switch", {"recovery_timout": 0.4}, "unknown keys \\['recovery_timout'\\]"),
    ("car_cmd_switch", {"watchdog_period": 0.0}, "watchdog_period must be > 0"),
    ("fsm", {"initial_stat": "LANE_FOLLOWING"}, "unknown keys \\['initial_stat'\\]"),
    ("bridge", {"command_timeout": -1.0}, "command_timeout must be > 0"),
    ("bridge", {"lab_master_url": "http://lab:11311"}, "unknown keys \\['lab_master_url'\\]"),
    ("city_sim", {"physics_rat": 50.0}, "unknown keys \\['physics_rat'\\]"),
    ("city_sim", {"bot_side": "inprocess"}, "bot_side must be one of nodes, in_process, internal"),
    ("sim_watchtowers", {"observer": {"tag_sise": 0.065}}, "observer: unknown keys \\['tag_sise'\\]"),
    ("sim_watchtowers", {"cslam": {"lag_s": [4.0, 2.0]}}, "cslam: lag_s must be \\[low, high\\]"),
    ("rescue_viz", {"publish_rate": 0.0}, "publish_rate must be > 0"),
    ("watchtower_sim", {"sim": {"encoding": "gif"}}, "sim: encoding must be one of jpeg, png"),
    ("apriltag_processor", {"processor": {"detector": {"threads": 0}}},
     "processor: detector: threads must be >= 1"),
    ("calibrate_towers", {"calibration": {"frame": 3}}, "calibration: unknown keys \\['frame'\\]"),
]


@pytest.mark.parametrize("node, change, message", TYPOS)
def test_a_typo_or_a_bad_value_stops_the_node_naming_the_file_and_the_key(monkeypatch, node, change,
                                                                          message):
    config, start = NODES[node]
    params = dict(shipped(config), config_file=config, **change)
    ros = FakeRos(params=params).install(monkeypatch, "/" + node)
    monkeypatch.setattr(rospy, "init_node", lambda *args, **kwargs: None)
    with pytest.raises(SystemExit):
        start()
    [fatal] = [text for level, text in ros.logs if level == "logfatal"]
    assert config in fatal
    assert re.search(message, fatal), fatal

"""The one parameter loader: dataclass defaults are the only defaults, and a typo or a bad
value anywhere in a config file (nested mappings too) is refused naming the file and key."""
from dataclasses import dataclass
from typing import Optional, Tuple

import pytest
import yaml

from city_rescue.common.params import ParamError, from_dict, param, split_from_dict
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.rescue.rescue_agent_logic import AgentConfig
from city_rescue.nodes.rescue_agent import AgentStart
from city_rescue.cameras.cameras_config import CamerasSettings
from city_rescue.duckiebot.bridge import BridgeSettings
from city_rescue.duckiebot.car_cmd_switch import SwitchOptions, load_switch_file
from city_rescue.duckiebot.kinematics import KinematicsParams
from city_rescue.localization.localizer import LocalizerParams
from city_rescue.nodes.city_sim import CitySimSettings
from city_rescue.nodes.sim_watchtowers import SimWatchtowersSettings
from city_rescue.sim.calibration_error import CalibrationError
from city_rescue.sim.world import WorldParams, world_params_from_config
from city_rescue.nodes.rescue_center import CenterSettings
from city_rescue.nodes.simple_localization import NodeSettings, OffsetRequest


@dataclass(frozen=True)
class Inner:
    gain: float = param(1.0, low=0.0, low_open=True)


@dataclass(frozen=True)
class Outer:
    rate_hz: float = 10.0
    count: int = param(3, low=1)
    on: bool = False
    mode: str = param("a", choices=("a", "b"))
    lag_s: Tuple[float, float] = param((0.1, 0.2), low=0.0, ordered=True)
    sources: tuple = param(("tf",), items=("tf", "config"))
    limit: Optional[float] = None
    inner: Inner = Inner()
    renamed: float = param(0.5, key="file_name")


def test_missing_keys_keep_the_dataclass_defaults_and_nested_keys_merge():
    loaded = from_dict(Outer, {"count": 5, "inner": {}, "file_name": 0.7}, "x.yaml")
    assert loaded == Outer(count=5, renamed=0.7)
    assert from_dict(Outer, None, "x.yaml") == Outer()


@pytest.mark.parametrize("values, message", [
    ({"rate_hz": 1, "rat_hz": 2}, "x.yaml: unknown keys \\['rat_hz'\\]"),
    ({"inner": {"gian": 1.0}}, "x.yaml: inner: unknown keys \\['gian'\\]"),
    ({"rate_hz": "fast"}, "x.yaml: rate_hz must be a number"),
    ({"rate_hz": float("nan")}, "x.yaml: rate_hz must be finite"),
    ({"rate_hz": True}, "x.yaml: rate_hz must be a number"),
    ({"count": 0}, "x.yaml: count must be >= 1"),
    ({"count": 2.5}, "x.yaml: count must be a whole number"),
    ({"on": "yes"}, "x.yaml: on must be true or false"),
    ({"mode": "c"}, "x.yaml: mode must be one of a, b"),
    ({"lag_s": [0.3, 0.2]}, "x.yaml: lag_s must be \\[low, high\\]"),
    ({"lag_s": [-1.0, 0.2]}, "x.yaml: lag_s\\[0\\] must be >= 0"),
    ({"sources": ["tf", "gps"]}, "x.yaml: sources must be a non-empty list of tf, config"),
    ({"inner": {"gain": 0.0}}, "x.yaml: inner: gain must be > 0"),
    ({"file_name": "x"}, "x.yaml: file_name must be a number"),
])
def test_bad_values_name_the_file_and_the_key(values, message):
    with pytest.raises(ParamError, match=message):
        from_dict(Outer, values, "x.yaml")


def test_a_flat_file_is_split_between_its_dataclasses_and_a_stray_key_is_refused():
    outer, inner = split_from_dict({"count": 4, "gain": 2.0}, "x.yaml", Outer, Inner)
    assert (outer.count, inner.gain) == (4, 2.0)
    with pytest.raises(ParamError, match="x.yaml: unknown keys \\['gainn'\\]"):
        split_from_dict({"gainn": 2.0}, "x.yaml", Outer, Inner)


def _config(name):
    with open(PACKAGE_ROOT + "/config/" + name) as stream:
        return yaml.safe_load(stream)


def test_the_shipped_configs_load_and_equal_the_dataclass_defaults():
    """One default per parameter: every value in the YAML files is the dataclass default."""
    centre = from_dict(CenterSettings, _config("rescue_center.yaml"), "rescue_center.yaml")
    assert centre == CenterSettings(monitored=[])
    start, agent = split_from_dict(_config("rescue_agent.yaml"), "rescue_agent.yaml",
                                   AgentStart, AgentConfig)
    assert (start, agent) == (AgentStart(), AgentConfig())
    assert split_from_dict(_config("simple_localization.yaml"), "simple_localization.yaml",
                           NodeSettings, OffsetRequest, LocalizerParams) == (
        NodeSettings(), OffsetRequest(), LocalizerParams())


def test_the_simulator_configs_equal_the_dataclass_defaults():
    sim = from_dict(CitySimSettings, _config("sim.yaml"), "sim.yaml")
    assert sim == CitySimSettings(world=sim.world)
    assert world_params_from_config(sim.world, "sim.yaml: world") == WorldParams()
    towers = _config("sim_watchtowers.yaml")
    assert from_dict(SimWatchtowersSettings, towers, "sim_watchtowers.yaml",
                     ignore=("calibration_error",)) == SimWatchtowersSettings()
    assert from_dict(CalibrationError, towers["calibration_error"], "x") == CalibrationError()
    assert from_dict(KinematicsParams, _config("kinematics.yaml"), "kinematics.yaml") == KinematicsParams()
    switch_config, options = load_switch_file(_config("car_cmd_switch.yaml"), "car_cmd_switch.yaml")
    assert options == SwitchOptions()
    assert from_dict(CamerasSettings, _config("watchtower_cameras.yaml"),
                     "watchtower_cameras.yaml") == CamerasSettings()
    bridge = from_dict(BridgeSettings, _config("bridge.yaml"), "bridge.yaml")
    assert bridge == BridgeSettings(to_bot=bridge.to_bot, to_lab=bridge.to_lab)   # the allow-list is the file's

"""Regression bags (test/bags/, one per distress class, recorded from the simulated lab
with test/bags/record_bags): each holds the class its name says, and replaying its
inputs into a fresh rescue server (scripts/replay) gives the recorded decisions again.

The replay plays the recorded /simple_loc_bots and FSM states (`--stage center`) at
twice the recorded speed, so the whole set takes a few minutes; every replay runs on
its own roscore and stops all it started."""
import pathlib
import subprocess

import pytest
import rosbag

from city_rescue.monitoring import decision_log as dl

REPO = pathlib.Path(__file__).resolve().parents[2]
BAGS = REPO / "test" / "bags"
EXPECTED = {
    "out_of_lane": "OUT_OF_LANE",
    "wrong_heading": "WRONG_HEADING",
    "stuck_at_intersection": "STUCK_AT_INTERSECTION",
    "stuck_in_intersection": "STUCK_IN_INTERSECTION",
    "stuck_general": "STUCK_GENERAL",
    "debug": "DEBUG",
}
REPLAY_TIMEOUT = 600   # wall s for one replay on a loaded machine


def recorded_decisions(path):
    with rosbag.Bag(str(path)) as bag:
        return [d for d in (dl.decision_from_message(topic, stamp.to_sec(), message)
                            for topic, message, stamp in bag.read_messages())
                if d is not None]


def test_there_is_one_small_bag_per_distress_class():
    bags = {path.stem: path for path in BAGS.glob("*.bag")}
    assert set(bags) == set(EXPECTED)
    assert sum(path.stat().st_size for path in bags.values()) < 8 * 2 ** 20
    for path in bags.values():
        with rosbag.Bag(str(path)) as bag:
            assert bag.version == 200         # rosbag format 2.0, any ROS 1 lab reads it


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_bag_holds_a_rescue_of_its_class(name):
    rescues, _ = dl.rescues(recorded_decisions(BAGS / (name + ".bag")), "autobot01")
    assert [dl.DISTRESS_NAMES[r.distress] for r in rescues][:1] == [EXPECTED[name]]
    assert rescues[0].triggered and rescues[0].drive


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_replaying_the_bag_gives_the_recorded_decisions(name):
    result = subprocess.run(
        [str(REPO / "scripts" / "replay"), str(BAGS / (name + ".bag")), "--stage", "center",
         "--rate", "2"], capture_output=True, text=True, timeout=REPLAY_TIMEOUT)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "replay: SAME decisions within tolerances" in result.stdout
    assert EXPECTED[name] in result.stdout

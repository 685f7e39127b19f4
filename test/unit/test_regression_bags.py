"""Regression bags (test/bags/, one per distress class, recorded from the simulated lab
with test/bags/record_bags, the faithful_2019 loop and the 2019 stuck rule): each holds the
class its name says, and replaying its inputs into a fresh rescue server (scripts/replay)
gives the recorded decisions again, through both stages:

- `--stage center`: the recorded /simple_loc_bots and FSM states into the centre; the
  decisions and the commands must agree (config/replay_tolerances.yaml);
- `--stage full`: the recorded tower detections through today's simple_localization. Its
  poses are re-estimated, centimetres and tenths of a second off the recorded ones, which
  moves the stuck timers and every command of the loop; so the full stage judges the
  decisions a user acts on (which bot, which class, trigger, outcome, release) within the
  times of config/replay_tolerances_full.yaml, not the commands.

Each bag is replayed at twice the recorded speed, one replay at a time (two at once on 2
cores made the timer-sensitive centre stage of wrong_heading.bag differ), each on its own
roscore, stopping all it started. A bag recorded while a rescue was under way (cut from out_of_lane.bag as
`scripts/record` started then would have written it) replays the same too."""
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
    "out_of_sight": "OUT_OF_SIGHT",
    "crashed": "CRASHED",
}
NOT_DRIVEN = {"out_of_sight"}      # stopped (recovery_mode, a zero command), never rescued
REPLAY_TIMEOUT = 600   # wall s for one replay on a loaded machine
RECORDED_MODE = "faithful_2019"   # the agents' loop of test/bags/record_bags
RECORDED_STUCK_RULE = "2019"      # the centre's stuck rule when the bags were recorded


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
    assert rescues[0].triggered
    if name in NOT_DRIVEN:
        assert not rescues[0].drive and rescues[0].stops and rescues[0].released_time is not None
    else:
        assert rescues[0].drive


def test_the_crash_bag_rescues_the_pair_one_at_a_time():
    decisions = recorded_decisions(BAGS / "crashed.bag")
    first, _ = dl.rescues(decisions, "autobot01")
    held, _ = dl.rescues(decisions, "autobot02")
    assert [dl.DISTRESS_NAMES[r.distress] for r in first[:1] + held[:1]] == ["CRASHED"] * 2
    assert first[0].drive and not held[0].drive         # the partner is held stopped ...
    partner = [r for r in held if r.drive]
    assert partner and partner[0].drive[0].time >= first[0].outcome_time   # ... until the first is done
    assert partner[0].outcome == dl.RESCUE_DONE


STAGES = ("center", "full")


def replay(bag, stage):
    """(exit code, output) of `scripts/replay BAG --stage STAGE --rate 2` with the recorded loop."""
    try:
        result = subprocess.run([str(REPO / "scripts" / "replay"), str(bag), "--stage", stage,
                                 "--rescue-mode", RECORDED_MODE, "--stuck-rule", RECORDED_STUCK_RULE,
                                 "--rate", "2"],
                                capture_output=True, text=True, timeout=REPLAY_TIMEOUT)
    except subprocess.TimeoutExpired as timeout:
        return None, str(timeout.stdout)
    return result.returncode, result.stdout + result.stderr


@pytest.mark.parametrize("name, stage", [(name, stage) for name in sorted(EXPECTED) for stage in STAGES])
def test_replaying_the_bag_gives_the_recorded_decisions(name, stage):
    code, output = replay(BAGS / (name + ".bag"), stage)
    assert code == 0, output
    assert "replay: SAME decisions within tolerances" in output
    assert EXPECTED[name] in output


LATCHED = ("/recovery_mode", "/distress_classification", "/autobot_info", "/fsm_mode", "/rescue/status")


def record_from(source, target, start_offset):
    """The bag `scripts/record` would have written had it started `start_offset` s into
    `source`: later messages as they are, and the last message of each latched topic
    before then, received at the start."""
    with rosbag.Bag(str(source)) as bag, rosbag.Bag(str(target), "w") as out:
        start = bag.get_start_time() + start_offset
        latched = {}
        for topic, message, stamp in bag.read_messages():
            if stamp.to_sec() < start:
                if topic.endswith(LATCHED):
                    latched[topic] = message
                continue
            for held_topic, held in sorted(latched.items()):
                out.write(held_topic, held, stamp)
            latched = {}
            out.write(topic, message, stamp)


def test_a_bag_recorded_during_a_rescue_replays_the_same(tmp_path):
    cut = tmp_path / "joined_during_rescue.bag"
    record_from(BAGS / "out_of_lane.bag", cut, 18.0)       # its rescue runs from 14.2 s to 22.1 s
    code, output = replay(cut, "center")
    assert code == 0, output
    assert "autobot01 was already in rescue when the recording began" in output
    assert "replay: SAME decisions within tolerances" in output

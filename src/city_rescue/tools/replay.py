"""Replay a recorded lab into a fresh rescue server and compare its decisions.

    replay BAG [--stage full|center] [--map FILE] [--monitored all|"[1, 5]"]
               [--rescue-mode faithful_2019|closed_loop] [--stuck-rule motion|2019] [--rate R] [--tolerances FILE] [--keep DIR]

Starts its own roscore on a free port with /use_sim_time, launch/rescue_server.launch
(with simple_localization for --stage full, without it for --stage center), records
the new server's decisions, plays the bag's inputs (`rosbag play --clock`: the
bag's times drive the server's clock), then prints the recorded and the replayed
rescues side by side. Exit 0 when they agree within the tolerances
(config/replay_tolerances.yaml; --stage full: config/replay_tolerances_full.yaml, the
decisions only; rules in city_rescue/decision_log.py), 1 when they
differ, 2 on bad input or a stack that did not come up. Every process it starts is
stopped, Ctrl-C too.

The bots monitored are those the recorded /rescue/status shows as monitored (all when
the bag has no status). How the bag is played (warm-up until the rescue agents are up,
manual DEBUG triggers re-applied, the bot's LANE_RECOVERY left out): see
city_rescue/replay_plan.py.
"""
import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import rosbag
import rosgraph
import rospkg
import yaml

from city_rescue.monitoring import decision_log, replay_plan
from city_rescue.rescue import distress
from city_rescue.common.naming import bot_number, veh_name
from city_rescue.monitoring.record_topics import STAGES, TopicConfigError, load_topic_config
from city_rescue.ros.processes import ProcessSet, free_port, stop_group
from city_rescue.ros.waiting import require
from city_rescue.common.topics import (RESCUE_AGENTS_NS, RESCUE_CENTER_NS, RESCUE_STATUS,
                                       SIMPLE_LOC_BOTS, recovery_car_cmd, recovery_mode)

START_TIMEOUT = 180.0     # wall s for the roscore and the server to come up (a loaded machine is slow)
PLAY_DELAY = 1.0          # wall s rosbag play waits after advertising, for subscribers to connect
PROGRESS_PERIOD = 10.0    # wall s between two progress lines of a long stretch
SETTLE_TIME = 2.0         # wall s after the play for the last decisions to arrive
SEEN_TIMEOUT = 5.0        # wall s after a warm-up step for the centre to see the bots and
                          # start their agents (it does so on its own sim-time loop, so only
                          # while the bag plays: a step more is played while they are missing)
TRIGGER_PARAM = "/rescue/rescue_agents/autobot%02d/trigger_rescue"


class Recording:
    """What the replay needs from the recorded bag."""

    def __init__(self, path, topics, stage, monitored):
        self.path = path
        with rosbag.Bag(path) as bag:
            self.topics = list(bag.get_type_and_topic_info().topics)
            self.start = bag.get_start_time()
            self.monitored = monitored or _monitored_bots(bag)
            self.bots = _bots_of(self.monitored, self.topics)
            self.first_poses = _first_poses(bag, self.bots)
            self.under_way = decision_log.rescues_under_way(_triggers(bag), self.start, bag.get_end_time())
        self.inputs = topics.select(self.topics, STAGES[stage])
        self.decisions = read_decisions(path)

    def write_inputs(self, out_path):
        """The inputs to play, without the server's effects; (start, end) of the new bag."""
        with rosbag.Bag(self.path) as bag, rosbag.Bag(out_path, "w",
                                                       compression=rosbag.Compression.LZ4) as out:
            for topic, message, stamp in bag.read_messages(topics=self.inputs):
                if not replay_plan.is_server_effect(topic, message):
                    out.write(topic, message, stamp)
        with rosbag.Bag(out_path) as played:
            return played.get_start_time(), played.get_end_time()

    def warmup_plan(self, played_start):
        return replay_plan.warmup_segments([t - played_start for t in self.first_poses.values()])

    def rest_plan(self, played_start, warmup):
        triggers = [(d.time - played_start, bot_number(d.veh)) for d in self.decisions
                    if d.kind == decision_log.DISTRESS and d.value == distress.DEBUG]
        return replay_plan.segments(warmup, triggers)


def _monitored_bots(bag):
    """YAML list of the bots the recorded centre monitored, or 'all' without a status."""
    monitored, seen = set(), False
    for _, message, _ in bag.read_messages(topics=[RESCUE_STATUS]):
        seen = True
        monitored |= {bot.bot_number for bot in message.bots if bot.monitored}
    return "[%s]" % ", ".join(map(str, sorted(monitored))) if seen else "all"


def _bots_of(monitored, topics):
    """Bot numbers the replay waits for: the monitored list, or with 'all' every bot
    with a topic in the bag."""
    if monitored != "all":
        return set(yaml.safe_load(monitored))
    return {bot_number(t.split("/")[1]) for t in topics} - {None}


def _triggers(bag):
    """{veh: [(bag time, header stamp, value)]} of every /<veh>/recovery_mode."""
    found = {}
    topics = [t for t in bag.get_type_and_topic_info().topics
              if decision_log.topic_kind(t) and decision_log.topic_kind(t)[1] == decision_log.RECOVERY_MODE]
    for topic, message, stamp in bag.read_messages(topics=topics):
        found.setdefault(decision_log.topic_kind(topic)[0], []).append(
            (stamp.to_sec(), message.header.stamp.to_sec(), bool(message.data)))
    return found


def _first_poses(bag, bots):
    """{bot: bag time of its first /simple_loc_bots pose}."""
    first = {}
    for _, message, stamp in bag.read_messages(topics=[SIMPLE_LOC_BOTS]):
        if message.data and int(message.data[0]) in bots:
            first.setdefault(int(message.data[0]), stamp.to_sec())
            if len(first) == len(bots):
                break
    return first


def read_decisions(bag_path):
    decisions = []
    with rosbag.Bag(bag_path) as bag:
        topics = [t for t in bag.get_type_and_topic_info().topics
                  if decision_log.topic_kind(t) is not None]
        for topic, message, stamp in bag.read_messages(topics=topics):
            decision = decision_log.decision_from_message(topic, stamp.to_sec(), message)
            if decision is not None:
                decisions.append(decision)
    return decisions


def master_state(uri):
    """(publishers, subscribers) as {topic: [node, ...]}, or None while no master answers."""
    try:
        publishers, subscribers, _ = rosgraph.Master("/replay", master_uri=uri).getSystemState()
    except OSError:
        return None
    return dict(publishers), dict(subscribers)


def node_names(uri):
    state = master_state(uri)
    if state is None:
        return set()
    return {node for nodes in list(state[0].values()) + list(state[1].values()) for node in nodes}


def centre_saw(uri, bots):
    """The centre creates a bot's publishers when it first sees the bot."""
    publishers = master_state(uri)[0]
    return all(RESCUE_CENTER_NS in publishers.get(recovery_mode(veh_name(bot)), [])
               for bot in bots)


def agents_ready(uri, bots):
    """Every bot's rescue agent publishes its rescueDone: an agent node of its own, or the
    centre that hosts the agents (agent_mode in_process)."""
    publishers = master_state(uri)[0]
    return all(publishers.get("%s/%s/rescueDone" % (RESCUE_AGENTS_NS, veh_name(bot)))
               for bot in bots)


def play_segment(stack, bag, segment, rate, timeout, length=None):
    """rosbag play --clock of one stretch of the bag, to its end."""
    window = ["-s", str(segment.start)]
    if segment.end is not None:
        window += ["-u", str(segment.end - segment.start)]
    player = stack.start("play_%.1f" % segment.start, ["rosbag", "play", bag, "--clock", "-q",
                                                         "-d", str(PLAY_DELAY), "-r", str(rate)] + window)
    started = time.monotonic()
    deadline = started + timeout
    while player.poll() is None:
        if time.monotonic() > deadline:
            raise RuntimeError("rosbag play did not finish")
        try:
            player.wait(timeout=PROGRESS_PERIOD)
        except subprocess.TimeoutExpired:
            position = segment.start + max(0.0, time.monotonic() - started - PLAY_DELAY) * rate
            end = length if segment.end is None else segment.end   # a loaded machine plays slower
            if length is not None:
                print("replay: at most %.0f of %.1f s" % (min(position, end), length), flush=True)
    if player.returncode != 0:
        raise RuntimeError("rosbag play failed")


def run_replay(args, recording, map_path, topics, work):
    """Fresh roscore + server + recorder, play the inputs; the replayed decisions."""
    played_bag = os.path.join(work, "inputs.bag")
    played_start, played_end = recording.write_inputs(played_bag)
    replayed_bag = os.path.join(work, "replayed.bag")
    port = free_port()
    uri = "http://localhost:%d" % port
    env = dict(os.environ, ROS_MASTER_URI=uri, ROS_HOME=os.path.join(work, "ros_home"))
    stack = ProcessSet(env, work)
    master = rosgraph.Master("/replay", master_uri=uri)
    print("replay: %s (%.1f s, %s stage, monitored %s) into a fresh server on %s"
          % (args.bag, played_end - played_start, args.stage, recording.monitored, uri),
          flush=True)
    try:
        core = stack.start("roscore", ["roscore", "-p", str(port)])
        require(lambda: master_state(uri) is not None, START_TIMEOUT, "the roscore",
                watch=[("roscore", core)])
        master.setParam("/use_sim_time", True)
        server = stack.start("server", [
            "roslaunch", "--wait", "city_rescue", "rescue_server.launch", "map:=" + map_path,
            "monitored:=" + recording.monitored, "localization_mode:=" + args.localization_mode,
            "with_localization:=" + ("true" if args.stage == "full" else "false"),
            "rescue_mode:=" + args.rescue_mode, "stuck_rule:=" + args.stuck_rule])
        require(lambda: SIMPLE_LOC_BOTS in master_state(uri)[1], START_TIMEOUT,
                "the rescue server", watch=[("server", server)])
        recorder = stack.start("recorder", [
            "rosrun", "rosbag", "record", "-O", replayed_bag, "--regex",
            topics.record_regex(["decisions"]), "__name:=replay_recorder"])
        require(lambda: "/replay_recorder" in node_names(uri), START_TIMEOUT,
                "the recorder", watch=[("recorder", recorder)])
        timeout = (played_end - played_start) / args.rate + START_TIMEOUT
        warmed = None
        length = played_end - played_start
        for segment in recording.warmup_plan(played_start):
            play_segment(stack, played_bag, segment, args.rate, timeout)
            try:
                require(lambda: centre_saw(uri, recording.bots) and agents_ready(uri, recording.bots),
                        SEEN_TIMEOUT, "the bots")
            except RuntimeError:
                continue
            warmed = segment.end
            break
        if warmed is None:
            seen = centre_saw(uri, recording.bots)
            raise RuntimeError("the centre did not %s the bots %s in the first %.1f s of the bag"
                               % ("start a rescue agent for" if seen else "see", sorted(recording.bots),
                                  segment.end))
        print("replay: warm-up done: the centre sees %s and runs their agents after %.1f of %.1f s"
              % (", ".join(veh_name(b) for b in sorted(recording.bots)), warmed, length), flush=True)
        for segment in recording.rest_plan(played_start, warmed):
            if segment.wait_for_agents:
                require(lambda: agents_ready(uri, recording.bots), START_TIMEOUT,
                        "a rescue agent for each of the bots %s" % sorted(recording.bots),
                        watch=[("server", server)])
            for bot in segment.triggers:
                master.setParam(TRIGGER_PARAM % bot, True)
            play_segment(stack, played_bag, segment, args.rate, timeout, length)
            print("replay: played %.1f of %.1f s%s" % (length if segment.end is None else segment.end, length,
                                                        "".join(" (manual trigger of %s)" % veh_name(b)
                                                                for b in segment.triggers)), flush=True)
        time.sleep(SETTLE_TIME)
        stop_group(recorder, grace=20.0)
    finally:
        stack.stop_all(grace=20.0)
    if not os.path.exists(replayed_bag):
        raise RuntimeError("the recorder wrote no bag")
    return read_decisions(replayed_bag)


def _raise_interrupt(_signum, _frame):
    raise KeyboardInterrupt()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("bag", help="bag recorded with scripts/record (or rosbag record)")
    parser.add_argument("--stage", choices=sorted(STAGES), default="full",
                        help="full: tower detections through simple_localization; "
                             "center: the recorded /simple_loc_bots into the centre")
    parser.add_argument("--map", help="city map of the lab (default: the AMoD lab)")
    parser.add_argument("--monitored", help="override the monitored bots (all, or '[1, 5]')")
    parser.add_argument("--localization-mode", default="full_chain", choices=["full_chain", "legacy"],
                        help="simple_localization mode of the full stage (default full_chain)")
    parser.add_argument("--rescue-mode", default="", choices=["", "faithful_2019", "closed_loop"],
                        help="the agents' loop the bag was recorded with (default: "
                             "config/rescue_agent.yaml rescue/mode)")
    parser.add_argument("--stuck-rule", default="", choices=["", "motion", "2019"],
                        help="the centre's stuck rule the bag was recorded with (default: "
                             "config/rescue_center.yaml distress/stuck_rule)")
    parser.add_argument("--rate", type=float, default=1.0, help="rosbag play rate")
    parser.add_argument("--topics", help="topic file (default: config/record_topics.yaml)")
    parser.add_argument("--tolerances", help="tolerance file (default: config/replay_tolerances.yaml; "
                        "--stage full: config/replay_tolerances_full.yaml, the decisions only)")
    parser.add_argument("--keep", help="keep the replayed bag and the logs in this directory")
    args = parser.parse_args()

    package = rospkg.RosPack().get_path("city_rescue")
    map_path = args.map or os.path.join(package, "maps", "ethz_amod_lab_k31.yaml")
    try:
        topics = load_topic_config(args.topics or os.path.join(package, "config",
                                                               "record_topics.yaml"))
        default_tolerances = "replay_tolerances_full.yaml" if args.stage == "full" else "replay_tolerances.yaml"
        with open(args.tolerances or os.path.join(package, "config", default_tolerances)) as stream:
            tolerances = decision_log.Tolerances.from_dict(yaml.safe_load(stream))
        recording = Recording(args.bag, topics, args.stage, args.monitored)
    except (TopicConfigError, ValueError, OSError, rosbag.ROSBagException) as error:
        print("replay: %s" % error, file=sys.stderr)
        return 2
    if not recording.inputs:
        print("replay: %s has none of the %s inputs (%s)"
              % (args.bag, args.stage, ", ".join(STAGES[args.stage])), file=sys.stderr)
        return 2

    work = args.keep or tempfile.mkdtemp(prefix="replay_")
    os.makedirs(work, exist_ok=True)
    signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        replayed = run_replay(args, recording, map_path, topics, work)
    except RuntimeError as error:
        print("replay: %s (logs kept in %s)" % (error, work), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("replay: interrupted", file=sys.stderr)
        return 130
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    recorded = recording.decisions
    if recording.under_way:
        # A rescue the recording caught half-way cannot be replayed: the fresh server never
        # saw its start. Both sides are compared from its end on.
        for veh, end in sorted(recording.under_way.items()):
            print("replay: %s was already in rescue when the recording began; its decisions up to "
                  "%.2f s (the end of that rescue) are not compared" % (veh, end - recording.start))
        recorded = decision_log.without_rescues_under_way(recorded, recording.under_way,
                                                          tolerances.event_time)
        replayed = decision_log.without_rescues_under_way(replayed, recording.under_way,
                                                          tolerances.event_time)
    comparison = decision_log.compare(recorded, replayed, tolerances, origin=recording.start)
    print(decision_log.format_comparison(comparison, recording.start))
    return 0 if comparison.same else 1

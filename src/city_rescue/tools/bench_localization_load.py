"""bench_localization_load: per-detection cost and latency of simple_localization_node.

Starts a private roscore (free port) and simple_localization_node with ~profile on, and
publishes synthetic AprilTagExtended detections on /poses_acquisition/poses: --towers
towers (pitched 70 deg, in pairs looking at the same spot from opposite sides) at --rate
frames per second each, one bot tag per frame, bots driving slow circles, image stamp =
publish time. Measures, over --duration seconds after a warm-up:
- per-detection callback time inside the node (thread CPU and wall, callback entry to
  the end of its publishing = receive to publish), median and p95 (~profile_stats);
- image stamp to /simple_loc_bots received by this process (median, p95, max);
- the node's process CPU (/proc/<pid>/stat), detections sent vs processed, the drops the
  node itself counted and reported (~input_stats: queue overflow, newest kept), outputs, and
  the position error against the truth at the image stamp.
--busy N runs N CPU-bound processes beside it (a busy machine: load shedding under test).
Messages are built once per tower and bot phase, so the publisher reaches high rates.
Prints the figures and writes reports/simple_localization.md.
"""
import argparse
import json
import math
import os
import shutil
import sys
import tempfile
import threading
import time

import numpy as np
import rospy
import yaml
from std_msgs.msg import Float64MultiArray, String
from std_srvs.srv import Trigger

from city_rescue.common.naming import tag_for_bot
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.common.watchtowers import parse_watchtowers
from city_rescue.localization.bot_pose import camera_from_tag_for
from city_rescue.msg import AprilTagExtended
from city_rescue.ros.conversions import set_transform
from city_rescue.ros.master import PrivateMaster
from city_rescue.ros.processes import cpu_seconds, start as start_process, stop_group
from city_rescue.ros.waiting import WaitTimeout, wait_for_subscribers
from city_rescue.common import topics
from city_rescue.tools.bench_report import write_report

REPO = PACKAGE_ROOT
NODE = "/simple_localization/loc_node"


PHASES_PER_TURN = 400     # prebuilt bot positions per 2 pi s circle (1.6 mm apart)


def bench_towers(count):
    """Tower config: pairs of towers 0.9 m apart facing each other across a spot."""
    towers = {}
    for index in range(count):
        pair, side = divmod(index, 2)
        spot_x, spot_y = 0.6 + 1.2 * (pair % 5), 0.6 + 1.2 * (pair // 5)
        yaw = 90.0 if side == 0 else -90.0
        offset = -0.3 if side == 0 else 0.3
        towers["watchtower%d" % (101 + index)] = {
            "position": [spot_x, spot_y + offset, 0.6], "yaw_deg": yaw, "pitch_deg": 70.0}
    return {"map": "bench", "towers": towers}


def bot_truth(bot_index, t, spot):
    """A bot driving a 0.1 m circle at 0.1 m/s around its spot."""
    angle = 1.0 * t + bot_index
    x = spot[0] + 0.1 * math.cos(angle)
    y = spot[1] + 0.1 * math.sin(angle)
    return x, y, angle + math.pi / 2.0


def percentile(values, q):
    return float(np.percentile(values, q)) if len(values) else float("nan")


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--towers", type=int, default=20)
    parser.add_argument("--rate", type=float, default=20.0, help="frames per second per tower")
    parser.add_argument("--duration", type=float, default=20.0, help="measured seconds")
    parser.add_argument("--warmup", type=float, default=3.0)
    parser.add_argument("--mode", choices=("full_chain", "legacy"), default="full_chain")
    parser.add_argument("--busy", type=int, default=0,
                        help="CPU-bound processes started beside the node (a busy machine)")
    parser.add_argument("--report", default=os.path.join(REPO, "reports", "simple_localization.md"))
    args = parser.parse_args()
    if args.towers < 2 or args.towers % 2:
        sys.exit("bench_localization_load: --towers must be even (towers work in pairs)")
    return args


def write_node_files(workdir, tower_count, mode):
    """The towers and offsets files the node reads, and its parameters pointing at them."""
    towers_data = bench_towers(tower_count)
    towers_file = os.path.join(workdir, "towers.yaml")
    with open(towers_file, "w") as stream:
        yaml.safe_dump(towers_data, stream)
    towers = list(parse_watchtowers(towers_data, towers_file))
    offsets_file = os.path.join(workdir, "offsets.yaml")
    if mode == "legacy":   # legacy publishes calibrated towers only: calibrate all at zero
        with open(offsets_file, "w") as stream:
            yaml.safe_dump({"offsets": {"legacy": {t.name: {"dx": 0.0, "dy": 0.0, "dtheta_deg": 0.0}
                                                   for t in towers}}}, stream)
    with open(os.path.join(REPO, "config", "simple_localization.yaml")) as stream:
        node_params = yaml.safe_load(stream)
    node_params.update(mode=mode, watchtowers_file=towers_file, offsets_file=offsets_file,
                       profile=True)
    return towers, node_params


class DetectionFeed:
    """Publishes the towers' interleaved bot detections, remembering each one's truth.

    Messages are built once per tower and bot phase; publish() serialises at once, so a
    pooled message can be re-stamped and reused."""

    def __init__(self, towers, publisher):
        self.towers = towers
        self.publisher = publisher
        self.spots = {index + 1: (towers[2 * index].position[0], towers[2 * index].position[1] + 0.3)
                      for index in range(len(towers) // 2)}
        self.truth = {}   # (bot, stamp rounded to us) -> (x, y)
        self.pool = {}    # (tower index, phase) -> (message, x, y)

    def _message(self, tower_index, bot, phase):
        if (tower_index, phase) not in self.pool:
            tower = self.towers[tower_index]
            x, y, heading = bot_truth(bot, 2.0 * math.pi * phase / PHASES_PER_TURN, self.spots[bot])
            msg = AprilTagExtended()
            msg.header.frame_id = tower.name
            msg.tag_id, msg.tag_family, msg.pose_error = tag_for_bot(bot), "tag36h11", 1e-7
            set_transform(msg.transform, camera_from_tag_for(tower.map_from_camera, x, y, heading))
            self.pool[(tower_index, phase)] = (msg, x, y)
        return self.pool[(tower_index, phase)]

    def publish(self, tick, elapsed):
        """Detection number tick: tower tick mod towers (towers' frames interleave), the bot
        that tower pair watches, at its position elapsed seconds into the run."""
        tower_index = tick % len(self.towers)
        bot = tower_index // 2 + 1
        phase = int(elapsed / (2.0 * math.pi) * PHASES_PER_TURN) % PHASES_PER_TURN
        msg, x, y = self._message(tower_index, bot, phase)
        stamp = rospy.Time.from_sec(time.time())
        msg.header.stamp = stamp
        self.truth[(bot, round(stamp.to_sec(), 6))] = (x, y)
        self.publisher.publish(msg)


class OutputLog:
    """The node's /simple_loc_bots outputs and ~input_stats, as received by this process."""

    def __init__(self):
        self.lock = threading.Lock()
        self.received = []     # (receive wall time, bot, x, y, stamp)
        self.measuring = False
        self.input_stats = []
        rospy.Subscriber(topics.SIMPLE_LOC_BOTS, Float64MultiArray, self._on_output,
                         queue_size=10000)
        rospy.Subscriber(NODE + "/input_stats", String,
                         lambda msg: self.input_stats.append(json.loads(msg.data)), queue_size=100)

    def _on_output(self, msg):
        now = time.time()   # the tool compares against wall-clock image stamps
        if self.measuring:
            with self.lock:
                self.received.append((now, int(msg.data[0]), msg.data[1], msg.data[2],
                                      msg.data[4] + msg.data[5] * 1e-9))

    def outputs(self):
        with self.lock:
            return list(self.received)

    def detection_counts(self, index):
        """The node's TAG_DETECTIONS counts in its index-th ~input_stats (empty before it)."""
        if index < 0 or index >= len(self.input_stats):
            return {}
        return self.input_stats[index].get(topics.TAG_DETECTIONS, {})


def measure(args, towers, node_params, master):
    """Runs the node, feeds it for warm-up + duration, and returns what was measured."""
    burners = []
    node = None
    try:
        rospy.init_node("bench_localization_load", disable_signals=True)
        rospy.set_param(NODE, node_params)
        node = start_process(
            [sys.executable, os.path.join(REPO, "nodes", "simple_localization_node"),
             "__name:=loc_node", "__ns:=/simple_localization"], env=master.env)
        log = OutputLog()
        pub = rospy.Publisher(topics.TAG_DETECTIONS, AprilTagExtended, queue_size=10000)
        if not wait_for_subscribers(pub, timeout=30.0):
            sys.exit("bench_localization_load: the node never subscribed")
        rospy.wait_for_service(NODE + "/profile_stats", 30.0)
        profile = rospy.ServiceProxy(NODE + "/profile_stats", Trigger)
        feed = DetectionFeed(towers, pub)

        slot = 1.0 / args.rate / args.towers   # towers' frames interleave
        start = time.monotonic()
        measured_from = start + args.warmup
        end = measured_from + args.duration
        tick = 0
        window = None
        while time.monotonic() < end:
            now = time.monotonic()
            if window is None and now >= measured_from:
                window = dict(processed=json.loads(profile().message)["count"],
                              cpu=cpu_seconds(node.pid), wall=now, sent=tick,
                              stats=len(log.input_stats))
                burners = [start_process([sys.executable, "-c", "while True: pass"])
                           for _ in range(args.busy)]
                log.measuring = True
            feed.publish(tick, now - start)
            tick += 1
            delay = start + tick * slot - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        wall = time.monotonic() - window["wall"]
        cpu_used = cpu_seconds(node.pid) - window["cpu"]
        for burner in burners:
            stop_group(burner)
        burners = []
        time.sleep(1.0)   # let the last outputs arrive
        log.measuring = False
        stats = json.loads(profile().message)
        time.sleep(1.5)   # one more ~input_stats period: the counts of the whole window
        node_counts = log.detection_counts(len(log.input_stats) - 1)
        counted_before = log.detection_counts(window["stats"] - 1)
    finally:
        for burner in burners:
            stop_group(burner)
        if node is not None:
            stop_group(node)
    return dict(
        outputs=log.outputs(), truth=feed.truth, stats=stats, wall=wall, cpu_used=cpu_used,
        sent=tick - window["sent"], processed=stats["count"] - window["processed"],
        node_received=node_counts.get("received", 0) - counted_before.get("received", 0),
        node_lost=node_counts.get("lost", 0) - counted_before.get("lost", 0))


def report_lines(args, m):
    outputs, truth, stats = m["outputs"], m["truth"], m["stats"]
    latencies = np.array([(r[0] - r[4]) * 1e3 for r in outputs])
    errors = np.array([math.hypot(r[2] - truth[key][0], r[3] - truth[key][1]) * 100.0
                       for r in outputs for key in [(r[1], round(r[4], 6))] if key in truth])
    return [
        "# simple_localization: per-detection cost and latency",
        "",
        "Command: `./scripts/ros scripts/bench_localization_load --towers %d --rate %g "
        "--duration %g --mode %s --busy %d`" % (args.towers, args.rate, args.duration, args.mode,
                                                args.busy),
        "",
        "Load: %d towers x %g Hz = %.0f detections/s offered (%.0f achieved by the publisher), "
        "one bot tag per frame, %d bots each seen by 2 towers (fused), mode %s, "
        "measured %.1f s after %.0f s warm-up; %d CPUs, shared with other work (load average "
        "%s at the end)." % (args.towers, args.rate, args.towers * args.rate, m["sent"] / m["wall"],
                             args.towers // 2, args.mode, m["wall"], args.warmup, os.cpu_count(),
                             "%.1f / %.1f / %.1f" % os.getloadavg()),
        "",
        "| figure | median | p95 | max |",
        "|---|---|---|---|",
        "| callback thread CPU per detection (ms) | %.3f | %.3f | |"
        % (stats["cpu_median_ms"], stats["cpu_p95_ms"]),
        "| receive to publish: callback entry to its last publish (ms) | %.3f | %.3f | |"
        % (stats["wall_median_ms"], stats["wall_p95_ms"]),
        "| image stamp to /simple_loc_bots received (ms) | %.2f | %.2f | %.2f |"
        % (np.median(latencies), percentile(latencies, 95), latencies.max()),
        "| position error vs truth at the image stamp (cm) | %.3f | %.3f | %.3f |"
        % (np.median(errors), percentile(errors, 95), errors.max()),
        "",
        "| detections sent | processed by the node | outputs received | node process CPU "
        "(% of one core) | node CPU per detection (ms, incl. ROS I/O) |",
        "|---|---|---|---|---|",
        "| %d | %d | %d | %.1f | %.3f |" % (
            m["sent"], m["processed"], len(outputs), 100.0 * m["cpu_used"] / m["wall"],
            1e3 * m["cpu_used"] / max(m["processed"], 1)),
        "",
        "| load shedding: sent in the window | received by the node | lost, counted and "
        "reported by the node (~input_stats, /diagnostics) | received + lost - sent "
        "(window edges) | busy processes beside it |",
        "|---|---|---|---|---|",
        "| %d | %d | %d (%.1f %%) | %+d | %d |" % (
            m["sent"], m["node_received"], m["node_lost"],
            100.0 * m["node_lost"] / max(m["node_received"] + m["node_lost"], 1),
            m["node_received"] + m["node_lost"] - m["sent"], args.busy),
        "",
        "Callback times come from the node's ~profile_stats (time.thread_time / perf_counter "
        "around each detection, over the whole run including warm-up); the node CPU is "
        "utime + stime from /proc/<pid>/stat over the measured window; latency uses the wall "
        "clock of this process against image stamps set at publish time (same host). "
        "Dropped by the node: %s." % (stats.get("dropped") or "nothing"),
    ]


def main():
    args = parse_args()
    workdir = tempfile.mkdtemp(prefix="bench_simple_localization_")
    try:
        towers, node_params = write_node_files(workdir, args.towers, args.mode)
        try:
            master = PrivateMaster()
        except WaitTimeout as error:
            sys.exit("bench_localization_load: %s" % error)
        os.environ["ROS_MASTER_URI"] = master.uri
        try:
            measured = measure(args, towers, node_params, master)
        finally:
            master.stop()
    finally:
        shutil.rmtree(workdir, ignore_errors=True)
    write_report(args.report, report_lines(args, measured))

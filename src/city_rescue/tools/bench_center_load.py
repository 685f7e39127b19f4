"""bench_center_load: CPU load of rescue_center_node with many bots at the localization rate.

Starts a private roscore (free port) and rescue_center_node (all bots monitored), publishes
synthetic /simple_loc_bots for --bots bots at --rate Hz each (bots driving along the lab map's
lanes, every tenth one parked so it gets classified STUCK_GENERAL and rescued), and samples the
centre's CPU time from /proc/<pid>/stat. Rescue agents are stood in for by one
/<veh>/autobot_info subscriber per bot in this process (the centre's publishing load is the
same; real agents, --agents, add 50 processes competing for the 2 cores). The subscribers'
message counts show that the centre kept up. Prints the figures and writes
reports/rescue_center_cpu.md.
"""
import argparse
import math
import os
import sys
import time
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.ros.master import PrivateMaster
from city_rescue.ros.processes import cpu_seconds, start as start_process, stop_group
from city_rescue.ros.waiting import WaitTimeout, wait_for_subscribers
from city_rescue.common import topics
from city_rescue.common.naming import veh_name
from city_rescue.tools.bench_report import write_report

REPO = PACKAGE_ROOT


def lane_pose(index, t):
    """A bot driving on the lab map's column-0 / row-5 lanes, parked ones for index % 10 == 0."""
    speed = 0.0 if index % 10 == 0 else 0.2
    lap = 2.9
    s = (index * 0.37 + speed * t) % lap
    if s < 1.45:
        return 0.4387, 1.8 + s * 0.7, 90.0
    return 0.1462, 2.8 - (s - 1.45) * 0.7, -90.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bots", type=int, default=50)
    parser.add_argument("--rate", type=float, default=20.0, help="poses per second per bot")
    parser.add_argument("--duration", type=float, default=20.0, help="measured seconds")
    parser.add_argument("--warmup", type=float, default=5.0)
    parser.add_argument("--agents", action="store_true",
                        help="let the centre spawn one rescue agent per bot (heavy)")
    parser.add_argument("--report", default=os.path.join(REPO, "reports", "rescue_center_cpu.md"))
    args = parser.parse_args()

    import rospy
    from std_msgs.msg import Float64MultiArray

    from city_rescue.msg import BotStatus

    try:
        master = PrivateMaster()
    except WaitTimeout as error:
        sys.exit("bench_center_load: %s" % error)
    env = master.env
    os.environ["ROS_MASTER_URI"] = master.uri
    centre = None
    try:
        centre_cmd = [
            sys.executable, os.path.join(REPO, "nodes", "rescue_center_node"),
            "__name:=rescue_center", "__ns:=/rescue",
            "_map_file:=%s" % os.path.join(REPO, "maps", "ethz_amod_lab_k31.yaml"),
            "_monitored:=all", "_spawn_agents:=%s" % ("true" if args.agents else "false"),
        ]
        centre = start_process(centre_cmd, env=env)

        rospy.init_node("bench_center_load", disable_signals=True)
        received = [0] * args.bots
        measuring = [False]

        def count(index):
            def on_info(_msg):
                if measuring[0]:
                    received[index] += 1
            return on_info
        if not args.agents:
            for index in range(args.bots):
                rospy.Subscriber(topics.autobot_info(veh_name(index + 1)), BotStatus,
                                 count(index), queue_size=100)
        pub = rospy.Publisher(topics.SIMPLE_LOC_BOTS, Float64MultiArray, queue_size=1000)
        if not wait_for_subscribers(pub, timeout=20.0):
            sys.exit("bench_center_load: rescue_center_node never subscribed")

        period = 1.0 / args.rate
        start = time.monotonic()
        next_tick = start
        sent = 0
        sample_start = None
        measured_from = start + args.warmup
        end = measured_from + args.duration
        cpu_start = wall_start = None
        while True:
            now = time.monotonic()
            if now >= end:
                break
            if sample_start is None and now >= measured_from:
                cpu_start, wall_start, sample_start = cpu_seconds(centre.pid), now, sent
                measuring[0] = True
            stamp = time.time()
            secs = math.floor(stamp)
            for index in range(args.bots):
                x, y, heading = lane_pose(index, now - start)
                pub.publish(Float64MultiArray(data=[index + 1, x, y, heading, secs,
                                                    (stamp - secs) * 1e9]))
            sent += args.bots
            next_tick += period
            delay = next_tick - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        cpu_used = cpu_seconds(centre.pid) - cpu_start
        wall = time.monotonic() - wall_start
        measuring[0] = False
        achieved = (sent - sample_start) / wall
        cpu_percent = 100.0 * cpu_used / wall
    finally:
        if centre is not None:
            stop_group(centre)
        master.stop()

    lines = [
        "# rescue_center CPU load",
        "",
        "Command: `./scripts/ros scripts/bench_center_load --bots %d --rate %g --duration %g%s`"
        % (args.bots, args.rate, args.duration, " --agents" if args.agents else ""),
        "",
        "| bots | rate per bot (Hz) | poses/s sent | autobot_info/s received | measured (s) "
        "| centre CPU (% of one core) |",
        "|---|---|---|---|---|---|",
        "| %d | %g | %.0f | %s | %.1f | %.1f |" % (
            args.bots, args.rate, achieved,
            "%.0f" % (sum(received) / wall) if not args.agents else "(agents)", wall, cpu_percent),
        "",
        "All bots monitored, every tenth parked (rescued as STUCK_GENERAL after 10 s); %s. "
        "CPU = (utime + stime) of the rescue_center_node process from /proc/<pid>/stat over the "
        "measured window, after %.0f s warm-up; %d CPUs on this machine."
        % ("one real rescue agent per bot" if args.agents
           else "agents stood in for by one autobot_info subscriber per bot", args.warmup,
           os.cpu_count()),
    ]
    write_report(args.report, lines)

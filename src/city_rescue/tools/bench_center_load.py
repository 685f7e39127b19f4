"""bench_center_load: CPU and memory of the rescue server with many bots at the localization rate.

Starts a private roscore (free port) and rescue_center_node (all bots monitored), publishes
synthetic poses for --bots bots at --rate Hz each (bots driving along the lanes of a synthetic
city, every tenth one standing across its lane, in distress and rescued: 10 rescues at once for
100 bots) as simple_localization does (--input batch: each pose on /simple_loc_bots and one
/simple_loc_bots_batch per tower frame of --bots-per-frame bots, which the centre takes;
per_pose: /simple_loc_bots only, the 2019 input), and samples CPU time (utime + stime) and
memory (RSS and PSS) of the centre and every process it started (its agents) from /proc over
the measured window.
--agents none: agents stood in for by one /<veh>/autobot_info subscriber per bot in this
process (their counts show that the centre kept up); processes: one real rescue_agent_node per
bot (2019); in_process: all real agents inside the centre. The window starts once every agent
is up and the bots across their lane are in rescue. Prints the figures with the load average and writes
reports/rescue_center_cpu.md (or --report).
"""
import argparse
import math
import os
import signal
import subprocess
import shutil
import sys
import tempfile
import time
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.common.pose import Pose2D
from city_rescue.ros.master import PrivateMaster
from city_rescue.ros.processes import cpu_seconds, descendants
from city_rescue.ros.waiting import WaitTimeout

REPO = PACKAGE_ROOT


def process_tree(root):
    """root and all its descendants (pids)."""
    return [root] + sorted(descendants([root]))


def _cmdline(pid):
    try:
        with open("/proc/%d/cmdline" % pid, "rb") as stream:
            return stream.read().decode(errors="replace")
    except OSError:
        return ""


def memory_mb(pids):
    """(RSS, PSS) summed over pids, MB; PSS shares libraries fairly between processes."""
    rss = pss = 0
    for pid in pids:
        try:
            with open("/proc/%d/smaps_rollup" % pid) as stream:
                for line in stream:
                    if line.startswith("Rss:"):
                        rss += int(line.split()[1])
                    elif line.startswith("Pss:"):
                        pss += int(line.split()[1])
        except OSError:
            continue
    return rss / 1024.0, pss / 1024.0


TILE = 0.585
ROW_TILES = 20          # a synthetic city of east-west streets, ten bots per street
BOTS_PER_ROW = 10
SPEED = 0.2             # m/s


def city_map_file(bots, directory):
    """A gd1 map with one horizontal street (two lanes) per ten bots: the lab map holds 49 bots
    at most, and synthetic bots must not drive through each other (that is a crash)."""
    rows = max(1, math.ceil(bots / BOTS_PER_ROW))
    path = os.path.join(directory, "bench_city_%d_streets.yaml" % rows)
    with open(path, "w") as stream:
        stream.write("tile_size: %g\ntiles:\n" % TILE)
        for _ in range(rows):
            stream.write("- [%s]\n" % ", ".join(["straight/E"] * ROW_TILES))
    return path


def lane_pose(index, t):
    """Bot index's pose at t: nine of ten drive east in their street's south lane, 1.3 m apart;
    the tenth stands across the north lane (in distress at once; it never turns, so its rescue
    lasts until the agent's max_rescue_time: ten rescues at once for 100 bots)."""
    row, slot = divmod(index, BOTS_PER_ROW)
    length = ROW_TILES * TILE
    if slot == 0:
        return 0.5 * length, (row + 0.75) * TILE, 90.0
    x = (slot * length / (BOTS_PER_ROW - 1) + SPEED * t) % length
    return x, (row + 0.25) * TILE, 0.0


def core_cost(bots, rate, duration, directory):
    """CPU s per sim s of the ROS-free core (classification, crash and sight checks, every
    in-process agent's logic at 20 Hz) for the same traffic, without ROS transport: the part
    of the centre's load that does not depend on how busy the machine is."""
    from city_rescue.common.city_map import CityMap
    from city_rescue.rescue.distress import DistressParams
    from city_rescue.rescue.rescue_agent_logic import BotView, RescueAgentLogic, RescueAgentParams
    from city_rescue.rescue.rescue_monitor import MonitoredSet, RescueMonitor
    from city_rescue.rescue.stuck_controller import StuckController, StuckControllerParams
    city_map = CityMap.load(city_map_file(bots, directory))
    monitor = RescueMonitor(city_map, DistressParams(), MonitoredSet.parse("all"))
    from city_rescue.rescue.closed_loop import ClosedLoopController, ClosedLoopParams
    agents = {bot: RescueAgentLogic(city_map, RescueAgentParams(), StuckController(StuckControllerParams()),
                                    ClosedLoopController(city_map, ClosedLoopParams()))
              for bot in range(1, bots + 1)}
    started = time.process_time()
    steps = int(duration * rate)
    tick_every = max(1, int(round(rate / 20.0)))
    for step in range(steps):
        t = 100.0 + step / rate
        for index in range(bots):
            x, y, heading = lane_pose(index, t - 100.0)
            monitor.on_pose(index + 1, Pose2D(x, y, math.radians(heading), t), t)
        if step % tick_every == 0:
            monitor.tick(t)
            for bot, logic in agents.items():
                record = monitor.record(bot)
                if record.in_rescue or logic.active:
                    logic.update(BotView(monitored=True, in_rescue=record.in_rescue,
                                         distress_class=record.distress_class,
                                         rescue_since=record.rescue_since,
                                         pose=record.pose))
                    logic.step(t)
    used = time.process_time() - started
    return used / duration, sum(r.in_rescue for r in monitor.bots.values())


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bots", type=int, default=50)
    parser.add_argument("--rate", type=float, default=20.0, help="poses per second per bot")
    parser.add_argument("--duration", type=float, default=20.0, help="measured seconds")
    parser.add_argument("--warmup", type=float, default=12.0,
                        help="s of poses before measuring (the bots across their lane get into rescue)")
    parser.add_argument("--agents", choices=("none", "processes", "in_process"), default="none",
                        help="rescue agents: stand-in subscribers, one process each, or in the centre")
    parser.add_argument("--agent-timeout", type=float, default=900.0,
                        help="wall s for every agent to come up")
    parser.add_argument("--input", choices=("batch", "per_pose"), default="batch",
                        help="poses as simple_localization sends them (per pose and one batch per "
                             "frame) or per pose only (2019)")
    parser.add_argument("--bots-per-frame", type=int, default=BOTS_PER_ROW,
                        help="bots in one tower frame (one batch); default: a tower per street")
    parser.add_argument("--report", default=os.path.join(REPO, "reports", "rescue_center_cpu.md"))
    parser.add_argument("--core", action="store_true",
                        help="only the ROS-free core for the same traffic (no master, no nodes)")
    args = parser.parse_args()
    if args.core:
        with tempfile.TemporaryDirectory(prefix="bench_center_load_") as work:
            cpu, rescues = core_cost(args.bots, args.rate, args.duration, work)
        print("core of the centre and its agents, %d bots at %g Hz, %g sim s: %.1f %% of one core "
              "(%.0f us per pose), %d in rescue at the end; load average %.1f"
              % (args.bots, args.rate, args.duration, 100.0 * cpu, 1e6 * cpu / (args.bots * args.rate),
                 rescues, os.getloadavg()[0]))
        return

    import rosgraph
    import rospy
    from std_msgs.msg import Float64MultiArray, Header

    from city_rescue.common import topics
    from city_rescue.msg import BotStatus, BotStatusArray, SimpleLocBotsBatch

    work = tempfile.mkdtemp(prefix="bench_center_load_")
    try:
        roscore = PrivateMaster(timeout=120.0)
    except WaitTimeout as error:
        sys.exit("bench_center_load: %s" % error)
    env = roscore.env
    os.environ["ROS_MASTER_URI"] = roscore.uri
    processes = []
    centre = None
    try:
        centre_cmd = [
            sys.executable, os.path.join(REPO, "nodes", "rescue_center_node"),
            "__name:=rescue_center", "__ns:=/rescue",
            "_map_file:=%s" % city_map_file(args.bots, work),
            "_monitored:=all", "_spawn_agents:=%s" % ("false" if args.agents == "none" else "true"),
            "_agent_mode:=%s" % ("processes" if args.agents == "none" else args.agents),
        ]
        agent_file = os.path.join(REPO, "config", "rescue_agent.yaml")
        subprocess.run(["rosparam", "load", agent_file, "/rescue/rescue_center/agent"], env=env,
                       check=True)
        centre = subprocess.Popen(centre_cmd, env=env, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL, start_new_session=True)
        processes.append(centre)

        rospy.init_node("bench_center_load", disable_signals=True)
        received = [0] * args.bots
        measuring = [False]

        def count(index):
            def on_info(_msg):
                if measuring[0]:
                    received[index] += 1
            return on_info
        in_rescue = []          # bots in rescue, one sample per /rescue/status in the window
        lag = [0.0]             # s: oldest pose in the centre's view (poses are stamped now)

        def on_status(msg):
            if measuring[0] and msg.bots:
                in_rescue.append(sum(b.in_rescue for b in msg.bots))
                lag[0] = max(lag[0], time.time() - min(b.header.stamp.to_sec() for b in msg.bots))
        rospy.Subscriber("/rescue/status", BotStatusArray, on_status, queue_size=5)
        # Every bot's autobot_info stands in for its agent; with real agents two bots (one in
        # rescue, one driving) tell how many poses the centre processed (one autobot_info per
        # pose). Hosted agents need no autobot_info subscriber: every one the bench adds costs
        # the centre its serialization and sending, 20 a second (ten were 13 % of its time, py-spy).
        listened = range(args.bots) if args.agents == "none" else range(min(2, args.bots))
        for index in listened:
            rospy.Subscriber("/autobot%02d/autobot_info" % (index + 1), BotStatus,
                             count(index), queue_size=100)
        pub = rospy.Publisher(topics.SIMPLE_LOC_BOTS, Float64MultiArray, queue_size=1000)
        batch_pub = rospy.Publisher(topics.SIMPLE_LOC_BOTS_BATCH, SimpleLocBotsBatch, queue_size=1000) \
            if args.input == "batch" else None
        centre_input = batch_pub if batch_pub is not None else pub
        deadline = time.monotonic() + 120.0      # a loaded machine starts nodes slowly
        while centre_input.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.1)
        if centre_input.get_num_connections() == 0:
            sys.exit("bench_center_load: rescue_center_node never subscribed")

        master = rosgraph.Master("/bench_center_load")
        agents_up = [args.agents == "none"]

        def all_agents_up():
            """Every bot's rescueDone has a publisher (its agent, either mode)."""
            if not agents_up[0]:
                publishers = master.getSystemState()[0]
                done = [t for t, nodes in publishers if t.endswith("/rescueDone") and nodes]
                agents_up[0] = len(done) >= args.bots
            return agents_up[0]

        period = 1.0 / args.rate
        start = time.monotonic()
        next_tick = start
        sent = 0
        sample_start = None
        measured_from = end = None
        agents_ready_s = None
        cpu_start = wall_start = None
        next_check = start
        while True:
            now = time.monotonic()
            if measured_from is None and now >= next_check:
                next_check = now + 2.0
                if all_agents_up():
                    agents_ready_s = now - start
                    measured_from = now + args.warmup
                    end = measured_from + args.duration
                elif now - start > args.agent_timeout:
                    sys.exit("bench_center_load: agents not up after %.0f s" % args.agent_timeout)
            if end is not None and now >= end:
                break
            if sample_start is None and measured_from is not None and now >= measured_from:
                tree = process_tree(centre.pid)
                cpu_start = sum(cpu_seconds(pid, gone=0.0) for pid in tree)
                wall_start, sample_start = now, sent
                load_start = os.getloadavg()
                measuring[0] = True
            stamp = time.time()
            secs = math.floor(stamp)
            rows = [[index + 1, *lane_pose(index, now - start), secs, (stamp - secs) * 1e9]
                    for index in range(args.bots)]
            if batch_pub is not None:       # a frame's batch first, as simple_localization
                header = Header(stamp=rospy.Time(secs, int((stamp - secs) * 1e9)), frame_id="map")
                for first in range(0, args.bots, args.bots_per_frame):
                    batch_pub.publish(SimpleLocBotsBatch(header=header, rows=[
                        value for row in rows[first:first + args.bots_per_frame] for value in row]))
            for row in rows:
                pub.publish(Float64MultiArray(data=row))
            sent += args.bots
            next_tick += period
            delay = next_tick - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        tree_end = process_tree(centre.pid)
        cpu_used = sum(cpu_seconds(pid, gone=0.0) for pid in tree_end) - cpu_start
        wall = time.monotonic() - wall_start
        measuring[0] = False
        rss, pss = memory_mb(tree_end)
        load_end = os.getloadavg()
        achieved = (sent - sample_start) / wall
        processed = sum(received) / wall * args.bots / len(listened)
        cpu_percent = 100.0 * cpu_used / wall
        # CPU per pose does not depend on how much CPU the loaded machine granted:
        projected = cpu_percent * args.bots * args.rate / processed if processed > 0 else float("nan")
    finally:
        agents = [pid for pid in process_tree(centre.pid) if pid != centre.pid] if centre else []
        for process in reversed(processes):
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
        for process in reversed(processes):
            try:
                process.wait(timeout=60)      # 100 agent processes take a while to stop
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
        for pid in agents:                    # agents in their own process groups
            if "rescue_agent" in _cmdline(pid):
                os.kill(pid, signal.SIGKILL)
        roscore.stop()
        shutil.rmtree(work, ignore_errors=True)

    rescues = "%d-%d" % (min(in_rescue), max(in_rescue)) if in_rescue else "-"
    lines = [
        "# rescue server CPU and memory",
        "",
        "Command: `nice -n 10 ./scripts/ros scripts/bench_center_load --bots %d --rate %g --duration %g "
        "--agents %s --input %s --bots-per-frame %d`" % (args.bots, args.rate, args.duration, args.agents,
                                                          args.input, args.bots_per_frame),
        "",
        "| bots | agents | processes | rate per bot (Hz) | poses/s sent | poses/s processed "
        "| in rescue | oldest pose seen (s) | measured (s) | CPU (% of one core) | CPU at full rate "
        "(% of one core) | RSS (MB) | PSS (MB) | load average (start, end) | agents up after (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        "| %d | %s | %d | %g | %.0f | %.0f | %s | %.2f | %.1f | %.1f | %.1f | %.0f | %.0f | %.1f, %.1f "
        "| %.0f |" % (
            args.bots, args.agents, len(tree_end), args.rate, achieved, processed, rescues, lag[0],
            wall, cpu_percent, projected, rss, pss, load_start[0], load_end[0], agents_ready_s),
        "",
        "A synthetic city of one street per ten bots (the lab map holds 49); all bots monitored, "
        "every tenth standing across its lane (in distress at once; the synthetic "
        "bots do not move, so those rescues last for the whole window); %s; %s. CPU = (utime + stime) "
        "of rescue_center_node and every process it started, from /proc over the measured window; "
        "memory at its end (PSS counts shared libraries once). 'Oldest pose seen': the largest age "
        "of a bot's pose in /rescue/status over the window (the centre keeping up: about the "
        "status period 0.5 s). 'CPU at full rate' = CPU / poses processed * poses sent per "
        "second of the target (bots x rate): what the centre needs when it gets the CPU it asks "
        "for (autobot_info of two bots counts the poses processed). %d CPUs on this machine, shared with "
        "other work: the load average says how much."
        % ({"none": "agents stood in for by one autobot_info subscriber per bot",
            "processes": "one real rescue_agent_node process per bot",
            "in_process": "every real rescue agent inside the centre's process"}[args.agents],
           "poses on /simple_loc_bots and in one /simple_loc_bots_batch per frame of %d bots (as "
           "simple_localization; the centre takes the batches)" % args.bots_per_frame
           if args.input == "batch" else "poses on /simple_loc_bots only (one message per pose, 2019)",
           os.cpu_count()),
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    os.makedirs(os.path.dirname(args.report), exist_ok=True)
    with open(args.report, "w") as stream:
        stream.write(text)
    print("written to %s" % args.report)

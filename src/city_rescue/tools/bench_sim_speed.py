"""Benchmark the simulated lab: sim seconds per wall second, for several bot counts.

  bench_sim_speed [--bots 3 10] [--duration 60] [--with-bot-nodes]
For each count it runs the ROS-free core alone and then city_sim as fast as it can
(rtf 0) under its own roscore (free port), by default with the simulator playing
the bot side itself (the node alone); --with-bot-nodes adds the real fsm,
car_cmd_switch and kinematics nodes of every bot. Prints a table and writes
reports/bench_sim_speed.md.
"""
import argparse
import os
import re
import subprocess
import sys
import time

from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.ros.processes import free_port

REPO = PACKAGE_ROOT

from city_rescue.sim.lane_graph import LaneGraph
from city_rescue.sim.world import World, WorldParams

LAB_MAP = os.path.join(REPO, "maps", "ethz_amod_lab_k31.yaml")
RESULT = re.compile(r"([\d.]+) sim s in ([\d.]+) wall s")


def bench_core(bots, duration):
    world = World(LaneGraph.from_yaml(LAB_MAP), WorldParams(internal_bot_side=True), seed=0)
    world.place_bots(list(range(1, bots + 1)))
    start, steps = time.monotonic(), int(duration * 50)
    for k in range(steps):
        world.step(0.02)
        if k % 2 == 1:
            world.control(0.04)
        if k % 10 == 9:
            world.truths()
    return duration / (time.monotonic() - start)


def bench_node(bots, duration, bot_nodes):
    cmd = [os.path.join(REPO, "scripts", "ros"), "roslaunch", "-p", str(free_port()), "city_rescue",
           "sim_lab.launch", "bots:=%d" % bots, "rtf:=0", "duration:=%s" % duration,
           "bot_side:=%s" % ("nodes" if bot_nodes else "internal"), "output:=screen"]
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          timeout=600, env=dict(os.environ, ROSCONSOLE_STDOUT_LINE_BUFFERED="1"))
    match = RESULT.search(proc.stdout)
    if not match:
        print(proc.stdout[-3000:], file=sys.stderr)
        raise SystemExit("bench_sim_speed: city_sim printed no timing line")
    return float(match.group(1)) / float(match.group(2))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bots", type=int, nargs="+", default=[3, 10])
    parser.add_argument("--duration", type=float, default=60.0, help="sim s per run")
    parser.add_argument("--with-bot-nodes", action="store_true")
    args = parser.parse_args()
    what = "city_sim + bot-side nodes" if args.with_bot_nodes else "city_sim alone"
    rows = []
    for bots in args.bots:
        core = bench_core(bots, args.duration)
        node = bench_node(bots, args.duration, args.with_bot_nodes)
        rows.append((bots, core, node))
        print("%2d bots: core %.1f sim s/wall s, %s %.1f sim s/wall s" % (bots, core, what, node))
    os.makedirs(os.path.join(REPO, "reports"), exist_ok=True)
    path = os.path.join(REPO, "reports", "bench_sim_speed.md")
    with open(path, "w") as report:
        report.write("# Simulator speed (lab map, %.0f sim s per run, %d CPUs)\n\n" % (args.duration, os.cpu_count()))
        report.write("| bots | core alone (sim s / wall s) | %s, rtf 0 (sim s / wall s) |\n|---|---|---|\n" % what)
        for bots, core, node in rows:
            report.write("| %d | %.1f | %.1f |\n" % (bots, core, node))
    print("report: %s" % path)

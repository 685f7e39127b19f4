"""bench_rescue: both rescue modes on the same distressed bots, many maps, in seconds.

For each map, bots are put on random lane points (seeded) and put in distress by the
simulator's own faults (city_rescue.sim.faults): off_road on straights and curves
(OUT_OF_LANE), turn_around on straights (WRONG_HEADING), stall on straights and curves
(STUCK_GENERAL), and a bot stopped 40 % into an intersection turn (STUCK_IN_INTERSECTION).
With --crowd a second bot stands still near the distressed one (an obstacle: touching it
is a collision). Every start is rescued by every mode (city_rescue.sim.rescue_trial: the
real agent logic, poses at 15 Hz arriving 0.15-0.25 s late with noise, the simulator's
plant and lane graph as the judge). Prints a table and writes a markdown report with PNG
plots (city_rescue.monitoring.rescue_report), default reports/bench_rescue.md.

This isolates the agent: no centre, no detection delay, no lane following after the
hand-over. scripts/scenarios measures the whole lab.
"""
import argparse
import glob
import math
import os
import random
import sys
import time

from city_rescue.common.city_map import CityMap, MapError
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.monitoring.rescue_report import percentile, write_report
from city_rescue.rescue import distress
from city_rescue.rescue.closed_loop import ClosedLoopController
from city_rescue.rescue.rescue_agent_logic import MODES, RescueAgentLogic, RescueAgentParams
from city_rescue.rescue.stuck_controller import StuckController
from city_rescue.sim.lane_graph import LaneGraph
from city_rescue.sim.rescue_trial import TrialParams, run_trial
from city_rescue.sim.scoring import tile_class
from city_rescue.sim.world import World

CASES = (  # (fault, lane kinds it starts from, distress class)
    ("off_road", ("straight", "curve_left", "curve_right"), distress.OUT_OF_LANE),
    ("turn_around", ("straight",), distress.WRONG_HEADING),
    ("stall", ("straight", "curve_left", "curve_right"), distress.STUCK_GENERAL),
    ("freeze_in_intersection", ("3way_left", "3way_right", "4way"), distress.STUCK_IN_INTERSECTION),
)


def distressed_starts(graph, fault, kinds, count, rng, crowd):
    """[(start pose, tile kind, other bots)] of bots the simulator put in distress."""
    segments = [s for s in graph.segments if s.tile_kind in kinds and
                (fault != "freeze_in_intersection" or s.turn != "straight")]
    starts = []
    attempts = 0
    while segments and len(starts) < count and attempts < 50 * count:
        attempts += 1
        seg = rng.choice(segments)
        world = World(graph, seed=attempts)
        try:
            if fault == "freeze_in_intersection":
                bot = world.add_bot_on_lane(1, seg.index, 0.4 * seg.length)
            else:
                bot = world.add_bot_on_lane(1, seg.index, rng.uniform(0.1, 0.9) * seg.length)
        except ValueError:
            continue
        if fault != "freeze_in_intersection" and not world.inject_fault(fault, 1)[0]:
            continue
        start = (bot.body.x, bot.body.y, math.degrees(bot.body.theta))
        others = []
        if crowd:
            other = _bystander(graph, start, rng)
            if other is None:
                continue
            others.append(other)
        starts.append((start, seg.tile_kind, others))
    return starts


def _bystander(graph, start, rng):
    """A lane point 0.3-0.6 m from the start (a bot standing near the distressed one)."""
    for _ in range(50):
        seg = rng.choice(graph.segments)
        x, y, heading = seg.point_at(rng.uniform(0.0, seg.length))
        if 0.3 <= math.hypot(x - start[0], y - start[1]) <= 0.6:
            return x, y, math.degrees(heading)
    return None


def make_logic(city_map, mode, controller):
    params = RescueAgentParams(mode=mode)
    return RescueAgentLogic(city_map, params, StuckController(),
                            controller if mode == "closed_loop" else None)


def load_maps(paths):
    maps = []
    for path in paths:
        try:
            city_map, graph = CityMap.load(path), LaneGraph.from_yaml(path)
        except (MapError, ValueError, KeyError) as error:
            print("skipping %s: %s" % (path, error), file=sys.stderr)
            continue
        if not graph.segments:
            print("skipping %s: no lane" % path, file=sys.stderr)
            continue
        maps.append((os.path.splitext(os.path.basename(path))[0], city_map, graph))
    return maps


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--maps", nargs="+", default=sorted(glob.glob(os.path.join(PACKAGE_ROOT, "maps",
                                                                                   "*.yaml"))))
    parser.add_argument("--trials", type=int, default=20, help="starts per fault kind and map")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--modes", default=",".join(MODES))
    parser.add_argument("--crowd", action="store_true", help="a still bot 0.3-0.6 m from each start")
    parser.add_argument("--max-time", type=float, default=60.0, help="s per rescue")
    parser.add_argument("--out", default=os.path.join(PACKAGE_ROOT, "reports", "bench_rescue.md"))
    args = parser.parse_args(argv)
    modes = args.modes.split(",")
    unknown = [m for m in modes if m not in MODES]
    if unknown or args.trials < 1:
        parser.error("--modes: known %s; --trials >= 1" % ", ".join(MODES))
    maps = load_maps(args.maps)
    if not maps:
        parser.error("no usable map")
    params = TrialParams(max_time=args.max_time)
    trials = []
    started = time.monotonic()
    for name, city_map, graph in maps:
        controller = ClosedLoopController(city_map)
        rng = random.Random("%s/%d" % (name, args.seed))
        for fault, kinds, distress_class in CASES:
            for k, (start, tile_kind, others) in enumerate(
                    distressed_starts(graph, fault, kinds, args.trials, rng, args.crowd)):
                for mode in modes:
                    result = run_trial(make_logic(city_map, mode, controller), graph, start, others,
                                       distress_class, seed=k, params=params)
                    trials.append({"mode": mode, "map": name, "class": distress.class_name(distress_class),
                                   "tile": tile_class(tile_kind), "success": result.success,
                                   "time_s": result.time_s if result.success else None,
                                   "collisions": result.collisions, "left_map": result.left_map,
                                   "start": start, "outcome": result.outcome})
        print("%s: %d trials so far, %.0f s wall" % (name, len(trials), time.monotonic() - started),
              flush=True)
    wall = time.monotonic() - started
    notes = ["`bench_rescue --trials %d --seed %d%s`, maps: %s; %.0f s wall (load average %s)."
             % (args.trials, args.seed, " --crowd" if args.crowd else "", ", ".join(m[0] for m in maps),
                wall, " ".join("%.1f" % v for v in os.getloadavg())),
             "The agent alone (city_rescue.sim.rescue_trial): poses at 15 Hz, 0.15-0.25 s late, "
             "1 cm / 2 deg noise; success = the agent reports done and the simulator's lane graph "
             "has the bot within 0.115 m and 30 deg of a lane; time = rescue start to done."]
    write_report(trials, args.out, "Rescue agent benchmark", notes)
    for mode in modes:
        mine = [t for t in trials if t["mode"] == mode]
        times = [t["time_s"] for t in mine if t["success"]]
        print("%-14s %4d/%4d rescued (%.1f %%), median %.1f s, p95 %.1f s, collisions %d, left map %d"
              % (mode, len(times), len(mine), 100.0 * len(times) / max(1, len(mine)),
                 percentile(times, 50) or 0.0, percentile(times, 95) or 0.0,
                 sum(t["collisions"] for t in mine), sum(t["left_map"] for t in mine)))
    print("report: %s (%.0f s wall)" % (args.out, wall))
    return 0

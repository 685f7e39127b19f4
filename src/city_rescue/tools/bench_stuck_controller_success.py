"""bench_stuck_controller_success: how often the rescue loop brings a bot back, per delta_d sign rule.

Samples distressed start poses on a map (a lane point pushed sideways by up to --offset m and
turned by up to --turn deg; kept when classified OUT_OF_LANE or WRONG_HEADING), then runs the
real rescue agent logic (city_rescue.rescue.rescue_agent_logic, config defaults) against a unicycle
bot driven through the Duckiebot kinematics (city_rescue.duckiebot.kinematics: v / omega clamps and duty
saturation), whose poses reach the agent --latency s late (0.25 s: the 2019 tag detection
lag). The same starts are used for every rule. Prints a table and writes
reports/stuck_controller_rules.md.
"""
import argparse
import math
import os
import random
import statistics

from city_rescue.common.angles import wrap_angle
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.common.pose import Pose2D

REPO = PACKAGE_ROOT

from city_rescue.rescue import distress
from city_rescue.common.city_map import CityMap
from city_rescue.rescue.distress import DistressParams, PoseHistory, classify
from city_rescue.duckiebot.kinematics import KinematicsParams, forward, inverse
from city_rescue.rescue.rescue_agent_logic import (DONE, BotView, RescueAgentLogic,
                                            RescueAgentParams)
from city_rescue.rescue.stuck_controller import (DISTANCE_SIGN_RULES, StuckController,
                                          StuckControllerParams)
from city_rescue.tools.bench_report import write_report

PHYSICS_DT = 0.01
AGENT_DT = 0.05
KINEMATICS = KinematicsParams()


def sample_starts(city_map, count, offset, turn, rng):
    starts = []
    size = city_map.tile_size * max(city_map.width, city_map.height)
    while len(starts) < count:
        x, y = rng.uniform(0, size), rng.uniform(0, size)
        if not city_map.is_on_road(x, y) or city_map.is_intersection(x, y):
            continue
        lane = city_map.ideal_position(x, y)
        heading = city_map.ideal_heading(x, y)
        if lane is None or heading is None:
            continue
        side = rng.uniform(-offset, offset)
        pose = Pose2D(lane[0] - math.sin(heading) * side, lane[1] + math.cos(heading) * side,
                      heading + math.radians(rng.uniform(-turn, turn)), 0.0)
        history = PoseHistory(0.5)
        history.add(pose)
        distress_class = classify(history, "LANE_FOLLOWING", 0.0, city_map, DistressParams())
        if distress_class in (distress.OUT_OF_LANE, distress.WRONG_HEADING):
            starts.append((pose, distress_class))
    return starts


def rescue(city_map, start, distress_class, rule, latency, params):
    """(outcome or None, seconds, final pose) of one closed-loop rescue."""
    logic = RescueAgentLogic(city_map, params, StuckController(StuckControllerParams(
        distance_sign=rule)))
    x, y, heading = start.x, start.y, start.heading_rad
    past = []           # poses, for the latency
    command = (0.0, 0.0)
    t = 0.0
    next_agent = 0.0
    while t < params.max_rescue_time + 1.0:
        past.append(Pose2D(x, y, heading, t))
        if t >= next_agent:
            seen = [p for p in past if p.stamp <= t - latency]
            if seen:
                past = past[len(seen) - 1:]
                logic.update(BotView(True, True, distress_class, 0.0, seen[-1]))
            step = logic.step(t)
            if step.command is not None:
                command = forward(*inverse(step.command[0], step.command[1], KINEMATICS),
                                  KINEMATICS)
            if step.outcome is not None:
                return step.outcome, t, (x, y, heading)
            next_agent += AGENT_DT
        v, omega = command
        x += v * math.cos(heading) * PHYSICS_DT
        y += v * math.sin(heading) * PHYSICS_DT
        heading = wrap_angle(heading + omega * PHYSICS_DT)
        t += PHYSICS_DT
    return None, t, (x, y, heading)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--map", default=os.path.join(REPO, "maps", "ethz_amod_lab_k31.yaml"))
    parser.add_argument("--starts", type=int, default=200)
    parser.add_argument("--offset", type=float, default=0.3, help="max sideways push, m")
    parser.add_argument("--turn", type=float, default=90.0, help="max heading change, deg")
    parser.add_argument("--latency", type=float, default=0.25, help="pose latency, s")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--report", default=os.path.join(REPO, "reports",
                                                         "stuck_controller_rules.md"))
    args = parser.parse_args()

    city_map = CityMap.load(args.map)
    params = RescueAgentParams(mode="faithful_2019")
    starts = sample_starts(city_map, args.starts, args.offset, args.turn, random.Random(args.seed))
    rows = []
    for rule in DISTANCE_SIGN_RULES:
        times = []
        for pose, distress_class in starts:
            outcome, seconds, _ = rescue(city_map, pose, distress_class, rule, args.latency, params)
            if outcome == DONE:
                times.append(seconds)
        times.sort()
        rows.append("| %s | %d | %.0f %% | %s | %s |" % (
            rule, len(starts), 100.0 * len(times) / len(starts),
            "%.1f" % statistics.median(times) if times else "-",
            "%.1f" % times[int(0.9 * (len(times) - 1))] if times else "-"))
    lines = [
        "# Stuck controller: delta_d sign rules compared",
        "",
        "Command: `./scripts/ros scripts/bench_stuck_controller_success --starts %d --offset %g --turn %g "
        "--latency %g --seed %d`" % (args.starts, args.offset, args.turn, args.latency, args.seed),
        "",
        "Map %s; starts: a lane point pushed sideways up to %.2f m and turned up to %.0f deg, "
        "kept when OUT_OF_LANE or WRONG_HEADING; rescue loop and Table I parameters as in "
        "config/rescue_agent.yaml; unicycle bot through the 2019 kinematics, poses %.2f s late; failure = not ready within "
        "max_rescue_time (%.0f s)." % (os.path.basename(args.map), args.offset, args.turn,
                                       args.latency, params.max_rescue_time),
        "",
        "| rule | starts | rescued (ready for lane following) | median time (s) "
        "| 90th percentile time (s) |",
        "|---|---|---|---|---|",
    ] + rows
    write_report(args.report, lines)

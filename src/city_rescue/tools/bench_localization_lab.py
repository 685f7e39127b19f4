"""Benchmark simple_localization on simulated lab data as a real lab delivers it.

  bench_localization_lab [--duration 60] [--seed 3] [--out reports/bench_localization_lab.md]

ROS-free: the simulator core drives bots on the lab map (one normal, one crawling at
0.05 m/s, one stopping and going, one standing still); the simulated towers
(sim.tower_observer: distorted cameras, pixel noise, IPPE, 15-20 Hz, delivered 0.15-0.25 s
after the image, interleaved out of order across towers) see them with their true poses;
the localizer knows the towers only as a calibration leaves them (sim.calibration_error:
2 cm, 1 deg). Detections are fed in delivery order to the localizer with each estimator
(kalman, fusion) and each tag position (ray_plane, pnp). Figures per configuration:
- share of bot detections used (kalman: every estimate taken by the filter; fusion: an
  estimate that produced an output);
- cross-tower agreement: |(A - truth) - (B - truth)| of two towers' own estimates of one
  bot at image times within 30 ms, median and p95;
- pose error of the outputs against the ground truth at their stamp, median and p95;
- the largest implied speed (distance / stamp difference of consecutive outputs) of the
  still, the crawling and the stop-and-go bot;
errors and speeds after a `--warmup` (1 s: new tracks, floor-tag misfits not learnt yet);
- the estimator's added latency: CPU time of one estimator call (thread time, so that the
  machine's load does not count), median, p95, max.
Writes a markdown report with a plot; run it with nice -n 10 and quote `uptime`.
"""
import argparse
import math
import os
import time
from collections import defaultdict

import numpy as np

from city_rescue.common.city_map import CityMap
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.common.watchtowers import load_watchtowers
from city_rescue.localization.estimator import EstimatorParams
from city_rescue.localization.localizer import InputRejected, Localizer, LocalizerParams
from city_rescue.sim.calibration_error import CalibrationError, miscalibrated
from city_rescue.sim.driving import PROFILES, DrivingProfile
from city_rescue.sim.lane_graph import PHYSICAL_LANE_OFFSET, LaneGraph
from city_rescue.sim.tower_observer import ObserverParams, TowerObserver
from city_rescue.sim.world import World, WorldParams

LAB_MAP = os.path.join(PACKAGE_ROOT, "maps", "ethz_amod_lab_k31.yaml")
LAB_TOWERS = os.path.join(PACKAGE_ROOT, "config", "watchtowers", "ethz_amod_lab_k31.yaml")
BOTS = {1: ("normal", PROFILES["normal"]), 2: ("crawl", PROFILES["crawl"]),
        3: ("stop_and_go", PROFILES["stop_and_go"]), 4: ("still", DrivingProfile(speed_scale=0.0))}
# (estimator, tag position, floor-tag correction)
CONFIGS = [("kalman", "pnp", True), ("kalman", "ray_plane", True), ("kalman", "pnp", False),
           ("kalman", "ray_plane", False), ("fusion", "pnp", False), ("fusion", "ray_plane", False)]


def simulate(duration, seed):
    """(truth {stamp: {bot: (x, y, theta)}}, detections in delivery order)."""
    world = World(LaneGraph.from_yaml(LAB_MAP, PHYSICAL_LANE_OFFSET),
                  WorldParams(internal_bot_side=True), seed=seed, start_time=100.0)
    world.place_bots(sorted(BOTS))
    for number, (_, profile) in BOTS.items():
        world.set_driving(number, profile)
    observer = TowerObserver(load_watchtowers(LAB_TOWERS), ObserverParams(), seed=seed,
                             start_time=world.now, floor_tags=CityMap.load(LAB_MAP).floor_tags)
    truth, delivered = {}, []
    for step in range(int(duration / 0.02)):
        world.step(0.02)
        if step % 2 == 1:
            world.control(0.04)
        snapshot = [(t.bot_number, t.x, t.y, t.theta) for t in world.truths()]
        stamp = round(world.now, 6)
        truth[stamp] = {b: (x, y, th) for b, x, y, th in snapshot}
        observer.capture(world.now, snapshot)
        delivered.extend(observer.deliver(world.now))
    return truth, delivered


def truth_at(truth, stamp):
    return truth.get(round(stamp, 6))


def run(config, detections, truth, towers, kalman=EstimatorParams(), warmup=1.0):
    estimator, tag_position, floor_correction = config
    localizer = Localizer(LocalizerParams(estimator=estimator, tag_position=tag_position,
                                          floor_correction=floor_correction, kalman=kalman),
                          floor_tags=CityMap.load(LAB_MAP).floor_tags)
    for tower in towers:
        localizer.set_tower_pose(tower.name, "config", tower.map_from_camera)
    used = total = 0
    latencies, per_tower, outputs = [], defaultdict(list), defaultdict(list)
    add = localizer.fusion.add
    timed = []

    def timed_add(estimate):
        start = time.thread_time()     # CPU time: what the call costs, not the machine's load
        result = add(estimate)
        timed.append(time.thread_time() - start)
        return result
    localizer.fusion.add = timed_add
    for d in detections:
        now = d.deliver_at
        if d.bot_number == 0:
            try:
                localizer.process(d.tower, d.tag_id, d.stamp, d.translation.tolist(),
                                  d.quaternion().tolist(), d.pose_error, now)
            except InputRejected:
                pass
            continue
        try:
            result = localizer.process(d.tower, d.tag_id, d.stamp, d.translation.tolist(),
                                       d.quaternion().tolist(), d.pose_error, now)
        except InputRejected:
            total += 1
            continue
        total += 1
        if result.dropped in (None, "late", "between_outputs") if estimator == "kalman" \
                else result.fused is not None:
            used += 1
        e = result.estimate
        per_tower[e.bot].append((e.stamp, e.tower, e.x, e.y))
        if result.fused is not None:
            outputs[result.fused.bot].append((result.fused.stamp, result.fused.x, result.fused.y))
    latencies = np.array(timed) * 1e3
    return summarise(used, total, latencies, per_tower, outputs, truth, min(truth) + warmup)


def summarise(used, total, latencies, per_tower, outputs, truth, warmup_until):
    agreement = []
    for bot, estimates in per_tower.items():
        estimates.sort()
        for i, (stamp, tower, x, y) in enumerate(estimates):
            true = truth_at(truth, stamp)[bot]
            for other in estimates[i + 1:]:
                if other[0] - stamp > 0.03:
                    break
                if other[1] == tower:
                    continue
                other_true = truth_at(truth, other[0])[bot]
                agreement.append(math.hypot((x - true[0]) - (other[2] - other_true[0]),
                                            (y - true[1]) - (other[3] - other_true[1])))
    errors, implied = [], defaultdict(float)
    for bot, poses in outputs.items():
        poses = [p for p in poses if p[0] >= warmup_until]
        for stamp, x, y in poses:
            true = truth_at(truth, stamp)[bot]
            errors.append(math.hypot(x - true[0], y - true[1]))
        for a, b in zip(poses, poses[1:]):
            if b[0] > a[0]:
                implied[bot] = max(implied[bot], math.hypot(b[1] - a[1], b[2] - a[2]) / (b[0] - a[0]))
            else:
                implied[bot] = math.inf
    return {
        "used": used / max(1, total), "detections": total,
        "agreement_median": float(np.median(agreement)), "agreement_p95": float(np.percentile(agreement, 95)),
        "error_median": float(np.median(errors)), "error_p95": float(np.percentile(errors, 95)),
        "implied_still": implied[4], "implied_crawl": implied[2], "implied_stop_and_go": implied[3],
        "latency_median_ms": float(np.median(latencies)), "latency_p95_ms": float(np.percentile(latencies, 95)),
        "latency_max_ms": float(np.max(latencies)), "errors": errors,
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--duration", type=float, default=60.0, help="sim s (default 60)")
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--warmup", type=float, default=1.0,
                        help="sim s not scored at the start (default 1)")
    parser.add_argument("--out", default=os.path.join("reports", "bench_localization_lab.md"))
    args = parser.parse_args(argv)
    started = time.monotonic()
    truth, detections = simulate(args.duration, args.seed)
    towers = miscalibrated(load_watchtowers(LAB_TOWERS), CalibrationError(), args.seed)
    bot_detections = [d for d in detections if d.bot_number]
    out_of_order = sum(1 for a, b in zip(bot_detections, bot_detections[1:]) if b.stamp < a.stamp)
    print("%d detections (%d of bots) in %.0f sim s, %.0f %% of the bots' delivered out of stamp "
          "order (%.0f s wall)" % (len(detections), len(bot_detections), args.duration,
                                   100.0 * out_of_order / max(1, len(bot_detections)),
             time.monotonic() - started))
    header = ("| estimator | tag position | floor correction | used | agreement median / p95 (cm) | error median / p95 (cm) "
              "| implied speed still / crawl / stop-and-go (m/s) | latency median / p95 / max (ms) |")
    lines = [header, "|" + "---|" * 8]
    results = {}
    for config in CONFIGS:
        r = results[config] = run(config, detections, truth, towers, warmup=args.warmup)
        lines.append("| %s | %s | %s | %.1f %% | %.2f / %.2f | %.2f / %.2f | %.3f / %.3f / %.3f | %.3f / %.3f / %.2f |" % (
            config[0], config[1], "yes" if config[2] else "no", 100.0 * r["used"], 100 * r["agreement_median"], 100 * r["agreement_p95"],
            100 * r["error_median"], 100 * r["error_p95"], r["implied_still"], r["implied_crawl"],
            r["implied_stop_and_go"], r["latency_median_ms"], r["latency_p95_ms"], r["latency_max_ms"]))
    table = "\n".join(lines)
    print(table)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    plot = os.path.splitext(args.out)[0] + ".png"
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figure, axis = plt.subplots(figsize=(7, 4))
    for config, r in results.items():
        axis.hist(np.array(r["errors"]) * 100, bins=60, range=(0, 6), histtype="step",
                  label="%s / %s / floor %s" % config)
    axis.set_xlabel("output position error (cm)")
    axis.set_ylabel("outputs")
    axis.legend()
    figure.tight_layout()
    figure.savefig(plot)
    with open(args.out, "w") as stream:
        stream.write("# simple_localization on simulated lab data\n\n%d detections (%d of 4 bots: "
                     "normal, crawl, stop-and-go, still; the rest the map's floor tags) over %.0f "
                     "sim s, seed %d, %.0f %% of the bots' delivered out of stamp order; towers "
                     "calibrated with a 2 cm / 1 deg error; errors and speeds after a %.0f s warm-up.\n\n%s\n\n![](%s)\n"
                     % (len(detections), len(bot_detections), args.duration, args.seed,
                        100.0 * out_of_order / max(1, len(bot_detections)), args.warmup, table,
                        os.path.basename(plot)))
    print("wrote %s" % args.out)

"""Benchmark simple_localization on simulated lab data as a real lab delivers it.

  bench_localization_lab [--duration 60] [--seeds 3 4 5] [--maps ethz_amod_lab_k31 OTHER.yaml]
                         [--out reports/bench_localization_lab.md] [--default-only] [--fast N]

ROS-free: the simulator core drives bots on each map (one normal, one crawling at
0.05 m/s, one stopping and going, one standing still; named and mounted as the first four
of config/sim_fleet.yaml: DB21, DB21, DB19, DB21); the simulated towers
(sim.tower_observer: distorted cameras, pixel noise, IPPE, 15-20 Hz, delivered 0.15-0.25 s
after the image, interleaved out of order across towers) see them with their true poses;
the localizer knows the towers only as a calibration leaves them (sim.calibration_error:
2 cm, 1 deg). A map without config/watchtowers/<map>.yaml gets a generated tower layout
(cameras.tower_layout); maps are names of maps/ or paths (e.g.
../shared/duckietown-world-maps/TTIC_large_loop.yaml, which has 17 floor tags).
Detections are fed in delivery order to the localizer with each estimator (kalman,
fusion), tag position (auto = ray_plane on refined towers, else pnp; ray_plane; pnp), use
of the floor tags (refine: each tower's pose refined online, tower_refinement, and
FloorCheck's misfit correction on the towers not refined, the node's defaults;
interpolate: FloorCheck's misfit correction only; none) and with or without the estimator's
zero-velocity hypothesis.
Figures per configuration, map and seed, and pooled over them (medians of all samples,
maxima of the speeds):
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
--fast N adds the default configuration on the simulated lab's fast mode (demo.launch fast:=true:
floor tags in every Nth frame, each standing for N frames in the refinement), rows "fast N", to
show what the fast mode costs in quality; --default-only runs only the default configuration.
Writes a markdown report with a plot; run it with nice -n 10 and quote `uptime`.
"""
import argparse
import math
import os
import time
from collections import defaultdict
from dataclasses import replace

import numpy as np

from city_rescue.common.city_map import CityMap
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.common.watchtowers import load_watchtowers
from city_rescue.localization.estimator import EstimatorParams
from city_rescue.localization.localizer import InputRejected, Localizer, LocalizerParams
from city_rescue.localization.tag_mapping import load_tag_mapping
from city_rescue.localization.tower_refinement import TowerRefinementParams
from city_rescue.sim.calibration_error import CalibrationError, miscalibrated
from city_rescue.sim.driving import PROFILES, DrivingProfile
from city_rescue.sim.lane_graph import PHYSICAL_LANE_OFFSET, LaneGraph
from city_rescue.sim.tower_observer import ObserverParams, TowerObserver
from city_rescue.sim.world import World, WorldParams

FLEET = os.path.join(PACKAGE_ROOT, "config", "sim_fleet.yaml")   # named DB21 and DB19 bots
BOTS = {1: ("normal", PROFILES["normal"]), 2: ("crawl", PROFILES["crawl"]),
        3: ("stop_and_go", PROFILES["stop_and_go"]), 4: ("still", DrivingProfile(speed_scale=0.0))}
# (estimator, tag position, floor tags: refine | interpolate | none, zero-velocity hypothesis)
CONFIGS = [("kalman", "auto", "refine", "yes"), ("kalman", "auto", "refine", "no"),
           ("kalman", "pnp", "refine", "yes"), ("kalman", "pnp", "interpolate", "no"),
           ("kalman", "ray_plane", "interpolate", "no"), ("kalman", "ray_plane", "none", "no"),
           ("fusion", "ray_plane", "none", "no")]
DEFAULT_CONFIG = CONFIGS[0]
BEFORE_CONFIG = CONFIGS[3]       # the default of the previous session


def map_file(name):
    """Path of a map given by path or by name in maps/."""
    for candidate in (name, os.path.join(PACKAGE_ROOT, "maps", name + ".yaml")):
        if os.path.isfile(candidate):
            return candidate
    raise SystemExit("bench_localization_lab: no map %r" % name)


def tower_file(map_path, directory):
    """config/watchtowers/<map>.yaml, else a generated layout written to directory."""
    name = os.path.splitext(os.path.basename(map_path))[0]
    configured = os.path.join(PACKAGE_ROOT, "config", "watchtowers", name + ".yaml")
    if os.path.isfile(configured):
        return configured
    from city_rescue.cameras.tower_layout import generate_file
    path = os.path.join(directory, name + ".watchtowers.yaml")
    generate_file(map_path, path)
    return path


def simulate(map_path, towers, fleet, duration, seed, floor_tag_every=1):
    """(truth {stamp: {bot: (x, y, theta)}}, detections in delivery order); floor tags in every
    floor_tag_every-th frame of a tower."""
    world = World(LaneGraph.from_yaml(map_path, PHYSICAL_LANE_OFFSET),
                  WorldParams(internal_bot_side=True), seed=seed, start_time=100.0,
                  names=fleet.name_for_number)
    world.place_bots(sorted(BOTS))
    for number, (_, profile) in BOTS.items():
        world.set_driving(number, profile)
    observer = TowerObserver(towers, ObserverParams(floor_tag_every=floor_tag_every), seed=seed,
                             start_time=world.now,
                             floor_tags=CityMap.load(map_path).floor_tags, fleet=fleet)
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


def run(config, detections, truth, towers, floor_tags, fleet, kalman=EstimatorParams(), warmup=1.0,
        floor_tag_weight=1):
    estimator, tag_position, floor, standing = config
    if standing == "no":
        kalman = replace(kalman, still_speed=1e-9)   # the test never finds a bot standing
    localizer = Localizer(LocalizerParams(
        estimator=estimator, tag_position=tag_position,
        floor_correction=floor in ("interpolate", "refine"),   # refine: on unrefined towers, as the node
        kalman=kalman, tower_refinement=TowerRefinementParams(enabled=floor == "refine"),
        floor_tag_weight=floor_tag_weight),
        tag_mapping=fleet, floor_tags=floor_tags)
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
                                  list(d.quaternion()), d.pose_error, now)
            except InputRejected:
                pass
            continue
        try:
            result = localizer.process(d.tower, d.tag_id, d.stamp, d.translation.tolist(),
                                       list(d.quaternion()), d.pose_error, now)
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


def agreements(per_tower, truth):
    """|(A - truth) - (B - truth)| of two towers' estimates of one bot within 30 ms."""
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
    return agreement


def summarise(used, total, latencies, per_tower, outputs, truth, warmup_until):
    agreement = agreements(per_tower, truth)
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
    return figures(used, total, agreement, errors, implied, latencies)


def figures(used, total, agreement, errors, implied, latencies):
    return {
        "used": used / max(1, total), "used_count": used, "detections": total,
        "agreement_median": float(np.median(agreement)), "agreement_p95": float(np.percentile(agreement, 95)),
        "error_median": float(np.median(errors)), "error_p95": float(np.percentile(errors, 95)),
        "implied_still": implied[4], "implied_crawl": implied[2], "implied_stop_and_go": implied[3],
        "latency_median_ms": float(np.median(latencies)), "latency_p95_ms": float(np.percentile(latencies, 95)),
        "latency_max_ms": float(np.max(latencies)), "errors": errors, "agreement": agreement,
        "implied": dict(implied), "latencies": latencies,
    }


def pooled(runs):
    """One figure set over several runs: all samples together, the largest speeds."""
    implied = defaultdict(float)
    for r in runs:
        for bot, speed in r["implied"].items():
            implied[bot] = max(implied[bot], speed)
    return figures(sum(r["used_count"] for r in runs), sum(r["detections"] for r in runs),
                   [a for r in runs for a in r["agreement"]], [e for r in runs for e in r["errors"]],
                   implied, np.concatenate([r["latencies"] for r in runs]))


def row(label, config, r):
    return ("| %s | %s | %s | %s | %s | %.1f %% | %.2f / %.2f | %.2f / %.2f | %.3f / %.3f / %.3f "
            "| %.3f / %.3f / %.2f |" % (
                label, config[0], config[1], config[2], config[3], 100.0 * r["used"],
                100 * r["agreement_median"], 100 * r["agreement_p95"], 100 * r["error_median"],
                100 * r["error_p95"], r["implied_still"], r["implied_crawl"], r["implied_stop_and_go"],
                r["latency_median_ms"], r["latency_p95_ms"], r["latency_max_ms"]))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--duration", type=float, default=60.0, help="sim s per run (default 60)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[3])
    parser.add_argument("--maps", nargs="+", default=["ethz_amod_lab_k31"])
    parser.add_argument("--warmup", type=float, default=1.0,
                        help="sim s not scored at the start (default 1)")
    parser.add_argument("--out", default=os.path.join("reports", "bench_localization_lab.md"))
    parser.add_argument("--default-only", action="store_true", help="only the default configuration")
    parser.add_argument("--fast", type=int, default=0, metavar="N",
                        help="also the default configuration in the fast mode: floor tags in every Nth frame")
    args = parser.parse_args(argv)
    configs = [DEFAULT_CONFIG] if args.default_only else CONFIGS
    fast_label = "fast %d" % args.fast
    directory = os.path.dirname(os.path.abspath(args.out))
    os.makedirs(directory, exist_ok=True)
    header = ("| run | estimator | tag position | floor tags | standing hypothesis | used "
              "| agreement median / p95 (cm) "
              "| error median / p95 (cm) | implied speed still / crawl / stop-and-go (m/s) "
              "| latency median / p95 / max (ms) |")
    lines, notes, results = [header, "|" + "---|" * 10], [], defaultdict(list)
    fleet = load_tag_mapping(FLEET)
    for name in args.maps:
        path = map_file(name)
        city_map = CityMap.load(path)
        true_towers = load_watchtowers(tower_file(path, directory))
        for seed in args.seeds:
            started = time.monotonic()
            truth, detections = simulate(path, true_towers, fleet, args.duration, seed)
            towers = miscalibrated(true_towers, CalibrationError(), seed)
            bot_detections = [d for d in detections if d.bot_number]
            out_of_order = sum(1 for a, b in zip(bot_detections, bot_detections[1:])
                               if b.stamp < a.stamp)
            label = "%s seed %d" % (city_map.name, seed)
            notes.append("- %s: %d towers, %d floor tags, %d detections (%d of bots, %.0f %% of "
                         "those delivered out of stamp order)" % (
                             label, len(true_towers), len(city_map.floor_tags), len(detections),
                             len(bot_detections), 100.0 * out_of_order / max(1, len(bot_detections))))
            print(notes[-1][2:] + " (%.0f s wall)" % (time.monotonic() - started), flush=True)
            for config in configs:
                r = run(config, detections, truth, towers, city_map.floor_tags, fleet,
                        warmup=args.warmup)
                results[config].append(r)
                lines.append(row(label, config, r))
                print(lines[-1], flush=True)
            if args.fast > 1:
                _, fast_detections = simulate(path, true_towers, fleet, args.duration, seed, args.fast)
                r = run(DEFAULT_CONFIG, fast_detections, truth, towers, city_map.floor_tags, fleet,
                        warmup=args.warmup, floor_tag_weight=args.fast)
                results[fast_label].append(r)
                lines.append(row(label + " " + fast_label, DEFAULT_CONFIG, r))
                print(lines[-1], flush=True)
    for config in configs:
        lines.append(row("**all**", config, pooled(results[config])))
    if args.fast > 1:
        lines.append(row("**all %s**" % fast_label, DEFAULT_CONFIG, pooled(results[fast_label])))
    summary_rows = len(configs) + (args.fast > 1)
    table = "\n".join(lines)
    print("\n".join(lines[:2] + lines[-summary_rows:]))
    plot = os.path.splitext(args.out)[0] + ".png"
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figure, axis = plt.subplots(figsize=(7, 4))
    for config in configs:
        axis.hist(np.array(pooled(results[config])["errors"]) * 100, bins=60, range=(0, 6),
                  histtype="step", label="%s / %s / floor %s / standing %s" % config)
    if args.fast > 1:
        axis.hist(np.array(pooled(results[fast_label])["errors"]) * 100, bins=60, range=(0, 6),
                  histtype="step", label="default, %s" % fast_label)
    axis.set_xlabel("output position error (cm)")
    axis.set_ylabel("outputs")
    axis.legend()
    figure.tight_layout()
    figure.savefig(plot)
    with open(args.out, "w") as stream:
        stream.write("# simple_localization on simulated lab data\n\n4 bots (normal, crawl, "
                     "stop-and-go, still; DB21, DB21, DB19, DB21 mounts), %.0f sim s per run; towers calibrated with a 2 cm / 1 deg "
                     "error; errors and speeds after a %.0f s warm-up.\n\n%s\n\n%s\n\n![](%s)\n"
                     % (args.duration, args.warmup, "\n".join(notes), table, os.path.basename(plot)))
    print("wrote %s" % args.out)

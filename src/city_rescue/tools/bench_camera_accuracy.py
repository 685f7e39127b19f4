"""Benchmark localization through rendered watchtower images, scored against ground truth.

  ./scripts/ros scripts/bench_camera_accuracy [--bots 4] [--duration 20] [--fps 10] [--seed 0]

A seeded run of the simulated lab (city_rescue.sim.world, bots lane following) is filmed
by every tower of config/watchtowers/<map>.yaml: each frame is rendered
(camera_render), JPEG-encoded, then decoded, detected and solved (apriltag_pipeline) and
fed to the localization core (city_rescue.localization.localizer) in two set-ups:
- full chain (6-DoF tower pose from the tower file, as the lab knows it: the true pose plus a
  seeded calibration error, or exact with --exact-towers) and its fusion over towers;
- legacy 2019 recipe + one-point offset per tower (offset measured with a bot under the
  image centre, as the 2019 calibration did).
Errors are taken against the ground truth at each image's stamp. Like watchtower_sim,
all towers render the same ground-truth instants. Also timed: the whole image pipeline
(decode, rectify, detect, PnP, message fill + serialisation) against the bare detector
on the same frames at 640 x 480 and 1296 x 972.
Prints the figures, writes reports/localization_benchmark.md and
reports/localization_error_map.png.
"""
import argparse
import io
import math
import os
import threading
import time
from dataclasses import replace

import cv2
import numpy as np

import yaml

from city_rescue.common.angles import wrap_angle
from city_rescue.cameras.apriltag_pipeline import AprilTagPipeline, decode_image, pipeline_settings
from city_rescue.cameras.cameras_config import CamerasSettings
from city_rescue.common.params import from_dict
from city_rescue.localization.bot_pose import TagMount, legacy_pose
from city_rescue.cameras.camera_render import FloorTexture, TowerRenderer, roof_tag_transform, tag_corners
from city_rescue.common.city_map import CityMap
from city_rescue.localization.localizer import InputRejected, Localizer, LocalizerParams
from city_rescue.msg import AprilTagExtended
from city_rescue.common.naming import bot_for_tag, tag_for_bot
from city_rescue.localization.offset_calibration import Offset, OffsetStore
from city_rescue.common.pose_math import matrix_to_quaternion
from city_rescue.sim.lane_graph import LaneGraph
from city_rescue.sim.world import World, WorldParams
from city_rescue.common.watchtowers import load_watchtowers
from city_rescue.sim.calibration_error import configured_calibration_error, miscalibrated
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.ros.conversions import fill_tag_detection
from city_rescue.ros.master import PrivateMaster
from city_rescue.common import topics

REPO = PACKAGE_ROOT
LAB_MAP = os.path.join(REPO, "maps", "ethz_amod_lab_k31.yaml")
LAB_TOWERS = os.path.join(REPO, "config", "watchtowers", "ethz_amod_lab_k31.yaml")
CAMERAS_CONFIG = os.path.join(REPO, "config", "watchtower_cameras.yaml")
SIM_DT = 0.02
LATENCY = 0.2     # s between image time and processing, as a real lab (no stale drops)
LARGE_TAG_PX = 20.0   # tags at least this big in the image are expected to be decoded


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bots", type=int, default=4)
    parser.add_argument("--duration", type=float, default=20.0, help="sim seconds")
    parser.add_argument("--fps", type=float, default=10.0, help="frames per second per tower")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--map", default=LAB_MAP)
    parser.add_argument("--towers-file", default=LAB_TOWERS)
    parser.add_argument("--exact-towers", action="store_true",
                        help="localize with the exact render poses (default: the true poses plus the seeded "
                             "calibration error of config/sim_watchtowers.yaml, as a lab knows its towers)")
    parser.add_argument("--timing-frames", type=int, default=30,
                        help="frames per resolution for the pipeline vs detector timing")
    parser.add_argument("--live", type=float, default=0.0, metavar="SIM_S",
                        help="also run the ROS graph (sim_lab + watchtower_cameras + "
                             "simple_localization) for SIM_S sim seconds: latency and rates")
    parser.add_argument("--live-fps", type=float, default=5.0,
                        help="camera frames per second per tower in the live run")
    parser.add_argument("--report", default=os.path.join(REPO, "reports",
                                                         "localization_benchmark.md"))
    parser.add_argument("--plot", default=os.path.join(REPO, "reports",
                                                       "localization_error_map.png"))
    return parser.parse_args()


class Camera:
    """One tower's renderer and pipeline."""

    def __init__(self, tower, city, texture, settings, mount, noise_sigma, jpeg_quality):
        self.tower = tower
        self.renderer = TowerRenderer(tower, city, texture, mount=mount)
        self.pipeline = AprilTagPipeline(tower.camera, **settings)
        self.noise_sigma = noise_sigma
        self.jpeg = [cv2.IMWRITE_JPEG_QUALITY, jpeg_quality]
        self.mount = mount

    def tag_in_view(self, x, y, theta):
        """Whether the bot's roof tag centre is inside the image, its face toward the camera."""
        map_from_tag = roof_tag_transform(x, y, theta, self.mount)
        _, visible = self.tower.project(map_from_tag[:3, 3][None, :])
        camera_from_tag = self.tower.camera_from_map @ map_from_tag
        return bool(visible[0]) and camera_from_tag[:3, 2] @ camera_from_tag[:3, 3] > 0.0

    def tag_side_px(self, x, y, theta):
        """Mean side of the roof tag's black square in the image, pixels."""
        map_from_tag = roof_tag_transform(x, y, theta, self.mount)
        corners = tag_corners() @ map_from_tag[:3, :3].T + map_from_tag[:3, 3]
        pixels, _ = self.tower.project(corners)
        return float(np.mean(np.linalg.norm(pixels - np.roll(pixels, 1, axis=0), axis=1)))

    def frame(self, bots, rng):
        image = self.renderer.render(bots, self.noise_sigma, rng)
        ok, data = cv2.imencode(".jpg", image, self.jpeg)
        assert ok
        return data.tobytes()


def planar_pose(tower):
    """The tower's 2019 planar pose (x, y, heading of image right), as cslam gave it."""
    transform = tower.map_from_camera
    return transform[0, 3], transform[1, 3], math.atan2(transform[1, 0], transform[0, 0])


def legacy_offsets(cameras, rng, known):
    """2019 one-point calibration: a bot under each tower's image centre, offset = legacy
    estimate (with the lab's known tower pose, `known`: name -> Watchtower) - truth. Towers
    that do not detect it stay uncalibrated (legacy drops them)."""
    store = OffsetStore()
    for camera in cameras:
        tower = camera.tower
        transform = tower.map_from_camera
        centre = np.linalg.solve(tower.camera.matrix, [tower.camera.width / 2.0,
                                                       tower.camera.height / 2.0, 1.0])
        ray = transform[:3, :3] @ centre
        point = transform[:3, 3] + ray * (camera.mount.height - transform[2, 3]) / ray[2]
        heading = math.atan2(ray[1], ray[0])
        detections = camera.pipeline.process(decode_image(camera.frame(
            [(point[0], point[1], heading, tag_for_bot(1))], rng)))
        found = [d for d in detections if d.tag_id == tag_for_bot(1)]
        if not found:
            continue
        pose = legacy_pose(*planar_pose(known[tower.name]), found[0].camera_from_tag)
        store.set("legacy", tower.name, Offset(pose.x - point[0], pose.y - point[1],
                                               wrap_angle(pose.heading - heading), 1, 1))
    return store


def make_localizer(mode, config, offsets=None):
    localizer = Localizer(LocalizerParams(mode=mode), offsets=offsets)
    for tower in config:
        localizer.set_tower_pose(tower.name, "config", tower.map_from_camera)
    return localizer


class Scores:
    """Errors of one set-up against the truth at the image stamp."""

    def __init__(self):
        self.position = []     # m
        self.heading = []      # rad
        self.points = []       # truth (x, y) of each sample
        self.stamps = {}       # bot -> set of stamps with an output

    def add(self, bot, stamp, x, y, heading, truth):
        self.position.append(math.hypot(x - truth[0], y - truth[1]))
        self.heading.append(abs(wrap_angle(heading - truth[2])))
        self.points.append((truth[0], truth[1]))
        self.stamps.setdefault(bot, set()).add(stamp)

    def row(self, name, duration, bots):
        if not self.position:
            return "| %s | 0 | - | - | - | - | - | - | - |" % name
        cm = np.array(self.position) * 100.0
        deg = np.degrees(self.heading)
        rate = np.mean([len(self.stamps.get(b, ())) for b in bots]) / duration
        return ("| %s | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.1f |"
                % (name, len(cm), np.median(cm), np.percentile(cm, 95), cm.max(),
                   np.median(deg), np.percentile(deg, 95), deg.max(), rate))


def feed(localizer, tower, detection, stamp, truth, own, fused, rejected):
    """One bot detection into a localizer; scores its tower estimate and fused output."""
    bot = bot_for_tag(detection.tag_id)
    transform = detection.camera_from_tag
    try:
        result = localizer.process(tower, detection.tag_id, stamp, transform[:3, 3],
                                   matrix_to_quaternion(transform[:3, :3]),
                                   detection.pose_error, stamp + LATENCY)
    except InputRejected as error:
        rejected[error.reason] = rejected.get(error.reason, 0) + 1
        return
    if result.fused is None and result.dropped == "uncalibrated":
        return
    estimate = result.estimate
    own.add(bot, stamp, estimate.x, estimate.y, estimate.heading, truth[bot])
    if result.fused is not None:
        f = result.fused
        fused.add(bot, stamp, f.x, f.y, f.heading, truth[bot])


def message_cost(detections, tower):
    """Fill and serialise the AprilTagExtended messages of a frame (the cost of publishing)."""
    buffer = io.BytesIO()
    for d in detections:
        msg = fill_tag_detection(AprilTagExtended(), d, d.camera_from_tag)
        msg.header.frame_id = tower
        msg.serialize(buffer)


def time_pipeline(frames, pipeline, repeats=3):
    """Median over frames of the bare detector's and the whole pipeline's CPU time (ms).

    CPU time of this thread (the detector runs in the calling thread with threads=1), each
    frame timed `repeats` times, interleaved, fastest kept: on a shared, overloaded machine
    wall time mostly measures the wait for a core.
    """
    bare, whole = [], []
    for tower, data in frames:
        image = decode_image(data)
        bare_runs, whole_runs = [], []
        for _ in range(repeats):
            start = time.thread_time()
            pipeline.detect_raw(image)
            bare_runs.append(time.thread_time() - start)
            start = time.thread_time()
            message_cost(pipeline.process(decode_image(data)), tower)
            whole_runs.append(time.thread_time() - start)
        bare.append(min(bare_runs))
        whole.append(min(whole_runs))
    return 1e3 * np.median(bare), 1e3 * np.median(whole)


def timing_frames(config, city, texture, settings, mount, sim, count, bots, size, rng):
    """`count` JPEG frames at resolution `size` from the towers that see a bot of `bots`."""
    cameras = []
    for tower in config:
        camera = Camera(replace(tower, camera=tower.camera.scaled(*size)), city, texture,
                        settings, mount, sim.noise_sigma, sim.jpeg_quality)
        if any(camera.tag_in_view(x, y, theta) for x, y, theta, _ in bots):
            cameras.append(camera)
    return [(cameras[k % len(cameras)].tower.name, cameras[k % len(cameras)].frame(bots, rng))
            for k in range(count)] if cameras else []


class LiveRecorder:
    """Ground truth, localization outputs and detections of the live graph, by image stamp."""

    def __init__(self):
        import rospy
        from std_msgs.msg import Float64MultiArray
        from city_rescue.msg import SimGroundTruth
        self.rospy = rospy
        self.lock = threading.Lock()
        self.truth = {}        # stamp ns -> {bot: (x, y, theta)}
        self.outputs = []      # (bot, stamp ns, x, y, heading rad, latency s)
        self.frames = {}       # tower -> set of image stamps with a bot tag detection
        self.tags = {}         # tower -> bot tag detections
        rospy.Subscriber(topics.SIM_GROUND_TRUTH, SimGroundTruth, self.on_truth, queue_size=50)
        rospy.Subscriber(topics.SIMPLE_LOC_BOTS, Float64MultiArray, self.on_output, queue_size=500)
        rospy.Subscriber(topics.TAG_DETECTIONS, AprilTagExtended, self.on_tag,
                         queue_size=500)

    def on_truth(self, msg):
        with self.lock:
            self.truth[msg.header.stamp.to_nsec()] = {b.bot_number: (b.x, b.y, b.theta)
                                                      for b in msg.bots}

    def on_output(self, msg):
        now = self.rospy.Time.now()
        bot, x, y, heading_deg, secs, nsecs = msg.data[:6]
        stamp = self.rospy.Time(int(secs), int(nsecs))
        with self.lock:
            self.outputs.append((int(bot), stamp.to_nsec(), x, y, math.radians(heading_deg),
                                 (now - stamp).to_sec()))

    def on_tag(self, msg):
        if bot_for_tag(msg.tag_id) is None:
            return
        with self.lock:
            self.frames.setdefault(msg.header.frame_id, set()).add(msg.header.stamp.to_nsec())
            self.tags[msg.header.frame_id] = self.tags.get(msg.header.frame_id, 0) + 1


def run_live(args, sim_seconds):
    """Start the graph on a free port, record `sim_seconds` of sim time, stop it."""
    launch_dir = os.path.join(REPO, "launch")
    command = ["roslaunch", os.path.join(launch_dir, "sim_lab.launch"),
               os.path.join(launch_dir, "watchtower_cameras.launch"),
               os.path.join(launch_dir, "simple_localization.launch"),
               "map:=%s" % args.map, "watchtowers_file:=%s" % args.towers_file,
               "watchtowers:=%s" % args.towers_file, "bots:=%d" % args.bots,
               "seed:=%d" % args.seed, "rtf:=1.0", "bot_side:=internal",
               "fps:=%g" % args.live_fps]
    launch = PrivateMaster(command, timeout=60.0)
    try:
        os.environ["ROS_MASTER_URI"] = launch.uri
        import rospy
        rospy.init_node("bench_camera_accuracy", anonymous=True, disable_signals=True)
        recorder = LiveRecorder()
        wall_limit = time.monotonic() + 30.0 * sim_seconds + 120.0
        while rospy.Time.now().to_sec() == 0.0 and time.monotonic() < wall_limit:
            time.sleep(0.1)
        while not recorder.outputs and time.monotonic() < wall_limit:
            time.sleep(0.2)
        start = rospy.Time.now()
        wall_start = time.monotonic()
        while (rospy.Time.now() - start).to_sec() < sim_seconds and time.monotonic() < wall_limit:
            time.sleep(0.2)
        elapsed = (rospy.Time.now() - start).to_sec()
        wall = time.monotonic() - wall_start
        rospy.signal_shutdown("bench done")
    finally:
        launch.stop(grace=30.0)
    start_ns = start.to_nsec()
    with recorder.lock:
        outputs = [o for o in recorder.outputs if o[1] >= start_ns]
        truth = dict(recorder.truth)
        frames = {t: len([s for s in v if s >= start_ns]) for t, v in recorder.frames.items()}
    scores = Scores()
    latencies = []
    unmatched = 0
    for bot, stamp, x, y, heading, latency in outputs:
        latencies.append(latency)
        if stamp in truth and bot in truth[stamp]:
            scores.add(bot, stamp, x, y, heading, truth[stamp][bot])
        else:
            unmatched += 1
    return {"scores": scores, "latencies": np.array(latencies) * 1e3, "elapsed": elapsed,
            "wall": wall, "frames": frames, "unmatched": unmatched,
            "load": os.getloadavg()[0]}


def live_section(args, live, static_fps):
    scores, lat = live["scores"], live["latencies"]
    elapsed = max(live["elapsed"], 1e-9)
    lines = [
        "## Live run (ROS graph: sim_lab + watchtower_cameras + simple_localization)",
        "",
        "`--live %g --live-fps %g`: %d bots, all towers at %g fps (%g while no bot is in "
        "view), %.1f sim s in %.1f wall s; load average %.1f on %d cores at the end: rates "
        "and latency below are what a starved machine delivers, not the code's limit." % (
            args.live, args.live_fps, args.bots, args.live_fps, static_fps, live["elapsed"],
            live["wall"], live["load"], os.cpu_count()),
        "",
    ]
    if not len(lat):
        return lines + ["No /simple_loc_bots output was received.", ""]
    lines += [
        "| set-up | samples | pos median cm | pos p95 cm | pos max cm | heading median deg "
        "| heading p95 deg | heading max deg | output rate per bot Hz |",
        "|---|---|---|---|---|---|---|---|---|",
        scores.row("simple_localization output", elapsed, list(range(1, args.bots + 1))),
        "",
        "Image stamp to /simple_loc_bots received (sim time): median %.0f ms, p95 %.0f ms, "
        "max %.0f ms over %d outputs (%d without a ground truth at their stamp)." % (
            np.median(lat), np.percentile(lat, 95), lat.max(), len(lat), live["unmatched"]),
        "",
        "Frames with a bot tag detection per tower per sim second: %s." % ", ".join(
            "%s %.1f" % (t, n / elapsed) for t, n in sorted(live["frames"].items())),
        "",
    ]
    return lines


def plot(path, city, config, full, legacy):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    size = city.tile_size
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.6))
    for axis, (title, scores) in zip(axes, (("full chain + fusion", full),
                                            ("legacy + one-point offset", legacy))):
        for i in range(city.width):
            for j in range(city.height):
                road = city.tile_kind(i, j) not in ("asphalt", "floor", "grass")
                axis.add_patch(plt.Rectangle((i * size, j * size), size, size,
                                             color="0.35" if road else "0.8", zorder=0))
        if scores.points:
            points = np.array(scores.points)
            shown = axis.scatter(points[:, 0], points[:, 1], c=np.array(scores.position) * 100,
                                 s=6, cmap="viridis", vmin=0, vmax=5 if scores is full else 20)
            fig.colorbar(shown, ax=axis, label="position error (cm)")
        for tower in config:
            axis.plot(tower.position[0], tower.position[1], "r^", markersize=5)
        axis.set_title(title)
        axis.set_aspect("equal")
        axis.set_xlim(-0.3, city.width * size + 0.3)
        axis.set_ylim(-0.3, city.height * size + 0.3)
        axis.set_xlabel("x (m)")
        axis.set_ylabel("y (m)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


class Filmed:
    """What the rendered run measured: pose scores per set-up, bot tags in view and decoded
    per tower, each frame's processing cost."""

    def __init__(self, tower_names):
        self.full_own, self.full_fused = Scores(), Scores()
        self.legacy_own, self.legacy_fused, self.legacy_raw = Scores(), Scores(), Scores()
        self.rejected = {}
        self.in_view, self.detected, self.large_in_view, self.large_detected = (
            {name: 0 for name in tower_names} for _ in range(4))
        self.latencies, self.cpu_costs = [], []
        self.wall = 0.0
        self.final_bots = []

    def count(self, camera, seen, found):
        """seen: the bots whose tag is in the camera's view; found: the tag ids decoded."""
        name = camera.tower.name
        large = [b for b in seen if camera.tag_side_px(b[0], b[1], b[2]) >= LARGE_TAG_PX]
        self.in_view[name] += len(seen)
        self.detected[name] += len(found & {b[3] for b in seen})
        self.large_in_view[name] += len(large)
        self.large_detected[name] += len(found & {b[3] for b in large})

    def detection_rows(self):
        rows = ["| %s | %d | %d | %s | %d | %s |" % (
            name, self.in_view[name], self.detected[name],
            percent(self.detected[name], self.in_view[name]),
            self.large_in_view[name], percent(self.large_detected[name], self.large_in_view[name]))
            for name in sorted(self.in_view)]
        totals = [sum(counts.values()) for counts in
                  (self.in_view, self.detected, self.large_in_view, self.large_detected)]
        rows.append("| all | %d | %d | %s | %d | %s |" % (
            totals[0], totals[1], percent(totals[1], totals[0]), totals[2],
            percent(totals[3], totals[2])))
        return rows


def percent(part, whole):
    return "%.0f %%" % (100.0 * part / whole) if whole else "-"


def film(args, cameras, known, offsets, rng):
    """Runs the seeded lab for --duration sim s; each tower that has a bot in view films a
    frame, which goes through the image pipeline into both localizers."""
    full_loc = make_localizer("full_chain", known)
    legacy_loc = make_localizer("legacy", known, offsets)
    planar = {t.name: planar_pose(t) for t in known}
    filmed = Filmed([camera.tower.name for camera in cameras])
    world = World(LaneGraph.from_yaml(args.map), WorldParams(internal_bot_side=True),
                  seed=args.seed, start_time=100.0)
    world.place_bots(list(range(1, args.bots + 1)))
    steps_per_frame = max(1, int(round(1.0 / (args.fps * SIM_DT))))
    wall_start = time.monotonic()
    for step in range(int(args.duration / SIM_DT)):
        world.step(SIM_DT)
        if step % 2 == 1:
            world.control(2 * SIM_DT)
        if step % steps_per_frame:
            continue
        stamp = world.now
        truth = {t.bot_number: (t.x, t.y, t.theta) for t in world.truths()}
        bots = [(x, y, theta, tag_for_bot(n)) for n, (x, y, theta) in truth.items()]
        for camera in cameras:
            seen = [b for b in bots if camera.tag_in_view(b[0], b[1], b[2])]
            if not seen:
                continue
            name = camera.tower.name
            data = camera.frame(bots, rng)
            start, cpu_start = time.perf_counter(), time.thread_time()
            detections = camera.pipeline.process(decode_image(data))
            bot_tags = [d for d in detections if bot_for_tag(d.tag_id) in truth]
            for detection in bot_tags:
                feed(full_loc, name, detection, stamp, truth, filmed.full_own, filmed.full_fused,
                     filmed.rejected)
                feed(legacy_loc, name, detection, stamp, truth, filmed.legacy_own,
                     filmed.legacy_fused, {})
                raw = legacy_pose(*planar[name], detection.camera_from_tag)
                bot = bot_for_tag(detection.tag_id)
                filmed.legacy_raw.add(bot, stamp, raw.x, raw.y, raw.heading, truth[bot])
            filmed.latencies.append(time.perf_counter() - start)
            filmed.cpu_costs.append(time.thread_time() - cpu_start)
            filmed.count(camera, seen, {d.tag_id for d in bot_tags})
    filmed.wall = time.monotonic() - wall_start
    filmed.final_bots = [(t.x, t.y, t.theta, tag_for_bot(t.bot_number)) for t in world.truths()]
    return filmed


def time_resolutions(config, city, texture, settings, mount, sim, count, bots, rng):
    """Whole pipeline vs bare detector CPU per frame, at the lab's 640 x 480 (its decimation)
    and at the full 1296 x 972 sensor (decimate 2): {size: (decimate, bare ms, whole ms)}."""
    timing = {}
    for size, decimate in (((640, 480), settings["options"].decimate), ((1296, 972), 2.0)):
        sized = dict(settings, options=replace(settings["options"], decimate=decimate))
        frames = timing_frames(config, city, texture, sized, mount, sim, count, bots, size, rng)
        if frames:
            pipeline = AprilTagPipeline(config.towers[0].camera.scaled(*size), **sized)
            timing[size] = (decimate,) + time_pipeline(frames, pipeline)
    return timing


def report_text(args, config, sim, settings, filmed, timing, calibrated, live, load_before):
    bots = list(range(1, args.bots + 1))
    rows = [filmed.full_fused.row("full chain, fused (published)", args.duration, bots),
            filmed.full_own.row("full chain, one tower", args.duration, bots),
            filmed.legacy_fused.row("legacy + offset, fused", args.duration, bots),
            filmed.legacy_own.row("legacy + offset, one tower", args.duration, bots),
            filmed.legacy_raw.row("legacy, no offset (2019 bias), one tower", args.duration, bots)]
    lat = np.array(filmed.latencies) * 1e3
    cpu = np.array(filmed.cpu_costs) * 1e3
    timing_rows = ["| %dx%d | %.1f | %.1f | %.1f | %.2fx |" % (size[0], size[1], d, bare, whole,
                                                              whole / bare)
                   for size, (d, bare, whole) in timing.items()]
    return "\n".join([
        "# Localization benchmark (rendered watchtower images)",
        "",
        "`scripts/bench_camera_accuracy --bots %d --duration %g --fps %g --seed %d`: %d bots lane "
        "following for %g sim s on `%s`, %d towers at %g fps (%s, noise sigma %g, JPEG %d), "
        "detector %s; run took %.0f s wall. Tower poses the localizers use: %s." % (
            args.bots, args.duration, args.fps, args.seed, args.bots, args.duration,
            os.path.basename(args.map), len(config), args.fps, "640x480", sim.noise_sigma,
            sim.jpeg_quality, settings["options"], filmed.wall,
            "the exact render poses (--exact-towers)" if args.exact_towers else
            "the true poses plus a seeded calibration error (%s)" % (configured_calibration_error(),)),
        "",
        "## Pose error against the ground truth at the image stamp",
        "",
        "| set-up | samples | pos median cm | pos p95 cm | pos max cm | heading median deg "
        "| heading p95 deg | heading max deg | output rate per bot Hz |",
        "|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        "Output rate: distinct image stamps with an output per bot per sim second. "
        "Legacy offsets measured with one bot under the image centre of %d of %d towers."
        % (len(calibrated), len(config)),
        "Full-chain detections rejected by the localizer: %s." % (filmed.rejected or "none"),
        "",
        "## Processing latency (image received -> pose out, this machine)",
        "",
        "Decode + rectify + detect + PnP + both localizers per frame: CPU median %.1f ms, "
        "p95 %.1f ms; wall median %.1f ms, p95 %.1f ms, max %.1f ms over %d frames (wall "
        "includes waiting for a core: load average %.1f at the start, %.1f at the end, on "
        "%d cores). Transport and the lab's camera/network latency (0.15-0.25 s, "
        "docs/watchtowers.md) are not included." % (
            np.median(cpu), np.percentile(cpu, 95), np.median(lat), np.percentile(lat, 95),
            lat.max(), len(lat), load_before, os.getloadavg()[0], os.cpu_count())
        if len(lat) else "No frame had a bot in view.",
        "",
        "## Detection rate per tower (bot tags in the image vs detected)",
        "",
        "| tower | bot tags in view | detected | rate | of them >= %g px | rate |" % LARGE_TAG_PX,
        "|---|---|---|---|---|---|",
        *filmed.detection_rows(),
        "",
        "## Image pipeline vs the bare detector (same JPEG frames, median CPU per frame)",
        "",
        "| resolution | decimate | bare detector CPU ms | whole pipeline CPU ms | ratio |",
        "|---|---|---|---|---|",
        *timing_rows,
        "",
        "Whole pipeline = JPEG decode, rectification (%s), detection, IPPE_SQUARE PnP per tag, "
        "AprilTagExtended fill + serialisation. Bare detector = `apriltag.detect` on the "
        "decoded image." % settings["rectify"],
        "",
        *(live_section(args, live, sim.static_fps) if live else []),
        "![error over the map](%s)" % os.path.basename(args.plot),
        "",
    ])


def main():
    args = parse_args()
    with open(CAMERAS_CONFIG) as stream:
        cameras_config = from_dict(CamerasSettings, yaml.safe_load(stream), CAMERAS_CONFIG)
    sim = cameras_config.sim
    settings = pipeline_settings(cameras_config.processor)
    config = load_watchtowers(args.towers_file)
    city = CityMap.load(args.map)
    texture = FloorTexture(city)
    mount = TagMount()
    rng = np.random.default_rng(args.seed)
    cameras = [Camera(tower, city, texture, settings, mount, sim.noise_sigma,
                      sim.jpeg_quality) for tower in config]
    # Images are rendered with the true tower poses; the localizers know them as a lab does,
    # through a calibration with its error (sim.calibration_error), unless --exact-towers.
    known = config if args.exact_towers else miscalibrated(config, configured_calibration_error(), args.seed)
    offsets = legacy_offsets(cameras, rng, {t.name: t for t in known})
    load_before = os.getloadavg()[0]
    filmed = film(args, cameras, known, offsets, rng)
    timing = time_resolutions(config, city, texture, settings, mount, sim, args.timing_frames,
                              filmed.final_bots, rng)
    live = run_live(args, args.live) if args.live > 0 else None

    os.makedirs(os.path.dirname(args.report), exist_ok=True)
    plot(args.plot, city, config, filmed.full_fused, filmed.legacy_own)
    report = report_text(args, config, sim, settings, filmed, timing,
                         sorted(offsets.calibrated("legacy")), live, load_before)
    with open(args.report, "w") as stream:
        stream.write(report)
    print(report)
    print("written %s and %s" % (args.report, args.plot))

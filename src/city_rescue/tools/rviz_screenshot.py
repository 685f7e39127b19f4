"""Screenshot of the City Rescue rviz view, headless: starts a private X server (Xvfb),
rviz with config/rviz/city_rescue.rviz on the running lab of ROS_MASTER_URI, together
with launch/rviz.launch's rescue_viz_node when the lab has none (or, after `--`, any
command that opens rviz, e.g. the demo), waits until the map is drawn, the picture is
steady and the bot colours asked for are on screen, saves it (PNG), and stops
everything it started (the command with Ctrl-C, as a user would).

    rviz_screenshot OUT.png [--timeout 60] [--size 1280x900] [--config FILE] [--map FILE]
                    [--wait-for "in rescue" ...] [-- COMMAND ...]

    rviz_screenshot docs/rviz.png --wait-for "in rescue" -- ./scripts/demo --rviz --bots 3

Exit 0 when all that was seen, 1 when the timeout passed first (the last picture is
saved anyway, to look at), 2 on a usage error or when no master answers. Prints the pixel count of every
tile and bot colour.
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

import cv2
import rosgraph
import rospkg

from city_rescue.common import topics
from city_rescue.monitoring import screenshot
from city_rescue.monitoring.viz_markers import BOT_STATES
from city_rescue.ros.master import interruptible, require_master
from city_rescue.ros.processes import stop_group

POLL_INTERVAL = 0.5          # s between two pictures while waiting
MIN_TILE_FRACTION = 0.10     # of the screen covered by tile colours: the map is drawn
STEADY_CHANGE = 0.01         # relative change of tile pixels between pictures: steady
MIN_BOT_PIXELS = 400         # a bot body is about 800 px at the config's 190 px/m
STOP_TIMEOUT = 30.0          # s for a stopped command (the demo) to finish
MASTER_TIMEOUT = 10.0        # s for the lab's master to answer


def start_xvfb(size):
    """Xvfb on the first free display; returns (process, display name)."""
    read_end, write_end = os.pipe()
    process = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write_end), "-screen", "0", size + "x24", "-nolisten", "tcp"],
        pass_fds=(write_end,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        start_new_session=True)
    os.close(write_end)
    with os.fdopen(read_end) as stream:
        number = stream.readline().strip()
    if not number:
        process.kill()
        raise RuntimeError("Xvfb did not start")
    return process, ":" + number


def grab(display, path):
    """Screenshot of the whole X screen into path; the RGB image, or None."""
    result = subprocess.run(["import", "-display", display, "-window", "root", path],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if result.returncode != 0:
        return None
    image = cv2.imread(path)
    return None if image is None else image[:, :, ::-1]


def wait_for_view(display, path, timeout, bot_states):
    """Poll pictures until tile colours cover the screen and stopped changing, and each
    of bot_states has its colour on screen."""
    deadline = time.monotonic() + timeout
    previous = None
    image = None
    while time.monotonic() < deadline:
        image = grab(display, path)
        if image is not None:
            tiles = sum(screenshot.tile_colour_counts(image).values())
            drawn = tiles >= MIN_TILE_FRACTION * image.shape[0] * image.shape[1]
            bots = screenshot.bot_colour_counts(image)
            if drawn and previous is not None and \
                    abs(tiles - previous) <= STEADY_CHANGE * max(previous, 1) and \
                    all(bots[state] >= MIN_BOT_PIXELS for state in bot_states):
                return True, image
            previous = tiles if drawn else None
        time.sleep(POLL_INTERVAL)
    return False, image


def published_topics():
    """Topics with a publisher on the master of ROS_MASTER_URI (empty when it is gone)."""
    try:
        return {name for name, _ in rosgraph.Master("/rviz_screenshot").getPublishedTopics("")}
    except Exception:       # the master went away meanwhile
        return set()


def start_viewer(config, map_path, env):
    """rviz on the running lab; with rviz.launch (rviz and rescue_viz_node) when nothing
    publishes the map layer yet, since rviz alone would show a black screen."""
    if topics.VIZ_MAP in published_topics():
        command = ["rviz", "-d", config]
    else:
        command = ["roslaunch", "city_rescue", "rviz.launch", "rviz_config:=" + config]
        if map_path:
            command.append("map:=" + os.path.abspath(map_path))
    return subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def missing_view_hint(attached):
    """Why the map may not have appeared: what the lab does not publish."""
    if not attached:
        return ""
    published = published_topics()
    if topics.VIZ_MAP not in published:
        return "; nothing publishes %s (rescue_viz_node of launch/rviz.launch)" % topics.VIZ_MAP
    if topics.RESCUE_STATUS not in published:
        return "; nothing publishes %s: is the rescue centre running?" % topics.RESCUE_STATUS
    return ""


@interruptible("rviz_screenshot")
def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     usage="%(prog)s OUT.png [options] [-- COMMAND ...]")
    parser.add_argument("out", help="PNG file to write")
    parser.add_argument("--timeout", type=float, default=60.0, help="s to wait for the map")
    parser.add_argument("--size", default="1280x900", help="screen size WIDTHxHEIGHT")
    parser.add_argument("--config", help="rviz config (default: the package's city_rescue.rviz)")
    parser.add_argument("--map", help="city map for the rescue_viz_node started when the lab has "
                                      "none (default: rviz.launch's, the AMoD lab)")
    parser.add_argument("--wait-for", action="append", default=[], choices=BOT_STATES,
                        help="also wait until a bot in this state is on screen (repeatable)")
    argv = sys.argv[1:]
    command = []            # after "--": run this instead of rviz (it must open rviz)
    if "--" in argv:
        argv, command = argv[:argv.index("--")], argv[argv.index("--") + 1:]
    args = parser.parse_args(argv)
    config = args.config or os.path.join(rospkg.RosPack().get_path("city_rescue"),
                                         "config", "rviz", "city_rescue.rviz")
    if not os.path.isfile(config):
        parser.error("no rviz config %s" % config)

    if not command:
        require_master("rviz_screenshot", min(MASTER_TIMEOUT, args.timeout))

    xvfb, display = start_xvfb(args.size)
    viewer = None
    workdir = tempfile.mkdtemp(prefix="rviz_screenshot_")
    try:
        if command:
            viewer = subprocess.Popen(command, env=dict(os.environ, DISPLAY=display),
                                      start_new_session=True)
        else:   # rviz keeps its settings in HOME: a private one leaves the user's alone
            env = dict(os.environ, DISPLAY=display, HOME=workdir)
            env.setdefault("ROS_HOME", os.path.join(os.path.expanduser("~"), ".ros"))
            viewer = start_viewer(config, args.map, env)
        seen, image = wait_for_view(display, os.path.join(workdir, "shot.png"), args.timeout,
                                    args.wait_for)
        hint = "" if seen else missing_view_hint(not command)
        if image is None:
            print("rviz_screenshot: no picture of display %s" % display, file=sys.stderr)
            return 1
        cv2.imwrite(args.out, image[:, :, ::-1])
    finally:
        if viewer is not None:
            stop_group(viewer, grace=STOP_TIMEOUT)
        stop_group(xvfb)
        shutil.rmtree(workdir, ignore_errors=True)
    for name, count in {**screenshot.tile_colour_counts(image),
                        **screenshot.bot_colour_counts(image)}.items():
        print("%-18s %8d px" % (name, count))
    if not seen:
        print("rviz_screenshot: the map%s did not appear within %.0f s (picture saved to %s)%s"
              % ("".join(" and a bot " + state for state in args.wait_for), args.timeout,
                 args.out, hint), file=sys.stderr)
        return 1
    print("rviz_screenshot: %s" % args.out)
    return 0

"""Record the rescue server's inputs and outputs of a running lab into a bag.

    record OUT.bag [--duration S] [--topics FILE] [--no-compress] [--timeout S]

Joins the master of ROS_MASTER_URI and runs `rosbag record` (rosbag format 2.0, lz4
chunks, readable by any ROS 1 rosbag) on every topic of config/record_topics.yaml
present now or appearing later. Stops after --duration (on the lab's ROS clock) or on
Ctrl-C; either way the bag is closed properly. With /use_sim_time (the simulated lab)
message times are simulation times, which is what scripts/replay needs. Exits 2 at once
when no master answers within --timeout.
"""
import argparse
import os
import sys

import rospkg

from city_rescue.monitoring.record_topics import TopicConfigError, load_topic_config
from city_rescue.ros.master import interruptible, require_master


@interruptible("record")
def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", help="bag file to write")
    parser.add_argument("--duration", type=float, help="seconds to record (default: until Ctrl-C)")
    parser.add_argument("--topics", help="topic file (default: the package's config/record_topics.yaml)")
    parser.add_argument("--no-compress", action="store_true", help="write uncompressed chunks")
    parser.add_argument("--timeout", type=float, default=5.0,
                        help="seconds to wait for the lab's master (default 5)")
    args = parser.parse_args()
    path = args.topics or os.path.join(rospkg.RosPack().get_path("city_rescue"), "config",
                                       "record_topics.yaml")
    try:
        topics = load_topic_config(path)
    except TopicConfigError as error:
        print("record: %s" % error, file=sys.stderr)
        return 2
    uri = require_master("record", args.timeout)
    out = args.out if args.out.endswith(".bag") else args.out + ".bag"
    command = ["rosrun", "rosbag", "record", "-O", out, "--regex", topics.record_regex(),
               "__name:=city_rescue_recorder"]
    if not args.no_compress:
        command.append("--lz4")
    if args.duration:
        command.append("--duration=%g" % args.duration)
    print("record: %s <- %s (Ctrl-C to stop)" % (out, uri), flush=True)
    os.execvp(command[0], command)

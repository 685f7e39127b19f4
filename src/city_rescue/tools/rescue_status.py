"""rescue_status: print the rescue centre's /rescue/status (every known bot) as a table.

  rescue_status              print the latest status once (latched topic) and exit
  rescue_status --watch      redraw the table on every update until Ctrl-C
  rescue_status --timeout 5  seconds to wait for the master and the rescue centre (exit 2 if
                             no master answers, 1 if no status arrives)
Columns: MON monitored, HEAD heading (deg), ROAD on road, RESCUE in rescue, FOR time in
rescue, STILL time since the bot last moved more than the movement threshold.
"""
import argparse
import sys
import threading

import rospy

from city_rescue.msg import BotStatusArray
from city_rescue.monitoring.status_table import format_table
from city_rescue.common import topics
from city_rescue.ros.master import interruptible, require_master

CLEAR_SCREEN = "\033[H\033[2J"     # cursor home, erase the screen (any ANSI terminal)


@interruptible("rescue_status")
def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--watch", action="store_true",
                        help="redraw the table on every update until Ctrl-C")
    parser.add_argument("--timeout", type=float, default=5.0,
                        help="seconds to wait for the master and /rescue/status (default 5)")
    parser.add_argument("--topic", default=topics.RESCUE_STATUS,
                        help="status topic (default %s)" % topics.RESCUE_STATUS)
    args = parser.parse_args(rospy.myargv()[1:])
    redraw = args.watch and sys.stdout.isatty()

    received = threading.Event()
    lock = threading.Lock()

    def show(msg):
        with lock:
            if received.is_set() and not args.watch:
                return
            table = format_table(msg.bots, msg.header.stamp.to_sec())
            if redraw:
                sys.stdout.write(CLEAR_SCREEN + "%s  (%s, Ctrl-C to stop)\n" % (args.topic, rospy.get_master_uri()))
            print(table)
            if args.watch and not redraw:
                print()
            sys.stdout.flush()
            received.set()

    require_master("rescue_status", args.timeout)
    rospy.init_node("rescue_status", anonymous=True, disable_signals=True)
    rospy.Subscriber(args.topic, BotStatusArray, show, queue_size=1)
    if not received.wait(args.timeout):
        print("rescue_status: nothing on %s within %.0f s (is the rescue centre running?)"
              % (args.topic, args.timeout), file=sys.stderr)
        return 1
    if args.watch:
        threading.Event().wait()
    return 0

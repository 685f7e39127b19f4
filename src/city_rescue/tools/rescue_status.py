"""rescue_status: print the rescue centre's /rescue/status (every known bot) as a table.

  rescue_status              print the latest status once (latched topic) and exit
  rescue_status --watch      reprint on every update until Ctrl-C
  rescue_status --timeout 5  seconds to wait for the rescue centre (exit 1 if none)
Columns: MON monitored, HEAD heading (deg), ROAD on road, RESCUE in rescue, FOR time in
rescue, STILL time since the bot last moved more than the movement threshold.
"""
import argparse
import sys
import threading

import rospy

from city_rescue.msg import BotStatusArray
from city_rescue.monitoring.status_table import format_table


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--watch", action="store_true", help="reprint on every update")
    parser.add_argument("--timeout", type=float, default=5.0,
                        help="seconds to wait for /rescue/status (default 5)")
    parser.add_argument("--topic", default="/rescue/status")
    args = parser.parse_args(rospy.myargv()[1:])

    received = threading.Event()
    lock = threading.Lock()

    def show(msg):
        with lock:
            if received.is_set() and not args.watch:
                return
            print(format_table(msg.bots, msg.header.stamp.to_sec()))
            if args.watch:
                print()
            sys.stdout.flush()
            received.set()

    rospy.init_node("rescue_status", anonymous=True, disable_signals=args.watch)
    rospy.Subscriber(args.topic, BotStatusArray, show, queue_size=1)
    if not received.wait(args.timeout):
        print("rescue_status: nothing on %s within %.0f s (is the rescue centre running?)"
              % (args.topic, args.timeout), file=sys.stderr)
        return 1
    if args.watch:
        try:
            threading.Event().wait()
        except KeyboardInterrupt:
            pass
    return 0

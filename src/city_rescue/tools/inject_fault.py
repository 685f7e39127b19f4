"""Inject a fault into the simulated lab through /sim/inject_fault.

  inject_fault BOT KIND [OTHER]
    BOT    a vehicle name (bwstod, autobot05) or a bot number (5)
    KIND   off_road | turn_around | stall | freeze_in_intersection | hold_at_stop_line |
           crash | hide | clear
    OTHER  the second bot of a crash (default: the nearest one)
Exits 0 when the simulator applied the fault, 1 when it refused, 2 when it is not running.
"""
import argparse
import sys

import rospy

from city_rescue.ros.master import interruptible, require_master
from city_rescue.sim.faults import KINDS
from city_rescue.srv import InjectFault
from city_rescue.common import topics


@interruptible("inject_fault")
def main():
    parser = argparse.ArgumentParser(description="Inject a fault into the simulated lab (city_sim).")
    parser.add_argument("bot", help="a vehicle name (the simulated fleet's, e.g. bwstod) or a bot number")
    parser.add_argument("kind", choices=KINDS)
    parser.add_argument("other", nargs="?", default="", help="second bot of a crash")
    parser.add_argument("--timeout", type=float, default=5.0,
                        help="seconds to wait for the master and the service (default 5)")
    args = parser.parse_args(rospy.myargv()[1:])
    require_master("inject_fault", args.timeout)
    rospy.init_node("inject_fault", anonymous=True, disable_signals=True)
    try:
        rospy.wait_for_service(topics.SIM_INJECT_FAULT, timeout=args.timeout)
        reply = rospy.ServiceProxy(topics.SIM_INJECT_FAULT, InjectFault)(bot=args.bot, kind=args.kind,
                                                                      other_bot=args.other)
    except (rospy.ROSException, rospy.ServiceException) as err:
        print("inject_fault: simulator not reachable: %s" % err, file=sys.stderr)
        return 2
    print(("ok: " if reply.success else "refused: ") + reply.message)
    return 0 if reply.success else 1

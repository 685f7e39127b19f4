"""Attaching a tool to a running lab: the master answers within a timeout, or the tool
stops at once with a message saying what to do (rospy.init_node would wait forever)."""
import functools
import socket
import sys
import time

import rosgraph

ATTACH_HINT = ("start the lab first, or paste the `export ROS_MASTER_URI=...` line that "
               "./scripts/demo prints")
PROBE_TIMEOUT = 1.0     # wall s for one master call: an unroutable host must not hang the tool


def master_answers(uri=None, timeout=PROBE_TIMEOUT):
    """True when the master at `uri` (default: ROS_MASTER_URI) answers one call in time."""
    uri = uri or rosgraph.get_master_uri()
    previous = socket.getdefaulttimeout()
    socket.setdefaulttimeout(timeout)
    try:
        rosgraph.Master("/city_rescue_probe", master_uri=uri).getPid()
        return True
    except Exception:       # refused, unreachable, timed out, not a master: all mean "not there"
        return False
    finally:
        socket.setdefaulttimeout(previous)


def wait_for_master(timeout, uri=None, poll=0.2):
    """True as soon as the master answers, False when `timeout` wall s passed first."""
    deadline = time.monotonic() + timeout
    while True:
        remaining = deadline - time.monotonic()
        if master_answers(uri, timeout=max(min(PROBE_TIMEOUT, remaining), 0.05)):
            return True
        if time.monotonic() + poll >= deadline:
            return False
        time.sleep(poll)


def require_master(tool, timeout, uri=None):
    """The master's URI, or exit 2 naming it when it does not answer within `timeout` s."""
    uri = uri or rosgraph.get_master_uri()
    if not wait_for_master(timeout, uri):
        print("%s: no ROS master answers at %s (waited %.0f s); %s"
              % (tool, uri, timeout, ATTACH_HINT), file=sys.stderr)
        raise SystemExit(2)
    return uri


def interruptible(tool):
    """Decorator for a tool's main(): Ctrl-C ends it with exit 130 and one line instead of
    a traceback."""
    def wrap(main):
        @functools.wraps(main)
        def run(*args, **kwargs):
            try:
                return main(*args, **kwargs)
            except KeyboardInterrupt:
                print("%s: interrupted" % tool, file=sys.stderr)
                return 130
        return run
    return wrap

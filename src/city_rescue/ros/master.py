"""ROS masters: attach a tool to a running lab (the master answers within a timeout, or the
tool stops at once with a message saying what to do; rospy.init_node would wait forever),
or run a master of one's own on a free port, so tools and tests never touch the user's.

    with PrivateMaster() as master:             # roscore; or ("rosmaster", "--core")
        os.environ["ROS_MASTER_URI"] = master.uri
    lab = PrivateMaster(["roslaunch", "city_rescue", "demo.launch"], log=stream)  # roslaunch
                                                 # brings its own master up on the port
"""
import functools
import os
import socket
import subprocess
import sys

import rosgraph

from city_rescue.ros.processes import free_port, start, stop_tree
from city_rescue.ros.waiting import require, wait_until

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
    return wait_until(lambda: master_answers(uri, timeout=min(PROBE_TIMEOUT, timeout)),
                      timeout, period=poll)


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
    a traceback. It exits at once (the tool's own finally blocks have run by then): a Ctrl-C
    that lands inside rospy's start-up can leave rospy threads that would hold the exit."""
    def wrap(main):
        @functools.wraps(main)
        def run(*args, **kwargs):
            try:
                return main(*args, **kwargs)
            except KeyboardInterrupt:
                print("%s: interrupted" % tool, file=sys.stderr)
                sys.stdout.flush()
                sys.stderr.flush()
                os._exit(130)
        return run
    return wrap


class PrivateMaster:
    """`command` (roscore, rosmaster --core, roslaunch ...) run with `-p PORT` on a free port
    (or on `port`: a master restarted where its clients know it).

    `env` is the environment with ROS_MASTER_URI set to `uri`; stop() stops the whole tree."""

    def __init__(self, command=("roscore",), host="localhost", log=subprocess.DEVNULL, env=None,
                 timeout=30.0, wait=True, port=None):
        self.port = free_port(host) if port is None else port
        self.uri = "http://%s:%d" % (host, self.port)
        self.env = dict(os.environ if env is None else env, ROS_MASTER_URI=self.uri)
        self.env.pop("ROS_NAMESPACE", None)
        self.command = [command[0], "-p", str(self.port)] + list(command[1:])
        self.process = start(self.command, env=self.env, log=log, stdin=subprocess.DEVNULL)
        if wait:
            try:
                self.wait_until_up(timeout)
            except BaseException:
                self.stop()
                raise

    def wait_until_up(self, timeout=30.0, ready=None):
        """Until the master answers (and `ready()` holds); WaitTimeout if `command` exits first."""
        require(lambda: master_answers(self.uri) and (ready is None or ready()), timeout,
                "a ROS master on port %d (%s)" % (self.port, self.command[0]),
                period=0.2, watch=[(self.command[0], self.process)])

    def alive(self):
        return self.process.poll() is None

    def stop(self, grace=8.0):
        stop_tree(self.process, grace)

    def __enter__(self):
        return self

    def __exit__(self, *_exc):
        self.stop()

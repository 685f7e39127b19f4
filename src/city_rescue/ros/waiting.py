"""Wait on a condition with a (wall-clock) timeout: tests and tools never sleep a fixed time."""
import threading
import time
import xmlrpc.client


class WaitTimeout(RuntimeError):
    """A condition did not hold in time, or a process it depended on exited."""


def wait_until(condition, timeout, period=0.02, watch=()):
    """Poll `condition()` until it is true or `timeout` s passed; returns its last value.
    `watch`: (name, Popen) pairs; raises WaitTimeout as soon as one of them exits."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value or time.monotonic() > deadline:
            return value
        for name, process in watch:
            if process.poll() is not None:
                raise WaitTimeout("%s exited (code %s)" % (name, process.returncode))
        threading.Event().wait(period)


def require(condition, timeout, what, period=0.02, watch=()):
    """wait_until, raising WaitTimeout 'timed out after T s waiting for WHAT' when it fails."""
    try:
        value = wait_until(condition, timeout, period, watch)
    except WaitTimeout as error:
        raise WaitTimeout("%s while waiting for %s" % (error, what)) from None
    if not value:
        raise WaitTimeout("timed out after %.0f s waiting for %s" % (timeout, what))
    return value


def wait_for_subscribers(publisher, count=1, timeout=10.0):
    """Wait until a rospy publisher has `count` connections, so its first message is not lost."""
    return wait_until(lambda: publisher.get_num_connections() >= count, timeout, period=0.02)


def publishers_of(topic):
    """The nodes the master lists as publishing `topic`. (rospy and rosgraph are imported
    here: the waits above serve tools that start the master and must not need them.)"""
    import rosgraph
    import rospy
    publishers, _, _ = rosgraph.Master(rospy.get_caller_id()).getSystemState()
    for name, nodes in publishers:
        if name == topic:
            return nodes
    return []


def publishers_connected(topic):
    """Every publisher of `topic` has its connection to this node open, by its own bus info:
    a subscriber counts a connection (get_num_connections) before the handshake, and what is
    published before the publisher adds it is lost."""
    import rosgraph
    import rospy
    master = rosgraph.Master(rospy.get_caller_id())
    me = rospy.get_caller_id()
    nodes = publishers_of(topic)
    for node in nodes:
        try:
            code, _, connections = xmlrpc.client.ServerProxy(master.lookupNode(node)).getBusInfo(me)
        except Exception:   # gone meanwhile
            return False
        if code != 1 or not any(c[1] == me and c[2] == "o" and c[4] == topic for c in connections):
            return False
    return bool(nodes)

"""Wait on a condition with a (wall-clock) timeout: tests and tools never sleep a fixed time."""
import threading
import time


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

"""Start and stop the processes a tool or a test runs (roscore, roslaunch, nodes, Xvfb, rviz).

Every process starts in a session of its own, so that a terminal's Ctrl-C reaches only the
tool, which then stops its children in order. Two ways to stop:
- stop_group: SIGINT to the process group, then SIGTERM, then SIGKILL, each after a grace;
  enough for a process that stops its own children (rosmaster, a node, Xvfb, a tool).
- stop_tree: roslaunch puts every node and the master in a session of its own (setsid), so
  signalling its group is not enough; the whole process tree is collected from /proc and
  signalled at once, scanned again before every round (a supervisor may restart a child).
"""
import os
import signal
import socket
import subprocess
import time


def free_port(host="localhost"):
    """A TCP port nobody listens on right now (the OS picks it)."""
    with socket.socket() as sock:
        sock.bind((host, 0))
        return sock.getsockname()[1]


def start(command, env=None, log=subprocess.DEVNULL, **popen_args):
    """Popen of `command` in a session of its own, stdout and stderr into `log`."""
    return subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True, **popen_args)


def _signal_group(process, sig):
    try:
        os.killpg(process.pid, sig)
    except ProcessLookupError:
        pass


def stop_group(process, grace=10.0):
    """Stop `process` and its process group: SIGINT, SIGTERM after `grace` s, SIGKILL after 5 s."""
    for sig, wait in ((signal.SIGINT, grace), (signal.SIGTERM, 5.0), (signal.SIGKILL, None)):
        if process.poll() is not None:
            return
        _signal_group(process, sig)
        try:
            process.wait(timeout=wait)
        except subprocess.TimeoutExpired:
            continue


def descendants(roots):
    """Every process below the `roots` pids (by parent pid), from /proc."""
    children = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % entry) as stat:
                fields = stat.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(int(entry))
    found, todo = set(), list(roots)
    while todo:
        for child in children.get(todo.pop(), []):
            if child not in found:
                found.add(child)
                todo.append(child)
    return found


def alive(pid):
    """True while the process exists and is not a zombie."""
    try:
        with open("/proc/%d/stat" % pid) as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _signal_pid(pid, sig):
    try:
        os.kill(pid, sig)
    except ProcessLookupError:
        pass


def stop_tree(process, grace=8.0):
    """Stop `process` and every process below it, wherever their sessions are: SIGINT to
    all at once (what roslaunch would send each node, one after the other, with 15 s of
    patience for a node that ignores it), SIGTERM after `grace` s, then SIGKILL."""
    tree = {process.pid}
    for sig, wait in ((signal.SIGINT, grace), (signal.SIGTERM, 3.0), (signal.SIGKILL, 5.0),
                      (signal.SIGKILL, 2.0)):
        # Only live pids stay: a dead one's number may already belong to someone else.
        tree = {pid for pid in tree | descendants(tree) if alive(pid)}
        for pid in tree:
            _signal_pid(pid, sig)
        deadline = time.monotonic() + wait
        while time.monotonic() < deadline and any(alive(pid) for pid in tree):
            process.poll()
            time.sleep(0.1)
        if not any(alive(pid) for pid in tree | descendants(tree)):
            break
    process.poll()


def cpu_seconds(pid, gone=None):
    """utime + stime of a process, in seconds (/proc/<pid>/stat); `gone` for a process that has
    exited (None: OSError)."""
    try:
        with open("/proc/%d/stat" % pid) as stream:
            fields = stream.read().rsplit(")", 1)[1].split()
    except OSError:
        if gone is None:
            raise
        return gone
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class ProcessSet:
    """Named processes with a log file each (LOG_DIR/<name>.log), stopped in reverse order."""

    def __init__(self, env, log_dir):
        self.env = env
        self.log_dir = str(log_dir)
        self.started = []

    def start(self, name, command, tree=False):
        """Start `command`; `tree`: stop it with stop_tree (a roslaunch) instead of stop_group."""
        log = open(os.path.join(self.log_dir, name + ".log"), "w")
        process = start(command, env=self.env, log=log)
        self.started.append((process, log, tree))
        return process

    def log_path(self, name):
        return os.path.join(self.log_dir, name + ".log")

    def stop_all(self, grace=15.0):
        for process, log, tree in reversed(self.started):
            (stop_tree if tree else stop_group)(process, grace)
            log.close()
        self.started = []

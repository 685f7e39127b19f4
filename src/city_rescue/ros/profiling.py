"""A node's cProfile on request, every thread (rospy runs each callback in a thread of its own).

With CITY_RESCUE_CPROFILE=DIR in the environment, profile_threads(name) (before rospy.init_node)
profiles the calling thread and every thread started after it, and at shutdown writes their
merged statistics to DIR/<name>.<pid>.pstats (scripts/bench_lab_profile --cprofile reads them).
Without it, nothing changes. cProfile only sees the thread that enabled it, hence one profiler
per thread, enabled from threading's start hook; each counts its thread's CPU time (wall time
would count the threads that wait on sockets and locks).
"""
import atexit
import cProfile
import os
import pstats
import threading
import time

import rospy

ENVIRONMENT = "CITY_RESCUE_CPROFILE"


class ThreadProfiles:
    """One cProfile.Profile per thread, merged into one pstats file."""

    def __init__(self, path):
        self.path = path
        self.lock = threading.Lock()
        self.profilers = []
        self.written = False

    def start(self, *_hook_args):
        """threading.setprofile hook: the thread's first event replaces it by its own profiler."""
        profiler = cProfile.Profile(time.thread_time)
        with self.lock:
            self.profilers.append((threading.get_ident(), profiler))
        profiler.enable()

    def write(self):
        """Merge every thread's statistics so far into self.path (once). Only this thread's
        profiler is stopped: stopping another thread's would close its open calls (a receive
        thread blocked in recv) with this thread's clock."""
        with self.lock:
            if self.written:
                return
            self.written = True
            profilers = list(self.profilers)
        threading.setprofile(None)
        merged = None
        for thread, profiler in profilers:
            if thread == threading.get_ident():
                profiler.disable()
            profiler.snapshot_stats()
            if not profiler.stats:
                continue
            if merged is None:
                merged = pstats.Stats(profiler)
            else:
                merged.add(profiler)
        if merged is not None:
            merged.dump_stats(self.path)


def profile_threads(name, environ=os.environ):
    """Profile this process's threads when CITY_RESCUE_CPROFILE names a directory; returns the
    ThreadProfiles (None when not requested)."""
    directory = environ.get(ENVIRONMENT)
    if not directory:
        return None
    os.makedirs(directory, exist_ok=True)
    profiles = ThreadProfiles(os.path.join(directory, "%s.%d.pstats" % (name, os.getpid())))
    threading.setprofile(profiles.start)
    profiles.start()
    atexit.register(profiles.write)
    rospy.on_shutdown(profiles.write)
    return profiles

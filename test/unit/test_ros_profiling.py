"""city_rescue.ros.profiling: a node's threads under cProfile, only when asked for."""
import os
import pstats
import threading

from city_rescue.ros.profiling import ENVIRONMENT, profile_threads


def spin_in_a_worker_thread():
    return sum(i * i for i in range(200000))


def test_without_the_environment_variable_nothing_is_profiled(tmp_path):
    assert profile_threads("node", {}) is None
    assert not os.listdir(tmp_path)


def test_every_thread_started_after_it_is_profiled_into_one_file(tmp_path):
    profiles = profile_threads("node", {ENVIRONMENT: str(tmp_path)})
    worker = threading.Thread(target=spin_in_a_worker_thread)
    worker.start()
    worker.join()
    profiles.write()
    profiles.write()                        # at shutdown and at exit: written once
    files = os.listdir(tmp_path)
    assert files == ["node.%d.pstats" % os.getpid()]
    stats = pstats.Stats(str(tmp_path / files[0])).stats
    spins = [entry for function, entry in stats.items() if function[2] == "spin_in_a_worker_thread"]
    assert spins and spins[0][3] > 0.0      # CPU time counted in the worker thread
    assert threading._profile_hook is None  # new threads are no longer profiled

"""Per-callback CPU and wall time of a node, for its profile service and the load benchmarks."""
import collections
import threading

import numpy as np


class Profile:
    """Per-detection CPU and wall time of the callbacks (only with ~profile)."""

    def __init__(self):
        self.cpu = collections.deque(maxlen=200000)
        self.wall = collections.deque(maxlen=200000)
        self.lock = threading.Lock()

    def add(self, cpu, wall):
        with self.lock:
            self.cpu.append(cpu)
            self.wall.append(wall)

    def summary(self):
        with self.lock:
            cpu, wall = np.array(self.cpu), np.array(self.wall)
        if not len(cpu):
            return {"count": 0}
        return {"count": int(len(cpu)),
                "cpu_median_ms": float(np.median(cpu) * 1e3),
                "cpu_p95_ms": float(np.percentile(cpu, 95) * 1e3),
                "wall_median_ms": float(np.median(wall) * 1e3),
                "wall_p95_ms": float(np.percentile(wall, 95) * 1e3)}

"""How the other bots move: their velocity from their last poses, for the closed loop's guard.

The guard checked a command against the other bots' footprints where their latest poses put
them, 0.15-0.3 s before now and standing still: a lane follower driving up behind a bot whose
rescue backed it slowly was 4-6 cm nearer than seen, and closing in. Each other bot's velocity
is its displacement between the newest pose and the oldest one within `window` (at least
`min_span` apart; slower than `min_speed` counts as standing: pose noise of a cm is no motion).
"""
import math
from collections import deque

WINDOW = 0.5        # s of poses the velocity is measured over
MIN_SPAN = 0.15     # s between the two poses at least
MIN_SPEED = 0.05    # m/s; slower is pose noise on a standing bot
MAX_SPEED = 0.6     # m/s; faster is a localization jump, not motion


class OthersMotion:
    """The poses of the bots around, each (x, y, heading rad, vx m/s, vy m/s, stamp s)."""

    def __init__(self):
        self._poses = {}

    def update(self, key, stamp, x, y, heading):
        """A pose of the bot `key` with its image stamp (a stamp seen already is ignored)."""
        poses = self._poses.setdefault(key, deque())
        if poses and stamp <= poses[-1][0]:
            return
        poses.append((stamp, x, y, heading))
        while len(poses) > 2 and stamp - poses[1][0] >= WINDOW:
            poses.popleft()

    def forget(self, keep):
        """Drop every bot not in `keep` (no longer listed)."""
        for key in [k for k in self._poses if k not in keep]:
            del self._poses[key]

    def pose(self, key):
        """(x, y, heading, vx, vy, stamp) of the newest pose of `key`, or None."""
        poses = self._poses.get(key)
        if not poses:
            return None
        stamp, x, y, heading = poses[-1]
        vx = vy = 0.0
        first = poses[0]
        span = stamp - first[0]
        if span >= MIN_SPAN:
            vx, vy = (x - first[1]) / span, (y - first[2]) / span
            speed = math.hypot(vx, vy)
            if speed < MIN_SPEED or speed > MAX_SPEED:
                vx = vy = 0.0
        return (x, y, heading, vx, vy, stamp)

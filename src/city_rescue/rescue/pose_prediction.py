"""Latency compensation: where the bot is now, from a pose seen at its image time.

A watchtower pose is 0.15-0.25 s old when it reaches the agent. The agent knows
which commands it sent since, so it integrates them (unicycle, exact arcs) from
the pose's stamp to now; a command is taken to act from the moment it was sent
until the next one.
"""
import math
from collections import deque

from city_rescue.common.angles import wrap_angle
from city_rescue.common.pose import Pose2D


def integrate_arc(x, y, theta, v, omega, dt):
    """Unicycle pose (x, y, theta rad) after dt at constant (v, omega)."""
    if abs(omega) > 1e-9:
        theta_next = theta + omega * dt
        radius = v / omega
        return (x + radius * (math.sin(theta_next) - math.sin(theta)),
                y - radius * (math.cos(theta_next) - math.cos(theta)), theta_next)
    return x + v * dt * math.cos(theta), y + v * dt * math.sin(theta), theta


class CommandHistory:
    """The commands sent lately, (time, v, omega), oldest first."""

    def __init__(self, keep_s=2.0):
        self.keep_s = keep_s
        self._commands = deque()

    def clear(self):
        self._commands.clear()

    def add(self, now, v, omega):
        self._commands.append((now, float(v), float(omega)))
        while len(self._commands) > 1 and self._commands[1][0] < now - self.keep_s:
            self._commands.popleft()

    def predict(self, pose, now):
        """The Pose2D at `now` of a bot seen at the stamped Pose2D `pose`."""
        if now <= pose.stamp:
            return pose
        x, y, theta = pose.x, pose.y, pose.heading_rad
        commands = list(self._commands)
        for k, (sent, v, omega) in enumerate(commands):
            until = commands[k + 1][0] if k + 1 < len(commands) else now
            start, end = max(sent, pose.stamp), min(until, now)
            if end > start:
                x, y, theta = integrate_arc(x, y, theta, v, omega, end - start)
        return Pose2D(x, y, wrap_angle(theta), now)

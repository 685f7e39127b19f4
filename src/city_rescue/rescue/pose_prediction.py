"""Latency compensation: where the bot is now, from a pose seen at its image time.

A watchtower pose is 0.15-0.25 s old when it reaches the agent. The agent knows
which commands it sent since, so it integrates them (unicycle, exact arcs) from
the pose's stamp to now; a command is taken to act from the moment it was sent
until the next one.
"""
import math
from collections import deque

from city_rescue.common.angles import wrap_degrees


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

    def predict(self, pose, stamp, now):
        """(x, y, heading_deg) at `now` of a bot seen at `pose` = (x, y, heading_deg) at `stamp`."""
        x, y, theta = pose[0], pose[1], math.radians(pose[2])
        if now <= stamp:
            return pose
        commands = list(self._commands)
        for k, (sent, v, omega) in enumerate(commands):
            until = commands[k + 1][0] if k + 1 < len(commands) else now
            start, end = max(sent, stamp), min(until, now)
            if end > start:
                x, y, theta = integrate_arc(x, y, theta, v, omega, end - start)
        return x, y, wrap_degrees(math.degrees(theta))

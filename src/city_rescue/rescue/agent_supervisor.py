"""Keeps one rescue agent process per monitored bot alive, without blocking.

The 2019 centre started each agent with a roslaunch subprocess and slept 3 s
in its localization callback. Here the node only asks for an agent (`want`);
its main thread calls `poll(now)`, which starts wanted agents, notices dead
ones and restarts them after `restart_delay` seconds. `spawn(bot)` returns a
handle with is_alive() and stop() (roslaunch's process object in the node,
a fake in the tests).
"""
from dataclasses import dataclass
from typing import Any, Optional

STARTED = "started"
DIED = "died"
RESTARTED = "restarted"
SPAWN_FAILED = "spawn_failed"


@dataclass
class _Agent:
    handle: Any = None
    died_at: Optional[float] = None
    starts: int = 0


class AgentSupervisor:
    def __init__(self, spawn, restart_delay=1.0):
        self.spawn = spawn
        self.restart_delay = restart_delay
        self.agents = {}

    def want(self, bot):
        """Ask for an agent for this bot (idempotent); started by the next poll()."""
        self.agents.setdefault(bot, _Agent())

    def is_running(self, bot):
        agent = self.agents.get(bot)
        return agent is not None and agent.handle is not None and agent.handle.is_alive()

    def not_running(self):
        """Bots that were asked for but have no live agent right now (their bots must be stopped)."""
        return [bot for bot in self.agents if not self.is_running(bot)]

    def poll(self, now):
        """Start, notice and restart agents; returns [(bot, event, detail)] to log."""
        events = []
        for bot, agent in self.agents.items():
            if agent.handle is not None and not agent.handle.is_alive():
                agent.handle = None
                agent.died_at = now
                events.append((bot, DIED, agent.starts))
            if agent.handle is None and (agent.died_at is None or
                                         now - agent.died_at >= self.restart_delay):
                try:
                    agent.handle = self.spawn(bot)
                except Exception as error:      # a bad spawn must not kill the centre
                    agent.died_at = now
                    events.append((bot, SPAWN_FAILED, str(error)))
                    continue
                agent.starts += 1
                events.append((bot, STARTED if agent.starts == 1 else RESTARTED, agent.starts))
        return events

    def stop_all(self):
        for agent in self.agents.values():
            if agent.handle is not None:
                agent.handle.stop()
                agent.handle = None

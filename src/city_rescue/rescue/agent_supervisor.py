"""Keeps one rescue agent process per monitored bot alive, without blocking.

The 2019 centre started each agent with a roslaunch subprocess and slept 3 s
in its localization callback. Here the node only asks for an agent (`want`);
its main thread calls `poll(now)`, which starts wanted agents, notices dead
ones and restarts them with a backoff: `restart_delay` after the first death,
doubled after each death that follows a short life (less than `stable_after`
seconds), capped at `max_restart_delay`; an agent that lived `stable_after`
seconds starts again from `restart_delay`. A crashing agent therefore costs a
start every `max_restart_delay` seconds, not one per second. `spawn(bot)`
returns a handle with is_alive() and stop() (roslaunch's process object in the
node, a fake in the tests).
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
    started_at: Optional[float] = None
    starts: int = 0
    delay: float = 0.0       # s from died_at to the next start
    last_error: str = ""


class AgentSupervisor:
    def __init__(self, spawn, restart_delay=1.0, max_restart_delay=30.0, stable_after=10.0):
        self.spawn = spawn
        self.restart_delay = restart_delay
        self.max_restart_delay = max_restart_delay
        self.stable_after = stable_after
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

    def describe(self, bot, now):
        """(state, starts) for /rescue/status: "" (no agent wanted), "running", "starting",
        "restarting in N s after K deaths" or "start failed: ..., retry in N s"."""
        agent = self.agents.get(bot)
        if agent is None:
            return "", 0
        if agent.handle is not None:
            return "running", agent.starts
        if agent.died_at is None:
            return "starting", agent.starts
        wait = max(0.0, agent.died_at + agent.delay - now)
        if agent.last_error:
            return "start failed: %s; retry in %.0f s" % (agent.last_error, wait), agent.starts
        return "restarting in %.0f s" % wait, agent.starts

    def _backoff(self, agent, now):
        lived = now - agent.started_at if agent.started_at is not None else 0.0
        if agent.delay <= 0.0 or lived >= self.stable_after:
            agent.delay = self.restart_delay
        else:
            agent.delay = min(2.0 * agent.delay, self.max_restart_delay)
        agent.died_at = now

    def poll(self, now):
        """Start, notice and restart agents; returns [(bot, event, detail)] to log."""
        events = []
        for bot, agent in self.agents.items():
            if agent.handle is not None and not agent.handle.is_alive():
                agent.handle = None
                self._backoff(agent, now)
                events.append((bot, DIED, "start %d; restart in %.0f s" % (agent.starts, agent.delay)))
            if agent.handle is None and (agent.died_at is None or
                                         now - agent.died_at >= agent.delay):
                try:
                    agent.handle = self.spawn(bot)
                except Exception as error:      # a bad spawn must not kill the centre
                    agent.last_error = str(error)
                    self._backoff(agent, now)
                    events.append((bot, SPAWN_FAILED, "%s; retry in %.0f s" % (error, agent.delay)))
                    continue
                agent.last_error = ""
                agent.started_at = now
                agent.starts += 1
                events.append((bot, STARTED if agent.starts == 1 else RESTARTED, agent.starts))
        return events

    def stop_all(self):
        for agent in self.agents.values():
            if agent.handle is not None:
                agent.handle.stop()
                agent.handle = None

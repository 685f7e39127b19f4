"""Keeps one rescue agent per monitored bot alive, without blocking: a process each (the
2019 design) or all in one process (AgentPool, `agent_mode: in_process`).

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
import threading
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


class HostedAgent:
    """Handle of an agent run inside the supervisor's own process (AgentPool): alive until
    one of its calls raised or it was stopped."""

    def __init__(self, pool, bot, agent):
        self.pool, self.bot, self.agent = pool, bot, agent
        self.alive = True
        self.error = None

    def is_alive(self):
        return self.alive

    def stop(self):
        self.pool.remove(self)


class AgentPool:
    """Agents that share one process: every call into an agent is isolated, so one that
    raises is marked dead (`on_failure(handle)` stops its bot) and AgentSupervisor restarts
    it like a dead process, while the others go on. Thread-safe: ticks and status updates
    arrive on different threads."""

    def __init__(self, on_failure=None):
        self.members = {}
        self.on_failure = on_failure
        self.lock = threading.Lock()

    def add(self, bot, agent):
        handle = HostedAgent(self, bot, agent)
        with self.lock:
            self.members[bot] = handle
        return handle

    def remove(self, handle):
        with self.lock:
            if self.members.get(handle.bot) is handle:
                del self.members[handle.bot]
        handle.alive = False

    def call(self, bot, method, *args):
        """agent.method(*args) for the live agent of `bot`; False when it has none or it failed."""
        with self.lock:
            handle = self.members.get(bot)
        return handle is not None and self._call(handle, method, args)

    def call_all(self, method, *args):
        with self.lock:
            handles = list(self.members.values())
        for handle in handles:
            self._call(handle, method, args)

    def _call(self, handle, method, args):
        if not handle.alive:
            return False
        try:
            getattr(handle.agent, method)(*args)
            return True
        except Exception as error:      # one agent's bug must not stop the others
            handle.error = "%s: %s" % (type(error).__name__, error)
            self.remove(handle)
            if self.on_failure is not None:
                self.on_failure(handle)
            return False

    def __len__(self):
        return len(self.members)

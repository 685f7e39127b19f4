"""Agents are started without blocking, noticed when dead and restarted after a delay that
grows while they keep crashing."""
from city_rescue.rescue.agent_supervisor import (DIED, RESTARTED, SPAWN_FAILED, STARTED,
                                          AgentSupervisor)


class FakeProcess:
    def __init__(self):
        self.alive = True

    def is_alive(self):
        return self.alive

    def stop(self):
        self.alive = False


def make(delay=1.0):
    spawned = []

    def spawn(bot):
        spawned.append(FakeProcess())
        return spawned[-1]
    return AgentSupervisor(spawn, delay), spawned


def test_wanted_agent_starts_on_the_next_poll_only_once():
    sup, spawned = make()
    sup.want(26)
    sup.want(26)
    assert sup.not_running() == [26]
    assert sup.poll(0.0) == [(26, STARTED, 1)]
    assert sup.poll(0.1) == [] and len(spawned) == 1
    assert sup.not_running() == []


def test_dead_agent_is_reported_and_restarted_after_the_delay():
    sup, spawned = make(delay=1.0)
    sup.want(26)
    sup.poll(0.0)
    spawned[0].alive = False
    assert [e[:2] for e in sup.poll(5.0)] == [(26, DIED)]
    assert sup.not_running() == [26]
    assert sup.poll(5.5) == []
    assert sup.poll(6.0) == [(26, RESTARTED, 2)]
    assert sup.is_running(26)


def test_failing_spawn_is_retried_and_does_not_raise():
    calls = []

    def spawn(bot):
        calls.append(bot)
        if len(calls) == 1:
            raise RuntimeError("no such package")
        return FakeProcess()
    sup = AgentSupervisor(spawn, 1.0)
    sup.want(3)
    assert sup.poll(0.0)[0][:2] == (3, SPAWN_FAILED)
    assert sup.poll(0.5) == []
    assert sup.poll(1.0) == [(3, STARTED, 1)]


def test_stop_all_stops_every_agent():
    sup, spawned = make()
    for bot in (1, 2):
        sup.want(bot)
    sup.poll(0.0)
    sup.stop_all()
    assert not any(p.alive for p in spawned)


def test_a_crashing_agent_backs_off_1_2_4_s_capped_and_is_described():
    sup, spawned = make(delay=1.0)
    sup.max_restart_delay = 4.0
    sup.want(26)
    now, starts = 0.0, []
    while now < 30.0:
        for bot, event, _ in sup.poll(now):
            if event in (STARTED, RESTARTED):
                starts.append(now)
                spawned[-1].alive = False       # dies at once, like an agent with a bad config
        now = round(now + 0.25, 2)
    gaps = [round(b - a, 2) for a, b in zip(starts, starts[1:])]
    assert gaps[:4] == [1.25, 2.25, 4.25, 4.25]   # noticed on the next poll, then the backoff
    assert len(starts) <= 9
    state, count = sup.describe(26, now)
    assert state.startswith("restarting in") and count == len(starts)


def test_an_agent_that_lived_long_enough_restarts_after_the_base_delay_again():
    sup, spawned = make(delay=1.0)
    sup.want(26)
    sup.poll(0.0)
    spawned[-1].alive = False
    sup.poll(1.0)
    assert sup.poll(2.0)[0][1] == RESTARTED
    assert sup.describe(26, 2.0) == ("running", 2)
    spawned[-1].alive = False                    # died after 1 s: short life, delay doubles
    sup.poll(3.0)
    assert sup.poll(4.5) == [] and sup.poll(5.0)[0][1] == RESTARTED
    spawned[-1].alive = False                    # lived 20 s: back to the base delay
    sup.poll(25.0)
    assert sup.poll(26.0)[0][1] == RESTARTED
class FlakyAgent:
    def __init__(self, fail=False):
        self.fail = fail
        self.ticks = 0

    def on_tick(self, now):
        if self.fail:
            raise RuntimeError("bug in this agent")
        self.ticks += 1


def test_an_in_process_agent_that_raises_is_restarted_while_the_others_go_on():
    from city_rescue.rescue.agent_supervisor import AgentPool
    failed = []
    pool = AgentPool(on_failure=failed.append)
    made = {}

    def spawn(bot):
        made[bot] = made.get(bot, []) + [FlakyAgent(fail=bot == 2 and not made.get(bot))]
        return pool.add(bot, made[bot][-1])
    supervisor = AgentSupervisor(spawn, restart_delay=1.0)
    for bot in (1, 2):
        supervisor.want(bot)
    supervisor.poll(0.0)
    pool.call_all("on_tick", 0.1)
    assert [h.bot for h in failed] == [2] and "bug in this agent" in failed[0].error
    assert supervisor.not_running() == [2] and len(pool) == 1
    pool.call_all("on_tick", 0.2)
    assert made[1][0].ticks == 2
    assert [e[1] for e in supervisor.poll(0.5)] == [DIED]
    assert [e[1] for e in supervisor.poll(1.6)] == [RESTARTED]
    pool.call_all("on_tick", 1.7)
    assert made[2][-1].ticks == 1 and supervisor.not_running() == []
    assert not pool.call(3, "on_tick", 1.8)

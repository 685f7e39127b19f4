"""The in-process lab of bench_rescue: the real centre, agents, localizer and bot side on the
simulator, judged by the scenario scoreboard."""
import os

import pytest

from city_rescue.sim.rescue_lab import RescueLab, plan_from

LAB = os.path.join(os.path.dirname(__file__), "..", "..", "maps", "ethz_amod_lab_k31.yaml")


@pytest.mark.parametrize("mode", ["closed_loop", "faithful_2019"])
def test_an_off_road_bot_is_detected_rescued_and_drives_on(mode):
    lab = RescueLab(LAB, 3, 5, mode, plan_from([{"at": 2, "kind": "off_road", "tile": "straight"}]))
    result = lab.run(120.0)
    (fault,) = result["faults"]
    assert fault["detected_name"] == "OUT_OF_LANE"
    assert fault["rescue_started_at"] is not None and fault["commands"] > 0
    assert fault["result"] == "success", fault["reason"]
    assert result["false_alarms"] == 0           # the two healthy bots drive on undisturbed
    assert result["mode"] == mode


def test_a_crash_pair_is_rescued_one_at_a_time():
    lab = RescueLab(LAB, 4, 3, "closed_loop", plan_from([{"at": 2, "kind": "crash"}]))
    starts = []
    original = lab.monitor.on_rescue_done

    def watched(bot, now):
        starts.append(sorted(n for n, r in lab.monitor.bots.items() if r.in_rescue))
        return original(bot, now)
    lab.monitor.on_rescue_done = watched
    result = lab.run(150.0)
    pair = [f for f in result["faults"] if f["kind"] == "crash"]
    assert len(pair) == 2 and all(f["detected_name"] == "CRASHED" for f in pair)
    assert all(len(in_rescue) <= 1 for in_rescue in starts)   # never both at once
    assert [f["result"] for f in pair] == ["success", "success"], [f["reason"] for f in pair]


def test_the_status_names_a_crash_partner_only_while_the_pair_lasts():
    """A bot whose pair is over and which the centre then holds for a rescue ahead (a yield): the
    scoreboard took the stale partner for a pair's hold, a rescue without an alarm, and crashed
    on its rescue time (bench_rescue --plan crash, seed 9203)."""
    lab = RescueLab(LAB, 2, 5, "closed_loop", plan_from([]))
    lab.run(3.0)
    record = lab.monitor.record(1)
    record.crash_partner, record.crash_partner_veh, record.yielding_to = None, "autobot02", 2
    status = next(s for s in lab._statuses() if s.veh == record.veh)
    assert status.crash_partner == "" and status.held

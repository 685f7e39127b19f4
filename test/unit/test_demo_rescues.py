"""The demo's promise on 5 seeds, in sim time: the demo's own fault script (every kind once,
4 bots, the AMoD lab, the demo's cap of DEMO_DURATION_S sim s), run as fast as the CPU allows
(rtf 0). Every fault of the plan is injected (a fault the map cannot have: reported not
applicable, with the reason), detected with the class it expects (a crash pair: any class, see
below) and rescued; the hidden bot is reported OUT_OF_SIGHT and never rescued; an intersection
fault disarmed on its way (the centre rescued the bot first) is tried once more, and that retry
is held to the same. Each run is `sim_lab_session run` (the demo's referee) on its own master,
under the rescue mode of config/rescue_agent.yaml; a run ends ~5 s after every fault is scored
(115-175 sim s, 1-3 min of wall time per seed on 2 shared cores).

Not in the default suite (5-10 min of wall time for 5 seeds on the shared 2 cores). Run it by
hand, like the benchmarks, on seeds 1-5 or on a seed list:
    CITY_RESCUE_DEMO_SEEDS=1 ./scripts/ros python3 -m pytest -v test/unit/test_demo_rescues.py
    CITY_RESCUE_DEMO_SEEDS=6-10 ./scripts/ros python3 -m pytest -v test/unit/test_demo_rescues.py
"""
import json
import os
import pathlib
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
DEFAULT_SEEDS = [1, 2, 3, 4, 5]
RUN_TIMEOUT_S = 600          # wall s for one run on a loaded machine
SWITCH = "CITY_RESCUE_DEMO_SEEDS"


def seeds_from(value):
    """CITY_RESCUE_DEMO_SEEDS: "1" runs the default seeds; a list ("6,7,8", "6-10", "2,6-9")
    runs those (held-out seeds); unset or empty: none."""
    if not value.strip():
        return []
    if value.strip() == "1":
        return DEFAULT_SEEDS
    seeds = []
    for item in value.split(","):
        first, _, last = item.strip().partition("-")
        seeds.extend(range(int(first), int(last or first) + 1))
    return seeds


SEEDS = seeds_from(os.environ.get(SWITCH, "")) or DEFAULT_SEEDS
pytestmark = pytest.mark.skipif(
    not os.environ.get(SWITCH, "").strip(),
    reason="the demo check takes minutes; set %s=1 (seeds 1-5) or to a seed list such as 6-10" % SWITCH)
KINDS = {"off_road", "turn_around", "stall", "hold_at_stop_line", "freeze_in_intersection", "crash", "hide"}


def run_demo(seed, tmp_path, rtf=0.0):
    spec = {"name": "demo", "bots": 4, "seed": seed, "rtf": rtf}      # the demo's cap, DEMO_DURATION_S
    out, log = tmp_path / ("seed%d.json" % seed), tmp_path / ("seed%d.log" % seed)
    result = subprocess.run([sys.executable, "-m", "city_rescue.tools.sim_lab_session", "run",
                             "--spec", json.dumps(spec), "--out", str(out), "--log", str(log)],
                            capture_output=True, text=True, timeout=RUN_TIMEOUT_S)
    assert result.returncode == 0, result.stdout + result.stderr + _tail(log)
    return json.loads(out.read_text()), log


def _tail(path, lines=60):
    return "\n".join(path.read_text().splitlines()[-lines:]) if path.exists() else ""


def _events(log):
    return _tail(log, 10 ** 6).split("=== referee events ===")[-1]


@pytest.mark.parametrize("seed", SEEDS)
def test_the_demo_rescues_every_fault_it_injects(seed, tmp_path):
    result, log = run_demo(seed, tmp_path)
    faults = result["faults"]
    assert {f["kind"] for f in faults} == KINDS, _events(log)     # each played or reported
    for fault in faults:
        what = "seed %d: %s on %s (%s): %s %s\n%s" % (seed, fault["kind"], fault["bot"], fault["tile_kind"],
                                                    fault["result"], fault["reason"], _events(log))
        if fault["result"] == "not_applicable":
            assert fault["reason"].startswith("not applicable here: "), what
            continue
        if fault["result"] == "not_in_effect" and fault["reason"].startswith("disarmed: ") \
                and any(f["kind"] == fault["kind"] and f["index"] > fault["index"] for f in faults):
            continue        # rescued on its way before its crossing: its retry is held to the promise
        assert fault["result"] != "not_injected", what
        assert fault["detected"], what
        # A crash pair steering at each other is often WRONG_HEADING or OUT_OF_LANE (or, once
        # the sim's crash gives up, STUCK_*) before the footprints touch: rescued all the same.
        assert fault["class_correct"] or fault["kind"] == "crash", what
        if fault["kind"] == "hide":
            assert fault["rescue_started_at"] is None or fault["result"] == "no_action", what
            assert fault["result"] in ("success", "no_action"), what
            continue
        assert fault["result"] == "success", what
        assert fault["time_to_lane_following_s"] is not None, what
    assert result["false_alarms"] == 0, result["false_alarm_list"]

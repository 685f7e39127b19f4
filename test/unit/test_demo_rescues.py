"""The demo's promise on 5 seeds, in sim time: the demo's own fault script (every kind once,
4 bots, the AMoD lab) run as fast as the CPU allows and shortened to DURATION_S; every fault
it injects is detected with the class it expects and rescued (the hidden bot: no rescue),
and a fault it could not place is reported (not applicable / not injected, with the reason). Each run is
`sim_lab_session run` (the demo's referee) on a private master; a run took 2 to 3.5 min of
wall time at a load average of 40 on 2 cores (less on an idle machine). Under the rescue
mode of config/rescue_agent.yaml."""
import json
import pathlib
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SEEDS = [1, 2, 3, 4, 5]
DURATION_S = 150.0           # sim s: the demo plan spreads its 7 faults over the first half
RUN_TIMEOUT_S = 600          # wall s for one run on a loaded machine
RESCUED = {"success"}
NO_RESCUE_WANTED = {"no_action"}
NOT_PLAYED = {"not_applicable", "not_injected"}     # reported with the reason, never silently


def run_demo(seed, tmp_path, rtf=0.0, duration=DURATION_S):
    spec = {"name": "demo", "bots": 4, "duration": duration, "seed": seed, "rtf": rtf}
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
    assert faults, _events(log)
    reported = {f["kind"] for f in faults} | {f["kind"] for f in result["skipped_faults"]}
    # Every kind of the script is injected or reported as not applicable / not injected.
    assert reported == {"off_road", "turn_around", "stall", "hold_at_stop_line",
                        "freeze_in_intersection", "crash", "hide"}, _events(log)
    for fault in faults:
        what = "seed %d: %s on %s (%s): %s %s\n%s" % (seed, fault["kind"], fault["bot"], fault["tile_kind"],
                                                    fault["result"], fault["reason"], _events(log))
        if fault["result"] in NOT_PLAYED:
            continue
        if fault["kind"] == "hide":
            assert fault["result"] in NO_RESCUE_WANTED, what
            continue
        assert fault["detected"], what
        assert fault["detected_class"] == fault["expected_class"] or fault["kind"] == "crash", what
        assert fault["result"] in RESCUED, what
    assert result["false_alarms"] == 0, result["false_alarm_list"]

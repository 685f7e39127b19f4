"""bench_rescue: both rescue modes on the same seeded scenarios, many maps, the whole lab in process.

  bench_rescue [--maps FILE ...] [--runs 10] [--seed 1] [--modes faithful_2019,closed_loop]
               [--bots 6] [--jobs 1] [--out reports/bench_rescue.md]

Each run (one map, one seed, one mode) is the simulated lab of scripts/scenarios without ROS
(city_rescue.sim.rescue_lab): the simulator's bots lane-follow with their own FSM and
car_cmd_switch, the simulated towers see them (PnP on noisy pixels, 15-20 Hz per tower, 0.15-0.25 s
late), the localizer works from miscalibrated tower poses, the real centre logic detects and
classifies, the real agents rescue, and the scenario scoreboard judges (success = back in lane
following in its lane for 10 s and driving on; rescue time = detection to lane following;
collisions during the rescue; false alarms on healthy bots). A run plays every distress class
once: off-road on a straight and on a curve, wrong heading, a stall, a bot held at a stop line
(STUCK_AT_INTERSECTION), one frozen in an intersection (STUCK_IN_INTERSECTION) and a crash pair.
Every mode gets the same seeds. Prints the summary and writes a markdown report with PNG plots
(city_rescue.monitoring.rescue_report) and the JSON of every fault beside it.
"""
import argparse
import glob
import json
import multiprocessing
import os
import sys
import time

from city_rescue.common.naming import bot_number
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.monitoring.rescue_report import percentile, write_report
from city_rescue.rescue.distress import DistressParams
from city_rescue.rescue.rescue_agent_logic import MODES

PLAN = (  # one run: every distress class once (scripts/scenarios fault format)
    {"at": 3, "kind": "off_road", "tile": "straight"},
    {"at": 3, "kind": "off_road", "tile": "curve"},
    {"at": 3, "kind": "turn_around", "tile": "straight"},
    {"at": 3, "kind": "stall", "tile": "any"},
    {"at": 3, "kind": "hold_at_stop_line"},
    {"at": 3, "kind": "freeze_in_intersection", "force_state": "LANE_FOLLOWING"},
    {"at": 3, "kind": "crash"},
)
PLANS = {"all": PLAN,
         # the classes a run of every class has least of: intersections (a hold needs a bot
         # that reaches a stop line, a freeze one that turns) and crash pairs (two free bots
         # within 1 m)
         "intersection": tuple({"at": 3 + 10 * k, "kind": kind, "force_state": state, "give_up_s": 90}
                               for k, (kind, state) in enumerate(
                                   (("hold_at_stop_line", ""), ("freeze_in_intersection", "LANE_FOLLOWING"))
                                   * 2)),
         "crash": tuple({"at": 3 + 10 * k, "kind": "crash", "give_up_s": 90} for k in range(3)),
         # the classes a run of every class plays once only: a bot turned around (on a
         # straight, on a curve) and a stall, twice each
         "heading_stall": ({"at": 3, "kind": "turn_around", "tile": "straight"},
                           {"at": 3, "kind": "stall", "tile": "any"},
                           {"at": 13, "kind": "turn_around", "tile": "curve", "give_up_s": 90},
                           {"at": 13, "kind": "stall", "tile": "any", "give_up_s": 90})}


def run_one(job):
    """One run in a worker: (map path, seed, mode, bots, duration, plan name) -> result dict."""
    from city_rescue.sim.rescue_lab import RescueLab, plan_from
    map_path, seed, mode, bots, duration, plan = job
    started = time.monotonic()
    try:
        lab = RescueLab(map_path, bots, seed, mode, plan_from(PLANS[plan]))
        result = lab.run(duration)
    except (ValueError, RuntimeError) as error:
        return {"map": os.path.splitext(os.path.basename(map_path))[0], "mode": mode, "seed": seed,
                "error": str(error)}
    result["seed"] = seed
    result["plan"] = plan
    result["wall_s"] = time.monotonic() - started
    return result


def trial_rows(results):
    """One flat trial per fault that expected a rescue (rescue_report's format)."""
    rows = []
    for result in results:
        for f in result.get("faults", []):
            if f["result"] in ("not_applicable", "not_injected", "not_in_effect") or f["expected_class"] is None:
                continue
            rows.append({"mode": result["mode"], "map": result["map"], "seed": result["seed"],
                         "class": f["expected_name"], "kind": f["kind"], "tile": f["tile"],
                         "success": f["success"], "time_s": f["time_to_lane_following_s"],
                         "handover_s": f["rescue_ended_at"] - f["effective_at"] - f["detection_delay_s"]
                         if f["success"] and f["rescue_ended_at"] is not None else None,
                         "collisions": f["collisions_during_rescue"], "result": f["result"],
                         "reason": f["reason"], "bot": f["bot"]})
    return rows


def crash_pairs(results, stood_s=DistressParams().crash_contact_time):
    """One row per crash fault played (its two records): whether the two bots touched (the
    simulator's first contact between them after the fault took effect) and stood touching for
    `stood_s` (the centre's crash_contact_time: a shorter contact is one bot driving on, which the
    centre's rule is not meant to call a crash), each bot's first class and whether it came before
    that contact, whether both were CRASHED and when, a third bot hit first. The fault turns both
    bots toward each other before they drive: the centre may catch a wrong heading (or off-road)
    and stop them before any contact, which is no crash."""
    rows = []
    for result in results:
        crashes = [f for f in result.get("faults", []) if f["kind"] == "crash" and f["effective_at"] is not None]
        for first in crashes:
            second = next((f for f in crashes if f["bot"] == first["other_bot"] and f["other_bot"] == first["bot"]
                           and f["injected_at"] == first["injected_at"]), None)
            if second is None or first["bot"] > second["bot"]:
                continue
            pair, since = (first, second), first["effective_at"]
            names = {f["bot"] for f in pair}
            numbers = {bot_number(name) for name in names}
            # Until the pair's rescues are over, or the next fault of either bot.
            ends = [f["rescue_ended_at"] for f in pair]
            until = min(([max(ends)] if None not in ends else []) + [
                f["effective_at"] for f in result["faults"] if f["bot"] in names
                and f["effective_at"] is not None and f["effective_at"] > since] + [float("inf")])
            contacts = [c for c in result["collisions"] if since <= c[0] <= until and numbers & set(c[1:])]
            contact = next((c[0] for c in contacts if set(c[1:]) == numbers), None)
            ended = next((c[0] for c in result.get("contact_ends", [])
                          if contact is not None and c[0] >= contact and set(c[1:]) == numbers), float("inf"))
            third = [c for c in contacts if set(c[1:]) != numbers and (contact is None or c[0] <= contact)]
            detected = [f["effective_at"] + f["detection_delay_s"] if f["detected"] else None for f in pair]
            crashed = [f["crashed_at"] for f in pair]
            rows.append({
                "mode": result["mode"], "map": result["map"], "seed": result["seed"],
                "bots": [f["bot"] for f in pair], "touched": contact is not None,
                "stood_touching": contact is not None and ended - contact >= stood_s,
                "contact_delay_s": None if contact is None else contact - since,
                "third_bot_first": bool(third),
                "first_classes": [f["detected_name"] for f in pair],
                "before_contact": [d is not None and (contact is None or d < contact) for d in detected],
                "class_after_contact_s": [None if d is None or contact is None or d < contact else d - contact
                                          for d in detected],
                "both_crashed": all(c is not None for c in crashed),
                "crashed_delay_s": max(crashed) - contact
                if contact is not None and all(c is not None for c in crashed) else None,
                "success": all(f["success"] for f in pair), "results": [f["result"] for f in pair]})
    return rows


def crash_pair_lines(pairs, modes):
    """The crash pairs' summary: pairs that touched (both CRASHED? contact -> both CRASHED delay)
    apart from pairs stopped before contact, with the first classes of each group."""
    lines = []
    for mode in modes:
        mine = [p for p in pairs if p["mode"] == mode]
        if not mine:
            continue
        touched = [p for p in mine if p["stood_touching"]]
        brief = [p for p in mine if p["touched"] and not p["stood_touching"]]
        apart = [p for p in mine if not p["touched"]]
        both = [p for p in touched if p["both_crashed"]]
        delays = [p["crashed_delay_s"] for p in both]
        lines.append("%s crash pairs: %d played, rescued (both bots) %d" % (
            mode, len(mine), sum(p["success"] for p in mine)))
        lines.append("  stood touching >= crash_contact_time %d: both CRASHED %d/%d, contact -> both CRASHED median %s "
                     "p95 %s s, rescued %d/%d, first classes %s (before the contact: %s; after it: %s)" % (
                         len(touched), len(both), len(touched), _seconds(percentile(delays, 50)),
                         _seconds(percentile(delays, 95)), sum(p["success"] for p in touched), len(touched),
                         _class_counts(touched), _class_counts(touched, before=True), _after_contact(touched)))
        lines.append("  touched shorter (one drove on) %d: both CRASHED %d, rescued %d/%d, first classes %s "
                     "(before the contact: %s; after it: %s)" % (
                         len(brief), sum(p["both_crashed"] for p in brief), sum(p["success"] for p in brief),
                         len(brief), _class_counts(brief), _class_counts(brief, before=True), _after_contact(brief)))
        lines.append("  stopped before contact %d: rescued %d/%d, first classes %s" % (
            len(apart), sum(p["success"] for p in apart), len(apart), _class_counts(apart)))
        third = [p for p in mine if p["third_bot_first"]]
        lines.append("  a third bot hit first: %d (touched each other after: %d, both CRASHED: %d)" % (
            len(third), sum(p["touched"] for p in third), sum(p["both_crashed"] for p in third)))
        for p in touched + brief:
            if not p["both_crashed"]:
                lines.append("  touched%s, not both CRASHED: %s seed %d %s, first classes %s, results %s" % (
                    "" if p["stood_touching"] else " briefly", p["map"], p["seed"], " + ".join(p["bots"]),
                    " / ".join(p["first_classes"]), " / ".join(p["results"])))
    return lines


def _class_counts(pairs, before=None):
    counts = {}
    for p in pairs:
        for name, early in zip(p["first_classes"], p["before_contact"]):
            if before is None or early == before:
                counts[name] = counts.get(name, 0) + 1
    return ", ".join("%s %d" % item for item in sorted(counts.items(), key=lambda i: -i[1])) or "none"


def _after_contact(pairs):
    """First classes given after the contact, with how long after it (min-max s): a class within
    the towers' delivery delay (0.15-0.25 s) was decided on poses from before the contact."""
    delays = {}
    for p in pairs:
        for name, after in zip(p["first_classes"], p["class_after_contact_s"]):
            if after is not None and name != "CRASHED":
                delays.setdefault(name, []).append(after)
    return ", ".join("%s %d (%.2f-%.2f s)" % (name, len(d), min(d), max(d))
                     for name, d in sorted(delays.items())) or "none but CRASHED"


def _seconds(value):
    return "-" if value is None else "%.2f" % value


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--maps", nargs="+", default=sorted(glob.glob(os.path.join(PACKAGE_ROOT, "maps", "*.yaml"))))
    parser.add_argument("--runs", type=int, default=5, help="seeds per map (each plays every class once)")
    parser.add_argument("--seed", type=int, default=1, help="first seed")
    parser.add_argument("--modes", default=",".join(MODES))
    parser.add_argument("--bots", type=int, default=6)
    parser.add_argument("--duration", type=float, default=400.0, help="sim s per run at most")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes")
    parser.add_argument("--plan", default="all", choices=sorted(PLANS),
                        help="all: every class once per run; intersection: two bots held at a stop "
                        "line and two frozen in a turn; crash: three crash pairs; heading_stall: two "
                        "bots turned around (straight, curve) and two stalls")
    parser.add_argument("--out", default=os.path.join(PACKAGE_ROOT, "reports", "bench_rescue.md"))
    parser.add_argument("--merge", nargs="+", metavar="JSON", default=[],
                        help="no runs: one report of the results of earlier bench_rescue JSON files")
    args = parser.parse_args(argv)
    modes = args.modes.split(",")
    if any(m not in MODES for m in modes) or args.runs < 1 or args.bots < 2:
        parser.error("--modes: known %s; --runs >= 1; --bots >= 2" % ", ".join(MODES))
    paths = [p for pattern in args.maps for p in sorted(glob.glob(pattern))]
    # Seed-major: every map once before any map twice (an interrupted series covers them all).
    jobs = [(path, args.seed + k, mode, args.bots, args.duration, args.plan)
            for k in range(args.runs) for path in paths for mode in modes]
    if args.merge:
        jobs = []
    started = time.monotonic()
    results = []
    for path in args.merge:
        with open(path) as stream:
            results.extend(json.load(stream)["results"])
        modes = sorted({r["mode"] for r in results if "mode" in r})
    with multiprocessing.Pool(max(1, args.jobs)) as pool:
        for result in pool.imap_unordered(run_one, jobs):
            results.append(result)
            if "error" in result:
                print("%s seed %d %s: not run: %s" % (result["map"], result["seed"], result["mode"],
                                                      result["error"]), flush=True)
                continue
            print("%s seed %d %s: %s; false alarms %d; %.0f sim s in %.0f s wall" % (
                result["map"], result["seed"], result["mode"],
                ", ".join("%s %s" % (f["kind"], f["result"]) for f in result["faults"]),
                result["false_alarms"], result["sim_time_s"], result["wall_s"]), flush=True)
            write_json(args, results)       # after every run: an interrupted series keeps its data
    wall = time.monotonic() - started
    rows = trial_rows(results)
    load = " ".join("%.1f" % v for v in os.getloadavg())
    command = "bench_rescue --merge %s" % " ".join(args.merge) if args.merge else \
        "bench_rescue --runs %d --seed %d --bots %d --plan %s" % (args.runs, args.seed, args.bots, args.plan)
    notes = ["`%s`, maps: %s; %d runs, %.0f s wall (load average at the end %s)."
             % (command, ", ".join(sorted({r["map"] for r in results})), len(results), wall, load),
             "The whole lab in one process (city_rescue.sim.rescue_lab): simulated towers and the "
             "localizer from miscalibrated tower poses, the centre logic, the agents, the bots' FSM "
             "and car_cmd_switch, the scenario scoreboard. Rescue time: detection to the start of the "
             "10 s of lane following that made the success (a contact with another bot in those 10 s "
             "starts them again); hand-over: detection to the agent's rescueDone."]
    lines = summary_lines(rows, results, modes)
    lines.extend(crash_pair_lines(crash_pairs(results), modes))
    notes.append("A collision caused by a rescue: a contact that starts while a bot drives under rescue "
                 "commands, unless the other bot is one the simulator's crash fault is driving into it "
                 "(counted apart). Summary:\n\n```\n%s\n```" % "\n".join(lines))
    write_report(rows, args.out, "Rescue benchmark (the lab in process)", notes)
    write_json(args, results)
    print("\n".join(lines))
    print("report: %s (%.0f s wall, load average %s)" % (args.out, wall, load))
    return 0 if not any("error" in r for r in results) else 1


def write_json(args, results):
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(os.path.splitext(args.out)[0] + ".json", "w") as stream:
        json.dump({"args": vars(args), "results": results}, stream, indent=1)


def summary_lines(rows, results, modes):
    """The summary as text lines: per class and mode, successes, rescue time and hand-over time
    (median / p95), then false alarms and collisions per mode."""
    classes = sorted({t["class"] for t in rows})
    lines = ["%-22s %s" % ("class", "".join("| %-52s" % m for m in modes)),
             "%-22s %s" % ("", "".join("| %-52s" % "rescued  rate  time med/p95  hand-over med/p95" for _ in modes))]
    for name in classes + ["all"]:
        cells = []
        for mode in modes:
            mine = [t for t in rows if t["mode"] == mode and (name == "all" or t["class"] == name)]
            times = [t["time_s"] for t in mine if t["success"] and t["time_s"] is not None]
            handovers = [t["handover_s"] for t in mine if t.get("handover_s") is not None]
            ok = sum(t["success"] for t in mine)
            cells.append("| %4d/%-4d %5.1f %%  %5.1f/%5.1f s  %5.1f/%5.1f s     " % (
                ok, len(mine), 100.0 * ok / max(1, len(mine)), percentile(times, 50) or 0.0,
                percentile(times, 95) or 0.0, percentile(handovers, 50) or 0.0, percentile(handovers, 95) or 0.0))
        lines.append("%-22s %s" % (name, "".join(cells)))
    for mode in modes:
        mine = [r for r in results if r.get("mode") == mode and "faults" in r]
        involved = [c for r in mine for c in r["rescue_collisions"]]
        rammed = [c for c in involved if len(c) > 4 and c[4]]
        met = [c for c in involved if len(c) > 5 and not c[4] and c[5]]
        lines.append("%s: false alarms on healthy bots %d, collisions caused by a rescue %d (%d of them with "
                     "the other bot driving into it on its own, e.g. lane following; and %d more where a crash "
                     "fault drove the other bot into a rescued one), contacts of rescued bots (any cause) %d" % (
                         mode, sum(r["false_alarms"] for r in mine), len(involved) - len(rammed), len(met),
                         len(rammed), sum(t["collisions"] for t in rows if t["mode"] == mode)))
        lines.append("%s: off-road pushes moved past nearer spots out of every tower's view (those would "
                     "be OUT_OF_SIGHT cases, stopped, not rescued): %d" % (
                         mode, sum(r.get("off_road_kept_in_view", 0) for r in mine)))
    return lines


if __name__ == "__main__":
    sys.exit(main())

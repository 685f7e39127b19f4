"""Profile the whole simulated lab: CPU seconds per process and the real-time factor.

  bench_lab_profile [--bots 3 10 20] [--duration 60] [--map maps/ethz_amod_lab_k31.yaml] [--seed 1] [--bot-nodes]
                    [--cprofile DIR]

Each count runs the demo's lab (launch/demo.launch through `sim_lab_session run`, rtf 0 and
with --fast its fast mode, no faults) and samples /proc every 0.5 s: CPU seconds of every process below it once the lab is
ready (start-up left out: rospy imports dominate it), grouped by
node (city_sim, sim_watchtowers, simple_localization, rescue_center, rescue agents, each bot's
fsm / car_cmd_switch / kinematics, rosmaster, rosout, the referee), and counts the localization's
warnings that it fell behind (input lost, detections stale): a run faster than its localization
does not measure the lab. Prints a table per count and writes reports/bench_lab_profile.md. The machine may be shared: the load average is
printed beside every figure; compare shares and ratios rather than absolute times.
With --cprofile DIR the lab server's and the simulator's nodes also run under cProfile (every
thread, city_rescue.ros.profiling; start-up included, and the profiler slows them, so the
CPU figures of such a run are not the lab's): DIR/<bots>/<node>.<pid>.pstats, and per node
the functions with the most own time and the package's callbacks with the most time in them.
"""
import argparse
import json
import os
import pstats
import re
import subprocess
import sys
import tempfile
import time

from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.ros.processes import descendants
from city_rescue.ros.profiling import ENVIRONMENT as CPROFILE_ENVIRONMENT

REPO = PACKAGE_ROOT
TICKS = os.sysconf("SC_CLK_TCK")
# A lab faster than its localization is no lab: these warnings say the run outpaced it.
FELL_BEHIND = "overloaded, dropping the oldest detections"
STALE = "detection(s) [stale]"
PER_BOT = ("fsm_node", "car_cmd_switch_node", "kinematics_node", "fsm_mode_relay")


def _cpu_and_cmdline(pid):
    try:
        with open("/proc/%d/stat" % pid) as stat:
            fields = stat.read().rsplit(")", 1)[1].split()
        with open("/proc/%d/cmdline" % pid, "rb") as cmdline:
            command = cmdline.read().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / TICKS, command


def group_of(command):
    """The node name (per-bot nodes summed over the bots), else the program."""
    name = re.search(r"__name:=(\S+)", command)
    if name:
        node = name.group(1)
        for per_bot in PER_BOT:
            if node.startswith(per_bot):
                return per_bot + " (all bots)"
        if re.fullmatch(r"autobot\d+|rescue_agent_\d+", node):
            return "rescue agents (all bots)"     # the centre names its agents after their bot
        return node
    if "sim_lab_session" in command:
        return "referee (sim_lab_session)"
    words = command.split()
    programs = [os.path.basename(w) for w in words[:3] if not w.startswith("-")]
    return next((p for p in programs if not p.startswith("python")), "other")


def profile_run(bots, duration, map_path, seed, bot_nodes=False, cprofile_dir=None, fast=False):
    """(result dict of the run, {group: cpu s}, start-up cpu s, wall s, load average at the end,
    warnings of the localization that it fell behind: input lost or detections stale)."""
    spec = {"name": "profile", "map": map_path, "bots": bots, "duration": duration, "seed": seed,
            "rtf": 0.0, "faults": [], "bot_nodes": bot_nodes, "fast": fast}
    with tempfile.TemporaryDirectory() as tmp:
        out, log = os.path.join(tmp, "result.json"), os.path.join(tmp, "lab.log")
        ready = os.path.join(tmp, "ready")
        command = [sys.executable, "-m", "city_rescue.tools.sim_lab_session", "run", "--spec", json.dumps(spec),
                   "--out", out, "--log", log, "--ready-file", ready]
        started = time.monotonic()
        env = dict(os.environ)
        if cprofile_dir:
            env[CPROFILE_ENVIRONMENT] = cprofile_dir
        child = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT, env=env)
        seen, at_ready = {}, None
        while child.poll() is None:
            for pid in {child.pid} | descendants({child.pid}):
                sample = _cpu_and_cmdline(pid)
                if sample is not None:      # a zombie's cmdline is empty: keep the first one
                    cpu, known = seen.get(pid, (0.0, ""))
                    seen[pid] = (max(sample[0], cpu), known or sample[1])
            if at_ready is None and os.path.exists(ready):
                at_ready = {pid: cpu for pid, (cpu, _) in seen.items()}   # start-up ends here
            time.sleep(0.5)
        wall = time.monotonic() - started
        if child.returncode != 0:
            raise SystemExit("bench_lab_profile: the run failed (log: %s)" % open(log).read()[-2000:])
        with open(out) as stream:
            result = json.load(stream)
        with open(log, errors="replace") as stream:
            behind = sum(FELL_BEHIND in line or STALE in line for line in stream)
    groups, startup = {}, 0.0
    for pid, (cpu, command) in seen.items():
        before = (at_ready or {}).get(pid, 0.0)
        startup += before
        groups[group_of(command)] = groups.get(group_of(command), 0.0) + cpu - before
    return result, groups, startup, wall, os.getloadavg(), behind


def _where(function):
    filename, line, name = function
    if filename == "~":
        return name
    parts = filename.split(os.sep)
    short = os.sep.join(parts[parts.index("city_rescue") + 1:]) if "city_rescue" in parts else os.path.basename(filename)
    return "%s:%d %s" % (short, line, name)


# Blocking calls: a thread waiting in them uses no CPU, yet the profiles give them seconds (more
# than the process used): left out of the totals and the tables.
WAITS = re.compile(r"<(method|built-in method) '?(recv|recv_into|_accept|acquire|__enter__|poll|select|"
                   r"time\.sleep|sleep|wait)'? ")


def cprofile_summary(directory, top=12):
    """Markdown lines per pstats file of `directory`: the functions with the most own time, and the
    package's functions (callbacks, the algorithms they call) with the most cumulative time."""
    lines = []
    for name in sorted(os.listdir(directory)):
        if not name.endswith(".pstats"):
            continue
        stats = {function: entry for function, entry in pstats.Stats(os.path.join(directory, name)).stats.items()
                 if not WAITS.match(_where(function) + " ")}
        total = sum(entry[2] for entry in stats.values()) or 1e-9
        lines += ["### %s: %.1f profiled CPU s (blocking calls left out)" % (name.split(".")[0], total), "",
                  "| own time | share | calls | function |", "|---|---|---|---|"]
        for function, (_, calls, own, _, _) in sorted(stats.items(), key=lambda item: -item[1][2])[:top]:
            lines.append("| %.2f s | %.1f %% | %d | %s |" % (own, 100.0 * own / total, calls, _where(function)))
        ours = [(function, entry) for function, entry in stats.items() if "city_rescue" in function[0]]
        lines += ["", "| in it (cumulative) | share | calls | package function |", "|---|---|---|---|"]
        for function, (_, calls, _, cumulative, _) in sorted(ours, key=lambda item: -item[1][3])[:top]:
            lines.append("| %.2f s | %.1f %% | %d | %s |" % (cumulative, 100.0 * cumulative / total, calls,
                                                           _where(function)))
        lines.append("")
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bots", type=int, nargs="+", default=[3, 10, 20])
    parser.add_argument("--duration", type=float, default=60.0, help="sim s per run")
    parser.add_argument("--map", default=os.path.join(REPO, "maps", "ethz_amod_lab_k31.yaml"))
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--bot-nodes", action="store_true",
                        help="every bot's real fsm / car_cmd_switch / kinematics nodes (default: in process)")
    parser.add_argument("--fast", action="store_true",
                        help="the simulated lab's fast mode (floor tags in every 4th tower frame, demo --fast)")
    parser.add_argument("--cprofile", metavar="DIR",
                        help="also profile the nodes per function (cProfile; slows them): DIR/<bots>/")
    args = parser.parse_args()
    lines = ["# Whole simulated lab: CPU per process (%s, %.0f sim s per run, rtf 0, %s, bot side %s, %d CPUs)\n"
             % (os.path.basename(args.map), args.duration, "fast mode" if args.fast else "every frame",
                "nodes" if args.bot_nodes else "in process", os.cpu_count())]
    for bots in args.bots:
        cprofile_dir = os.path.abspath(os.path.join(args.cprofile, str(bots))) if args.cprofile else None
        result, groups, startup, wall, load, behind = profile_run(bots, args.duration, args.map, args.seed,
                                                                  args.bot_nodes, cprofile_dir, args.fast)
        total = sum(groups.values())
        sim_s = result["sim_time_s"]
        head = ("%d bots: real-time factor %.2f (%.0f sim s refereed), %.0f s wall with start-up; running lab "
                "%.1f CPU s = %.2f CPU s per sim s (start-up %.0f CPU s); load average %.1f %.1f %.1f; "
                "localization fell behind: %d warnings"
                % (bots, result["rtf_reached"], sim_s, wall, total, total / max(sim_s, 1e-9), startup, *load, behind))
        print(head)
        lines += ["## %s\n" % head, "| process | CPU s | share | CPU s per sim s |", "|---|---|---|---|"]
        for name, cpu in sorted(groups.items(), key=lambda item: -item[1]):
            print("  %-28s %7.1f CPU s  %5.1f %%" % (name, cpu, 100.0 * cpu / total))
            lines.append("| %s | %.1f | %.1f %% | %.3f |" % (name, cpu, 100.0 * cpu / total, cpu / max(sim_s, 1e-9)))
        lines.append("")
        if cprofile_dir and os.path.isdir(cprofile_dir):
            summary = cprofile_summary(cprofile_dir)
            print("\n".join(summary))
            lines += summary
    os.makedirs(os.path.join(REPO, "reports"), exist_ok=True)
    path = os.path.join(REPO, "reports", "bench_lab_profile.md")
    with open(path, "w") as report:
        report.write("\n".join(lines) + "\n")
    print("report: %s" % path)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Run the simulated lab (launch/demo.launch) on a private master and referee it.

    sim_lab_session demo [--map M] [--bots N] [--duration S] [--seed K] [--rviz] [--rtf R] [--cameras]
                         [--mode faithful_2019|closed_loop]
    sim_lab_session scenarios [--config config/scenarios/default.yaml] [--out reports/scenarios.json]
                              [--cameras] [--mode faithful_2019,closed_loop]
    sim_lab_session run --spec JSON --out FILE      (one scenario run; used by `scenarios`)

Each run starts roslaunch on a free port (roslaunch brings up its own rosmaster there),
joins it as the referee node (`sim_referee`): it injects
a script of faults through /sim/inject_fault when the situation allows, watches
/sim/ground_truth, /rescue/status and every /<veh>/lane_recovery_node/car_cmd, and
scores each fault with city_rescue.sim.scoring. At the end, or on Ctrl-C / SIGTERM,
roslaunch and its whole process tree are stopped (SIGINT, then SIGTERM, then SIGKILL),
so no rosmaster or node survives. Scripts/demo and scripts/scenarios call this tool.
With --cameras (demo.launch cameras:=true) the towers' tag detections come from rendered
images through the AprilTag processor instead of the fast path. --fast (a spec's "fast": true) runs
demo.launch's fast mode (floor tags in every 4th tower frame). --mode selects the rescue
agents' loop (config/rescue_agent.yaml rescue/mode when not given); scenarios with several
modes run every seed once per mode and write, beside the JSON, a markdown report with
PNG plots comparing them (city_rescue.monitoring.rescue_report).
"""
import argparse
import glob
import json
import os
import queue
import re
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np
import yaml
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.localization.tag_mapping import load_tag_mapping
from city_rescue.rescue.rescue_agent_logic import MODES
from city_rescue.ros.master import PrivateMaster
from city_rescue.ros.processes import free_port
from city_rescue.ros.waiting import WaitTimeout
from city_rescue.sim.fault_script import DEMO_DURATION_S
from city_rescue.common import topics

REPO = PACKAGE_ROOT
DEFAULT_MAP = os.path.join(REPO, "maps", "ethz_amod_lab_k31.yaml")
FLEET = os.path.join(REPO, "config", "sim_fleet.yaml")      # launch/sim_lab.launch's tag_database
DEFAULT_SCENARIOS = os.path.join(REPO, "config", "scenarios", "default.yaml")
MASTER_TIMEOUT_S = 120.0       # wall s for roslaunch to bring the master and the simulator up
                               # (more than 30 s on a loaded machine)
SILENCE_TIMEOUT_S = 60.0       # wall s without ground truth: the lab is broken, give up
READY_TIMEOUT_S = 60.0         # sim s to wait for the centre to localize every bot
READY_AFTER_S = 20.0           # sim s after the first ground truth the script starts when every
                               # bot is localized by then (a fixed start: same seed, same run)
START_PARAM = "/sim/start"     # city_sim holds time still until the referee sets it (start_param:=)
NODES_TIMEOUT_S = 120.0        # wall s for the lab's nodes to advertise before time runs anyway
INJECT_LEAD_S = 0.5            # sim s between deciding on a fault and its effect in the simulator,
                               # which applies it at that sim time however long the call takes


class Stop(Exception):
    """Ctrl-C or SIGTERM: end the run cleanly."""


def _raise_stop(_signum, _frame):
    raise Stop()


class LabProcesses:
    """roslaunch, and with it rosmaster and every node, on a free port."""

    def __init__(self, launch_args, log_path):
        self.log_path = log_path
        self.log = open(log_path, "w")
        command = ["roslaunch", "city_rescue", "demo.launch"] + \
            ["%s:=%s" % item for item in launch_args.items()]
        port = free_port()
        self.log.write("$ %s -p %d %s\n" % (command[0], port, " ".join(command[1:])))
        self.log.flush()
        # A session of its own: a terminal's Ctrl-C reaches only this tool, which then shuts
        # the lab down in order (roslaunch gets SIGINT exactly once).
        self.lab = PrivateMaster(command, log=self.log, wait=False, port=port)
        self.port, self.master_uri = self.lab.port, self.lab.uri
        os.environ["ROS_MASTER_URI"] = self.master_uri

    def alive(self):
        return self.lab.alive()

    def wait_for_master(self, timeout):
        """Until the master answers and roslaunch has loaded the parameters."""
        import rosgraph
        master = rosgraph.Master("/sim_referee", master_uri=self.master_uri)
        try:
            self.lab.wait_until_up(timeout, ready=lambda: master.hasParam("/use_sim_time"))
        except WaitTimeout as error:
            raise RuntimeError("%s (log: %s)" % (error, self.log_path)) from None

    def fatal_lines(self):
        """': ' + the fatal errors the nodes logged, or '' (for a lab that did not come up)."""
        self.log.flush()
        with open(self.log_path) as log:
            lines = [line.strip() for line in log if "bad configuration" in line or "[FATAL]" in line]
        return ": " + "; ".join(lines[-3:]) if lines else ""

    def stop(self):
        """Stop roslaunch and everything it started (the whole process tree)."""
        self.lab.stop()
        self.log.close()


class Referee:
    """The ROS side of a run: inputs into the scoreboard, faults out of the script."""

    def __init__(self, plan, seed, printer, applicability=None, bots=2):
        import rospy
        from city_rescue.msg import BotStatusArray, SimGroundTruth
        from city_rescue.sim.fault_script import FaultScript
        from city_rescue.sim.scoring import Scoreboard
        from city_rescue.srv import InjectFault
        self.rospy = rospy
        self.queue = queue.Queue()
        self.board = Scoreboard()
        self.script = FaultScript(plan, np.random.default_rng(seed), applicability=applicability, bots=bots)
        self._skipped_told = 0
        self._not_applicable_told = 0
        self.refusals = {}             # id(planned) -> the simulator's last refusal
        self.printer = printer
        self.start = None              # sim time the lab was ready: the script's t = 0
        self.first_truth = None
        self.now = None
        self.vehs = set()
        self.localized = set()
        self.cleared = set()
        self.to_force = {}             # veh -> FSM state to force once its fault is in effect
        self.planned_of = {}           # record index -> the planned fault that made it
        self.retried = set()
        self.command_subs = {}
        self.inject = rospy.ServiceProxy(topics.SIM_INJECT_FAULT, InjectFault)
        self.truth_sub = rospy.Subscriber(topics.SIM_GROUND_TRUTH, SimGroundTruth, self._queue_msg, "truth",
                                          queue_size=50)
        rospy.Subscriber(topics.RESCUE_STATUS, BotStatusArray, self._queue_msg, "status", queue_size=50)

    def start_time_when_ready(self, timeout=NODES_TIMEOUT_S):
        """Once localization, centre and towers are up and this referee hears the ground truth,
        let sim time run (START_PARAM): every run of a seed then starts at the same sim time,
        however long the lab took to come up."""
        rospy = self.rospy
        needed = {topics.SIMPLE_LOC_BOTS, topics.RESCUE_STATUS, topics.SIM_GROUND_TRUTH_DONE}
        deadline = time.monotonic() + timeout
        missing = needed
        while time.monotonic() < deadline and not rospy.is_shutdown():
            missing = needed - {name for name, _ in rospy.get_published_topics()}
            if not missing and self.truth_sub.get_num_connections() > 0 and rospy.get_time() > 0.0:
                break
            time.sleep(0.1)
        else:
            self.printer(0.0, "lab", "time runs although %s did not come up within %.0f s"
                         % (", ".join(sorted(missing)) or "the ground truth", timeout))
        self.first_truth = rospy.get_time()       # the sim's start: the ready clock counts from here
        rospy.set_param(START_PARAM, True)

    def _queue_msg(self, msg, kind):
        self.queue.put((kind, self.rospy.Time.now().to_sec(), msg))

    def _watch_commands(self, veh):
        from city_rescue.msg import Twist2DStamped
        self.command_subs[veh] = self.rospy.Subscriber(
            topics.recovery_car_cmd(veh), Twist2DStamped,
            lambda _msg, v=veh: self.queue.put(("command", self.rospy.Time.now().to_sec(), v)),
            queue_size=100)

    def run(self, duration, linger_s=5.0):
        """Referee until `duration` sim s passed, or (with faults) every fault is scored and
        `linger_s` more passed; returns (refereed sim s, real-time factor since the first
        ground truth)."""
        first_truth_wall = None
        last_truth_wall = time.monotonic()
        finished_at = None
        while True:
            try:
                kind, stamp, msg = self.queue.get(timeout=1.0)
            except queue.Empty:
                if time.monotonic() - last_truth_wall > SILENCE_TIMEOUT_S:
                    raise RuntimeError("no /sim/ground_truth for %.0f s of wall time" % SILENCE_TIMEOUT_S)
                continue
            if kind == "truth":
                last_truth_wall = time.monotonic()
                first_truth_wall = first_truth_wall or last_truth_wall
                self.now = msg.header.stamp.to_sec()
                self.vehs = {truth.veh for truth in msg.bots}
                for truth in msg.bots:
                    if truth.veh not in self.command_subs:
                        self._watch_commands(truth.veh)
                if self.start is None:
                    self._wait_until_ready()
                    continue
                events = self.board.on_truth(self.now, msg.bots)
                self._emit(events)
                self._force_states(events)
                self._retry_failed()
                self._inject_due(msg.bots)
                self._tell_not_applicable()
                self._tell_skipped()
                self._clear_closed()
                if self.now - self.start >= duration:
                    break
                if self.board.records and self.script.done and not any(r.open for r in self.board.records):
                    finished_at = self.now if finished_at is None else finished_at
                    if self.now - finished_at >= linger_s:
                        break
                else:
                    finished_at = None
            elif kind == "status":
                self.localized = {b.veh for b in msg.bots if b.pose_valid and b.monitored}
                if self.start is not None:
                    self._emit(self.board.on_status(stamp, msg.bots))
            elif kind == "command":
                self.board.on_command(stamp, msg)
        self._tell_skipped()
        for planned in self.script.pending:
            self._emit(self.board.not_played(self.now, planned.kind, "not_injected",
                                             "not injected: the run ended before its time (t = %.0f s)" % planned.at))
        self._emit(self.board.finish(self.now))
        wall = time.monotonic() - first_truth_wall
        return self.now - self.start, (self.now - self.first_truth) / wall if wall > 0 else None

    def _wait_until_ready(self):
        """The run starts when the centre has a pose of every bot (nodes start at their own
        pace while sim time already runs), or after READY_TIMEOUT_S of sim time anyway."""
        if self.first_truth is None:
            self.first_truth = self.now
        missing = sorted(self.vehs - self.localized)
        waited = self.now - self.first_truth
        if waited < READY_AFTER_S or (missing and waited < READY_TIMEOUT_S):
            return
        self.start = self.script.start_time = self.now
        self.printer(0.0, "lab", "ready after %.1f sim s%s" % (
            self.now - self.first_truth, "; never localized: %s" % ", ".join(missing) if missing else
            ": every bot localized and monitored"))
        self._tell_not_applicable()

    def _tell_not_applicable(self):
        """Faults the map cannot have, or no bot can reach any more, become records with the reason."""
        for planned, reason in self.script.not_applicable[self._not_applicable_told:]:
            self._emit(self.board.not_played(self.now, planned.kind, "not_applicable", "not applicable here: "
                                             + reason, planned.tile))
        self._not_applicable_told = len(self.script.not_applicable)

    def _inject_due(self, truths):
        for planned, veh, other in self.script.due(self.now, truths, self.board.healthy, self.board.armed()):
            at = self.now + INJECT_LEAD_S
            try:
                response = self.inject(bot=veh, kind=planned.kind, other_bot=other,
                                       at=self.rospy.Time.from_sec(at))
            except self.rospy.ServiceException as error:
                self._emit(self.board.not_played(self.now, planned.kind, "not_injected",
                                                 "not injected: inject_fault failed: %s" % error, planned.tile))
                continue
            if not response.success:
                self.printer(self.now - self.start, veh, "inject_fault %s refused: %s; it waits for another "
                             "chance" % (planned.kind, response.message))
                self.refusals[id(planned)] = response.message
                self.script.put_back(planned)
                continue
            events = self.board.fault_injected(at, veh, planned.kind, other)
            for record in self.board.records[-len(events):]:
                self.planned_of[record.index] = planned
            self._emit(events)
            self.printer(at - self.start, veh, "  (%s)" % response.message)
            # Each injection sets the bot's pending force, or clears one left by an earlier
            # fault of that bot that never took effect (it must not apply to this one).
            self.to_force.pop(veh, None)
            if planned.force_state:
                self.to_force[veh] = planned.force_state

    def _tell_skipped(self):
        """Faults the script gave up on (no free bot in their situation in time) become records."""
        for planned in self.script.skipped[self._skipped_told:]:
            where = "" if planned.tile == "any" else " on a %s tile%s" % (planned.tile, (
                " (any tile after %.0f s)" % planned.any_tile_after_s) if planned.any_tile_after_s else "")
            refused = self.refusals.get(id(planned))
            waited = "within %.0f s" % planned.give_up_s
            if planned.past_deadline(self.now - self.start):
                waited = "by t = %.0f s (placed later, it could not be scored before the run ends)" % planned.deadline
            self._emit(self.board.not_played(
                self.now, planned.kind, "not_injected", "not injected: no free bot in the situation it needs%s %s%s%s"
                % (where, waited, self.script.waited_text(planned),
                   " (last refusal: %s)" % refused if refused else ""), planned.tile))
        self._skipped_told = len(self.script.skipped)

    def _force_states(self, events):
        from city_rescue.srv import SetFSMState
        for event in events:
            state = self.to_force.pop(event.veh, None) if event.kind == "effect" else None
            if state is None:
                continue
            try:
                self.rospy.ServiceProxy(topics.fsm_set_state(event.veh), SetFSMState)(state)
            except (self.rospy.ServiceException, self.rospy.ROSException) as error:
                self.printer(self.now - self.start, event.veh, "set_state %s failed: %s" % (state, error))
                continue
            self._emit(self.board.state_forced(self.now, event.veh, state))

    def _retry_failed(self):
        for record in self.board.records:
            planned = self.planned_of.get(record.index)
            if record.result in ("failed", "not_detected", "not_in_effect") and planned is not None \
                    and id(planned) not in self.retried:
                self.retried.add(id(planned))     # a crash fails two records: one retry
                if self.script.retry(planned, self.now - self.start):
                    self.printer(self.now - self.start, record.veh, "%s failed: trying it once more on "
                                 "another bot" % record.kind)

    def _clear_closed(self):
        """Faults the simulator still holds although their record is closed are cleared: a
        hidden bot is shown again after its watch period, an armed fault that never took
        effect is disarmed."""
        for record in self.board.to_clear():
            if record.index not in self.cleared:
                self.cleared.add(record.index)
                try:
                    self.inject(bot=record.veh, kind="clear", other_bot="",
                                at=self.rospy.Time.from_sec(self.now + INJECT_LEAD_S))
                except self.rospy.ServiceException as error:
                    self.printer(self.now - self.start, record.veh, "clearing its fault failed: %s" % error)

    def _emit(self, events):
        for event in events:
            self.printer(event.time - self.start, event.veh, event.text)


def generated_watchtowers(map_path, directory, printer):
    """A lab-like tower layout for a map without config/watchtowers/<map>.yaml (written to
    directory/<map>.watchtowers.yaml); its coverage is printed."""
    from city_rescue.cameras.tower_layout import generate_file
    map_name = os.path.splitext(os.path.basename(map_path))[0]
    path = os.path.join(directory, map_name + ".watchtowers.yaml")
    cover = generate_file(map_path, path)
    printer(0.0, "lab", "no config/watchtowers/%s.yaml: generated layout %s (%s)" % (map_name, path,
                                                                                   cover.summary()))
    return path


def check_map_holds_bots(map_path, bots, fit=False, shown=None):
    """(lane graph, bot numbers); RuntimeError naming the map and its limit when the map cannot
    hold the bots (before anything starts: city_sim would die with it in its log only), or with
    `fit` the first bots that fit (scenarios across maps)."""
    from city_rescue.sim.lane_graph import LaneGraph
    from city_rescue.sim.placement import capacity
    graph = LaneGraph.from_yaml(map_path)
    numbers = parse_bots(str(bots))
    limit = capacity(graph)
    if fit:
        return graph, numbers[:limit]
    if len(numbers) > limit:
        raise RuntimeError("%d bots do not fit on map %s: it holds at most %d (one per lane middle, none in "
                           "another's way)" % (len(numbers), shown or map_path, limit))
    return graph, numbers


def simulated_bot_slots():
    """Bot numbers that have Duckiebot-side nodes in launch/sim_lab.launch (one slot each)."""
    with open(os.path.join(REPO, "launch", "sim_lab.launch")) as stream:
        return {int(n) for n in re.findall(r'<arg name="n" value="(\d+)"', stream.read())}


def check_bots(value, bot_nodes=False):
    """The bots of a run as numbers; ValueError naming the problem for none, one the simulated
    fleet gives no tag, or (with the real bot-side nodes) one without nodes in the simulated lab."""
    numbers = parse_bots(value)
    if not numbers:
        raise ValueError("--bots %s: a run needs at least one bot" % value)
    fleet = load_tag_mapping(FLEET)
    untagged = fleet.untagged(numbers)
    if untagged:
        raise ValueError("--bots %s: the simulated fleet (%s) names %d vehicles; bot %d and on "
                         "would carry no tag the towers know" % (value, FLEET, len(fleet), untagged[0]))
    if not bot_nodes:
        return numbers          # in process, any bot number has its bot side
    slots = simulated_bot_slots()
    beyond = sorted(set(numbers) - slots)
    if beyond:
        raise ValueError("--bots %s: the simulated lab has Duckiebot nodes for bots %d to %d only "
                         "(launch/sim_lab.launch), not %s" % (value, min(slots), max(slots),
                                                              ", ".join(map(str, beyond))))
    return numbers


def user_path(path):
    """A path as the user meant it: relative to the current directory, else (the scenario
    files' maps/...) to the package."""
    in_package = os.path.join(REPO, path)
    if os.path.isabs(path) or os.path.exists(path) or not os.path.exists(in_package):
        return os.path.abspath(path)
    return in_package


def parse_bots(value):
    """Bot numbers of a --bots value (sim.world.parse_bots)."""
    from city_rescue.sim.world import parse_bots as parse
    return parse(str(value))


def unplayable_result(spec, map_name, seed, plan, reason):
    """The result of a run that cannot start (a map without lanes): every planned fault is
    recorded not applicable, with the reason."""
    from city_rescue.sim.scoring import Scoreboard
    board = Scoreboard()
    for planned in plan:
        board.not_played(0.0, planned.kind, "not_applicable", "not applicable here: " + reason, planned.tile)
    return {"name": spec.get("name", "demo"), "map": map_name, "bots": 0, "seed": seed,
            "rtf_requested": float(spec.get("rtf", 1.0)), "start_time": 0.0, "sim_time_s": 0.0,
            "wall_time_s": 0.0, "rtf_reached": None, "false_alarms": 0, "false_alarm_list": [],
            "secondary_incidents": 0, "faults": [r.as_dict() for r in board.records], "skipped_faults": []}


def fast_mode(spec):
    """Whether a run uses demo.launch's fast mode (the spec's "fast", off by default: it saves about
    a tenth of the lab's CPU and every figure of the scenarios and the demo check was measured
    without it; scripts/bench_localization_lab --fast measures its cost in localization quality)."""
    return bool(spec.get("fast", False))


def run_lab(spec, printer, log_path, on_master=None):
    """One run of the lab for a spec dict; returns the result dict (JSON-ready).
    on_master(uri) is called once the lab's master answers."""
    from city_rescue.sim.applicability import FaultApplicability
    from city_rescue.sim.fault_script import PlannedFault, demo_plan, with_deadlines
    map_path = user_path(spec.get("map", DEFAULT_MAP))
    if not os.path.isfile(map_path):
        raise RuntimeError("no map file %s" % map_path)
    check_bots(spec.get("bots", 3), bool(spec.get("bot_nodes")))
    map_name = os.path.splitext(os.path.basename(map_path))[0]
    duration = float(spec.get("duration", DEMO_DURATION_S))
    seed = int(spec.get("seed", 0))
    faults = spec.get("faults")
    plan = demo_plan(duration) if faults is None else \
        with_deadlines([PlannedFault.from_dict(f, "fault %d" % k) for k, f in enumerate(faults)], duration)
    # The lanes first: a map without any (field1) has no road a tower layout could watch either.
    graph, bots = check_map_holds_bots(map_path, spec.get("bots", 3), fit=bool(spec.get("fit_bots")),
                                       shown=spec.get("map"))
    if not bots:
        return unplayable_result(spec, map_name, seed, plan, "the map has no lane a bot can start on")
    if len(bots) < len(parse_bots(str(spec.get("bots", 3)))):
        printer(0.0, "lab", "the map holds %d bots: running %d" % (len(bots), len(bots)))
        spec = dict(spec, bots=len(bots))
    watchtowers = user_path(spec.get("watchtowers") or os.path.join(REPO, "config", "watchtowers",
                                                                    map_name + ".yaml"))
    if not os.path.exists(watchtowers):
        if spec.get("watchtowers"):
            raise RuntimeError("no watchtower file %s for map %s" % (watchtowers, map_path))
        watchtowers = generated_watchtowers(map_path, os.path.dirname(os.path.abspath(log_path)), printer)
    launch_args = {"map": map_path, "watchtowers": watchtowers, "bots": str(spec.get("bots", 3)),
                   "seed": seed, "rtf": float(spec.get("rtf", 1.0)),
                   "rviz": "true" if spec.get("rviz") else "false",
                   "cameras": "true" if spec.get("cameras") else "false",
                   "rescue_mode": spec.get("mode", ""),
                   "bot_side": "nodes" if spec.get("bot_nodes") else "in_process",
                   "fast": "true" if fast_mode(spec) else "false",
                   "start_param": START_PARAM}
    # demo.launch's defaults unless the spec says (test/bags/record_bags, --exact-towers)
    for key in ("stuck_rule", "tag_database", "floor_tags", "exact_towers"):
        if key in spec:
            launch_args[key] = str(spec[key]).lower() if isinstance(spec[key], bool) else spec[key]
    wall_start = time.monotonic()
    lab = LabProcesses(launch_args, log_path)
    try:
        lab.wait_for_master(MASTER_TIMEOUT_S)
        if on_master is not None:
            on_master(lab.master_uri)
        import rospy
        rospy.init_node("sim_referee", disable_signals=True)
        referee = Referee(plan, seed, printer, FaultApplicability(graph), len(bots))
        try:
            rospy.wait_for_service(topics.SIM_INJECT_FAULT, timeout=MASTER_TIMEOUT_S)
        except rospy.ROSException:
            raise RuntimeError("the simulator did not come up within %.0f s%s (log: %s)"
                               % (MASTER_TIMEOUT_S, lab.fatal_lines(), log_path))
        referee.start_time_when_ready()
        sim_s, rtf = referee.run(duration)
        board = referee.board
        return {
            "name": spec.get("name", "demo"), "map": map_name, "bots": spec.get("bots", 3), "seed": seed,
            "mode": spec.get("mode") or "default",
            "rtf_requested": float(spec.get("rtf", 1.0)), "start_time": referee.start,
            "sim_time_s": sim_s, "wall_time_s": time.monotonic() - wall_start, "rtf_reached": rtf,
            "false_alarms": len(board.false_alarms),
            "false_alarm_list": [{"t": t - referee.start, "bot": veh, "class": c}
                                 for t, veh, c in board.false_alarms],
            "secondary_incidents": sum(e.kind == "secondary" for e in board.events),
            "faults": [r.as_dict() for r in board.records],
            "skipped_faults": [{"kind": p.kind, "at": p.at, "tile": p.tile}
                               for p in referee.script.skipped + referee.script.pending],
        }
    finally:
        lab.stop()


def ros_home():
    """Where the logs go: ROS_HOME (scripts/ros sets the workspace's), as for roslaunch."""
    return os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros")


def print_event(elapsed, veh, text):
    print("[%7.1f s] %-10s %s" % (elapsed, veh, text), flush=True)


def print_attach_hint(uri):
    """How to reach the demo's private master from a second terminal."""
    print("demo: ROS master %s; to attach from another terminal (rescue_status, record, "
          "inject_fault, rviz):\n  export ROS_MASTER_URI=%s" % (uri, uri), flush=True)


def records_from(result):
    """FaultRecord-likes from JSON records, for the shared table and summary code."""
    from city_rescue.sim.scoring import FaultRecord
    records = []
    for f in result["faults"]:
        record = FaultRecord(f["index"], f["bot"], f["kind"], f["injected_at"], other_bot=f["other_bot"],
                             effective_at=f["effective_at"], tile_kind=f["tile_kind"],
                             fsm_state=f["fsm_state"],
                             expected=f["expected_class"], detected_class=f["detected_class"],
                             result=f["result"], reason=f["reason"], commands=f["commands"],
                             collisions=f["collisions_during_rescue"])
        if f["detected"]:
            origin = record.effective_at if record.effective_at is not None else record.injected_at
            record.detected_at = origin + f["detection_delay_s"]
            record.distance_m = f["detection_distance_m"]
        if f["time_to_lane_following_s"] is not None:
            record.succeeded_at = record.detected_at + f["time_to_lane_following_s"]
        records.append(record)
    return records


def cmd_demo(args):
    from city_rescue.sim.scoring import fault_table
    spec = {"name": "demo", "map": args.map, "bots": args.bots, "duration": args.duration, "seed": args.seed,
            "rtf": args.rtf, "rviz": args.rviz, "cameras": args.cameras, "exact_towers": args.exact_towers,
            "mode": args.mode, "bot_nodes": args.bot_nodes, "fast": args.fast}
    log_dir = ros_home()
    os.makedirs(log_dir, exist_ok=True)
    log_path = os.path.join(log_dir, "demo.log")
    print("demo: %s bots on %s, at most %.0f sim s, seed %d, rtf %s, %s, rescue mode %s (roslaunch log: %s)"
          % (args.bots, os.path.basename(args.map), args.duration, args.seed, args.rtf,
             "rendered cameras" if args.cameras else "fast-path detections",
             args.mode or "of config/rescue_agent.yaml", log_path), flush=True)
    result = run_lab(spec, print_event, log_path, on_master=print_attach_hint)
    print()
    print(fault_table(records_from(result), start=result["start_time"]))
    print()
    print("false alarms on healthy bots: %d; secondary incidents: %d; %.0f sim s refereed, %.0f s wall "
          "with start-up, real-time factor %.2f" % (result["false_alarms"], result["secondary_incidents"],
                                                    result["sim_time_s"], result["wall_time_s"],
                                                    result["rtf_reached"]))
    for fault in result["faults"]:
        if fault["result"] in ("not_applicable", "not_injected"):
            print("#%d %s: %s" % (fault["index"], fault["kind"], fault["reason"]))
    return 0


def expand_runs(config, source, repeat=0):
    """Scenario YAML -> list of run specs (one per seed); repeat > 0 overrides every `repeat`."""
    if not isinstance(config, dict) or not isinstance(config.get("runs"), list):
        raise ValueError("%s: needs a list 'runs' (and optional 'defaults')" % source)
    defaults = config.get("defaults", {}) or {}
    specs = []
    for k, run in enumerate(config["runs"]):
        merged = dict(defaults, **run)
        if "name" not in merged or "faults" not in merged:
            raise ValueError("%s: run %d needs 'name' and 'faults'" % (source, k))
        seeds = merged.pop("seeds", None)
        count = repeat or int(merged.pop("repeat", 1))
        merged.pop("repeat", None)
        if seeds is None or repeat:
            first = int(merged.get("seed", 0))
            seeds = list(range(first, first + count))
        for seed in seeds:
            specs.append(dict(merged, seed=int(seed)))
    return specs


def map_stem(path):
    return os.path.splitext(os.path.basename(path))[0]


def expand_maps(items):
    """Map files from paths and globs (relative to the current directory), in order, each once;
    ValueError for an item that matches nothing."""
    paths = []
    for item in items:
        matches = sorted(glob.glob(item)) if glob.has_magic(item) else [item]
        matches = [os.path.abspath(m) for m in matches if os.path.isfile(m)]
        if not matches:
            raise ValueError("--maps: %r matches no map file" % item)
        paths.extend(m for m in matches if m not in paths)
    return paths


def _rtf_text(value):
    return "-" if value is None else "%.1f" % value


def cmd_scenarios(args):
    from city_rescue.sim.scoring import map_table, summary_table
    with open(args.config) as stream:
        config = yaml.safe_load(stream)
    specs = expand_runs(config, args.config, args.repeat or 0)
    if args.only:
        names = sorted({s["name"] for s in specs})
        specs = [s for s in specs if args.only in s["name"]]
        if not specs:      # refused before the report is touched
            print("scenarios: --only %s matches no run of %s (runs: %s)"
                  % (args.only, args.config, ", ".join(names)), file=sys.stderr)
            return 2
    if args.maps:
        # Seed-major: every map once before any map twice (an interrupted sweep still covers them all).
        specs = [dict(s, map=path, fit_bots=True, name="%s@%s" % (s["name"], map_stem(path)))
                 for k, s in sorted(enumerate(specs), key=lambda item: (item[1]["seed"], item[0]))
                 for path in expand_maps(args.maps)]
    if args.cameras:
        specs = [dict(s, cameras=True) for s in specs]
    modes = [m for m in args.mode.split(",") if m] if args.mode else []
    unknown = [m for m in modes if m not in MODES]
    if unknown:
        raise ValueError("--mode: unknown %s (known: %s)" % (", ".join(unknown), ", ".join(MODES)))
    if modes:
        specs = [dict(s, mode=m) for s in specs for m in modes]
    if args.bot_nodes:
        specs = [dict(s, bot_nodes=True) for s in specs]
    if args.fast:
        specs = [dict(s, fast=True) for s in specs]
    log_dir = os.path.join(ros_home(), "scenarios")
    os.makedirs(log_dir, exist_ok=True)
    results = []
    started = time.monotonic()
    waiting, running = list(enumerate(specs)), []
    try:
        while waiting or running:
            while waiting and len(running) < max(1, args.jobs):
                k, spec = waiting.pop(0)
                running.append(start_run(k, spec, log_dir))
            time.sleep(0.2)
            for run in [r for r in running if r["child"].poll() is not None]:
                running.remove(run)
                results.append(finish_run(run, len(specs)))
                write_report(args, results, started)     # after every run: an interrupted series keeps its data
    except Stop:
        for run in running:
            run["child"].wait()     # the child got the same signal and is shutting its lab down
        raise
    report = write_report(args, results, started)
    records = [r for result in results if "faults" in result for r in records_from(result)]
    print()
    print(summary_table(report["summary"]))
    if len(report["per_map"]) > 1:
        print()
        print(map_table(report["per_map"]))
    print()
    print("%d runs, %d faults, %d false alarms, %.0f s wall; JSON: %s; report: %s"
          % (len(results), len(records), report["false_alarms"], report["wall_time_s"], args.out,
             markdown_path(args.out)))
    return 0 if all("faults" in r for r in results) else 1


def start_run(k, spec, log_dir):
    """One scenario run in a child process (`sim_lab_session run`), its output to a file."""
    out = tempfile.NamedTemporaryFile("w+", suffix=".json")
    output = tempfile.TemporaryFile("w+")
    log_path = os.path.join(log_dir, "%s-%d%s.log" % (spec["name"], spec["seed"],
                                                       "-" + spec["mode"] if spec.get("mode") else ""))
    command = [sys.executable, "-m", "city_rescue.tools.sim_lab_session", "run", "--spec", json.dumps(spec),
               "--out", out.name, "--log", log_path]
    child = subprocess.Popen(command, stdout=output, stderr=subprocess.STDOUT, text=True)
    return {"k": k, "spec": spec, "child": child, "out": out, "output": output}


def finish_run(run, total):
    """The result dict of a finished run (or its error), printed as one line."""
    k, spec, child = run["k"], run["spec"], run["child"]
    run["out"].seek(0)
    text = run["out"].read()
    run["out"].close()
    run["output"].seek(0)
    output = run["output"].read()
    run["output"].close()
    if child.returncode != 0 or not text:
        print("[%d/%d] %s seed %d %s: FAILED to run (%s)" % (k + 1, total, spec["name"], spec["seed"],
                                                              spec.get("mode", ""), output.strip().splitlines()[-1:]),
              flush=True)
        return {"name": spec["name"], "map": map_stem(spec.get("map", DEFAULT_MAP)), "seed": spec["seed"],
                "index": k, "error": output[-2000:]}
    result = json.loads(text)
    result["index"] = k
    outcome = ", ".join("%s %s" % (f["kind"], f["result"]) for f in result["faults"])
    print("[%d/%d] %s seed %d %s: %s; false alarms %d; %.0f sim s, %.0f s wall, rtf %s"
          % (k + 1, total, spec["name"], spec["seed"], result.get("mode", ""), outcome, result["false_alarms"],
             result["sim_time_s"], result["wall_time_s"], _rtf_text(result["rtf_reached"])), flush=True)
    return result


def write_report(args, results, started):
    """The scenarios JSON: every run, and the summary per distress class and tile kind."""
    from city_rescue.sim.scoring import map_rows, summary_rows
    records = [r for result in results if "faults" in result for r in records_from(result)]
    by_map, runs_by_map = {}, {}
    for result in results:
        if "faults" in result:
            by_map.setdefault(result["map"], []).extend(records_from(result))
            runs_by_map[result["map"]] = runs_by_map.get(result["map"], 0) + 1
    results = sorted(results, key=lambda r: r.get("index", 0))
    report = {"config": os.path.relpath(os.path.abspath(args.config), REPO), "runs": results,
              "summary": summary_rows(records), "per_map": map_rows(by_map, runs_by_map),
              "wall_time_s": time.monotonic() - started,
              "sim_time_s": sum(r.get("sim_time_s", 0.0) for r in results),
              "false_alarms": sum(r.get("false_alarms", 0) for r in results)}
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as stream:
        json.dump(report, stream, indent=1)
    write_markdown(results, args, report)
    return report


def markdown_path(json_path):
    return os.path.splitext(json_path)[0] + ".md"


def trial_rows(results):
    """One flat trial per scored fault that expected a rescue (rescue_report's format)."""
    rows = []
    for result in results:
        for f in result.get("faults", []):
            if f["expected_class"] is None or f["result"] in ("not_in_effect",):
                continue
            rows.append({"mode": result.get("mode", "default"), "map": result["map"],
                         "class": f["expected_name"], "tile": f["tile"], "success": f["success"],
                         "time_s": f["time_to_lane_following_s"],
                         "collisions": f["collisions_during_rescue"]})
    return rows


def write_markdown(results, args, report):
    from city_rescue.monitoring.rescue_report import write_report as write_rescue_report
    notes = ["Scenario config `%s`, %d runs, %.0f sim s, %.0f s wall, %d false alarms on healthy "
             "bots (all modes). Success: back in lane following in its lane for 10 s; rescue time: "
             "detection to lane following." % (report["config"], len(results), report["sim_time_s"],
                                               report["wall_time_s"], report["false_alarms"])]
    for mode in sorted({r.get("mode", "default") for r in results if "faults" in r}):
        notes.append("- false alarms, %s: %d" % (mode, sum(r.get("false_alarms", 0) for r in results
                                                            if r.get("mode", "default") == mode)))
    errors = [r for r in results if "error" in r]
    if errors:
        notes.append("- runs that failed to run: %d" % len(errors))
    write_rescue_report(trial_rows(results), markdown_path(args.out), "Rescue scenarios", notes)


def cmd_run(args):
    spec = json.loads(args.spec)
    lines = []

    def remember(elapsed, veh, text):
        lines.append("[%7.1f s] %-10s %s" % (elapsed, veh, text))
        if veh == "lab" and text.startswith("ready") and args.ready_file:
            with open(args.ready_file, "w") as ready:     # benchmarks: the lab is up, time runs
                ready.write(text)

    try:
        result = run_lab(spec, remember, args.log)
    finally:
        with open(args.log, "a") as log:
            log.write("\n".join(["", "=== referee events ==="] + lines) + "\n")
    with open(args.out, "w") as stream:
        json.dump(result, stream)
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="the City Rescue demo: faults of every kind, one line per event")
    demo.add_argument("--map", default=DEFAULT_MAP, help="gd1 map YAML (default: the AMoD lab)")
    demo.add_argument("--bots", default="4", help="number of bots, or a list like '2,5,7' (default 4)")
    demo.add_argument("--duration", type=float, default=DEMO_DURATION_S,
                      help="sim seconds at most (default %.0f); the demo ends once every fault is scored, "
                           "and places a fault only while it can still be scored by then" % DEMO_DURATION_S)
    demo.add_argument("--seed", type=int, default=1,
                      help="seed of the simulator, tower noise, cslam errors and fault script (default 1)")
    demo.add_argument("--rviz", action="store_true", help="open rviz on the lab")
    demo.add_argument("--rtf", type=float, default=1.0, help="real-time factor; 0: as fast as possible")
    cameras_help = ("detect the tags in rendered watchtower images (watchtower_sim + apriltag_processor, "
                    "5 fps per tower) instead of the fast path; CPU-heavy: lower --rtf")
    bot_nodes_help = ("run every bot's real fsm / car_cmd_switch / kinematics nodes (4 processes per bot) instead "
                      "of their cores inside city_sim (default: in process, the same logic and topics, faster)")
    fast_help = ("the simulated lab's fast mode: floor tags in every 4th tower frame, each counted for 4 by "
                 "the localization (about a tenth less CPU; README 'Where the simulated lab's time goes')")
    demo.add_argument("--cameras", action="store_true", help=cameras_help)
    demo.add_argument("--bot-nodes", action="store_true", help=bot_nodes_help)
    demo.add_argument("--fast", action="store_true", help=fast_help)
    demo.add_argument("--exact-towers", action="store_true",
                      help="localize with the exact tower poses used to render (default: the true poses plus "
                           "the calibration error of config/sim_watchtowers.yaml)")
    mode_help = "rescue agents' loop: faithful_2019 or closed_loop (default: config/rescue_agent.yaml)"
    demo.add_argument("--mode", default="", choices=("",) + MODES, help=mode_help)
    scenarios = sub.add_parser("scenarios", help="seeded scenarios, headless, faster than real time")
    scenarios.add_argument("--config", default=DEFAULT_SCENARIOS,
                           help="scenario file (default config/scenarios/default.yaml)")
    scenarios.add_argument("--out", default=os.path.join(REPO, "reports", "scenarios.json"),
                           help="JSON report to write (default reports/scenarios.json)")
    scenarios.add_argument("--only", default="", help="only runs whose name contains this")
    scenarios.add_argument("--repeat", type=int,
                           help="seeds per run (1 or more), overriding the file's `repeat` (seed, seed+1, ...)")
    scenarios.add_argument("--cameras", action="store_true", help=cameras_help)
    scenarios.add_argument("--mode", default="", help="comma-separated rescue modes, every seed run once "
                           "per mode (e.g. faithful_2019,closed_loop; default: config/rescue_agent.yaml)")
    scenarios.add_argument("--bot-nodes", action="store_true", help=bot_nodes_help)
    scenarios.add_argument("--fast", action="store_true", help=fast_help)
    scenarios.add_argument("--jobs", type=int, default=1,
                           help="runs at the same time (default 1; each run is a whole lab)")
    scenarios.add_argument("--maps", nargs="+", metavar="FILE|GLOB",
                           help="run every scenario on each of these maps (files or quoted globs, e.g. "
                                "'../shared/duckietown-world-maps/*.yaml'); a map that holds fewer bots runs "
                                "with as many as fit; prints a summary per map")
    run = sub.add_parser("run", help="one scenario run (internal)")
    run.add_argument("--spec", required=True)
    run.add_argument("--out", required=True)
    run.add_argument("--log", required=True)
    run.add_argument("--ready-file", default="", help="written when the lab is ready (benchmarks)")
    args = parser.parse_args()
    if args.command == "scenarios" and args.repeat is not None and args.repeat < 1:
        parser.error("--repeat %d: give 1 or more seeds per run (without --repeat: the file's)" % args.repeat)
    if args.command == "demo":
        try:
            check_bots(args.bots, args.bot_nodes)
            if os.path.isfile(user_path(args.map)):
                check_map_holds_bots(user_path(args.map), args.bots, shown=args.map)
        except (ValueError, RuntimeError) as error:
            parser.error(str(error))
        if args.rviz and not os.environ.get("DISPLAY"):
            parser.error("--rviz needs a display and $DISPLAY is not set; headless, take a picture "
                         "instead: scripts/rviz_screenshot OUT.png -- ./scripts/demo --rviz")
    signal.signal(signal.SIGTERM, _raise_stop)
    signal.signal(signal.SIGINT, _raise_stop)
    try:
        return {"demo": cmd_demo, "scenarios": cmd_scenarios, "run": cmd_run}[args.command](args)
    except Stop:
        print("\ninterrupted: the lab has been shut down", file=sys.stderr)
        return 130
    except (RuntimeError, ValueError, OSError) as error:
        print("%s: %s" % (args.command, error), file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())

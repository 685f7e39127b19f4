"""rescue_center_node (/rescue/rescue_center): classifies every monitored bot on each pose
and starts / ends rescues; keeps one rescue agent process per monitored bot alive.

Inputs: /simple_loc_bots_batch (simple_localization: one message per frame), /simple_loc_bots
(only while a node publishes it whose batches do not arrive: a bag, a test, a 2019
localization), /cslam_markers (fallback), /<veh>/fsm_mode,
/rescue/rescue_agents/<veh>/rescueDone and rescueStopped (agent processes; hosted agents
report to the centre directly); rosparams ~add_duckiebot,
~remove_duckiebot and /rescue/rescue_agents/<veh>/trigger_rescue.
Outputs: /<veh>/recovery_mode, /<veh>/distress_classification, /<veh>/autobot_info
(latched), /rescue/status (latched); /<veh>/lane_recovery_node/car_cmd zero commands while
a bot in rescue has no live agent. Parameters: config/rescue_center.yaml.
Agents are started with roslaunch's Python API from the main thread, never from a callback.
Vehicle names: /simple_loc_bots and the 2019 parameters carry numbers; ~tag_database (the
file simple_localization reads, see tag_mapping) turns them into names (default autobotNN).
Each bot's agent is the node /rescue/rescue_agents/<veh>: its topics (rescueDone,
rescueStopped, desired_pose) and its ~trigger_rescue live in its own namespace.
SIGINT/SIGTERM/SIGHUP shut the node down from a helper thread (see shutdown_on_signals).
"""
import math
import signal
import sys
import threading
import time
import traceback
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import rosgraph
import rospy
from diagnostic_msgs.msg import DiagnosticArray
from std_msgs.msg import Bool, Float64MultiArray, Header, String
from visualization_msgs.msg import MarkerArray

from city_rescue.rescue import agent_supervisor, others_motion
from city_rescue.common import validate
from city_rescue.monitoring.input_health import RejectionRates
from city_rescue.ros.conversions import diagnostic_array, fill_status_pose, simple_loc_bots_pose
from city_rescue.nodes import rescue_agent
from city_rescue.rescue.agent_supervisor import AgentPool, AgentSupervisor
from city_rescue.common.city_map import CityMap, MapError
from city_rescue.common.watchtowers import WatchtowerConfigError
from city_rescue.rescue.closed_loop import ClosedLoopController
from city_rescue.rescue.distress import DistressParams
from city_rescue.msg import (BoolStamped, BotStatus, BotStatusArray, FSMState, SimpleLocBotsBatch,
                             Twist2DStamped)
from city_rescue.localization.tag_mapping import TagMappingError, load_tag_mapping
from city_rescue.rescue.rescue_agent_logic import DONE, check_agent_config
from city_rescue.rescue.rescue_monitor import (CSLAM, SIMPLE_LOC, InputParams, MonitoredSet,
                                               RescueMonitor)
from city_rescue.common.params import param
from city_rescue.ros.params import get_params, private_params, source_of_params
from city_rescue.ros.profiling import profile_threads
from city_rescue.common import topics

AGENTS_NS = topics.RESCUE_AGENTS_NS
AGENT_SCAN_PERIOD = 1.0    # wall s between two looks for trigger params of no bot's agent
INPUT_SCAN_PERIOD = 5.0    # wall s between two looks at who publishes the poses (the master's
                           # whole graph: with 100 bots, each second was 4 % of the centre's time)
ROW = 6                    # values of one /simple_loc_bots row
RECENT_STATUS_MAX = 50     # /rescue/status messages kept for an agent whose rescue starts
NO_BOT = -1
DIAGNOSTICS_PERIOD_S = 1.0      # the usual rate of /diagnostics


def trigger_param(veh):
    return "%s/%s/trigger_rescue" % (AGENTS_NS, veh)


def per_pose_input_wanted(publishers, batch_sources):
    """publishers: the master's [(topic, [node])]; batch_sources: the nodes whose batches
    arrive. /simple_loc_bots is taken unless every node publishing it sends its batches (the
    same poses: taking both would double the receive threads' work, which is per message); a
    node that registered the batch topic but has sent nothing yet still counts as per pose."""
    per_pose = set(dict(publishers).get(topics.SIMPLE_LOC_BOTS, ()))
    return not per_pose or not per_pose <= set(batch_sources)


def _caller(msg):
    """The node that published msg (rospy's connection header), or None."""
    return (getattr(msg, "_connection_header", None) or {}).get("callerid")


class BotTopics:
    """Per-bot publishers and subscribers, created when a bot is first seen. recovery_mode
    and distress_classification are latched: a bot first seen in distress gets its rescue
    published at once, before any subscriber had time to connect. In process, the agents
    report the end of their rescues directly (AgentHost), not over the centre's own topics.
    car_cmd's queue is the agent's: a hosted agent's commands go out on this publisher's
    connections, which keep the queue size they were opened with."""

    def __init__(self, centre, bot, veh, remote_estop):
        self.recovery_mode = rospy.Publisher(topics.recovery_mode(veh), BoolStamped, queue_size=2,
                                             latch=True)
        self.classification = rospy.Publisher(topics.distress_classification(veh), String,
                                              queue_size=2, latch=True)
        self.info = rospy.Publisher(topics.autobot_info(veh), BotStatus, queue_size=2, latch=True)
        self.car_cmd = rospy.Publisher(topics.recovery_car_cmd(veh), Twist2DStamped,
                                       queue_size=rescue_agent.COMMAND_QUEUE)
        # The bridge carries it to the bot; not latched: a late joiner must not get an old stop.
        self.emergency_stop = rospy.Publisher("/%s/toggleEmergencyStop" % veh, Bool,
                                              queue_size=2) if remote_estop else None
        self.subscribers = [
            rospy.Subscriber(topics.fsm_mode(veh), FSMState,
                             lambda msg: centre.on_fsm_state(bot, msg), queue_size=5)]
        if centre.host is None:
            self.subscribers += [
                rospy.Subscriber(topics.rescue_done(veh), BoolStamped,
                                 lambda msg: centre.on_agent_report(bot, msg, done=True), queue_size=5),
                rospy.Subscriber(topics.rescue_stopped(veh), BoolStamped,
                                 lambda msg: centre.on_agent_report(bot, msg, done=False), queue_size=5)]


def set_agent_params(bot, veh, agent_params, map_file):
    """The parameter namespace of a bot's agent (either mode reads it): config/rescue_agent.yaml
    plus the map and the bot; trigger_rescue is left as it is."""
    base = "%s/%s" % (AGENTS_NS, veh)
    for key, value in agent_params.items():
        rospy.set_param("%s/%s" % (base, key), value)
    rospy.set_param(base + "/map_file", map_file)
    rospy.set_param(base + "/bot_number", bot)
    rospy.set_param(base + "/distressed_veh", veh)
    return base


class AgentHost:
    """agent_mode in_process: every rescue agent inside the centre's process, on the same
    topics and per-agent parameters as the agent processes. The centre hands each agent its
    status record directly (no serialization); one timer ticks them all; an agent that raises
    is stopped (its bot gets a zero command) and restarted by the supervisor. An agent's
    rescue outcome goes to `on_outcome(bot, done)` (the centre's) directly."""

    def __init__(self, agent_params, map_file, city_map, names, status_period):
        self.names = names
        self.agent_params = agent_params
        self.map_file = map_file
        self.city_map = city_map
        self.pool = AgentPool(on_failure=self._failed)
        self.towers = {}            # watchtowers file -> its towers, loaded once for all agents
        self.busy = set()           # bots whose agent is (or is about to be) in a rescue
        # The statuses an agent whose rescue starts is handed: its others' velocities
        # (rescue.others_motion) need the poses of the last WINDOW s.
        self.recent_status = deque(maxlen=RECENT_STATUS_MAX)
        self.status_lock = threading.Lock()
        self.recent_s = others_motion.WINDOW + status_period
        self.on_outcome = None      # (bot, done): set by the centre
        tick_rate = check_agent_config(agent_params, "~agent")[3]   # checked by load_config already
        self.timer = rospy.Timer(rospy.Duration(1.0 / tick_rate), self._tick)

    def spawn(self, bot):
        base = set_agent_params(bot, self.names(bot), self.agent_params, self.map_file)
        values = rospy.get_param(base)
        shared_map = self.city_map if values.get("map_file") == self.map_file else None
        veh, city_map, _, params, controller, closed_loop_params, tick_rate, towers = \
            rescue_agent.config_from(values, "params of %s" % base, shared_map, self.shared_towers)
        logic = rescue_agent.make_logic(city_map, params, controller, closed_loop_params, towers)
        agent = rescue_agent.RescueAgent(veh, logic, tick_rate, trigger_param=base + "/trigger_rescue",
                                         standalone=False,
                                         report=lambda outcome: self.on_outcome(bot, outcome == DONE))
        return self.pool.add(bot, agent)

    def shared_towers(self, path):
        if path not in self.towers:
            self.towers[path] = rescue_agent.load_towers(path)
        return self.towers[path]

    def on_all_status(self, msg):
        """/rescue/status: where the other bots are (the closed loop's obstacles), for the
        agents in a rescue; the others get the recent ones when theirs starts. Every agent
        reading every status of 100 bots was a tenth of the centre's time (py-spy)."""
        with self.status_lock:
            self.recent_status.append(msg)
            newest = msg.header.stamp.to_sec()
            while newest - self.recent_status[0].header.stamp.to_sec() > self.recent_s:
                self.recent_status.popleft()
        for bot in list(self.busy):
            self.pool.call(bot, "on_all_status", msg)

    def on_status(self, bot, msg):
        if msg.in_rescue and bot not in self.busy:
            with self.status_lock:
                recent = list(self.recent_status)
            for status in recent:
                self.pool.call(bot, "on_all_status", status)
        if self.pool.call(bot, "on_status", msg) and msg.in_rescue:
            self.busy.add(bot)

    def _tick(self, event):
        """Only agents in a rescue have anything to do (an idle one waits for in_rescue)."""
        for bot in list(self.busy):
            handle = self.pool.members.get(bot)
            if handle is None or not self.pool.call(bot, "on_tick", event) or \
                    not (handle.agent.logic.active or handle.agent.logic.view.in_rescue):
                self.busy.discard(bot)

    def _failed(self, handle):
        rospy.logerr("rescue_center: in-process rescue agent of %s failed (%s); restarting it",
                     handle.agent.veh, handle.error)
        try:
            handle.agent.send((0.0, 0.0), rospy.Time.now())
        finally:
            handle.agent.close()

    def stop(self):
        """Stop the ticks; agents in a rescue leave their bots a zero command."""
        self.timer.shutdown()
        for handle in list(self.pool.members.values()):
            self.pool.call(handle.bot, "shutdown")
            handle.stop()


class AgentLauncher:
    """Starts rescue_agent_node processes through roslaunch's Python API."""

    def __init__(self, agent_params, map_file, output, names):
        import roslaunch
        self.names = names
        self.roslaunch = roslaunch
        self.agent_params = agent_params
        self.map_file = map_file
        self.output = output
        self.launch = roslaunch.scriptapi.ROSLaunch()
        self.launch.start()
        # roslaunch installs its signal handlers when it creates its first process (the first
        # agent); install them now so that shutdown_on_signals, called after, replaces them.
        roslaunch.pmon._init_signal_handlers()

    def spawn(self, bot):
        veh = self.names(bot)
        set_agent_params(bot, veh, self.agent_params, self.map_file)
        node = self.roslaunch.core.Node("city_rescue", "rescue_agent_node", name=veh,
                                        namespace=AGENTS_NS, output=self.output)
        return self.launch.launch(node)

    def stop(self):
        """Stops every agent in parallel (roslaunch's process monitor), then its servers."""
        self.launch.stop()


def stop_orphaned_agents():
    """Agents of a previous centre (killed, respawned) still registered: ask each to shut
    down (an active one sends its bot a zero first); this centre starts its own."""
    import rosgraph
    import xmlrpc.client
    master = rosgraph.Master(rospy.get_name())
    try:
        publishers, subscribers, _ = master.getSystemState()
    except Exception as error:      # no master answer: nothing to clean
        rospy.logwarn("rescue_center: cannot list running agents: %s", error)
        return
    orphans = sorted({node for _, nodes in publishers + subscribers for node in nodes
                      if node.startswith(AGENTS_NS + "/")})
    for node in orphans:
        try:
            xmlrpc.client.ServerProxy(master.lookupNode(node)).shutdown(
                rospy.get_name(), "a new rescue centre started")
            rospy.logwarn("rescue_center: stopped %s, left over from a previous centre", node)
        except Exception as error:  # already gone
            rospy.logdebug("rescue_center: %s: %s", node, error)


def shutdown_on_signals():
    """Replace the handlers of rospy and of roslaunch's process monitor (which chains to
    rospy's). Both run rospy.signal_shutdown inside the handler, on the main thread: when the
    signal lands while the main thread is in a parameter-server call (poll_params, 4 Hz), the
    shutdown's unregistration waits for the master proxy's lock that very thread holds, and
    the node hangs until SIGKILL. Shutting down from another thread lets that call finish."""
    def on_signal(signum, _frame):
        threading.Thread(target=rospy.signal_shutdown, args=("signal-%d" % signum,),
                         daemon=True).start()
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, on_signal)


class RescueCenter:
    def __init__(self, city_map, monitor, supervisor, inputs, remote_estop=True, host=None):
        self.map = city_map
        self.inputs = inputs
        self.bounds = validate.MapBounds.of(city_map, inputs.map_margin)
        self.rejections = validate.WarningLimiter(
            lambda text: rospy.logwarn("rescue_center: %s", text), inputs.warn_period)
        self.monitor = monitor
        self.supervisor = supervisor
        self.host = host            # AgentHost of in-process agents, or None
        if host is not None:
            host.on_outcome = self.agent_finished
        self.remote_estop = remote_estop
        self.lock = threading.RLock()
        self.topics = {}
        self.new_agents = []
        self.warned_triggers = set()     # trigger_rescue params already warned about
        self.other_agent_names = set()   # names under the agents' namespace that are no bot's
        self.next_agent_scan = -math.inf
        self.status_pub = rospy.Publisher(topics.RESCUE_STATUS, BotStatusArray, queue_size=2, latch=True)
        self.status_dirty = True
        self.published_alarm = {}        # bot -> (distress class, in rescue) last on /rescue/status
        self.batch_sources = set()       # nodes whose batches arrive: their single poses are the same
        self.per_pose_sub = None
        self.take_per_pose(True)
        self.next_input_scan = -math.inf
        rospy.Subscriber(topics.SIMPLE_LOC_BOTS_BATCH, SimpleLocBotsBatch, self.on_simple_loc_batch,
                         queue_size=50)
        rospy.Subscriber(topics.CSLAM_MARKERS, MarkerArray, self.on_cslam_markers, queue_size=2)
        self.rejection_rates = RejectionRates(rospy.get_name(), [topics.SIMPLE_LOC_BOTS,
                                                                 topics.SIMPLE_LOC_BOTS_BATCH,
                                                                 topics.CSLAM_MARKERS])
        self.diagnostics_pub = rospy.Publisher(topics.DIAGNOSTICS, DiagnosticArray, queue_size=2)
        rospy.Timer(rospy.Duration(DIAGNOSTICS_PERIOD_S), self.publish_diagnostics)

    def publish_diagnostics(self, _event):
        """Rejected inputs per topic and reason, with their rates, on /diagnostics."""
        statuses = self.rejection_rates.statuses(self.rejections.snapshot(), rospy.get_time())
        self.diagnostics_pub.publish(diagnostic_array(statuses, rospy.Time.now()))

    # ------------------------------------------------------------------ inputs

    def on_simple_loc(self, msg):
        if self.batch_sources and _caller(msg) in self.batch_sources:
            return      # its batch has it (until select_pose_input unsubscribes)
        now = rospy.Time.now().to_sec()
        try:
            bot, pose = simple_loc_bots_pose(msg.data, now, self.inputs.simple_loc, self.bounds)
        except validate.Rejected as rejection:
            self.rejections.reject(topics.SIMPLE_LOC_BOTS, rejection, rospy.get_time())
            return
        self.handle_pose(bot, pose, SIMPLE_LOC)

    def on_simple_loc_batch(self, msg):
        """A frame's poses, each checked like a /simple_loc_bots row, applied under one lock."""
        caller = _caller(msg)
        if caller is not None and caller not in self.batch_sources:
            self.batch_sources = self.batch_sources | {caller}
        now = rospy.Time.now().to_sec()
        rows = msg.rows
        if len(rows) % ROW:
            self.rejections.reject(topics.SIMPLE_LOC_BOTS_BATCH, validate.Rejected(
                "bad_length", "%d values, not rows of %d" % (len(rows), ROW)), rospy.get_time())
            return
        poses = []
        for start in range(0, len(rows), ROW):
            try:
                poses.append(simple_loc_bots_pose(rows[start:start + ROW], now, self.inputs.simple_loc,
                                                  self.bounds))
            except validate.Rejected as rejection:
                self.rejections.reject(topics.SIMPLE_LOC_BOTS_BATCH, rejection, rospy.get_time())
        with self.lock:
            now = rospy.Time.now().to_sec()
            for bot, pose in poses:
                self.apply(bot, self.monitor.on_pose(bot, pose, now, SIMPLE_LOC))

    def take_per_pose(self, wanted):
        if wanted and self.per_pose_sub is None:
            self.per_pose_sub = rospy.Subscriber(topics.SIMPLE_LOC_BOTS, Float64MultiArray,
                                                 self.on_simple_loc, queue_size=200)
        elif not wanted and self.per_pose_sub is not None:
            self.per_pose_sub.unregister()
            self.per_pose_sub = None
        else:
            return
        rospy.loginfo("rescue_center: poses from %s", "%s too" % topics.SIMPLE_LOC_BOTS if wanted else
                      "%s only (every publisher of %s sends it)" % (topics.SIMPLE_LOC_BOTS_BATCH,
                                                                     topics.SIMPLE_LOC_BOTS))

    def select_pose_input(self):
        """Now and then: /simple_loc_bots subscribed only while a node publishes it whose
        batches do not arrive (per_pose_input_wanted)."""
        now = time.monotonic()
        if now < self.next_input_scan:
            return
        self.next_input_scan = now + INPUT_SCAN_PERIOD
        try:
            publishers = rosgraph.Master(rospy.get_name()).getSystemState()[0]
        except Exception as error:      # no master answer: keep what we take
            rospy.logwarn_throttle(10.0, "rescue_center: cannot list the pose publishers: %s" % error)
            return
        self.batch_sources = self.batch_sources & set(dict(publishers).get(topics.SIMPLE_LOC_BOTS_BATCH, ()))
        self.take_per_pose(per_pose_input_wanted(publishers, self.batch_sources))

    def on_cslam_markers(self, msg):
        now = rospy.Time.now().to_sec()
        for marker in msg.markers:
            if marker.ns != "duckiebots":
                continue
            p, q = marker.pose.position, marker.pose.orientation
            stamp = marker.header.stamp.to_sec() or now - self.inputs.cslam_latency
            try:
                bot, pose = validate.cslam_bot_pose(marker.id, p.x, p.y, (q.x, q.y, q.z, q.w), stamp,
                                                    now, self.inputs.cslam, self.bounds)
            except validate.Rejected as rejection:
                self.rejections.reject(topics.CSLAM_MARKERS, rejection, rospy.get_time())
                continue
            self.handle_pose(bot, pose, CSLAM)

    def handle_pose(self, bot, pose, source):
        with self.lock:
            now = rospy.Time.now().to_sec()
            self.apply(bot, self.monitor.on_pose(bot, pose, now, source))

    def on_fsm_state(self, bot, msg):
        with self.lock:
            self.apply(bot, self.monitor.on_fsm_state(bot, msg.state))

    def on_agent_report(self, bot, msg, done):
        """rescueDone / rescueStopped of an agent process."""
        if msg.data:
            self.agent_finished(bot, done)

    def agent_finished(self, bot, done):
        with self.lock:
            now = rospy.Time.now().to_sec()
            actions = (self.monitor.on_rescue_done(bot, now) if done
                       else self.monitor.on_rescue_stopped(bot, now))
            record = self.monitor.record(bot)
            if actions.status_changed:
                rospy.loginfo("rescue_center: %s rescue %s", record.veh,
                              "done" if done else ("failed: bot held stopped" if record.rescue_failed
                                                   else "stopped: bot held stopped"))
            self.apply(bot, actions)

    # ------------------------------------------------------------------ outputs

    def apply(self, bot, actions):
        """Publish what the monitor decided (called with the lock held)."""
        record = self.monitor.record(bot)
        if actions.note:
            rospy.loginfo("rescue_center: %s", actions.note)
        for other, other_actions in actions.others.items():
            self.apply(other, other_actions)
        if actions.new_bot:
            self.topics[bot] = BotTopics(self, bot, record.veh, self.remote_estop)
            if not rospy.has_param(trigger_param(record.veh)):
                rospy.set_param(trigger_param(record.veh), False)
            if record.monitored:
                self.new_agents.append(bot)
            rospy.loginfo("rescue_center: new bot %s (%s)", record.veh,
                          "monitored" if record.monitored else "not monitored")
        bot_topics = self.topics.get(bot)
        if bot_topics is None:
            return
        stamp = rospy.Time.now()
        if actions.classification is not None:
            rospy.loginfo("rescue_center: %s in distress: %s at (%.2f, %.2f, %.0f deg): %s",
                          record.veh, record.distress_name, record.pose.x, record.pose.y,
                          math.degrees(record.pose.heading_rad),
                          "rescue" if record.in_rescue else "held stopped")
            bot_topics.classification.publish(String(data=str(actions.classification)))
        if actions.classification is not None or actions.stop_now:
            bot_topics.car_cmd.publish(Twist2DStamped(header=_header(stamp), v=0.0, omega=0.0))
        elif actions.status_changed and record.out_of_sight and not record.sight_stopped:
            rospy.logwarn("rescue_center: %s out of sight at (%.2f, %.2f), %s: alert only",
                          record.veh, record.pose.x, record.pose.y,
                          "left the map" if record.left_map else "lost inside the map")
        if actions.emergency_stop is not None and bot_topics.emergency_stop is not None:
            bot_topics.emergency_stop.publish(Bool(data=actions.emergency_stop))
        if actions.recovery_mode is not None:
            if actions.recovery_mode is False and actions.classification is None:
                rospy.loginfo("rescue_center: %s back to lane following", record.veh)
            bot_topics.recovery_mode.publish(BoolStamped(header=_header(stamp),
                                                         data=actions.recovery_mode))
        if actions.pose_updated or actions.status_changed:
            status = self.status_of(record)
            bot_topics.info.publish(status)
            if self.host is not None:
                self.host.on_status(bot, status)
        if actions.status_changed:
            self.status_dirty = True
            if self.published_alarm.get(bot) != (record.distress_class, record.in_rescue):
                # A rescue's start and end go out at once: a rescue shorter than the
                # status period (a held bot released at once) would not be seen at all.
                self.publish_status()

    def status_of(self, record):
        msg = BotStatus(veh=record.veh, bot_number=record.bot, monitored=record.monitored,
                        fsm_state=record.fsm_state, on_road=record.on_road,
                        distress_class=record.distress_class, distress_name=record.distress_name,
                        in_rescue=record.in_rescue)
        if record.pose is not None:
            fill_status_pose(msg, record.pose)
            msg.last_moved = rospy.Time.from_sec(record.history.last_moved)
        if record.in_rescue:
            msg.rescue_since = rospy.Time.from_sec(record.rescue_since)
        if self.supervisor is not None:
            msg.agent_state, msg.agent_starts = self.supervisor.describe(record.bot,
                                                                         rospy.get_time())
        if record.last_seen is not None:
            msg.last_seen = rospy.Time.from_sec(record.last_seen)
        msg.left_map, msg.rescue_failed = record.left_map, record.rescue_failed
        msg.held = record.held_stopped
        if record.crash_partner is not None:
            msg.crash_partner = record.crash_partner_veh
        return msg

    def tick(self, now):
        """Out-of-sight checks (no pose triggers them)."""
        with self.lock:
            for bot, actions in self.monitor.tick(now).items():
                self.apply(bot, actions)

    def publish_status(self):
        with self.lock:
            bots = [self.status_of(self.monitor.bots[b]) for b in sorted(self.monitor.bots)]
            self.published_alarm = {b: (r.distress_class, r.in_rescue) for b, r in self.monitor.bots.items()}
            self.status_dirty = False
        status = BotStatusArray(header=_header(rospy.Time.now()), bots=bots)
        self.status_pub.publish(status)
        if self.host is not None:
            self.host.on_all_status(status)

    # ------------------------------------------------------------------ main thread

    def poll_params(self):
        """2019 add/remove rosparams (reset to -1 after reading) and the per-bot triggers."""
        for name, monitored in (("~add_duckiebot", True), ("~remove_duckiebot", False)):
            value = rospy.get_param(name, NO_BOT)
            if value == NO_BOT:
                continue
            rospy.set_param(name, NO_BOT)
            try:
                bot = validate.bot_number(value, name)
            except validate.Rejected as rejection:
                self.rejections.reject(rospy.resolve_name(name), rejection, rospy.get_time())
                continue
            with self.lock:
                self.apply(bot, self.monitor.set_monitored(bot, monitored))
                if monitored and bot in self.topics:
                    self.new_agents.append(bot)
            rospy.loginfo("rescue_center: bot %d %s; monitored: %s", bot,
                          "added" if monitored else "removed", self.monitor.monitored.describe())
        with self.lock:
            vehicles = {record.veh: bot for bot, record in self.monitor.bots.items()}
        self.scan_agent_names(vehicles)
        trigger = "%s/%%s/trigger_rescue" % AGENTS_NS
        names = {veh: trigger % veh for veh in set(vehicles) | self.other_agent_names}
        values = get_params(names.values())
        agents = {veh: {"trigger_rescue": values[name]} for veh, name in names.items() if name in values}
        with self.lock:
            for veh, bot in vehicles.items():
                self.monitor.set_trigger(bot, agents.get(veh, {}).get("trigger_rescue") is True)
            self.warn_triggers_without_agent(agents)

    def scan_agent_names(self, vehicles):
        """Now and then, the names under the agents' namespace that are no bot's: a trigger
        there is warned about. Refuses a namespace that is a value."""
        now = time.monotonic()
        if now < self.next_agent_scan:
            return
        self.next_agent_scan = now + AGENT_SCAN_PERIOD
        names = rospy.get_param_names()
        if AGENTS_NS in names:
            self.rejections.reject(AGENTS_NS, validate.Rejected(
                "not_a_namespace", "%s is %r, not a namespace of agents"
                % (AGENTS_NS, rospy.get_param(AGENTS_NS, None))), rospy.get_time())
        prefix = AGENTS_NS + "/"
        self.other_agent_names = {name[len(prefix):].split("/", 1)[0] for name in names
                                  if name.startswith(prefix) and name.count("/") > prefix.count("/")
                                  } - set(vehicles)

    def warn_triggers_without_agent(self, agents):
        """A trigger_rescue for an agent that does not exist would do nothing, silently:
        say so once per trigger (again after it was reset)."""
        for name, entry in agents.items():
            if not (isinstance(entry, dict) and entry.get("trigger_rescue") is True):
                self.warned_triggers.discard(name)
                continue
            record = next((r for r in self.monitor.bots.values() if r.veh == name), None)
            if (record is not None and record.monitored) or name in self.warned_triggers:
                continue
            self.warned_triggers.add(name)
            if record is None:
                why = ("no vehicle %s has been seen yet (agents are named after their vehicle, "
                       "e.g. %s)" % (name, self.monitor.names(26)))
            else:
                why = "%s is not monitored (rosparam set ~add_duckiebot %d)" % (name, record.bot)
            rospy.logwarn("rescue_center: %s/%s/trigger_rescue is true but %s: nothing happens",
                          AGENTS_NS, name, why)

    def supervise(self, now):
        with self.lock:
            wanted, self.new_agents = self.new_agents, []
        for bot in wanted:
            self.supervisor.want(bot)
        for bot, event, detail in self.supervisor.poll(now):
            veh = self.monitor.names(bot)
            self.status_dirty = True
            if event == agent_supervisor.DIED:
                rospy.logwarn("rescue_center: rescue agent of %s died (%s); its bot is held "
                              "stopped until the agent is restarted", veh, detail)
            elif event == agent_supervisor.SPAWN_FAILED:
                rospy.logerr("rescue_center: cannot start the rescue agent of %s: %s", veh, detail)
            else:
                rospy.loginfo("rescue_center: rescue agent of %s %s (start %d)", veh, event, detail)
        stamp = rospy.Time.now()
        with self.lock:
            for bot in self.supervisor.not_running():
                record = self.monitor.record(bot)
                if record is not None and (record.in_rescue or record.held):
                    self.topics[bot].car_cmd.publish(Twist2DStamped(header=_header(stamp)))


def _header(stamp):
    return Header(stamp=stamp)


@dataclass(frozen=True)
class CenterSettings:
    """The centre's parameters (config/rescue_center.yaml; map_file and monitored from the
    launch file). `agent` holds config/rescue_agent.yaml, given to every agent it starts."""
    map_file: str = ""
    monitored: Any = ()                  # "all" or a list of bot numbers (MonitoredSet)
    add_duckiebot: int = NO_BOT          # 2019 rosparams, read and reset while running
    remove_duckiebot: int = NO_BOT
    distress: DistressParams = field(default_factory=DistressParams)
    tag_database: str = ""               # vehicle names of the bot numbers; empty: autobotNN
    input: InputParams = InputParams()
    cslam_fallback_after: float = param(2.0, low=0.0)         # s
    spawn_agents: bool = True
    agent_mode: str = param("in_process", choices=("in_process", "processes"))
    out_of_sight_action: str = param("stop", choices=("stop", "alert"))
    remote_estop: bool = True            # publish /<veh>/toggleEmergencyStop
    agent_restart_delay: float = param(1.0, low=0.0)          # s, doubled after each short-lived
    agent_max_restart_delay: float = param(30.0, low=0.0)     # agent up to this
    agent_stable_after: float = param(10.0, low=0.0)          # s alive: the delay starts again
    agent_output: str = param("log", choices=("log", "screen"))
    supervision_rate: float = param(4.0, low=0.0, low_open=True)   # Hz
    status_rate: float = param(2.0, low=0.0, low_open=True)        # Hz
    agent: dict = field(default_factory=dict)


def load_config():
    """All parameters checked before anything starts; ValueError/MapError name the problem."""
    settings = private_params(CenterSettings)
    if not settings.map_file:
        raise KeyError("~map_file")
    city_map = CityMap.load(settings.map_file)
    try:
        fleet = load_tag_mapping(settings.tag_database)
    except TagMappingError as error:
        raise ValueError("~tag_database: %s" % error)
    rescue, _, closed_loop_params, _ = check_agent_config(settings.agent, "%s: agent (the agents' config)"
                                                          % source_of_params())
    towers = rescue_agent.load_towers(settings.agent.get("watchtowers_file", ""))   # a bad file stops the centre once
    monitored = MonitoredSet.parse(settings.monitored, fleet.number_for_name)
    # A crash pair's first rescue: a bot the agents' planner finds a path for.
    path_check = ClosedLoopController(city_map, closed_loop_params, towers).finds_path \
        if rescue.mode == "closed_loop" else None
    return city_map, monitored, settings, fleet.name_for_number, path_check


def main():
    profile_threads("rescue_center")
    rospy.init_node("rescue_center")
    try:
        city_map, monitored, settings, names, path_check = load_config()
    except KeyError as err:
        rospy.logfatal("rescue_center: refusing to start: parameter %s is not set", err)
        sys.exit(1)
    except (ValueError, MapError, WatchtowerConfigError) as err:
        rospy.logfatal("rescue_center: refusing to start: %s", err)
        sys.exit(1)
    try:
        monitor = RescueMonitor(city_map, settings.distress, monitored, settings.cslam_fallback_after,
                                names, settings.out_of_sight_action, path_check)
    except ValueError as err:
        rospy.logfatal("rescue_center: refusing to start: %s", err)
        sys.exit(1)
    launcher = host = supervisor = None
    if settings.spawn_agents and settings.agent_mode == "processes":
        launcher = AgentLauncher(settings.agent, settings.map_file, settings.agent_output, names)
        spawn = launcher.spawn
    elif settings.spawn_agents:
        host = AgentHost(settings.agent, settings.map_file, city_map, names, 1.0 / settings.status_rate)
        spawn = host.spawn
    if settings.spawn_agents:
        supervisor = AgentSupervisor(spawn, settings.agent_restart_delay,
                                     settings.agent_max_restart_delay, settings.agent_stable_after)
        stop_orphaned_agents()
    shutdown_on_signals()
    centre = RescueCenter(city_map, monitor, supervisor, settings.input, settings.remote_estop, host)
    rospy.loginfo("rescue_center: map %s, monitored %s, %s, agents %s", settings.map_file,
                  monitored.describe(), settings.distress,
                  "not started (spawn_agents false)" if supervisor is None else
                  "in this process" if host else "one process each, supervised here")
    rate = rospy.Rate(settings.supervision_rate)
    status_period = 1.0 / settings.status_rate
    last_status = -math.inf
    try:
        while not rospy.is_shutdown():
            now = rospy.Time.now().to_sec()
            try:
                centre.poll_params()
                centre.select_pose_input()
                centre.tick(now)
                if supervisor:
                    centre.supervise(now)
                if centre.status_dirty or now - last_status >= status_period or now < last_status:
                    centre.publish_status()
                    last_status = now
            except Exception:   # last line of defence: one bad input must not end every rescue
                rospy.logerr_throttle(5.0, "rescue_center: supervision step failed:\n%s"
                                      % traceback.format_exc())
            try:
                rate.sleep()
            except rospy.ROSTimeMovedBackwardsException:
                last_status = -math.inf
    except rospy.ROSInterruptException:
        pass
    finally:
        if launcher:
            launcher.stop()
        if host:
            host.stop()
        if supervisor:
            supervisor.stop_all()

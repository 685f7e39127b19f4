"""city_sim: the simulated lab, one process for every bot, and the source of /clock.

It plays each bot's hardware (wheels_driver_node/wheels_cmd in) and perception and
indefinite-navigation helpers (lane_controller_node/car_cmd and the FSM events out),
while the real fsm_node, car_cmd_switch_node and kinematics_node close the loop.
Being the clock, it must pace itself on the WALL clock (time.monotonic, time.sleep):
its own ROS time is the simulated time it publishes.
"""
import math
import threading
import time
from dataclasses import dataclass
from typing import Any

import rospy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, Time
from visualization_msgs.msg import MarkerArray

from city_rescue.msg import (BoolStamped, FSMState, SimBotTruth, SimGroundTruth, Twist2DStamped,
                             WheelsCmdStamped)
from city_rescue.localization.tag_mapping import TagMappingError, load_tag_mapping
from city_rescue.sim.lane_graph import LaneGraph, PHYSICAL_LANE_OFFSET
from city_rescue.sim.driving import parse_driving
from city_rescue.sim.world import World, parse_bots, world_params_from_config
from city_rescue.sim.server_lag import ServerLag
from city_rescue.sim.bot_side import EVENT_TOPICS, InProcessBotSide, load_bot_side_files
from city_rescue.srv import InjectFault, InjectFaultResponse, SetFSMState, SetFSMStateResponse
from city_rescue.common import topics
from city_rescue.common.params import from_dict, param
from city_rescue.monitoring import viz_markers as viz
from city_rescue.ros.markers import marker_array
from city_rescue.ros.params import private_params, source_of_params
from city_rescue.ros.profiling import profile_threads

WAIT_SLICE_S = 0.05      # wall s between checks while waiting for the server
INJECT_WAIT_S = 30.0     # wall s an injection scheduled in the future may wait for its sim time
BOT_SIDES = ("nodes", "in_process", "internal")
LANE_CONTROLLER_TOPIC = topics.LANE_CONTROLLER_CAR_CMD_RELATIVE


@dataclass(frozen=True)
class CitySimSettings:
    """city_sim's private parameters (config/sim.yaml; map, bots, seed, rtf, duration, bot_side
    and the bot-side files from launch/sim_lab.launch)."""
    map: str = ""                        # gd1 map file (required)
    bots: Any = 3                        # a count, a list of numbers or names, or "5,7" (parse_bots)
    seed: int = 0
    rtf: float = 1.0                     # sim s per wall s; <= 0: as fast as possible
    physics_rate: float = param(50.0, low=0.0, low_open=True)      # Hz of sim time
    clock_rate: float = param(25.0, low=0.0, low_open=True)
    control_rate: float = param(25.0, low=0.0, low_open=True)
    ground_truth_rate: float = param(20.0, low=0.0, low_open=True)
    marker_rate: float = param(5.0, low=0.0, low_open=True)
    lane_offset: float = param(PHYSICAL_LANE_OFFSET, low=0.0, low_open=True)   # m
    start_time: float = param(100.0, low=0.0, low_open=True)       # s: first /clock value
    duration: float = param(0.0, low=0.0)                          # sim s; 0: run until shut down
    bot_side: str = param("nodes", choices=BOT_SIDES)
    start_lane_following: bool = True
    lockstep: bool = True
    lockstep_timeout: float = param(0.2, low=0.0)                  # s of wall time
    tower_lockstep_timeout: float = param(5.0, low=0.0)            # s of wall time
    server_max_lag: float = param(0.6, low=0.0)                    # sim s; 0: do not wait for the server
    server_lockstep_timeout: float = param(2.0, low=0.0)           # s of wall time
    server_bot_timeout: float = param(1.0, low=0.0, low_open=True)  # wall s without a newer pose of a
                                                                   # bot: it is not waited for
    driving: dict = param(factory=lambda: {"4": "stop_and_go", "7": "crawl"})   # bot -> driving
    # profile (sim/driving; bots not simulated are skipped): a lab has slow and stopping bots
    wait_for_bots: float = param(30.0, low=0.0)                    # s of wall time; 0: no wait
    start_param: str = ""                # time stands still until this ROS parameter is true ("": at once)
    start_timeout: float = param(120.0, low=0.0)                   # s of wall time: then it runs anyway
    start_poses: dict = param(factory=dict)                        # bot -> [x, y, heading_deg]
    world: dict = param(factory=dict)                              # sim/world.WorldParams
    fsm_config_file: str = ""            # bot_side in_process: the files the bot-side nodes load
    car_cmd_switch_file: str = ""
    kinematics_file: str = ""
    tag_database: str = ""               # the fleet: bot N's name (config/sim_fleet.yaml); "": autobotNN


class CitySim:
    def __init__(self):
        settings = self.settings = private_params(CitySimSettings)
        if not settings.map:
            raise ValueError("~map is not set (path of a gd1 map file)")
        map_path = settings.map
        self.rtf = settings.rtf
        self.dt = 1.0 / settings.physics_rate
        self.control_every = max(1, int(round(settings.physics_rate / settings.control_rate)))
        self.clock_every = max(1, int(round(settings.physics_rate / settings.clock_rate)))
        self.truth_every = max(1, int(round(1.0 / (self.dt * settings.ground_truth_rate))))
        self.marker_every = max(1, int(round(1.0 / (self.dt * settings.marker_rate))))
        self.duration = settings.duration
        self.bot_side = settings.bot_side
        self.bot_nodes = self.bot_side == "nodes"
        self.lockstep = settings.lockstep
        self.lockstep_timeout = settings.lockstep_timeout
        self.tower_lockstep_timeout = settings.tower_lockstep_timeout
        self.wait_for_bots = settings.wait_for_bots
        self.start_param = settings.start_param
        self.start_timeout = settings.start_timeout
        # The fleet (a tag database): bot N's name; "" = autobotNN (sim_fleet.yaml: named DB21/DB19).
        self.fleet = load_tag_mapping(settings.tag_database)
        self.veh_name = self.fleet.name_for_number
        config = dict(settings.world, internal_bot_side=self.bot_side == "internal")
        params = world_params_from_config(config, "%s: world" % source_of_params())
        graph = LaneGraph.from_yaml(map_path, settings.lane_offset)
        self.world = World(graph, params, seed=settings.seed, start_time=settings.start_time,
                           names=self.veh_name)
        numbers = parse_bots(settings.bots, self.fleet.number_for_name)
        untagged = self.fleet.untagged(numbers)
        if untagged:
            raise ValueError("~bots: %d bot(s) from bot %d on carry no tag of the fleet (%s, %d "
                             "vehicles): the towers could not localize them"
                             % (len(untagged), untagged[0], self.fleet.source, len(self.fleet)))
        placed = []
        for key, pose in (settings.start_poses or {}).items():
            number = int(key) if str(key).isdigit() else self.fleet.number_for_name(str(key))
            if number not in numbers or len(pose) != 3:
                raise ValueError("~start_poses: %r must be one of ~bots with [x, y, heading_deg]" % key)
            x, y, heading_deg = (float(v) for v in pose)      # the config file's unit
            self.world.add_bot(number, x, y, math.radians(heading_deg))
            placed.append(number)
        self.world.place_bots([n for n in numbers if n not in placed], source=map_path)
        for number, profile in parse_driving(settings.driving or {}, numbers,
                                             self.fleet.number_for_name).items():
            self.world.set_driving(number, profile)
        self.map_path = map_path

        self.lock = threading.Lock()
        self.answered = threading.Condition(self.lock)
        self.wheels_stamp = {n: -1.0 for n in numbers}   # stamp of the last wheels_cmd per bot
        self.responsive = {n: False for n in numbers}    # has answered a car_cmd (lockstep waits on it)
        self.truth_done = -1.0                            # latest truth stamp the towers have processed
        self.truth_sent = -1.0
        self.towers_responsive = False
        self.server_lag = ServerLag(settings.server_max_lag, settings.server_bot_timeout)
        self.server_responsive = False
        if self.lockstep:
            rospy.Subscriber("/sim/ground_truth_done", Time, self.on_truth_done, queue_size=5, tcp_nodelay=True)
            if settings.server_max_lag > 0.0:
                rospy.Subscriber(topics.SIMPLE_LOC_BOTS, Float64MultiArray, self.on_server_pose,
                                 queue_size=50, tcp_nodelay=True)
        self.scheduled = []                              # injections waiting for their sim time
        self.clock_pub = rospy.Publisher(topics.CLOCK, Clock, queue_size=10)
        self.truth_pub = rospy.Publisher(topics.SIM_GROUND_TRUTH, SimGroundTruth, queue_size=5)
        self.marker_pub = rospy.Publisher(topics.SIM_MARKERS, MarkerArray, queue_size=2)
        self.cmd_pubs, self.event_pubs = {}, {}
        for n in numbers:
            veh = self.veh_name(n)
            self.cmd_pubs[n] = rospy.Publisher(topics.lane_controller_car_cmd(veh), Twist2DStamped,
                                               queue_size=5)
            self.event_pubs[n] = {e: rospy.Publisher("/%s/%s" % (veh, t), BoolStamped, queue_size=5)
                                  for e, t in EVENT_TOPICS.items()}
            if self.bot_nodes:
                rospy.Subscriber(topics.wheels_cmd(veh), WheelsCmdStamped,
                                 self.on_wheels, callback_args=n, queue_size=5, tcp_nodelay=True)
                rospy.Subscriber(topics.fsm_node_mode(veh), FSMState, self.on_mode, callback_args=n,
                                 queue_size=5)
        self.in_process = {}
        if self.bot_side == "in_process":
            self.start_in_process_bot_sides(numbers)
        rospy.Service(topics.SIM_INJECT_FAULT, InjectFault, self.on_inject)
        self._logged_faults = self._logged_collisions = 0
        if self.bot_nodes and settings.start_lane_following:
            for n in numbers:
                threading.Thread(target=self.start_lane_following, args=(n,), daemon=True).start()
        rospy.loginfo("city_sim: %d bots %s on %s, seed %d, rtf %s, %s bot side", len(numbers),
                      [self.veh_name(n) for n in numbers], map_path, self.world.seed,
                      self.rtf if self.rtf > 0 else "max", {"nodes": "ROS nodes", "in_process": "in-process",
                                                            "internal": "internal"}[self.bot_side])

    # ---- inputs ------------------------------------------------------------------------
    def on_wheels(self, msg, number):
        if not (math.isfinite(msg.vel_left) and math.isfinite(msg.vel_right)):
            rospy.logwarn_throttle(5.0, "city_sim: non-finite wheels_cmd for %s dropped" % self.veh_name(number))
            return
        with self.answered:
            self.world.set_wheels(number, msg.vel_left, msg.vel_right)
            self.wheels_stamp[number] = max(self.wheels_stamp[number], msg.header.stamp.to_sec())
            self.responsive[number] = True
            self.answered.notify_all()

    def on_truth_done(self, msg):
        with self.answered:
            self.truth_done = max(self.truth_done, msg.data.to_sec())
            self.towers_responsive = True
            self.answered.notify_all()

    def wait_for_towers(self):
        """Lockstep with the simulated watchtowers: the previous truth is processed before the next
        goes out, so detections keep their 0.15-0.25 s latency however fast the sim runs."""
        deadline = time.monotonic() + self.tower_lockstep_timeout
        with self.answered:
            while self.towers_responsive and self.truth_done < self.truth_sent - 1e-6:
                remaining = deadline - time.monotonic()
                if remaining <= 0.0:
                    self.towers_responsive = False      # until its next answer
                    return
                self.answered.wait(remaining)

    def on_server_pose(self, msg):
        if len(msg.data) >= 6:
            with self.answered:
                if self.server_lag.on_pose(int(msg.data[0]), msg.data[4] + msg.data[5] * 1e-9,
                                           time.monotonic()):
                    self.server_responsive = True
                    self.answered.notify_all()

    def wait_for_server(self, now):
        """Lockstep with the lab server: time runs on only while simple_localization's newest
        pose of every bot it still localizes is at most server_max_lag old (sim.server_lag).
        As fast as possible would otherwise outrun a loaded server (at 12x its poses came
        seconds late: false OUT_OF_SIGHT, missed detections). A server that gives no newer pose
        for server_lockstep_timeout (no server) is not waited for until its next pose."""
        deadline = time.monotonic() + self.settings.server_lockstep_timeout
        with self.answered:
            while self.server_responsive and self.server_lag.lagging(now, time.monotonic()):
                remaining = deadline - time.monotonic()
                if remaining <= 0.0:
                    self.server_responsive = False
                    return
                # Woken by a pose, or soon enough to notice a bot that is no longer seen.
                self.answered.wait(min(remaining, WAIT_SLICE_S))

    def on_mode(self, msg, number):
        with self.lock:
            self.world.set_fsm_state(number, msg.state)

    def on_inject(self, request):
        number_of = self.fleet.number_for_name
        number = int(request.bot) if request.bot.isdigit() else number_of(request.bot)
        other = None
        if request.other_bot:
            other = int(request.other_bot) if request.other_bot.isdigit() else number_of(request.other_bot)
            if other is None:
                return InjectFaultResponse(False, "other_bot %r is not a bot name" % request.other_bot)
        if number is None:
            return InjectFaultResponse(False, "bot %r is not a bot name" % request.bot)
        at = request.at.to_sec()
        with self.answered:
            if at > self.world.now:
                # Applied by the physics loop at exactly that sim time, however long this call
                # took in wall time: a seeded run stays the same at any rtf.
                order = {"kind": request.kind, "number": number, "other": other, "at": at}
                self.scheduled.append(order)
                deadline = time.monotonic() + INJECT_WAIT_S
                while "result" not in order and not rospy.is_shutdown() and time.monotonic() < deadline:
                    self.answered.wait(0.1)
                if "result" not in order:
                    self.scheduled.remove(order)
                    return InjectFaultResponse(False, "sim time did not reach %.2f s" % at)
                success, message = order["result"]
            else:
                if request.at.to_sec() > 0.0:
                    rospy.logwarn("city_sim: inject %s asked for t=%.2f arrived at t=%.2f: applied late",
                                  request.kind, at, self.world.now)
                success, message = self.world.inject_fault(request.kind, number, other)
        (rospy.loginfo if success else rospy.logwarn)("city_sim: inject %s: %s", request.kind, message)
        return InjectFaultResponse(success, message)

    def apply_scheduled(self):
        """Faults whose sim time has come (caller holds the lock)."""
        for order in [o for o in self.scheduled if o["at"] <= self.world.now + 1e-9]:
            order["result"] = self.world.inject_fault(order["kind"], order["number"], order["other"])
            self.scheduled.remove(order)
            self.answered.notify_all()

    # ---- in-process bot side ---------------------------------------------------------
    def start_in_process_bot_sides(self, numbers):
        """Every bot's FSM, car_cmd_switch and kinematics cores in this process, with the topics and
        services the lab uses of a bot (sim.bot_side)."""
        fsm_config, switch_config, options, kinematics = load_bot_side_config(self.settings)
        now = self.world.now
        own_events = set(EVENT_TOPICS.values())
        own_sources = {LANE_CONTROLLER_TOPIC}
        self.mode_pubs = {}
        for n in numbers:
            veh = self.veh_name(n)
            side = InProcessBotSide(fsm_config, switch_config, kinematics, options.stop_on_recovery_entry,
                                    options.recovery_timeout, options.stop_on_unmapped)
            self.in_process[n] = side
            self.mode_pubs[n] = [rospy.Publisher("/%s/%s" % (veh, topic), FSMState, queue_size=5, latch=True)
                                 for topic in ("fsm_node/mode", "fsm_mode")]
            for topic in side.event_topics():
                if topic not in own_events:
                    rospy.Subscriber("/%s/%s" % (veh, topic), BoolStamped, self.on_bot_event,
                                     callback_args=(n, topic), queue_size=10)
            for source, topic in side.source_topics().items():
                if topic not in own_sources:
                    rospy.Subscriber("/%s/%s" % (veh, topic), Twist2DStamped, self.on_bot_command,
                                     callback_args=(n, source), queue_size=10, tcp_nodelay=True)
            rospy.Service("/%s/fsm_node/set_state" % veh, SetFSMState,
                          lambda request, number=n: self.on_set_state(number, request))
            with self.lock:
                self.apply_bot_side(n, side.start(now), rospy.Time.from_sec(now))
            if self.settings.start_lane_following:
                with self.lock:
                    self.apply_bot_side(n, side.set_state("LANE_FOLLOWING", now), rospy.Time.from_sec(now))

    def apply_bot_side(self, number, output, stamp):
        """An in-process bot side's output: the FSM modes it entered, the wheels it commands
        (caller holds self.lock)."""
        side = self.in_process[number]
        for state in output.states:
            self.world.set_fsm_state(number, state)
            mode = FSMState(state=state)
            mode.header.stamp = stamp
            for pub in self.mode_pubs[number]:
                pub.publish(mode)
        for warning in side.warnings:
            rospy.logwarn("city_sim: %s car_cmd_switch: %s", self.veh_name(number), warning)
        side.warnings.clear()
        if output.wheels is not None:
            self.world.set_wheels(number, *output.wheels)

    def on_bot_event(self, msg, args):
        number, topic = args
        with self.lock:
            self.apply_bot_side(number, self.in_process[number].on_event(topic, msg.data, self.world.now),
                                msg.header.stamp)

    def on_bot_command(self, msg, args):
        number, source = args
        if not (math.isfinite(msg.v) and math.isfinite(msg.omega)):
            rospy.logwarn_throttle(5.0, "city_sim: non-finite car_cmd for %s dropped" % self.veh_name(number))
            return
        with self.lock:
            self.apply_bot_side(number, self.in_process[number].on_command(source, msg.v, msg.omega,
                                                                           self.world.now), msg.header.stamp)

    def on_set_state(self, number, request):
        with self.lock:
            try:
                output = self.in_process[number].set_state(request.state, self.world.now)
            except ValueError as err:
                rospy.logwarn("city_sim: %s fsm set_state refused: %s", self.veh_name(number), err)
                raise rospy.ServiceException(str(err))
            self.apply_bot_side(number, output, rospy.Time.from_sec(self.world.now))
        return SetFSMStateResponse()

    def step_in_process_bot_sides(self, outputs, stamp):
        """The simulated lane controller and FSM events of a control tick, and the switch watchdog,
        straight into the in-process bot sides (caller holds self.lock)."""
        now = self.world.now
        for out in outputs:
            side = self.in_process[out.bot_number]
            for event in out.events:
                self.apply_bot_side(out.bot_number, side.on_event(EVENT_TOPICS[event], True, now), stamp)
            if out.car_cmd is not None:
                self.apply_bot_side(out.bot_number, side.on_command(side.source_of(LANE_CONTROLLER_TOPIC),
                                                                    out.car_cmd[0], out.car_cmd[1], now), stamp)
        for number, side in self.in_process.items():
            self.apply_bot_side(number, side.watchdog(now), stamp)

    def start_lane_following(self, number):
        """The FSM starts in NORMAL_JOYSTICK_CONTROL: force LANE_FOLLOWING once through ~set_state."""
        name = topics.fsm_set_state(self.veh_name(number))
        while not rospy.is_shutdown():
            try:
                rospy.wait_for_service(name, timeout=1.0)
                rospy.ServiceProxy(name, SetFSMState)("LANE_FOLLOWING")
                rospy.loginfo("city_sim: %s set to LANE_FOLLOWING", self.veh_name(number))
                return
            except (rospy.ROSException, rospy.ServiceException):
                continue

    # ---- loop --------------------------------------------------------------------------
    def hold_clock_until_bots_ready(self):
        """Keep time still (but ticking out /clock) until every bot's FSM is in LANE_FOLLOWING,
        so a fast run does not race ahead of bot-side nodes that are still starting."""
        deadline, waiting = time.monotonic() + self.wait_for_bots, []
        while not rospy.is_shutdown() and time.monotonic() < deadline:
            self.publish_clock()
            with self.lock:
                waiting = [b.veh for b in self.world.bots.values() if b.fsm_state != "LANE_FOLLOWING"]
            if not waiting:
                rospy.loginfo("city_sim: every bot is in LANE_FOLLOWING, time runs")
                return
            time.sleep(0.05)
        rospy.logwarn("city_sim: starting although %s did not reach LANE_FOLLOWING within %.0f s",
                      waiting, self.wait_for_bots)

    def hold_clock_until_started(self):
        """Keep time at its start (ticking out /clock) until the ROS parameter `~start_param`
        is true: a referee that needs its nodes up before time runs (sim_lab_session) gets a run
        whose sim time does not depend on how long the lab took to start. Runs anyway after
        `~start_timeout` wall s."""
        deadline = time.monotonic() + self.start_timeout
        while not rospy.is_shutdown() and time.monotonic() < deadline:
            self.publish_clock()
            if rospy.get_param(self.start_param, False):
                rospy.loginfo("city_sim: %s is set, time runs", self.start_param)
                return
            time.sleep(0.05)
        rospy.logwarn("city_sim: starting although %s was not set within %.0f s", self.start_param,
                      self.start_timeout)

    def run(self):
        if self.bot_nodes and self.wait_for_bots > 0.0:
            self.hold_clock_until_bots_ready()
        if self.start_param:
            self.hold_clock_until_started()
        wall_start, sim_start, steps = time.monotonic(), self.world.now, 0
        self.publish_clock()
        while not rospy.is_shutdown():
            with self.lock:
                self.apply_scheduled()
                self.world.step(self.dt)
                steps += 1
                outputs = self.world.control(self.dt * self.control_every) if steps % self.control_every == 0 else []
                stamp = rospy.Time.from_sec(self.world.now)
                if self.in_process and outputs:
                    self.step_in_process_bot_sides(outputs, stamp)
            if steps % self.clock_every == 0:
                self.publish_clock()
            sent = [] if self.in_process else self.publish_control(outputs, stamp)
            if steps % self.truth_every == 0:
                if self.lockstep:
                    self.wait_for_towers()
                    if self.settings.server_max_lag > 0.0:
                        self.wait_for_server(stamp.to_sec())
                self.publish_truth(stamp)
                self.truth_sent = stamp.to_sec()
            if steps % self.marker_every == 0:
                self.publish_markers(stamp, with_lanes=steps % (self.marker_every * 10) == self.marker_every)
            self.log_news()
            if self.lockstep and sent:
                self.wait_for_wheels(sent, stamp.to_sec())
            elapsed = self.world.now - sim_start
            if self.rtf > 0.0:
                delay = wall_start + elapsed / self.rtf - time.monotonic()
                if delay > 0.0:
                    time.sleep(delay)
            if self.duration > 0.0 and elapsed >= self.duration - 1e-9:
                wall = time.monotonic() - wall_start
                rospy.loginfo("city_sim: %.1f sim s in %.2f wall s: %.2f sim s per wall s with %d bots",
                              elapsed, wall, elapsed / max(wall, 1e-9), len(self.world.bots))
                rospy.signal_shutdown("duration reached")

    def wait_for_wheels(self, sent, stamp):
        """Lockstep: let the bot-side nodes answer this car_cmd before time runs on."""
        deadline = time.monotonic() + self.lockstep_timeout
        with self.answered:
            while True:
                waiting = [n for n in sent if self.responsive[n] and self.wheels_stamp[n] < stamp - 1e-6]
                remaining = deadline - time.monotonic()
                if not waiting:
                    return
                if remaining <= 0.0:
                    for n in waiting:
                        self.responsive[n] = False   # until its next wheels_cmd
                    return
                self.answered.wait(remaining)

    # ---- outputs -----------------------------------------------------------------------
    def publish_clock(self):
        self.clock_pub.publish(Clock(clock=rospy.Time.from_sec(self.world.now)))

    def publish_control(self, outputs, stamp):
        sent = []
        for out in outputs:
            for event in out.events:
                msg = BoolStamped(data=True)
                msg.header.stamp = stamp
                self.event_pubs[out.bot_number][event].publish(msg)
                rospy.logdebug("city_sim: %s %s", self.veh_name(out.bot_number), event)
            if out.car_cmd is not None:
                cmd = Twist2DStamped(v=out.car_cmd[0], omega=out.car_cmd[1])
                cmd.header.stamp = stamp
                self.cmd_pubs[out.bot_number].publish(cmd)
                sent.append(out.bot_number)
        return sent

    def publish_truth(self, stamp):
        with self.lock:
            truths = self.world.truths()
        msg = SimGroundTruth()
        msg.header.stamp, msg.header.frame_id = stamp, "map"
        for t in truths:
            bot = SimBotTruth(veh=t.veh, bot_number=t.bot_number, x=t.x, y=t.y, theta=t.theta, v=t.v,
                              omega=t.omega, tile_i=t.tile_i, tile_j=t.tile_j, tile_kind=t.tile_kind,
                              on_road=t.on_road, lane_error=t.lane_error, in_lane=t.in_lane,
                              in_collision=t.in_collision, fsm_state=t.fsm_state, fault=t.fault)
            if t.fault:
                bot.fault_since = rospy.Time.from_sec(t.fault_since)
            msg.bots.append(bot)
        self.truth_pub.publish(msg)
        self.last_truths = truths

    def publish_markers(self, stamp, with_lanes):
        """/sim/markers, built only while someone listens (rviz; not latched, the lanes come
        again every tenth time)."""
        if not self.marker_pub.get_num_connections():
            return
        truths = getattr(self, "last_truths", None) or self.world.truths()
        specs = [spec for t in truths for spec in viz.sim_bot_markers(t)]
        if with_lanes:
            specs.append(viz.sim_lane_marker(self.world.graph.segments))
        self.marker_pub.publish(marker_array(specs, "map", stamp))

    def log_news(self):
        with self.lock:
            faults = self.world.fault_log[self._logged_faults:]
            collisions = self.world.collisions[self._logged_collisions:]
            self._logged_faults += len(faults)
            self._logged_collisions += len(collisions)
        for when, number, kind, detail in faults:
            rospy.loginfo("city_sim: t=%.2f %s fault %s %s", when, self.veh_name(number), kind, detail)
        for when, a, b in collisions:
            rospy.loginfo("city_sim: t=%.2f collision %s / %s", when, self.veh_name(a), self.veh_name(b))


def load_bot_side_config(settings):
    """(FSM config, switch config, switch options, kinematics params) of the in-process bot side,
    from the files the bot-side nodes load (~fsm_config_file, ~car_cmd_switch_file, ~kinematics_file)."""
    for name in ("fsm_config_file", "car_cmd_switch_file", "kinematics_file"):
        if not getattr(settings, name):
            raise ValueError("~%s is not set (bot_side in_process needs it)" % name)
    return load_bot_side_files(settings.fsm_config_file, settings.car_cmd_switch_file, settings.kinematics_file)


def main():
    profile_threads("city_sim")
    rospy.init_node("city_sim")
    try:
        sim = CitySim()
    except (ValueError, KeyError, TagMappingError) as err:   # ParamError, the map's, bot and fleet files' errors
        rospy.logfatal("city_sim: bad configuration: %s", err)
        raise SystemExit(1)
    sim.run()

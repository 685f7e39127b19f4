"""rescue_agent_node (/rescue/rescue_agents/<veh>): drives one distressed bot back
into its lane (report §III-E) while the rescue centre says it is in rescue.

Input: /<veh>/autobot_info (BotStatus from the centre: pose, distress class, in_rescue);
/rescue/status (BotStatusArray: where the other bots are, obstacles of the closed loop).
Outputs: /<veh>/lane_recovery_node/car_cmd (Twist2DStamped),
/rescue/rescue_agents/<veh>/rescueDone and rescueStopped (BoolStamped, data True),
/rescue/rescue_agents/<veh>/desired_pose (Pose2DStamped, map frame, theta rad; for rviz).
Parameters (config/rescue_agent.yaml): ~bot_number, ~distressed_veh (default autobotNN),
~map_file, ~tick_rate, ~rescue/* (mode, loop timing, tolerances, safety), ~controller/*
(Table I, faithful_2019 mode), ~closed_loop/* (closed_loop mode: hand-over, speeds, planner).
The loop is city_rescue.rescue.rescue_agent_logic; every wait is on ROS time. In closed_loop
mode every tick sends a command (the timer rate is the command rate).
RescueAgent is also what the centre hosts for every bot with `agent_mode: in_process`
(same topics and parameters, fed the statuses directly and ticked by one shared timer).
"""
import math
import os
import sys
import threading
import time
from dataclasses import dataclass

import rospy
from std_msgs.msg import Header

from city_rescue.common import naming, validate
from city_rescue.common.city_map import CityMap, MapError
from city_rescue.common.watchtowers import WatchtowerConfigError, load_watchtowers
from city_rescue.msg import BoolStamped, BotStatus, BotStatusArray, Pose2DStamped, Twist2DStamped
from city_rescue.rescue import closed_loop
from city_rescue.rescue.rescue_agent_logic import DONE, AgentConfig, BotView, RescueAgentLogic
from city_rescue.rescue.others_motion import OthersMotion
from city_rescue.rescue.stuck_controller import StuckController
from city_rescue.common import topics
from city_rescue.common.params import field_names, from_dict
from city_rescue.ros.params import private_params
from city_rescue.ros.conversions import status_pose

PARENT_CHECK_PERIOD = 0.5      # s
COMMAND_QUEUE = 5              # car_cmd publisher queue (the centre's shares it in process)
AGENTS_NS = "/rescue/rescue_agents"


class RescueAgent:
    """One bot's agent. As a node: its own subscribers and timer; hosted in the centre
    (`standalone` False): the host calls on_status, on_all_status and on_tick, and `report`
    (outcome) hands the centre the end of a rescue directly, besides rescueDone/rescueStopped
    (the centre's connection to its own topic opens only after the agent starts, and a
    rescue ended before it would never be released)."""

    def __init__(self, veh, logic, tick_rate, trigger_param="~trigger_rescue", standalone=True,
                 report=None):
        self.veh = veh
        self.logic = logic
        self.trigger_param = trigger_param
        self.report = report
        self.lock = threading.Lock()
        self.cmd_pub = rospy.Publisher(topics.recovery_car_cmd(veh), Twist2DStamped,
                                       queue_size=COMMAND_QUEUE)
        self.done_pub = rospy.Publisher(topics.rescue_done(veh), BoolStamped, queue_size=2)
        self.stopped_pub = rospy.Publisher(topics.rescue_stopped(veh), BoolStamped, queue_size=2)
        self.desired_pub = rospy.Publisher("%s/%s/desired_pose" % (AGENTS_NS, veh), Pose2DStamped,
                                           queue_size=2, latch=True)
        self.published_desired = None
        self.others = ()
        self.others_motion = OthersMotion()   # the other bots' velocities, for the closed loop's guard
        self.timer = None
        if standalone:
            rospy.Subscriber(topics.autobot_info(veh), BotStatus, self.on_status, queue_size=5)
            rospy.Subscriber(topics.RESCUE_STATUS, BotStatusArray, self.on_all_status, queue_size=2)
            self.timer = rospy.Timer(rospy.Duration(1.0 / tick_rate), self.on_tick)

    def close(self):
        """Hosted agents: unregister the publishers (the caller has stopped the bot)."""
        for publisher in (self.cmd_pub, self.done_pub, self.stopped_pub, self.desired_pub):
            publisher.unregister()

    def on_status(self, msg):
        if msg.veh and msg.veh != self.veh:
            rospy.logwarn_throttle(10.0, "rescue_agent %s: ignoring a status record of %s"
                                   % (self.veh, msg.veh))
            return
        view = BotView(monitored=msg.monitored, in_rescue=msg.in_rescue,
                       distress_class=msg.distress_class, rescue_since=msg.rescue_since.to_sec())
        if msg.pose_valid:
            view.pose = status_pose(msg)
        with self.lock:
            previous = self.logic.view
            view.pose_received = previous.pose_received \
                if view.pose is not None and previous.pose is not None \
                and view.pose.stamp == previous.pose.stamp else rospy.Time.now().to_sec()
            view.others = self.others
            self.logic.update(view)

    def on_all_status(self, msg):
        seen = [b for b in msg.bots if b.veh != self.veh and b.pose_valid and math.isfinite(b.x) and
                math.isfinite(b.y) and math.isfinite(b.heading_deg)]
        for b in seen:
            self.others_motion.update(b.veh, b.header.stamp.to_sec(), b.x, b.y, math.radians(b.heading_deg))
        self.others_motion.forget({b.veh for b in seen})
        others = tuple(self.others_motion.pose(b.veh) for b in seen)
        with self.lock:
            self.others = others
            self.logic.view.others = others

    def on_tick(self, _event):
        now = rospy.Time.now()
        with self.lock:
            step = self.logic.step(now.to_sec())
        if step.note:
            rospy.loginfo("rescue_agent %s: %s", self.veh, step.note)
        if step.command is not None:
            self.send(step.command, now)
        self.publish_desired_pose(now)
        if step.outcome is not None:
            self.finish(step.outcome, now)

    def send(self, command, stamp):
        self.cmd_pub.publish(Twist2DStamped(header=Header(stamp=stamp), v=command[0],
                                            omega=command[1]))

    def publish_desired_pose(self, stamp):
        desired = self.logic.desired_pose
        if desired is None or desired == self.published_desired:
            return
        self.published_desired = desired
        self.desired_pub.publish(Pose2DStamped(header=Header(stamp=stamp, frame_id="map"),
                                               x=desired.x, y=desired.y, theta=desired.heading_rad))

    def finish(self, outcome, stamp):
        """Clear the manual trigger (as 2019) before telling the centre, so it cannot re-fire."""
        rospy.set_param(self.trigger_param, False)
        publisher = self.done_pub if outcome == DONE else self.stopped_pub
        publisher.publish(BoolStamped(header=Header(stamp=stamp), data=True))
        rospy.loginfo("rescue_agent %s: rescue %s, reported on %s", self.veh, outcome,
                      publisher.resolved_name)
        if self.report is not None:
            self.report(outcome)

    def shutdown(self):
        if self.logic.active:
            self.send((0.0, 0.0), rospy.Time.now())


@dataclass(frozen=True)
class AgentStart:
    """What the agent's starter (the centre or launch/rescue_agent.launch) sets beside
    config/rescue_agent.yaml (rescue_agent_logic.AgentConfig)."""
    bot_number: int = -1
    distressed_veh: str = ""             # empty: autobotNN of bot_number
    map_file: str = ""
    watchtowers_file: str = ""           # the lab's towers: closed-loop paths stay in their view
                                         # (empty: coverage unknown, no constraint)
    trigger_rescue: bool = False         # 2019 manual trigger, read and reset while running


def load_config():
    start, config = private_params(AgentStart, AgentConfig)
    if start.bot_number < 0 or not start.map_file:
        raise KeyError("~bot_number" if start.bot_number < 0 else "~map_file")
    bot = validate.bot_number(start.bot_number, "~bot_number")
    veh = start.distressed_veh or naming.veh_name(bot)
    city_map = CityMap.load(start.map_file)
    return (veh, city_map, start.map_file, config.rescue, config.controller, config.closed_loop,
            config.tick_rate, load_towers(start.watchtowers_file))


def load_towers(path):
    """The WatchtowerConfig of `path`, None for an empty path (WatchtowerConfigError names the file)."""
    return load_watchtowers(path) if path else None


def config_from(values, source, city_map=None, towers_loader=None):
    """An agent's configuration from its parameter namespace (a dict), as load_config; city_map:
    reuse a loaded map (hosted agents share the centre's); towers_loader: path -> towers, e.g. one
    that loads each file once (hosted agents then share the towers and their planner's coverage
    grid). KeyError / ValueError name the problem."""
    start_keys = field_names(AgentStart)
    start = from_dict(AgentStart, {k: v for k, v in values.items() if k in start_keys}, source)
    config = from_dict(AgentConfig, {k: v for k, v in values.items() if k not in start_keys},
                       source, ignore=("config_file",))
    if start.bot_number < 0 or not start.map_file:
        raise KeyError("bot_number" if start.bot_number < 0 else "map_file")
    bot = validate.bot_number(start.bot_number, "bot_number")
    veh = start.distressed_veh or naming.veh_name(bot)
    if city_map is None:
        city_map = CityMap.load(start.map_file)
    return (veh, city_map, start.map_file, config.rescue, config.controller, config.closed_loop,
            config.tick_rate, (towers_loader or load_towers)(start.watchtowers_file))


def exit_with_parent(parent):
    """An agent outlives nothing: when the process that started it (the rescue centre, or
    roslaunch) dies, its bot gets a zero (on_shutdown) and the agent ends; a respawned
    centre starts its own."""
    while not rospy.is_shutdown():
        time.sleep(PARENT_CHECK_PERIOD)     # wall time: the sim clock may be gone too
        if os.getppid() != parent:
            rospy.logwarn("rescue_agent: the process that started me (pid %d) is gone: exiting", parent)
            rospy.signal_shutdown("parent process gone")


def make_logic(city_map, params, controller, closed_loop_params, towers=None):
    closed = closed_loop.ClosedLoopController(city_map, closed_loop_params, towers) \
        if params.mode == "closed_loop" else None
    return RescueAgentLogic(city_map, params, StuckController(controller), closed)


def main():
    parent = os.getppid()
    rospy.init_node("rescue_agent")
    try:
        veh, city_map, map_file, params, controller, closed_loop_params, tick_rate, towers = load_config()
    except KeyError as err:
        rospy.logfatal("rescue_agent: refusing to start: parameter %s is not set", err)
        sys.exit(1)
    except (ValueError, TypeError, MapError, WatchtowerConfigError, validate.Rejected) as err:
        rospy.logfatal("rescue_agent: refusing to start: %s", err)
        sys.exit(1)
    agent = RescueAgent(veh, make_logic(city_map, params, controller, closed_loop_params, towers), tick_rate)
    rospy.on_shutdown(agent.shutdown)
    threading.Thread(target=exit_with_parent, args=(parent,), daemon=True).start()
    rospy.loginfo("rescue_agent: ready for %s (map %s, %s, %s)", veh, map_file, params,
                  closed_loop_params if params.mode == "closed_loop" else controller)
    rospy.spin()

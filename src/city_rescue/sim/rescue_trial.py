"""One rescue agent against one simulated bot, in process: the agent's loop in isolation.

No ROS, no centre: the bot is put in distress at a pose, the agent logic gets the
bot's poses the way the lab delivers them (at a tower frame rate, each one stamped
with its image time and arriving `latency` later, with noise), its commands move a
BotBody (the simulator's plant, map walls included), and the lane graph (the
simulator's own, independent of the agent's city map) judges the hand-over. Other
bots stand still where given: touching one is a collision. Used by the pytest tests
of both modes (the whole lab in process, for benchmarks: sim.rescue_lab).
"""
import math
import random
from dataclasses import dataclass, field

from city_rescue.common.angles import wrap_angle
from city_rescue.duckiebot.kinematics import KinematicsParams, inverse
from city_rescue.rescue import distress
from city_rescue.rescue.rescue_agent_logic import DONE, BotView
from city_rescue.sim.bot import BotBody, boxes_overlap, footprint_corners
from city_rescue.common.pose import Pose2D


@dataclass
class TrialParams:
    tick: float = 0.05                  # s, agent timer
    physics_dt: float = 0.01            # s
    pose_rate: float = 15.0             # Hz of poses (one tower)
    latency: tuple = (0.15, 0.25)       # s from image time to the agent, drawn per pose
    position_noise: float = 0.01        # m std
    heading_noise_deg: float = 2.0      # deg std
    max_time: float = 60.0              # s
    in_lane_distance: float = 0.115     # m, the simulator's truth in_lane
    in_lane_heading_deg: float = 30.0
    kinematics: KinematicsParams = field(default_factory=KinematicsParams)


@dataclass
class TrialResult:
    outcome: str            # done, stopped, failed, timeout
    success: bool           # done and in lane by the simulator's lane graph
    time_s: float           # rescue start to outcome
    commands: int
    collisions: int
    left_map: bool          # a command would have pushed the footprint out of the map
    final_pose: tuple       # (x, y, heading_deg)
    lane_error: tuple       # (d m, phi deg) to the simulator's nearest lane at the end


def run_trial(logic, graph, start, others=(), distress_class=distress.OUT_OF_LANE, seed=0,
              params=None):
    """Rescue a bot standing at start = (x, y, heading_deg); returns a TrialResult."""
    p = params or TrialParams()
    rng = random.Random(seed)
    body = BotBody(start[0], start[1], math.radians(start[2]))
    width, height = graph.width * graph.tile_size, graph.height * graph.tile_size
    other_boxes = [footprint_corners(o[0], o[1], math.radians(o[2])) for o in others]
    view = BotView(monitored=True, in_rescue=True, distress_class=distress_class,
                   rescue_since=0.0, others=tuple((o[0], o[1]) for o in others))
    in_flight = []                 # (arrival, stamp, pose)
    now, next_frame, next_tick = 0.0, 0.0, 0.0
    commands = collisions = 0
    touching = left_map = False
    outcome = "timeout"
    while now < p.max_time:
        if now >= next_frame - 1e-9:
            pose = Pose2D(body.x + rng.gauss(0.0, p.position_noise),
                          body.y + rng.gauss(0.0, p.position_noise),
                          body.theta + math.radians(rng.gauss(0.0, p.heading_noise_deg)), now)
            in_flight.append((now + rng.uniform(*p.latency), now, pose))
            next_frame += 1.0 / p.pose_rate
        arrived = [f for f in in_flight if f[0] <= now + 1e-9]
        if arrived:
            newest = max(arrived, key=lambda f: f[1])
            if view.pose is None or newest[1] > view.pose.stamp:
                view.pose, view.pose_received = newest[2], now
            in_flight = [f for f in in_flight if f[0] > now + 1e-9]
        if now >= next_tick - 1e-9:
            next_tick += p.tick
            logic.update(view)
            step = logic.step(now)
            if step.command is not None:
                commands += step.command != (0.0, 0.0)
                body.command(*inverse(step.command[0], step.command[1], p.kinematics))
            if step.outcome is not None:
                outcome = step.outcome
                break
        body.update_wheels(p.physics_dt)
        x, y, theta = body.predict(p.physics_dt)
        corners = footprint_corners(x, y, theta)
        if any(not (0.0 <= cx <= width and 0.0 <= cy <= height) for cx, cy in corners):
            left_map = True
        elif any(boxes_overlap(corners, box) for box in other_boxes):
            collisions += not touching
            touching = True
        else:
            touching = False
            body.place(x, y, theta)
        now += p.physics_dt
    d, phi = _lane_error(graph, body)
    success = outcome == DONE and d is not None and abs(d) < p.in_lane_distance and \
        abs(phi) < p.in_lane_heading_deg
    return TrialResult(outcome, success, now, commands, collisions, left_map,
                       (body.x, body.y, math.degrees(body.theta)),
                       (d, phi))


def _lane_error(graph, body):
    seg, proj = graph.nearest_lane(body.x, body.y, body.theta)
    if seg is None or not graph.on_road(body.x, body.y):
        return None, None
    return proj.d, math.degrees(abs(wrap_angle(body.theta - proj.heading)))

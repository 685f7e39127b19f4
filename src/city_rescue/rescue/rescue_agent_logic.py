"""The rescue agent's loop (report §III-E) as a non-blocking state machine.

The 2019 agent slept inside its loop; here the node calls step(now) on a fast
timer and the machine keeps its own deadlines, so every wait is on ROS time and
the node stays responsive (monitoring switched off, stale poses, time limit).

Two modes (`mode`):

- `faithful_2019`: stop first; then repeatedly compute a PI command toward the map's
  ideal pose, hold it `command_time`, stop for `stop_time`; after
  `commands_per_check` commands check whether the bot is ready for lane
  following. Special cases as 2019: no desired pose -> `no_pose_fallback`
  (`reverse`: 2019, reverse straight and retry; `nearest_lane`: steer to the
  nearest lane point anywhere on the map); drove into an intersection -> stop,
  finish if ready, else treat it as STUCK_IN_INTERSECTION.
- `closed_loop`: a command on every tick from the latest pose predicted to now
  with the commands already sent (pose_prediction), toward a planned path onto
  the lane (closed_loop.ClosedLoopController); done when the measured and the
  predicted pose are both in lane and aligned.

Safety in both: a stale pose stops the bot until poses come back (no new pose for
`pose_timeout`, or a pose older than `max_pose_age` since its image; each mode
has its own pair); a rescue longer than `max_rescue_time` stops the bot and ends
as FAILED.
"""
import math
from dataclasses import dataclass, field
from typing import Optional, Tuple

from city_rescue.common.angles import wrap_angle
from city_rescue.common.pose import Pose2D
from city_rescue.common.params import from_dict, param
from city_rescue.rescue import distress
from city_rescue.rescue.closed_loop import ClosedLoopParams
from city_rescue.rescue.pose_prediction import CommandHistory
from city_rescue.rescue.stuck_controller import StuckControllerParams

DONE = "done"          # ready for lane following: rescueDone
STOPPED = "stopped"    # monitoring removed or rescue cancelled: rescueStopped
FAILED = "failed"      # time limit reached, bot left stopped: rescueStopped

STOP = (0.0, 0.0)

_IDLE, _SETTLE, _COMPUTE, _HOLD, _PAUSE, _WAIT_POSE, _DRIVE = (
    "idle", "settle", "compute", "hold", "pause", "wait_pose", "drive")

MODES = ("faithful_2019", "closed_loop")
FALLBACKS = ("reverse", "nearest_lane")


@dataclass
class RescueAgentParams:
    command_time: float = param(0.3, low=0.0, low_open=True)   # s a command is held
    stop_time: float = param(1.0, low=0.0)              # s stopped between commands
    commands_per_check: int = param(3, low=1)
    position_tolerance_tiles: float = param(0.25, low=0.0)   # of the tile size (0.14625 m on the lab map)
    heading_tolerance_deg: float = param(30.0, low=0.0)
    initial_stop_time: float = param(0.0, low=0.0)      # s stopped before the first command (2019 demo: 3)
    pose_timeout: float = param(0.4, low=0.0, low_open=True)   # s without a new pose: stop the bot
                                                               # (stop budget 0.5 s)
    max_pose_age: float = param(1.0, low=0.0, low_open=True)   # s since its image stamp: an older
                                                               # pose stops the bot
    max_rescue_time: float = param(60.0, low=0.0, low_open=True)   # s; then stop and report failure
    everything_ok: bool = False         # debug: always ready for lane following (2019 everythingOK)
    mode: str = param("closed_loop", choices=MODES)    # README "Rescue agent": measured
    no_pose_fallback: str = param("reverse", choices=FALLBACKS)   # faithful loop without a desired
                                                                  # pose: 2019, or nearest_lane


@dataclass
class BotView:
    """What the agent knows of its bot: the centre's latest status record."""
    monitored: bool = False
    in_rescue: bool = False
    distress_class: int = distress.NORMAL_OPERATION
    rescue_since: float = 0.0
    pose: Optional[Pose2D] = None                        # stamped with its image time
    pose_received: Optional[float] = None                # s, arrival of that pose (None: stamp)
    others: Tuple[Tuple[float, ...], ...] = ()           # (x, y, heading rad[, vx, vy m/s, stamp s])
                                                         # of every other bot seen (others_motion)


@dataclass
class Step:
    command: Optional[Tuple[float, float]] = None   # (v, omega) to publish now
    outcome: Optional[str] = None                   # DONE, STOPPED or FAILED when a rescue ends
    note: Optional[str] = None                      # what happened, for the log


class RescueAgentLogic:
    def __init__(self, city_map, params, controller, closed_loop=None):
        """controller: the 2019 StuckController; closed_loop: a ClosedLoopController
        (required in closed_loop mode)."""
        if params.mode == "closed_loop" and closed_loop is None:
            raise ValueError("closed_loop mode needs a closed-loop controller")
        self.map = city_map
        self.params = params
        self.controller = controller
        self.closed_loop = closed_loop
        self.history = CommandHistory()
        self.view = BotView()
        self.phase = _IDLE
        self.distress_class = distress.NORMAL_OPERATION
        self.commands_applied = 0
        self.started_at = None
        self._phase_end = 0.0
        self._last_desired = None
        self._finished_rescue = None    # rescue_since of the rescue this agent already ended

    @property
    def active(self):
        return self.phase != _IDLE

    @property
    def desired_pose(self):
        """The Pose2D the rescue is steering to, None before the first command."""
        return self._last_desired

    def update(self, view):
        self.view = view

    def step(self, now):
        view = self.view
        if not self.active:
            if view.in_rescue and view.monitored and view.rescue_since != self._finished_rescue:
                return self._start(now)
            return Step()
        if not view.monitored or not view.in_rescue:
            return self._finish(STOPPED, "monitoring or rescue ended by the centre")
        if now - self.started_at > self.params.max_rescue_time:
            return self._finish(FAILED, "rescue took more than %.0f s" % self.params.max_rescue_time)
        stale = self._stale_pose(now)
        if stale:
            if self.phase == _WAIT_POSE:
                return Step()
            self.phase = _WAIT_POSE
            self.history.add(now, *STOP)
            return Step(STOP, note="%s: stopped, waiting" % stale)
        if self._closed:
            return self._drive(now)
        if self.phase == _WAIT_POSE:
            self.phase = _COMPUTE
        if self.phase in (_SETTLE, _PAUSE) and now >= self._phase_end:
            self.phase = _COMPUTE
        if self.phase == _HOLD and now >= self._phase_end:
            self._enter(_PAUSE, now + self.params.stop_time)
            return Step(STOP)
        if self.phase == _COMPUTE:
            return self._compute(now)
        return Step()

    def _stale_pose(self, now):
        """Why the pose cannot be driven on, or None: no new pose arrived for `pose_timeout`
        (the stop budget), or the pose is older than `max_pose_age` since its image (closed
        loop: the prediction horizon). Each mode has its own pair of limits."""
        view = self.view
        if view.pose is None or view.pose.stamp is None:
            return "no pose"
        limits = self.closed_loop.params if self._closed else self.params
        age = now - view.pose.stamp
        received = view.pose_received if view.pose_received is not None else view.pose.stamp
        if now - received > limits.pose_timeout:
            return "no new pose for %.2f s (limit %.2f s)" % (now - received, limits.pose_timeout)
        if age > limits.max_pose_age:
            return "pose %.2f s old (limit %.2f s)" % (age, limits.max_pose_age)
        return None

    @property
    def _closed(self):
        return self.params.mode == "closed_loop"

    def _start(self, now):
        self.distress_class = self.view.distress_class
        self.commands_applied = 0
        self.started_at = now
        self._last_desired = None
        self.controller.reset()
        self.history.clear()
        self.history.add(now, *STOP)
        if self._closed:
            self.closed_loop.reset()
        self._enter(_SETTLE, now + self.params.initial_stop_time)
        return Step(STOP, note="rescue started for %s: stopped"
                    % distress.class_name(self.distress_class))

    def _finish(self, outcome, note):
        self._finished_rescue = self.view.rescue_since
        self.phase = _IDLE
        return Step(STOP, outcome, note)

    def _enter(self, phase, until):
        self.phase = phase
        self._phase_end = until

    def _hold(self, command, now, note=None):
        self._enter(_HOLD, now + self.params.command_time)
        return Step(command, note=note)

    def _drive(self, now):
        """Closed loop: one command from the pose predicted to now."""
        if self.phase == _SETTLE and now < self._phase_end:
            return Step()
        self.phase = _DRIVE
        measured = self.view.pose
        predicted = self.history.predict(measured, now)
        if self.params.everything_ok or (self.closed_loop.ready(measured) and
                                         self.closed_loop.ready(predicted)):
            return self._finish(DONE, "in lane and aligned: ready for lane following")
        replans = self.closed_loop.replans
        command = self.closed_loop.command(predicted, now, self.view.others,
                                           now - measured.stamp)
        plan = self.closed_loop.plan
        self._last_desired = plan.target if plan is not None else None
        self.history.add(now, *command)
        note = None
        if self.closed_loop.replans != replans:
            target = plan.target if plan is not None else None
            note = ("no path to a lane from (%.2f, %.2f): stopped" % (predicted.x, predicted.y)
                    if plan is None else "path of %d points to the lane at (%.2f, %.2f, %.0f deg)%s"
                    % (len(plan.points), target.x, target.y, math.degrees(target.heading_rad),
                       ", approach backward" if plan.backward else ""))
        return Step(command, note=note)

    def _compute(self, now):
        pose = self.view.pose
        x, y = pose.x, pose.y
        if self.map.is_intersection(x, y) and \
                self.distress_class != distress.STUCK_IN_INTERSECTION:
            if self._last_desired is not None and self._ready(self._last_desired):
                return self._finish(DONE, "ready for lane following on entering an intersection")
            self.distress_class = distress.STUCK_IN_INTERSECTION
        desired = self._desired_pose(pose)
        if desired is None and self.params.no_pose_fallback == "nearest_lane":
            desired = self.map.nearest_lane_pose(x, y, pose.heading_rad)
        if desired is None:
            return self._hold((-self.controller.params.v_ref, 0.0), now,
                              "no desired pose near (%.2f, %.2f): reversing" % (x, y))
        self._last_desired = desired
        if self.commands_applied >= self.params.commands_per_check:
            if self._ready(desired):
                return self._finish(DONE, "ready for lane following")
            self.commands_applied = 0
        self.commands_applied += 1
        command = self.controller.command(pose, desired)
        return self._hold(command, now)

    def _desired_pose(self, pose):
        """Desired position and heading taken from the same lane.

        2019 looked the heading up again at the desired position; on a 4-way the
        projection can land nearer another corner and flip that heading by 180 deg.
        """
        desired = self.map.ideal_pose(pose.x, pose.y, pose.heading_rad)
        if desired is None or not desired.finite:
            return None
        return desired

    def _ready(self, desired):
        if self.params.everything_ok:
            return True
        pose = self.view.pose
        if self.distress_class == distress.STUCK_IN_INTERSECTION and \
                self.map.is_intersection(pose.x, pose.y):
            return False
        tolerance = self.params.position_tolerance_tiles * self.map.tile_size
        return math.hypot(pose.x - desired.x, pose.y - desired.y) < tolerance and \
            abs(wrap_angle(pose.heading_rad - desired.heading_rad)) \
            < math.radians(self.params.heading_tolerance_deg)


@dataclass(frozen=True)
class AgentConfig:
    """config/rescue_agent.yaml: what every rescue agent gets (the centre passes it on)."""
    tick_rate: float = param(20.0, low=0.0, low_open=True)   # Hz of the loop's clock checks
    rescue: RescueAgentParams = field(default_factory=RescueAgentParams)
    controller: StuckControllerParams = field(default_factory=StuckControllerParams)
    closed_loop: ClosedLoopParams = field(default_factory=ClosedLoopParams)


def check_agent_config(values, source="rescue agent config"):
    """The agent's config: (RescueAgentParams, StuckControllerParams, ClosedLoopParams,
    tick_rate). The centre checks it before starting any agent, so a bad file stops the centre
    once, naming the key, instead of agents dying one by one."""
    config = from_dict(AgentConfig, values, source, ignore=("config_file", "watchtowers_file"))
    return config.rescue, config.controller, config.closed_loop, config.tick_rate

"""The whole simulated lab in one process, without ROS: the rescue benchmark's engine.

Every stage is the code the ROS lab runs, called directly instead of over topics:
- the simulator core (sim.world: physics, the simulated lane follower and intersections,
  the faults) with each bot's own FSM, car_cmd_switch and kinematics cores (sim.bot_side,
  as city_sim's `bot_side: in_process`, from config/fsm, car_cmd_switch.yaml, kinematics.yaml);
- the watchtowers (sim.tower_observer: distorted cameras, pixel noise, PnP, 15-20 Hz per
  tower, delivered 0.15-0.25 s after the image) and the lab server's localizer
  (localization.localizer, the Kalman estimator) knowing the towers only as a calibration
  leaves them (sim.calibration_error, config/sim_watchtowers.yaml);
- the rescue centre's logic (rescue.rescue_monitor: detection, classes, crash pairs) and
  one rescue agent per bot (rescue.rescue_agent_logic) ticked at its tick_rate, planning in
  the calibrated towers' coverage as the lab's agents do (rescue_server.launch passes them);
- the fault script and the scoreboard of scripts/scenarios (sim.fault_script, sim.scoring),
  so success, rescue time, collisions and false alarms mean exactly what they mean there.

What it leaves out: message transport (a few ms in the lab), process scheduling, and the
centre's input validation. Deterministic for a seed: runs of many maps and seeds in minutes.
"""
import os
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
import yaml

from city_rescue.common.city_map import CityMap
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.common.pose import Pose2D
from city_rescue.common.topics import (LANE_CONTROLLER_CAR_CMD_RELATIVE, RECOVERY_CAR_CMD_RELATIVE,
                                      RECOVERY_MODE_RELATIVE)
from city_rescue.common.watchtowers import load_watchtowers
from city_rescue.localization.localizer import InputRejected, Localizer, LocalizerParams
from city_rescue.rescue import distress
from city_rescue.rescue.closed_loop import ClosedLoopController
from city_rescue.rescue.others_motion import OthersMotion
from city_rescue.rescue.rescue_agent_logic import DONE, AgentConfig, BotView, RescueAgentLogic
from city_rescue.rescue.rescue_monitor import MonitoredSet, RescueMonitor
from city_rescue.rescue.stuck_controller import StuckController
from city_rescue.common.params import from_dict
from city_rescue.sim.applicability import FaultApplicability
from city_rescue.sim.bot_side import EVENT_TOPICS, InProcessBotSide, load_bot_side_files
from city_rescue.sim.calibration_error import configured_calibration_error, miscalibrated
from city_rescue.sim.fault_script import FaultScript, PlannedFault
from city_rescue.sim.lane_graph import LaneGraph, PHYSICAL_LANE_OFFSET
from city_rescue.sim.scoring import Scoreboard
from city_rescue.sim.tower_observer import ObserverParams, TowerObserver
from city_rescue.sim.world import World, world_params_from_config

CONFIG = os.path.join(PACKAGE_ROOT, "config")


@dataclass
class LabParams:
    physics_dt: float = 0.02          # s (city_sim physics_rate 50 Hz)
    control_every: int = 2            # physics steps per lane-controller tick (25 Hz)
    monitor_period: float = 0.25      # s between the centre's time-driven checks
    start_time: float = 100.0         # s (city_sim start_time)
    ready_after: float = 2.0          # s before the fault script starts (every bot localized)
    linger: float = 2.0               # s after the last fault is scored
    fsm_config: str = os.path.join(CONFIG, "fsm", "indefinite_navigation_recovery.yaml")
    calibration_seed: int = None      # None: the run's seed
    exact_towers: bool = False        # localize with the true tower poses (no calibration error)
    agent_overrides: dict = field(default_factory=dict)   # merged into config/rescue_agent.yaml


def load_yaml(path):
    with open(path) as stream:
        return yaml.safe_load(stream) or {}


def towers_for(map_path):
    """The map's config/watchtowers/<map>.yaml, or a generated lab-like layout."""
    name = os.path.splitext(os.path.basename(map_path))[0]
    path = os.path.join(CONFIG, "watchtowers", name + ".yaml")
    if os.path.exists(path):
        return load_watchtowers(path)
    from city_rescue.cameras.tower_layout import generate_layout
    config, _ = generate_layout(CityMap.load(map_path))
    return config


class RescueLab:
    """One run: a map, bots, a seed, a rescue mode and a fault plan."""

    def __init__(self, map_path, bots, seed, mode, plan, params=None, towers=None, city_map=None,
                 graph=None):
        p = self.params = params or LabParams()
        self.map_path = map_path
        self.city_map = city_map or CityMap.load(map_path)
        sim_config = load_yaml(os.path.join(CONFIG, "sim.yaml"))
        self.graph = graph or LaneGraph.from_yaml(map_path, float(sim_config.get("lane_offset",
                                                                                 PHYSICAL_LANE_OFFSET)))
        world_params = world_params_from_config(sim_config.get("world", {}), "config/sim.yaml: world")
        self.world = World(self.graph, world_params, seed=seed, start_time=p.start_time)
        numbers = list(range(1, bots + 1))
        self.world.place_bots(numbers, self.map_path)
        self.now = self.world.now
        # Towers and the lab server's localizer.
        true_towers = towers or towers_for(map_path)
        watch_config = load_yaml(os.path.join(CONFIG, "sim_watchtowers.yaml"))
        observer_params = from_dict(ObserverParams, watch_config.get("observer", {}),
                                    "config/sim_watchtowers.yaml: observer")
        self.observer = TowerObserver(true_towers, observer_params, seed=seed, start_time=self.now)
        self.world.in_view = self.observer.seen_by_any
        calibration = configured_calibration_error()
        known = true_towers if p.exact_towers else miscalibrated(
            true_towers, calibration, seed if p.calibration_seed is None else p.calibration_seed)
        self.localizer = Localizer(LocalizerParams(), floor_tags=self.city_map.floor_tags)
        for tower in known:
            self.localizer.set_tower_pose(tower.name, "config", tower.map_from_camera)
        # The centre and the agents.
        centre = load_yaml(os.path.join(CONFIG, "rescue_center.yaml"))
        distress_params = from_dict(distress.DistressParams, centre.get("distress", {}),
                                    "config/rescue_center.yaml: distress")
        agent_values = _merged(load_yaml(os.path.join(CONFIG, "rescue_agent.yaml")),
                               dict(p.agent_overrides, rescue=dict(p.agent_overrides.get("rescue", {}),
                                                                  mode=mode)))
        config = from_dict(AgentConfig, agent_values, "config/rescue_agent.yaml")
        self.mode = config.rescue.mode
        ranking = ClosedLoopController(self.city_map, config.closed_loop, known) \
            if config.rescue.mode == "closed_loop" else None
        self.monitor = RescueMonitor(self.city_map, distress_params, MonitoredSet.parse("all"),
                                     path_check=ranking.finds_path if ranking else None)
        self.tick_period = 1.0 / config.tick_rate
        self.agents = {}
        for n in numbers:
            closed = ClosedLoopController(self.city_map, config.closed_loop, known) \
                if config.rescue.mode == "closed_loop" else None
            self.agents[n] = RescueAgentLogic(self.city_map, config.rescue, StuckController(config.controller),
                                              closed)
        # The bots' own software.
        fsm_config, switch_config, options, kinematics = load_bot_side_files(
            p.fsm_config, os.path.join(CONFIG, "car_cmd_switch.yaml"), os.path.join(CONFIG, "kinematics.yaml"))
        self.sides = {}
        for n in numbers:
            side = InProcessBotSide(fsm_config, switch_config, kinematics, options.stop_on_recovery_entry,
                                    options.recovery_timeout, options.stop_on_unmapped)
            self.sides[n] = side
            self._apply_side(n, side.start(self.now))
            self._apply_side(n, side.set_state("LANE_FOLLOWING", self.now))
        self._received = {}
        self.others_motion = OthersMotion()     # what the agents get from /rescue/status
        self._next_tick = self.now
        self._next_monitor = self.now
        # Referee.
        applicability = FaultApplicability(self.graph, world_params.fault)
        self.board = Scoreboard()
        self.script = FaultScript(plan, np.random.default_rng(seed), applicability=applicability, bots=bots)
        self.to_force = {}
        self._cleared = set()
        self._skipped_told = 0
        self._not_applicable_told = 0
        self._collisions_seen = 0
        self.rescue_collisions = []     # (time, veh a, veh b, [the bots driving under rescue],
                                        #  [the bots a crash fault drove into the other],
                                        #  [the bots driving on their own, e.g. lane following])
        self.start = None

    # ------------------------------------------------------------------ the bot side

    def _apply_side(self, number, output):
        for state in output.states:
            self.world.set_fsm_state(number, state)
            self.monitor.on_fsm_state(number, state)
        if output.wheels is not None:
            self.world.set_wheels(number, *output.wheels)

    def _recovery(self, number, v, omega, now):
        side = self.sides[number]
        return side.on_command(side.source_of(RECOVERY_CAR_CMD_RELATIVE), v, omega, now)

    def _apply_actions(self, number, actions):
        if actions.recovery_mode is not None:
            self._apply_side(number, self.sides[number].on_event(RECOVERY_MODE_RELATIVE, actions.recovery_mode,
                                                                 self.now))
        if actions.stop_now:
            self._apply_side(number, self._recovery(number, 0.0, 0.0, self.now))
        for other, other_actions in actions.others.items():
            self._apply_actions(other, other_actions)

    # ------------------------------------------------------------------ loop

    def run(self, duration):
        """Run until every planned fault is scored (or `duration` sim s); returns the result dict
        in the format of one scenarios run."""
        p = self.params
        steps = 0
        finished_at = None
        while self.now < self.params.start_time + duration:
            self.world.step(p.physics_dt)
            self.now = self.world.now
            steps += 1
            self._attribute_collisions()
            if steps % p.control_every == 0:
                self._control(p.physics_dt * p.control_every)
            self._sense()
            if self.now >= self._next_monitor:
                self._next_monitor += p.monitor_period
                for number, actions in self.monitor.tick(self.now).items():
                    self._apply_actions(number, actions)
            if self.now >= self._next_tick - 1e-9:
                self._next_tick += self.tick_period
                self._tick_agents()
            if steps % p.control_every == 0:
                if self._referee():
                    finished_at = self.now if finished_at is None else finished_at
                    if self.now - finished_at >= p.linger:
                        break
                else:
                    finished_at = None
        self._tell_skipped()
        for planned in self.script.pending:
            self.board.not_played(self.now, planned.kind, "not_injected", "not injected: the run ended")
        self.board.finish(self.now)
        return {"map": os.path.splitext(os.path.basename(self.map_path))[0], "mode": self.mode,
                "faults": [r.as_dict() for r in self.board.records],
                "false_alarms": len(self.board.false_alarms),
                "false_alarm_list": [list(a) for a in self.board.false_alarms],
                "sim_time_s": self.now - (self.start or self.params.start_time),
                "collisions": [list(c) for c in self.world.collisions],
                "contact_ends": [list(c) for c in self.world.contact_ends],
                "rescue_collisions": [list(c) for c in self.rescue_collisions],
                "off_road_kept_in_view": self.world.off_road_kept_in_view,
                "events": ["%7.2f %s %s: %s" % (e.time - (self.start or 0.0), e.veh, e.kind, e.text)
                           for e in self.board.events]}

    def _tell_not_applicable(self):
        for planned, reason in self.script.not_applicable[self._not_applicable_told:]:
            self.board.not_played(self.now, planned.kind, "not_applicable", "not applicable here: " + reason,
                                  planned.tile)
        self._not_applicable_told = len(self.script.not_applicable)

    def _tell_skipped(self):
        for planned in self.script.skipped[self._skipped_told:]:
            self.board.not_played(self.now, planned.kind, "not_injected", "not injected: no free bot in the "
                                  "situation it needs within %.0f s" % planned.give_up_s, planned.tile)
        self._skipped_told = len(self.script.skipped)

    def _attribute_collisions(self):
        """A contact that starts while a bot drives under rescue commands (LANE_RECOVERY, wheels
        turning) involves a rescue; it is caused by the rescue unless the other bot is the one a
        crash fault is driving into it (the simulator's fault, not a command of the rescue)."""
        for when, a, b in self.world.collisions[self._collisions_seen:]:
            drivers = [self.world.bots[n].veh for n in (a, b)
                       if self.world.bots[n].fsm_state == "LANE_RECOVERY" and
                       (self.world.bots[n].body.v != 0.0 or self.world.bots[n].body.omega != 0.0)]
            rammers = [self.world.bots[n].veh for n in (a, b)
                       if self.world.bots[n].fault.crash_partner is not None]
            movers = [self.world.bots[n].veh for n in (a, b)
                      if self.world.bots[n].fsm_state != "LANE_RECOVERY" and abs(self.world.bots[n].body.v) > 0.02]
            if drivers:
                self.rescue_collisions.append((when - (self.start or 0.0), self.world.bots[a].veh,
                                               self.world.bots[b].veh, drivers, rammers, movers))
        self._collisions_seen = len(self.world.collisions)

    def _control(self, dt):
        for out in self.world.control(dt):
            side = self.sides[out.bot_number]
            for event in out.events:
                self._apply_side(out.bot_number, side.on_event(EVENT_TOPICS[event], True, self.now))
            if out.car_cmd is not None:
                self._apply_side(out.bot_number, side.on_command(side.source_of(LANE_CONTROLLER_CAR_CMD_RELATIVE),
                                                                 out.car_cmd[0], out.car_cmd[1], self.now))
        for number, side in self.sides.items():
            self._apply_side(number, side.watchdog(self.now))

    def _sense(self):
        bots = [(n, b.body.x, b.body.y, b.body.theta) for n, b in self.world.bots.items()
                if b.fault.kind != "hide"]
        self.observer.capture(self.now, bots)
        for d in self.observer.deliver(self.now):
            try:
                result = self.localizer.process(d.tower, d.tag_id, d.stamp, d.translation.tolist(),
                                                list(d.quaternion()), d.pose_error, self.now)
            except InputRejected:
                continue
            fused = result.fused
            if fused is None:
                continue
            self._apply_actions(fused.bot, self.monitor.on_pose(
                fused.bot, Pose2D(fused.x, fused.y, fused.heading, fused.stamp), self.now))

    def _tick_agents(self):
        for n, r in self.monitor.bots.items():
            if r.pose is not None:
                self.others_motion.update(n, r.pose.stamp, r.pose.x, r.pose.y, r.pose.heading_rad)
        others = {n: self.others_motion.pose(n) for n, r in self.monitor.bots.items() if r.pose is not None}
        for number, logic in self.agents.items():
            record = self.monitor.record(number)
            if record is None:
                continue
            if not (logic.active or record.in_rescue):
                continue
            view = BotView(monitored=record.monitored, in_rescue=record.in_rescue,
                           distress_class=record.distress_class, rescue_since=record.rescue_since)
            if record.pose is not None:
                view.pose = record.pose
                previous = self._received.get(number)
                view.pose_received = previous[1] if previous and previous[0] == view.pose.stamp else self.now
                self._received[number] = (view.pose.stamp, view.pose_received)
            view.others = tuple(xy for n, xy in others.items() if n != number)
            logic.update(view)
            step = logic.step(self.now)
            if step.command is not None:
                self._apply_side(number, self._recovery(number, step.command[0],
                                                                       step.command[1], self.now))
                if self.start is not None:
                    self.board.on_command(self.now, self.world.bots[number].veh)
            if step.outcome is not None:
                actions = self.monitor.on_rescue_done(number, self.now) if step.outcome == DONE \
                    else self.monitor.on_rescue_stopped(number, self.now)
                self._apply_actions(number, actions)

    def _statuses(self):
        """The centre's records as /rescue/status has them (a crash partner only while in a pair:
        a stale one made a later yield look like a pair's hold to the scoreboard)."""
        out = []
        for record in self.monitor.bots.values():
            partner = record.crash_partner_veh if record.crash_partner is not None else ""
            out.append(SimpleNamespace(veh=record.veh, distress_class=record.distress_class,
                                       in_rescue=record.in_rescue,
                                       held=record.held_stopped,
                                       crash_partner=partner, rescue_failed=record.rescue_failed,
                                       monitored=record.monitored, pose_valid=record.pose is not None))
        return out

    def _referee(self):
        """Scoreboard and fault script at a control tick; True when every fault is scored."""
        truths = self.world.truths()
        if self.start is None:
            localized = all(self.monitor.record(n) is not None and self.monitor.record(n).pose is not None
                            for n in self.world.bots)
            if self.now - self.params.start_time < self.params.ready_after or not localized:
                return False
            self.start = self.script.start_time = self.now
            self._tell_not_applicable()
        events = self.board.on_truth(self.now, truths)
        self.board.on_status(self.now, self._statuses())
        for event in events:
            state = self.to_force.pop(event.veh, None) if event.kind == "effect" else None
            if state is not None:
                number = _number_of(self.world, event.veh)
                self._apply_side(number, self.sides[number].set_state(state, self.now))
                self.board.state_forced(self.now, event.veh, state)
        for planned, veh, other in self.script.due(self.now, truths, self.board.healthy):
            number = _number_of(self.world, veh)
            ok, _message = self.world.inject_fault(planned.kind, number,
                                                   _number_of(self.world, other) if other else None)
            if not ok:
                self.script.put_back(planned)
                continue
            self.board.fault_injected(self.now, veh, planned.kind, other)
            if planned.force_state:
                self.to_force[veh] = planned.force_state
        self._tell_not_applicable()
        self._tell_skipped()
        for record in self.board.to_clear():
            if record.index not in self._cleared:
                self._cleared.add(record.index)
                self.world.inject_fault("clear", _number_of(self.world, record.veh))
        return bool(self.board.records) and self.script.done and not any(r.open for r in self.board.records)


def _number_of(world, veh):
    return next(n for n, b in world.bots.items() if b.veh == veh)


def _merged(base, overrides):
    out = dict(base)
    for key, value in overrides.items():
        out[key] = _merged(out.get(key, {}), value) if isinstance(value, dict) else value
    return out


def plan_from(faults):
    """[PlannedFault] from dicts of the scenario format."""
    return [PlannedFault.from_dict(f) for f in faults]

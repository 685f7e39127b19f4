"""A Duckiebot's own software inside the simulator process: the real FSM, car_cmd_switch and
kinematics cores (duckiebot/), wired as their nodes wire them, without three processes per bot.

The per-bot nodes cost most of the simulated lab's CPU (each spins on every /clock message);
city_sim with `bot_side: in_process` runs these cores in its own loop instead and gives the lab
the same interface (fsm_node/mode, fsm_mode, fsm_node/set_state, recovery_mode,
lane_recovery_node/car_cmd). The logic is the nodes' logic: events go through the StateMachine,
every state it enters goes to the CarCmdSwitch, the forwarded command through the inverse
kinematics to the wheels; the switch watchdog runs at every control tick.
"""
from dataclasses import dataclass

import yaml

from city_rescue.common.params import from_dict
from city_rescue.duckiebot import fsm
from city_rescue.duckiebot.car_cmd_switch import CarCmdSwitch, load_switch_file
from city_rescue.duckiebot.fsm import StateMachine
from city_rescue.duckiebot.kinematics import KinematicsParams, inverse
from city_rescue.sim.intersection import AT_STOP_LINE, INTERSECTION_DONE, INTERSECTION_GO

ZERO = (0.0, 0.0)
EVENT_TOPICS = {        # the simulated perception's events -> the FSM's event topics (bot namespace)
    AT_STOP_LINE: "stop_line_filter_node/at_stop_line",
    INTERSECTION_GO: "coordinator_node/intersection_go",
    INTERSECTION_DONE: "intersection_navigation_node/intersection_done",
}


def load_bot_side_files(fsm_path, switch_path, kinematics_path):
    """(FSM config, switch config, switch options, kinematics params) from the files the
    bot-side nodes load; ValueError (ParamError) names the file and the problem."""
    def load(path):
        try:
            with open(path) as stream:
                return yaml.safe_load(stream) or {}
        except (OSError, yaml.YAMLError) as err:
            raise ValueError("%s: %s" % (path, err))

    fsm_config = fsm.parse_config(load(fsm_path), fsm_path)
    switch_config, options = load_switch_file(load(switch_path), switch_path)
    kinematics = from_dict(KinematicsParams, load(kinematics_path), kinematics_path)
    return fsm_config, switch_config, options, kinematics


@dataclass
class BotSideOutput:
    """What one input did: the FSM states entered (in order) and the wheel duty cycles to apply
    (None: the wheels keep their last command)."""
    states: list
    wheels: tuple = None


class InProcessBotSide:
    def __init__(self, fsm_config, switch_config, kinematics=KinematicsParams(), stop_on_recovery_entry=True,
                 recovery_timeout=0.5, stop_on_unmapped=True):
        self.machine = StateMachine(fsm_config)
        self.switch = CarCmdSwitch(switch_config, stop_on_recovery_entry, recovery_timeout, stop_on_unmapped)
        self.kinematics = kinematics
        self.warnings = []          # the switch's warnings, for the node to log
        self._source_of_topic = {topic: name for name, topic in switch_config.source_topics.items()}

    @property
    def state(self):
        return self.machine.state

    def event_topics(self):
        """The FSM's event topics (relative to the bot namespace)."""
        return self.machine.config.event_topics()

    def source_topics(self):
        return dict(self.switch.config.source_topics)

    def start(self, now):
        """The FSM's initial mode reaches the switch, as the latched ~mode does at start."""
        return self._entered([self.machine.state], now)

    def on_event(self, topic, data, now):
        return self._entered(self.machine.on_message(topic, data), now)

    def set_state(self, state, now):
        """fsm_node/set_state; ValueError for an undeclared state."""
        self.machine.set_state(state)
        return self._entered([state], now)

    def on_command(self, source, v, omega, now):
        """A car command from `source` (lane, recovery, ...); the wheels when it is forwarded."""
        if not self.switch.on_command(source, now, v != 0.0 or omega != 0.0):
            return BotSideOutput([])
        return BotSideOutput([], inverse(v, omega, self.kinematics))

    def source_of(self, topic):
        return self._source_of_topic.get(topic)

    def watchdog(self, now):
        return BotSideOutput([], ZERO if self.switch.watchdog(now) else None)

    def _entered(self, states, now):
        wheels = None
        for state in states:
            result = self.switch.on_mode(state, now)
            if result.warning:
                self.warnings.append(result.warning)
            if result.publish_zero:
                wheels = ZERO
        return BotSideOutput(list(states), wheels)

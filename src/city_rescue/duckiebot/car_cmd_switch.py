"""Which car command reaches the wheels, by FSM state (docs/interfaces.md section 4), without ROS.

Upstream routing: the FSM state selects a source, only that source's commands are
forwarded, the initial source is the joystick, and selecting `stop` emits one zero
command. City Rescue adds three safety rules, each switchable off to get upstream
behaviour back:
- entering LANE_RECOVERY emits one zero command (the bot must not keep driving on the
  lane controller's last command until the rescue agent speaks);
- in LANE_RECOVERY, when no recovery command arrived for `recovery_timeout` seconds, a
  zero command is emitted, and again every `recovery_timeout` while the source stays
  silent (a stalled server or lost link must not leave a bot driving);
- an unmapped state is reported and emits one zero command (upstream forwarded
  nothing, leaving the wheels on their last command).
"""
from dataclasses import dataclass

from city_rescue.common.params import from_dict, param

INITIAL_SOURCE = "joystick"
STOP_SOURCE = "stop"
RECOVERY_STATE = "LANE_RECOVERY"


class SwitchConfigError(ValueError):
    """The car_cmd_switch configuration cannot be used; the message names the problem."""


@dataclass(frozen=True)
class SwitchConfig:
    mode_topic: str
    source_topics: dict   # source name -> car_cmd topic
    mappings: dict        # FSM state -> source name


ROUTING_KEYS = ("mode_topic", "source_topics", "mappings")


@dataclass(frozen=True)
class SwitchOptions:
    """City Rescue's safety rules (config/car_cmd_switch.yaml besides the upstream routing)."""
    stop_on_recovery_entry: bool = True
    recovery_timeout: float = param(0.4, low=0.0)     # s; 0: no watchdog
    watchdog_period: float = param(0.025, low=0.0, low_open=True)   # s between watchdog checks
    stop_on_unmapped: bool = True


def load_switch_file(values, source):
    """(SwitchConfig, SwitchOptions) from one car_cmd_switch.yaml mapping: the upstream routing
    keys and the options; any other key is a typo (ParamError naming `source` and the key)."""
    values = dict(values or {})
    routing = {key: values.pop(key) for key in ROUTING_KEYS if key in values}
    return parse_config(routing, source), from_dict(SwitchOptions, values, source)


def parse_config(params, source="car_cmd_switch config"):
    """Validate the upstream config format (mode_topic, source_topics, mappings)."""
    for key in ("mode_topic", "source_topics", "mappings"):
        if key not in params:
            raise SwitchConfigError("%s: missing '%s'" % (source, key))
    mode_topic, topics, mappings = params["mode_topic"], params["source_topics"], params["mappings"]
    if not isinstance(mode_topic, str) or not mode_topic.strip("/"):
        raise SwitchConfigError("%s: mode_topic must be a topic name, got %r" % (source, mode_topic))
    if not isinstance(topics, dict) or not topics:
        raise SwitchConfigError("%s: source_topics must map source names to topics" % source)
    for name, topic in topics.items():
        if not isinstance(topic, str) or not topic.strip("/"):
            raise SwitchConfigError("%s: source_topics.%s must be a topic name, got %r" % (source, name, topic))
    if not isinstance(mappings, dict):
        raise SwitchConfigError("%s: mappings must map FSM states to source names" % source)
    for state, name in mappings.items():
        if name not in topics:
            raise SwitchConfigError("%s: mappings.%s uses undeclared source %r (declared: %s)"
                                    % (source, state, name, ", ".join(sorted(topics))))
    if INITIAL_SOURCE not in topics:
        raise SwitchConfigError("%s: source_topics must declare the initial source %r" % (source, INITIAL_SOURCE))
    return SwitchConfig(mode_topic, dict(topics), dict(mappings))


@dataclass(frozen=True)
class ModeResult:
    """What the node must do after a mode message."""
    publish_zero: bool
    warning: str = None


class CarCmdSwitch:
    def __init__(self, config, stop_on_recovery_entry=True, recovery_timeout=0.4, stop_on_unmapped=True):
        self.config = config
        self.stop_on_recovery_entry = stop_on_recovery_entry
        self.recovery_timeout = recovery_timeout   # <= 0 disables the watchdog
        self.stop_on_unmapped = stop_on_unmapped
        self.state = None
        self.source = INITIAL_SOURCE
        self._last_recovery_activity = None   # last recovery command or zero emitted, seconds
        self._recovery_moving = False         # the last recovery command was not a stop
        self.watchdog_stopped_motion = False  # the last watchdog zero interrupted a moving command

    def on_mode(self, state, now):
        """The FSM entered `state` (also re-published): select its source."""
        entering = state != self.state
        self.state = state
        if state not in self.config.mappings:
            was_driving = self.source is not None
            self.source = None
            if not entering:
                return ModeResult(False)
            return ModeResult(self.stop_on_unmapped and was_driving,
                              "state %s has no mapping: forwarding nothing" % state)
        previous, self.source = self.source, self.config.mappings[state]
        zero = self.source == STOP_SOURCE and previous != STOP_SOURCE
        if state == RECOVERY_STATE and entering:
            self._last_recovery_activity = now
            zero = zero or self.stop_on_recovery_entry
        return ModeResult(zero)

    def on_command(self, source, now, moving=True):
        """A command arrived from `source` (`moving`: not a zero command); True when it must be forwarded."""
        if source != self.source:
            return False
        if self.state == RECOVERY_STATE:
            self._last_recovery_activity = now
            self._recovery_moving = moving
        return True

    def watchdog(self, now):
        """Periodic check; True when a zero command must be published (stale recovery source)."""
        if self.state != RECOVERY_STATE or self.recovery_timeout <= 0 or self.source is None:
            return False
        if self._last_recovery_activity is None or now - self._last_recovery_activity < self.recovery_timeout:
            return False
        self._last_recovery_activity = now
        self.watchdog_stopped_motion = self._recovery_moving
        self._recovery_moving = False
        return True

"""Acquisition bridge between a Duckiebot's ROS master and the lab server's, without ROS.

rospy talks to one master per process, so the bridge is two processes (as in 2019): the
bot side on the bot's master and the lab side on the lab's, joined by a local socket pair
that carries serialized messages as frames. This module holds what does not need ROS:
the allow-list (which topics cross, in which direction, under which name), the type-name
re-labelling between duckietown_msgs and our md5-identical city_rescue copies, the frame
format, the lab master address, and the link watchdog that keeps a bot stopped in
LANE_RECOVERY while the lab is unreachable or its rescue commands stop coming.
"""
import struct
from dataclasses import dataclass

from city_rescue.common import topics
from city_rescue.common.params import ParamError, from_dict, param

TO_BOT, TO_LAB = "to_bot", "to_lab"
RELABEL_PACKAGES = ("duckietown_msgs", "city_rescue")
# Messages with an md5-identical copy in both packages (docs/interfaces.md section 1).
RELABELLED_MESSAGES = ("BoolStamped", "Twist2DStamped", "FSMState", "WheelsCmdStamped", "Pose2DStamped",
                       "LanePose", "AprilTagExtended", "AprilTagDetection", "AprilTagDetectionArray")
DEFAULT_LAB_MASTER_PORT = 11311


class BridgeConfigError(ValueError):
    """The bridge configuration cannot be used; the message names the problem."""


@dataclass(frozen=True)
class RelayRule:
    """One allow-listed topic: read `source` on one master, publish it as `target` on the other."""
    direction: str
    source: str
    target: str
    msg: str        # a RELABELLED_MESSAGES name, or a full type name ("std_msgs/Bool") kept as is
    latch: bool

    def type_on(self, package):
        """Type name of this rule's message on a side whose Duckietown messages live in `package`."""
        return self.msg if "/" in self.msg else "%s/%s" % (package, self.msg)


@dataclass(frozen=True)
class BridgeConfig:
    rules: tuple
    bot_msg_package: str
    lab_msg_package: str
    stop_topic: str            # bot-side topic that gets zero commands while the link is down
    link_check_period: float   # s between lab-master probes
    link_probe_timeout: float  # s before a silent lab master counts as unreachable
    command_timeout: float     # s after the last moving stop_topic command before a zero
    command_check_period: float  # s between command freshness checks
    lab_master_uri: str = ""     # the ~lab_master_uri param (lab_master_uri() falls back to the environment)
    fsm_mode_topic: str = "fsm_node/mode"

    def rules_from(self, direction):
        return [(index, rule) for index, rule in enumerate(self.rules) if rule.direction == direction]

    def stop_rule(self):
        for index, rule in self.rules_from(TO_BOT):
            if rule.target == self.stop_topic:
                return index, rule
        return None


def _topic(value, where, source):
    if not isinstance(value, str) or not value.strip("/") or " " in value:
        raise BridgeConfigError("%s: %s must be a topic name, got %r" % (source, where, value))
    return value


def _parse_rule(direction, position, spec, source):
    where = "%s[%d]" % (direction, position)
    if not isinstance(spec, dict) or "topic" not in spec or "msg" not in spec:
        raise BridgeConfigError("%s: %s needs 'topic' and 'msg', got %r" % (source, where, spec))
    unknown = sorted(set(spec) - {"topic", "as", "msg", "latch"})
    if unknown:
        raise BridgeConfigError("%s: %s has unknown keys %s" % (source, where, unknown))
    msg = spec["msg"]
    if not isinstance(msg, str) or ("/" not in msg and msg not in RELABELLED_MESSAGES):
        raise BridgeConfigError("%s: %s.msg %r is neither a Duckietown message (%s) nor a full type name"
                                % (source, where, msg, ", ".join(RELABELLED_MESSAGES)))
    topic = _topic(spec["topic"], where + ".topic", source)
    target = _topic(spec.get("as", topic), where + ".as", source)
    latch = spec.get("latch", False)
    if not isinstance(latch, bool):
        raise BridgeConfigError("%s: %s.latch must be true or false" % (source, where))
    return RelayRule(direction, topic, target, msg, latch)


_POSITIVE = {"low": 0.0, "low_open": True}


@dataclass(frozen=True)
class BridgeSettings:
    """config/bridge.yaml and the node's launch parameters, every key checked."""
    to_bot: tuple = ()                   # allow-list: {topic, as, msg, latch} per topic
    to_lab: tuple = ()
    bot_msg_package: str = param("duckietown_msgs", choices=RELABEL_PACKAGES)
    lab_msg_package: str = param("city_rescue", choices=RELABEL_PACKAGES)
    stop_topic: str = topics.RECOVERY_CAR_CMD_RELATIVE
    link_check_period: float = param(0.1, **_POSITIVE)      # s
    link_probe_timeout: float = param(0.3, **_POSITIVE)     # s
    command_timeout: float = param(0.4, **_POSITIVE)        # s
    command_check_period: float = param(0.025, **_POSITIVE)  # s
    lab_master_uri: str = ""             # empty: LAB_ROS_MASTER_IP (lab_master_uri())
    fsm_mode_topic: str = "fsm_node/mode"


def parse_config(params, source="bridge config"):
    """Validate the allow-list and link settings of config/bridge.yaml."""
    try:
        settings = from_dict(BridgeSettings, params, source)
    except ParamError as error:
        raise BridgeConfigError(str(error)) from None
    rules = []
    for direction in (TO_BOT, TO_LAB):
        specs = getattr(settings, direction)
        rules += [_parse_rule(direction, position, spec, source) for position, spec in enumerate(specs)]
    if not rules:
        raise BridgeConfigError("%s: the allow-list (to_bot, to_lab) is empty" % source)
    seen = set()
    for rule in rules:
        key = (rule.direction, rule.target)
        if key in seen:
            raise BridgeConfigError("%s: %s publishes %s twice" % (source, rule.direction, rule.target))
        seen.add(key)
    config = BridgeConfig(tuple(rules), settings.bot_msg_package, settings.lab_msg_package,
                          settings.stop_topic, settings.link_check_period, settings.link_probe_timeout,
                          settings.command_timeout, settings.command_check_period,
                          settings.lab_master_uri, settings.fsm_mode_topic)
    stop = config.stop_rule()
    if stop is None or stop[1].msg != "Twist2DStamped":
        raise BridgeConfigError("%s: stop_topic %r must be a to_bot Twist2DStamped topic of the allow-list"
                                % (source, config.stop_topic))
    return config


def relabel(type_name, package):
    """`type_name` as seen on a side using `package` for Duckietown messages (same md5sum)."""
    owner, _, name = type_name.partition("/")
    if owner in RELABEL_PACKAGES and name in RELABELLED_MESSAGES:
        return "%s/%s" % (package, name)
    return type_name


def lab_master_uri(param, environ):
    """The lab master's URI: the ~lab_master_uri param, else LAB_ROS_MASTER_IP (as 2019)."""
    if param:
        return param
    host = environ.get("LAB_ROS_MASTER_IP", "")
    if not host:
        raise BridgeConfigError("no lab master: set ~lab_master_uri or the LAB_ROS_MASTER_IP environment variable")
    if host.startswith("http://"):
        return host
    return "http://%s:%d" % (host, DEFAULT_LAB_MASTER_PORT) if ":" not in host else "http://%s" % host


# Frames on the socket between the two processes: kind, rule index, payload length, payload.
FRAME_HEADER = struct.Struct("!BHI")
DATA, READY = 0, 1


def encode_frame(kind, channel, payload=b""):
    return FRAME_HEADER.pack(kind, channel, len(payload)) + payload


class FrameDecoder:
    """Splits a byte stream into (kind, channel, payload) frames, whatever the read sizes."""

    def __init__(self):
        self._buffer = bytearray()

    def feed(self, data):
        self._buffer += data
        frames = []
        while len(self._buffer) >= FRAME_HEADER.size:
            kind, channel, length = FRAME_HEADER.unpack_from(self._buffer)
            end = FRAME_HEADER.size + length
            if len(self._buffer) < end:
                break
            frames.append((kind, channel, bytes(self._buffer[FRAME_HEADER.size:end])))
            del self._buffer[:end]
        return frames


class LinkWatchdog:
    """Link state from lab-master probes and the freshness of the rescue commands: says when
    to stop the bot and when to reconnect."""

    def __init__(self, command_timeout=0.4):
        self.up = False
        self.command_timeout = command_timeout
        self._last_command = None
        self._moving = False

    def on_probe(self, reachable, lab_side_ready):
        """Returns 'lost', 'restored' or None; 'lost' fires once, at the first failed probe."""
        if self.up and not (reachable and lab_side_ready):
            self.up = False
            return "lost"
        if not self.up and reachable and lab_side_ready:
            self.up = True
            return "restored"
        return None

    def hold_stop(self, fsm_state):
        """While the link is down, a bot in LANE_RECOVERY is kept stopped."""
        return not self.up and fsm_state == "LANE_RECOVERY"

    def on_command(self, now, moving):
        """A rescue command crossed to the bot (`moving`: not a zero command)."""
        self._last_command = now
        self._moving = moving

    def command_stale(self, now):
        """True once when the last crossing command was a moving one and nothing followed it
        for command_timeout s (lab link or server stalled): the bot must get a zero."""
        if not self._moving or now - self._last_command < self.command_timeout:
            return False
        self._moving = False
        return True

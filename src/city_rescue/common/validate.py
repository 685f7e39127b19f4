"""Input validation for every boundary of the lab server and the bot (no ROS).

A message or parameter that fails a check raises Rejected(reason, detail): `reason` is a
short key (counted and rate-limited per topic), `detail` says what was wrong. Nodes catch
it, hand it to a WarningLimiter and drop the input: malformed input never kills a node and
never starts an agent, a rescue or a command.
"""
import math
import threading
from dataclasses import dataclass

from city_rescue.common.pose import Pose2D

BOT_NUMBER_MAX = 9999       # autobot0 .. autobot9999 (Duckietown hostnames carry 2-4 digits)
QUATERNION_NORM_TOLERANCE = 0.01
HEADING_LIMIT_DEG = 720.0   # a heading beyond two turns is no measurement


class Rejected(ValueError):
    """Input that failed validation: `reason` is a short key, the message says why."""

    def __init__(self, reason, detail):
        super().__init__(detail)
        self.reason = reason


def number(value, name):
    """A finite real number (bool and strings refused)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise Rejected("not_a_number", "%s must be a number, got %r" % (name, value))
    if not math.isfinite(value):
        raise Rejected("non_finite", "%s is not finite: %r" % (name, value))
    return float(value)


def bot_number(value, name="bot number"):
    """A bot number 0..BOT_NUMBER_MAX, given as an int or an integral float."""
    value = number(value, name)
    if value != int(value):
        raise Rejected("bad_bot_id", "%s %r is not an integer" % (name, value))
    if not 0 <= value <= BOT_NUMBER_MAX:
        raise Rejected("bad_bot_id", "%s %d is outside 0..%d" % (name, value, BOT_NUMBER_MAX))
    return int(value)


@dataclass(frozen=True)
class StampLimits:
    """How old and how far ahead of the receiving node's clock a stamp may be."""
    max_age: float = 2.0      # s
    max_future: float = 0.5   # s


def stamp(value, now, limits, name="stamp"):
    """An image / message stamp in s checked against the node's clock `now` (ROS time)."""
    value = number(value, name)
    if not now > 0.0:
        raise Rejected("no_clock", "the node's clock is not running yet (now = %r)" % now)
    if value <= 0.0:
        raise Rejected("zero_stamp", "%s is %r (unset)" % (name, value))
    if now - value > limits.max_age:
        raise Rejected("stale", "%s is %.3f s old (max %.3f s)" % (name, now - value, limits.max_age))
    if value - now > limits.max_future:
        raise Rejected("future", "%s is %.3f s in the future (max %.3f s)"
                       % (name, value - now, limits.max_future))
    return value


def stamp_from_parts(secs, nsecs, name="stamp"):
    """secs + nsecs * 1e-9 of a [.., secs, nsecs] array: secs >= 0, nsecs in [0, 1e9)."""
    secs, nsecs = number(secs, name + " secs"), number(nsecs, name + " nsecs")
    if secs < 0 or nsecs < 0 or nsecs >= 1e9:
        raise Rejected("bad_stamp", "%s (%r, %r) is not secs >= 0 and nsecs in [0, 1e9)"
                       % (name, secs, nsecs))
    return secs + nsecs * 1e-9


def unit_quaternion(x, y, z, w, name="quaternion"):
    """(x, y, z, w), finite and of norm 1 within QUATERNION_NORM_TOLERANCE."""
    values = tuple(number(v, name) for v in (x, y, z, w))
    norm = math.sqrt(sum(v * v for v in values))
    if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
        raise Rejected("bad_quaternion", "%s %s has norm %.4f, not 1" % (name, values, norm))
    return tuple(v / norm for v in values)


def heading_deg(value, name="heading"):
    value = number(value, name)
    if abs(value) > HEADING_LIMIT_DEG:
        raise Rejected("bad_heading", "%s %r deg is beyond +-%g deg" % (name, value, HEADING_LIMIT_DEG))
    return value


@dataclass(frozen=True)
class MapBounds:
    """The city's extent in frame `map` (origin at the south-west corner) plus a margin."""
    width: float      # m
    height: float     # m
    margin: float = 0.3

    @classmethod
    def of(cls, city_map, margin):
        return cls(city_map.width * city_map.tile_size, city_map.height * city_map.tile_size, margin)

    def position(self, x, y, name="position"):
        x, y = number(x, name + " x"), number(y, name + " y")
        if not (-self.margin <= x <= self.width + self.margin
                and -self.margin <= y <= self.height + self.margin):
            raise Rejected("outside_map", "%s (%.3f, %.3f) is outside the %.2f x %.2f m map (margin %.2f m)"
                           % (name, x, y, self.width, self.height, self.margin))
        return x, y


@dataclass(frozen=True)
class SimpleLocRow:
    """A checked /simple_loc_bots row, in the message's units (ros/conversions makes the Pose2D)."""
    bot: int
    x: float
    y: float
    heading_deg: float
    stamp: float


def simple_loc_pose(data, now, limits, bounds):
    """One /simple_loc_bots message [bot, x, y, heading_deg, secs, nsecs] -> SimpleLocRow."""
    if len(data) != 6:
        raise Rejected("bad_length", "expected [bot, x, y, heading_deg, secs, nsecs], got %d values"
                       % len(data))
    bot = bot_number(data[0])
    x, y = bounds.position(data[1], data[2], "bot %d" % bot)
    heading = heading_deg(data[3])
    when = stamp(stamp_from_parts(data[4], data[5]), now, limits)
    return SimpleLocRow(bot, x, y, heading, when)


def cslam_bot_pose(marker_id, x, y, quaternion, marker_stamp, now, limits, bounds):
    """A /cslam_markers marker of ns duckiebots (id = bot number) -> (bot, Pose2D).
    cslam's bot markers are seconds old by design; a zero stamp is refused (no age known)."""
    bot = bot_number(marker_id, "marker id")
    x, y = bounds.position(x, y, "marker %d" % bot)
    qx, qy, qz, qw = unit_quaternion(*quaternion)
    when = stamp(marker_stamp, now, limits)
    return bot, Pose2D(x, y, math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz)), when)


class WarningLimiter:
    """Counts rejected inputs per (topic, reason) and lets one warning per key through per
    `period` seconds, with the number dropped since the last one. `warn(text)` logs."""

    def __init__(self, warn, period=5.0):
        self.warn = warn
        self.period = period
        self.counts = {}          # (topic, reason) -> total dropped
        self._unreported = {}
        self._last = {}
        self._lock = threading.Lock()

    def reject(self, topic, rejection, now):
        key = (topic, rejection.reason)
        with self._lock:
            self.counts[key] = self.counts.get(key, 0) + 1
            self._unreported[key] = self._unreported.get(key, 0) + 1
            last = self._last.get(key)
            if last is not None and 0.0 <= now - last < self.period:
                return False
            count, self._unreported[key] = self._unreported[key], 0
            self._last[key] = now
        self.warn("dropped %d message(s) on %s [%s] since the last warning; latest: %s"
                  % (count, topic, rejection.reason, rejection))
        return True

    def snapshot(self):
        """A copy of the counts: (topic, reason) -> rejected so far."""
        with self._lock:
            return dict(self.counts)

    def total(self, topic=None):
        with self._lock:
            return sum(n for (t, _), n in self.counts.items() if topic is None or t == topic)

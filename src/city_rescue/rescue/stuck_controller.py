"""PI "stuck controller" of the 2019 rescue (report §III-E, Table I).

The bot always reverses at v_ref; omega comes from a PI law on
err = c1 * delta_d + c2 * delta_phi. How delta_d gets its sign is selectable:

- `coordinate_sum` (2019 default): the distance to the desired point, negated
  when the desired point's x + y is smaller than the bot's. This depends on how
  the road is oriented in the map frame.
- `signed_lateral`: the offset of the desired point from the bot, across the
  desired driving direction, positive when the desired lane line is to the
  left (seen along that direction). With v < 0 this makes the closed loop
  steer toward the line on every road orientation.
"""
import math
from dataclasses import dataclass

from city_rescue.common.angles import wrap_angle
from city_rescue.common.param_checks import finite_number, reject_unknown_keys


DISTANCE_SIGN_RULES = ("coordinate_sum", "signed_lateral")


@dataclass
class StuckControllerParams:
    v_ref: float = 0.3      # m/s, always driven backwards (report: -0.3)
    c1: float = -5.0        # weight of the distance error
    c2: float = 1.0         # weight of the heading error
    k_p: float = 6.0
    k_i: float = 0.1
    dt: float = 0.3         # s, one command hold
    distance_sign: str = "coordinate_sum"

    @classmethod
    def from_dict(cls, values, source="rescue agent ~controller"):
        """Build from a parameter dict; a ValueError names the source and the bad entry."""
        if not isinstance(values, dict):
            raise ValueError("%s must be a mapping, got %r" % (source, values))
        reject_unknown_keys(cls, values, source)
        merged = {}
        for name, value in values.items():
            if name == "distance_sign":
                if value not in DISTANCE_SIGN_RULES:
                    raise ValueError("%s: distance_sign must be one of %s, got %r"
                                     % (source, ", ".join(DISTANCE_SIGN_RULES), value))
                merged[name] = value
                continue
            low = 0.0 if name in ("v_ref", "dt", "k_p", "k_i") else None
            merged[name] = finite_number(value, name, source, low=low, low_open=name == "dt")
        return cls(**merged)


def distance_error(x, y, desired_x, desired_y, desired_heading_deg, rule):
    """delta_d of the selected sign rule, in metres."""
    if rule == "coordinate_sum":
        distance = math.hypot(desired_x - x, desired_y - y)
        return -distance if desired_x + desired_y < x + y else distance
    psi = math.radians(desired_heading_deg)
    return -math.sin(psi) * (desired_x - x) + math.cos(psi) * (desired_y - y)


class StuckController:
    """One PI controller per rescue; reset() at the start of each rescue."""

    def __init__(self, params=None):
        self.params = params or StuckControllerParams()
        self.integral = 0.0

    def reset(self):
        self.integral = 0.0

    def command(self, x, y, heading_deg, desired_x, desired_y, desired_heading_deg):
        """(v, omega) in (m/s, rad/s) driving from the current toward the desired pose."""
        p = self.params
        delta_d = distance_error(x, y, desired_x, desired_y, desired_heading_deg,
                                 p.distance_sign)
        delta_phi = wrap_angle(math.radians(desired_heading_deg - heading_deg))
        err = p.c1 * delta_d + p.c2 * delta_phi
        omega = p.k_p * err + self.integral
        self.integral += p.dt * p.k_i * err
        return -p.v_ref, omega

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
from city_rescue.common.params import param


DISTANCE_SIGN_RULES = ("coordinate_sum", "signed_lateral")


@dataclass
class StuckControllerParams:
    v_ref: float = param(0.3, low=0.0)     # m/s, always driven backwards (report: -0.3)
    c1: float = -5.0                       # weight of the distance error
    c2: float = 1.0                        # weight of the heading error
    k_p: float = param(6.0, low=0.0)
    k_i: float = param(0.1, low=0.0)
    dt: float = param(0.3, low=0.0, low_open=True)   # s, one command hold
    distance_sign: str = param("coordinate_sum", choices=DISTANCE_SIGN_RULES)


def distance_error(pose, desired, rule):
    """delta_d of the selected sign rule from Pose2D `pose` to Pose2D `desired`, in metres."""
    dx, dy = desired.x - pose.x, desired.y - pose.y
    if rule == "coordinate_sum":
        distance = math.hypot(dx, dy)
        return -distance if desired.x + desired.y < pose.x + pose.y else distance
    psi = desired.heading_rad
    return -math.sin(psi) * dx + math.cos(psi) * dy


class StuckController:
    """One PI controller per rescue; reset() at the start of each rescue."""

    def __init__(self, params=None):
        self.params = params or StuckControllerParams()
        self.integral = 0.0

    def reset(self):
        self.integral = 0.0

    def command(self, pose, desired):
        """(v, omega) in (m/s, rad/s) driving from the current toward the desired Pose2D."""
        p = self.params
        delta_d = distance_error(pose, desired, p.distance_sign)
        delta_phi = wrap_angle(desired.heading_rad - pose.heading_rad)
        err = p.c1 * delta_d + p.c2 * delta_phi
        omega = p.k_p * err + self.integral
        self.integral += p.dt * p.k_i * err
        return -p.v_ref, omega

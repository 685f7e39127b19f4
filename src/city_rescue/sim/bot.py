"""One simulated Duckiebot body: wheel duty cycles in, unicycle motion out.

The motors play the hardware of docs/interfaces.md: the last wheel command holds until
a new one arrives (no watchdog upstream), duty cycles saturate at +-1, and the
optional first-order motor lag and wheel trim let tests make the plant imperfect.
"""
import math
from dataclasses import dataclass

from city_rescue.common.duckiebot_body import BOT_LENGTH, BOT_WIDTH, BOX_CENTRE_BEHIND_AXIS
from city_rescue.common.footprint import boxes_overlap, footprint_corners  # noqa: F401
from city_rescue.duckiebot.kinematics import KinematicsParams, forward


@dataclass
class MotorParams:
    """Physical plant. trim > 0 makes the right wheel faster than commanded, the left slower."""
    radius: float = 0.0318
    baseline: float = 0.1
    k: float = 27.0
    trim: float = 0.0
    lag: float = 0.0  # s, first-order time constant of each wheel (0: instantaneous)

    def kinematics(self):
        return KinematicsParams(radius=self.radius, baseline=self.baseline, k=self.k)


def _saturate(duty):
    return max(-1.0, min(1.0, duty))


class BotBody:
    """Pose of the wheel-axis centre in the map frame and the wheel state."""

    def __init__(self, x, y, theta, motors=None):
        self.x, self.y, self.theta = float(x), float(y), float(theta)
        self.motors = motors or MotorParams()
        self._kinematics = self.motors.kinematics()
        self.cmd_left = self.cmd_right = 0.0   # last commanded duty cycles (held)
        self.duty_left = self.duty_right = 0.0  # duty cycles the motors currently deliver
        self.v = self.omega = 0.0
        self.override = None                    # (duty_left, duty_right) a fault imposes on the motors

    def command(self, duty_left, duty_right):
        """New wheel command; it holds until the next one (bad numbers are the caller's to drop)."""
        self.cmd_left, self.cmd_right = _saturate(duty_left), _saturate(duty_right)

    def wheel_target(self):
        if self.override is not None:
            return self.override
        return self.cmd_left * (1.0 - self.motors.trim), self.cmd_right * (1.0 + self.motors.trim)

    def update_wheels(self, dt):
        target_left, target_right = self.wheel_target()
        if self.motors.lag > 0.0:
            alpha = 1.0 - math.exp(-dt / self.motors.lag)
            self.duty_left += alpha * (target_left - self.duty_left)
            self.duty_right += alpha * (target_right - self.duty_right)
        else:
            self.duty_left, self.duty_right = target_left, target_right
        self.v, self.omega = forward(_saturate(self.duty_left), _saturate(self.duty_right), self._kinematics)

    def predict(self, dt):
        """Pose after dt at the current (v, omega), integrated exactly along the arc."""
        theta_next = self.theta + self.omega * dt
        if abs(self.omega) > 1e-9:
            radius = self.v / self.omega
            x = self.x + radius * (math.sin(theta_next) - math.sin(self.theta))
            y = self.y - radius * (math.cos(theta_next) - math.cos(self.theta))
        else:
            x = self.x + self.v * dt * math.cos(self.theta)
            y = self.y + self.v * dt * math.sin(self.theta)
        return x, y, math.atan2(math.sin(theta_next), math.cos(theta_next))

    def place(self, x, y, theta):
        self.x, self.y, self.theta = x, y, math.atan2(math.sin(theta), math.cos(theta))

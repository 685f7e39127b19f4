"""Duckiebot differential-drive kinematics (docs/interfaces.md section 5).

Inverse: car command (v, omega) -> wheel duty cycles, as dt-car-interface did in
2019; forward: duty cycles -> (v, omega), used by the simulator and for checks.
"""
from dataclasses import dataclass

from city_rescue.common.params import param

# Keys of a Duckietown calibration file that carry no kinematics parameter.
METADATA_KEYS = frozenset({"calibration_time"})
_POSITIVE = {"low": 0.0, "low_open": True}


@dataclass(frozen=True)
class KinematicsParams:
    """Loaded with common/params.from_dict (config/kinematics.yaml, then the robot's calibration
    file with ignore=METADATA_KEYS); values that would divide by zero or invert a wheel are refused."""
    gain: float = 1.0
    trim: float = 0.0
    baseline: float = param(0.1, **_POSITIVE)     # m, wheel distance
    radius: float = param(0.0318, **_POSITIVE)    # m, wheel radius
    k: float = param(27.0, **_POSITIVE)           # motor constant: rad/s of the wheel at duty 1 and gain 1
    limit: float = param(1.0, **_POSITIVE)        # duty-cycle saturation
    v_max: float = param(1.0, **_POSITIVE)        # m/s
    omega_max: float = param(8.0, **_POSITIVE)    # rad/s

    def __post_init__(self):
        if not (self.gain - abs(self.trim)) > 0:
            raise ValueError("gain %r with trim %r drives a wheel backwards (need gain > |trim|)"
                             % (self.gain, self.trim))


def _clip(value, bound):
    return max(-bound, min(bound, value))


def inverse(v, omega, params=KinematicsParams()):
    """(v m/s, omega rad/s) -> (duty_left, duty_right), clamped as upstream."""
    v = _clip(v, params.v_max)
    omega = _clip(omega, params.omega_max)
    k_r_inv = (params.gain + params.trim) / params.k
    k_l_inv = (params.gain - params.trim) / params.k
    omega_r = (v + 0.5 * omega * params.baseline) / params.radius
    omega_l = (v - 0.5 * omega * params.baseline) / params.radius
    return (_clip(omega_l * k_l_inv, params.limit), _clip(omega_r * k_r_inv, params.limit))


def forward(duty_left, duty_right, params=KinematicsParams()):
    """(duty_left, duty_right) -> (v, omega): the motion the wheels actually produce."""
    omega_r = duty_right * params.k / (params.gain + params.trim)
    omega_l = duty_left * params.k / (params.gain - params.trim)
    v = params.radius * (omega_r + omega_l) / 2.0
    omega = params.radius * (omega_r - omega_l) / params.baseline
    return v, omega

"""Duckiebot differential-drive kinematics (docs/interfaces.md section 5).

Inverse: car command (v, omega) -> wheel duty cycles, as dt-car-interface did in
2019; forward: duty cycles -> (v, omega), used by the simulator and for checks.
"""
from dataclasses import dataclass, fields

from city_rescue.common.param_checks import finite_number, reject_unknown_keys

# Keys of a Duckietown calibration file that carry no kinematics parameter.
METADATA_KEYS = frozenset({"calibration_time"})


@dataclass(frozen=True)
class KinematicsParams:
    gain: float = 1.0
    trim: float = 0.0
    baseline: float = 0.1     # m, wheel distance
    radius: float = 0.0318    # m, wheel radius
    k: float = 27.0           # motor constant: rad/s of the wheel at duty 1 and gain 1
    limit: float = 1.0        # duty-cycle saturation
    v_max: float = 1.0        # m/s
    omega_max: float = 8.0    # rad/s

    @classmethod
    def from_dict(cls, values, source="kinematics parameters", base=None):
        """Build from a calibration dict; missing keys keep the values of `base` (default: the
        defaults), unknown keys and values that make the wheels undrivable are refused."""
        reject_unknown_keys(cls, values, source, also_allowed=METADATA_KEYS)
        known = {f.name for f in fields(cls)}
        merged = {f.name: getattr(base or cls(), f.name) for f in fields(cls)}
        merged.update({key: finite_number(value, key, source)
                       for key, value in values.items() if key in known})
        params = cls(**merged)
        params.check(source)
        return params

    def check(self, source="kinematics parameters"):
        """Refuse values that would divide by zero or invert a wheel."""
        for name in ("baseline", "radius", "k", "limit", "v_max", "omega_max"):
            if not getattr(self, name) > 0:
                raise ValueError("%s: %s must be > 0, got %r" % (source, name, getattr(self, name)))
        if not (self.gain - abs(self.trim)) > 0:
            raise ValueError("%s: gain %r with trim %r drives a wheel backwards (need gain > |trim|)"
                             % (source, self.gain, self.trim))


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

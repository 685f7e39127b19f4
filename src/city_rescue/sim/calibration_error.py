"""Tower poses as a lab knows them: the true poses plus a seeded calibration error.

The simulator renders with the true tower poses; a real lab localizes with poses from its
ground-tag calibration, which are off by a few centimetres and about a degree even with
several floor tags (docs/watchtowers.md: multi-tag anchoring is what makes cm accuracy possible;
a single tag is off by 2-12 cm and 4-12 deg). Localizing simulated detections with the exact
render poses would make sub-millimetre accuracy look achievable.
"""
import random
from dataclasses import dataclass, replace

from city_rescue.common.param_checks import reject_unknown_keys
from city_rescue.common.watchtowers import WatchtowerConfig


@dataclass(frozen=True)
class CalibrationError:
    """Standard deviations of the error of each tower's calibrated pose (0 everywhere: exact)."""
    position_m: float = 0.02      # per horizontal axis
    height_m: float = 0.01
    angle_deg: float = 1.0        # per angle: yaw, pitch, roll

    @classmethod
    def from_dict(cls, values, source="calibration_error"):
        values = dict(values or {})
        reject_unknown_keys(cls, values, source)
        try:
            params = cls(**{k: float(v) for k, v in values.items()})
        except (TypeError, ValueError) as error:
            raise ValueError("%s: bad value (%s)" % (source, error))
        if min(params.position_m, params.height_m, params.angle_deg) < 0.0:
            raise ValueError("%s: standard deviations must be >= 0, got %s" % (source, values))
        return params


def miscalibrated(config, params=CalibrationError(), seed=0):
    """The WatchtowerConfig a lab would have calibrated: every tower moved and turned by a
    seeded Gaussian error (the same seed, the same errors)."""
    rng = random.Random("calibration/%s" % seed)
    towers = []
    for tower in config:
        x, y, z = tower.position
        towers.append(replace(
            tower, position=(x + rng.gauss(0.0, params.position_m), y + rng.gauss(0.0, params.position_m),
                             z + rng.gauss(0.0, params.height_m)),
            yaw_deg=tower.yaw_deg + rng.gauss(0.0, params.angle_deg),
            pitch_deg=tower.pitch_deg + rng.gauss(0.0, params.angle_deg),
            roll_deg=tower.roll_deg + rng.gauss(0.0, params.angle_deg)))
    return WatchtowerConfig(config.map_name, tuple(towers), config.camera,
                            "%s with a simulated calibration error" % config.source)

"""Tower poses as a lab knows them: the true poses plus a seeded calibration error.

The simulator renders with the true tower poses; a real lab localizes with poses from its
ground-tag calibration, which are off by a few centimetres and about a degree even with
several floor tags (docs/watchtowers.md: multi-tag anchoring is what makes cm accuracy possible;
a single tag is off by 2-12 cm and 4-12 deg). Localizing simulated detections with the exact
render poses would make sub-millimetre accuracy look achievable.
"""
import os
import random
from dataclasses import dataclass, replace

import yaml

from city_rescue.common.params import from_dict
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.common.watchtowers import WatchtowerConfig

SIM_WATCHTOWERS_CONFIG = os.path.join(PACKAGE_ROOT, "config", "sim_watchtowers.yaml")


@dataclass(frozen=True)
class CalibrationError:
    """Standard deviations of the error of each tower's calibrated pose (0 everywhere: exact)."""
    PARAM_CHECKS = {"low": 0.0}
    position_m: float = 0.02      # per horizontal axis
    height_m: float = 0.01
    angle_deg: float = 1.0        # per angle: yaw, pitch, roll


def configured_calibration_error(path=SIM_WATCHTOWERS_CONFIG):
    """The calibration_error section of config/sim_watchtowers.yaml (the demo's, the scenarios'
    and bench_camera_accuracy's); ParamError naming the file and the key."""
    with open(path) as stream:
        section = (yaml.safe_load(stream) or {}).get("calibration_error", {})
    return from_dict(CalibrationError, section, "%s: calibration_error" % path)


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

"""The one pose type of a bot, from the localizer's output through the rescue centre.

Map frame, wheel-axis centre, heading counter-clockwise from +x in radians. Degrees appear
only where a message carries them (/simple_loc_bots, BotStatus): ros/conversions converts.
"""
import math
from dataclasses import dataclass
from typing import Optional


@dataclass(frozen=True)
class Pose2D:
    x: float                        # m
    y: float                        # m
    heading_rad: float
    stamp: Optional[float] = None   # s, image time of the observation (None: a place, not a sighting)

    @property
    def finite(self):
        return math.isfinite(self.x) and math.isfinite(self.y) and math.isfinite(self.heading_rad)

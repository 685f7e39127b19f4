"""One pose per bot from several towers that see it at about the same image time.

Every new tower estimate is fused with the latest estimate of each other tower whose
image stamp lies within `window` seconds of it. The estimates agreeing (within
`outlier_distance` and `outlier_heading_deg`) with the one most others agree with are
averaged with weights 1 / sigma^2; the rest are outliers (the majority wins; of two
towers that disagree, the more precise one). Output stamps per bot never go backwards:
an estimate older than the bot's last output still counts in later fusions but produces
no output of its own.
"""
import math
from dataclasses import dataclass

from city_rescue.common.angles import wrap_angle



@dataclass(frozen=True)
class TowerEstimate:
    """One tower's estimate of one bot's floor pose at an image time."""

    bot: int
    tower: str
    stamp: float      # image time, s
    x: float
    y: float
    heading: float    # rad, CCW from +x
    sigma: float      # 1-sigma position uncertainty, m
    settled: bool = True   # False: the tower's pose is still being refined (estimator offsets)


@dataclass(frozen=True)
class FusedEstimate:
    bot: int
    stamp: float
    x: float
    y: float
    heading: float
    sigma: float          # 1-sigma position uncertainty of the fused estimate, m
    towers: tuple         # towers whose estimates were averaged


@dataclass(frozen=True)
class FusionParams:
    window: float = 0.06              # s: frames of different towers fused together
    outlier_distance: float = 0.10    # m
    outlier_heading_deg: float = 30.0


class Fusion:
    """Per-bot fusion state: the latest estimate of every tower and the last output."""

    def __init__(self, params=FusionParams()):
        self.params = params
        self._latest = {}          # bot -> {tower: TowerEstimate}
        self._last_output = {}     # bot -> stamp of the last FusedEstimate

    def add(self, estimate):
        """Fuse a new estimate; returns (FusedEstimate or None, reason when None)."""
        towers = self._latest.setdefault(estimate.bot, {})
        previous = towers.get(estimate.tower)
        if previous is None or estimate.stamp >= previous.stamp:
            towers[estimate.tower] = estimate
        if estimate.stamp < self._last_output.get(estimate.bot, -math.inf):
            return None, "out_of_order"
        candidates = [estimate] + [
            e for tower, e in towers.items()
            if tower != estimate.tower and abs(e.stamp - estimate.stamp) <= self.params.window]
        kept = self._consistent(candidates)
        if estimate not in kept:
            return None, "outlier"
        self._last_output[estimate.bot] = estimate.stamp
        return _weighted_mean(estimate.bot, estimate.stamp, kept), None

    def last_output_stamp(self, bot):
        return self._last_output.get(bot)

    def _agree(self, a, b):
        return (math.hypot(a.x - b.x, a.y - b.y) <= self.params.outlier_distance
                and abs(wrap_angle(a.heading - b.heading))
                <= math.radians(self.params.outlier_heading_deg))

    def _consistent(self, candidates):
        """The candidates agreeing with the one most others agree with (ties: by weight)."""
        if len(candidates) == 1:
            return candidates

        def support(c):
            agreeing = [o for o in candidates if self._agree(c, o)]
            return (len(agreeing), sum(_weight(o) for o in agreeing), c.stamp)

        reference = max(candidates, key=support)
        return [c for c in candidates if self._agree(reference, c)]


def _weight(estimate):
    return 1.0 / (estimate.sigma * estimate.sigma)


def _weighted_mean(bot, stamp, estimates):
    weights = [_weight(e) for e in estimates]
    total = sum(weights)
    x = sum(w * e.x for w, e in zip(weights, estimates)) / total
    y = sum(w * e.y for w, e in zip(weights, estimates)) / total
    heading = math.atan2(sum(w * math.sin(e.heading) for w, e in zip(weights, estimates)),
                         sum(w * math.cos(e.heading) for w, e in zip(weights, estimates)))
    towers = tuple(sorted(e.tower for e in estimates))
    return FusedEstimate(bot, stamp, x, y, heading, math.sqrt(1.0 / total), towers)

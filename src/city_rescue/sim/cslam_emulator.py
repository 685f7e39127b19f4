"""Emulated cslam graph optimiser: what `/cslam_markers` carried in a 2019 autolab.

cslam anchored every watchtower by ground tags, which left each tower pose a few cm
and degrees off (docs/watchtowers.md: 2 to 12 cm, 4 to 12 deg with one anchor tag), and
it optimised the graph once every 5 s with a result 2 to 4 s old when it came out.
This module reproduces exactly that from the ground truth: tower poses perturbed
once per run, bot poses sampled every `refresh_s`, published `lag` seconds later
(lag drawn in `lag_s` per optimisation), with a small position error.
"""
import math
from dataclasses import dataclass
from typing import Tuple

import numpy as np

from city_rescue.common.angles import wrap_angle
from city_rescue.common.params import param
from city_rescue.common.pose_math import rot_x, rot_y, rot_z


@dataclass(frozen=True)
class CslamParams:
    tower_position_error_m: float = 0.04     # std dev per axis
    tower_angle_error_deg: float = 3.0       # std dev per axis
    bot_position_error_m: float = 0.02       # std dev per axis
    bot_heading_error_deg: float = 3.0
    refresh_s: float = param(5.0, low=0.0, low_open=True)    # one optimisation every ...
    lag_s: Tuple[float, float] = param((2.0, 4.0), low=0.0, ordered=True)   # output this old


@dataclass(frozen=True)
class TowerEstimate:
    name: str
    number: int
    position: np.ndarray       # optical centre, map frame
    rotation: np.ndarray       # R_map_cam as cslam estimated it


@dataclass(frozen=True)
class BotEstimate:
    bot_number: int
    x: float
    y: float
    theta: float               # rad
    stamp: float               # the (old) time this estimate describes


class CslamEmulator:
    """Tower estimates (fixed per run) and bot estimates (refreshed, stale)."""

    def __init__(self, towers, params=CslamParams(), seed=0, start_time=0.0):
        """towers: city_rescue.common.watchtowers.Watchtower objects (their true poses)."""
        self.params = params
        self._rng = np.random.default_rng(seed)
        angle_sigma = math.radians(params.tower_angle_error_deg)
        estimates = []
        for tower in sorted(towers, key=lambda t: t.name):
            true_pose = tower.map_from_camera
            position_error = self._rng.normal(scale=params.tower_position_error_m, size=3)
            roll, pitch, yaw = self._rng.normal(scale=angle_sigma, size=3)
            # The error is a small rotation of the whole camera, expressed in the map frame.
            error_rotation = rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)
            estimates.append(TowerEstimate(tower.name, tower.number, true_pose[:3, 3] + position_error,
                                           error_rotation @ true_pose[:3, :3]))
        self.towers = estimates
        self._next_optimisation = start_time + params.refresh_s
        self._running = []          # (publish_at, [BotEstimate]) optimisations not out yet
        self.bots = []              # latest published bot estimates

    def step(self, now, bots):
        """Feed a ground-truth snapshot (bots: (bot_number, x, y, theta)); True when `bots` changed."""
        if now >= self._next_optimisation:
            self._next_optimisation = max(self._next_optimisation + self.params.refresh_s, now)
            lag = self._rng.uniform(*self.params.lag_s)
            self._running.append((now + lag, [self._estimate(b, now) for b in bots]))
        finished = [r for r in self._running if r[0] <= now]
        if not finished:
            return False
        self._running = [r for r in self._running if r[0] > now]
        self.bots = max(finished, key=lambda r: r[0])[1]
        return True

    def _estimate(self, bot, stamp):
        bot_number, x, y, theta = bot
        dx, dy = self._rng.normal(scale=self.params.bot_position_error_m, size=2)
        dtheta = self._rng.normal(scale=math.radians(self.params.bot_heading_error_deg))
        return BotEstimate(int(bot_number), x + dx, y + dy, wrap_angle(theta + dtheta), stamp)

"""Per-tower offset calibration against cslam, and the file that keeps the offsets.

The 2019 procedure placed one bot in a tower's view and took offset = own estimate -
cslam estimate, pairing whatever arrived last (the bot had to stand still, cslam lags
2-4 s). Here each cslam pose of the bot is paired with the tower's own raw estimate
closest to the cslam pose's stamp (within `match_window`), and the offset is the
median over all pairs, so a slowly moving bot calibrates too and single bad frames do
not count. Offsets (dx, dy, dtheta) are subtracted from that tower's estimates.

Offsets file (YAML), one section per localization mode since each mode has its own bias:
    offsets:
      legacy:
        watchtower101: {dx: 0.12, dy: -0.03, dtheta_deg: 1.5, samples: 40, bot: 26}
      full_chain: {}
"""
import bisect
import math
import os
import statistics
import tempfile
from dataclasses import dataclass

import yaml

from city_rescue.common.angles import wrap_angle
from city_rescue.common.naming import tower_name
from city_rescue.common.errors import FileProblem

MODES = ("full_chain", "legacy")


class OffsetFileError(FileProblem):
    """An offsets file that cannot be used."""


@dataclass(frozen=True)
class Offset:
    dx: float
    dy: float
    dtheta: float        # rad
    samples: int = 0
    bot: int = 0         # bot used for the measurement (0: unknown)

    def apply(self, x, y, heading):
        """Corrected pose: the measured offset removed."""
        return x - self.dx, y - self.dy, wrap_angle(heading - self.dtheta)


class OffsetStore:
    """Committed offsets: mode -> tower -> Offset."""

    def __init__(self):
        self._offsets = {mode: {} for mode in MODES}

    def get(self, mode, tower):
        return self._offsets[mode].get(tower)

    def set(self, mode, tower, offset):
        self._offsets[mode][tower] = offset

    def calibrated(self, mode):
        return set(self._offsets[mode])

    def to_dict(self):
        return {"offsets": {mode: {
            tower: {"dx": round(o.dx, 6), "dy": round(o.dy, 6),
                    "dtheta_deg": round(math.degrees(o.dtheta), 4),
                    "samples": o.samples, "bot": o.bot}
            for tower, o in sorted(towers.items())} for mode, towers in self._offsets.items()}}


def load_offsets(path):
    """Offsets from a file; a missing file is an empty store (nothing calibrated yet)."""
    store = OffsetStore()
    if not path or not os.path.exists(path):
        return store
    try:
        with open(path) as stream:
            data = yaml.safe_load(stream) or {}
    except (OSError, yaml.YAMLError) as error:
        raise OffsetFileError(path, "cannot read offsets: %s" % error)
    sections = data.get("offsets") if isinstance(data, dict) else None
    if not isinstance(sections, dict):
        raise OffsetFileError(path, "expected a mapping 'offsets: {full_chain: ..., legacy: ...}'")
    for mode, towers in sections.items():
        if mode not in MODES:
            raise OffsetFileError(path, "unknown mode %r (modes: %s)" % (mode, ", ".join(MODES)))
        for tower, entry in (towers or {}).items():
            store.set(mode, _tower(path, tower), _offset(path, tower, entry))
    return store


def save_offsets(store, path):
    """Write atomically (a crash mid-write must not lose the calibrated offsets)."""
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=directory, prefix=".offsets-", suffix=".yaml")
    with os.fdopen(handle, "w") as stream:
        stream.write("# Watchtower offsets of simple_localization (written by the node).\n")
        yaml.safe_dump(store.to_dict(), stream, default_flow_style=False, sort_keys=False)
    os.replace(temporary, path)


def _tower(path, name):
    if not isinstance(name, str) or tower_name(name) != name:
        raise OffsetFileError(path, "%r is not a watchtower name" % (name,))
    return name


def _offset(path, tower, entry):
    try:
        values = [float(entry[key]) for key in ("dx", "dy", "dtheta_deg")]
        if not all(math.isfinite(v) for v in values):
            raise ValueError("not finite")
        return Offset(values[0], values[1], math.radians(values[2]),
                      int(entry.get("samples", 0)), int(entry.get("bot", 0)))
    except (TypeError, KeyError, ValueError, AttributeError) as error:
        raise OffsetFileError(path, "%s: needs finite dx, dy, dtheta_deg (%s)" % (tower, error))


class OffsetMeasurement:
    """An offset being measured for one tower with one bot."""

    def __init__(self, tower, bot, match_window=0.25, history=10.0):
        self.tower = tower
        self.bot = bot
        self.match_window = match_window
        self.history = history
        self._stamps = []       # own raw estimates, sorted by stamp
        self._poses = []
        self._differences = []  # (dx, dy, dtheta) per paired cslam pose
        self._paired_stamps = set()

    @property
    def samples(self):
        return len(self._differences)

    def add_estimate(self, stamp, x, y, heading):
        """The tower's raw (uncorrected) estimate of the calibration bot."""
        index = bisect.bisect(self._stamps, stamp)
        self._stamps.insert(index, stamp)
        self._poses.insert(index, (x, y, heading))
        cutoff = bisect.bisect_left(self._stamps, self._stamps[-1] - self.history)
        del self._stamps[:cutoff], self._poses[:cutoff]

    def add_reference(self, stamp, x, y, heading):
        """A cslam pose of the bot for `stamp`; True when it was paired with an estimate."""
        if stamp in self._paired_stamps or not self._stamps:
            return False
        index = bisect.bisect(self._stamps, stamp)
        nearby = [i for i in (index - 1, index) if 0 <= i < len(self._stamps)]
        best = min(nearby, key=lambda i: abs(self._stamps[i] - stamp))
        if abs(self._stamps[best] - stamp) > self.match_window:
            return False
        own_x, own_y, own_heading = self._poses[best]
        self._differences.append((own_x - x, own_y - y, wrap_angle(own_heading - heading)))
        self._paired_stamps.add(stamp)
        return True

    def offset(self):
        """Median offset over all pairs, or None before the first pair."""
        if not self._differences:
            return None
        dx, dy, dtheta = (statistics.median(values) for values in zip(*self._differences))
        return Offset(dx, dy, dtheta, self.samples, self.bot)


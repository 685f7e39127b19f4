"""Per-bot state estimator: delayed, out-of-order tower estimates in, smooth poses out.

Each tower's detections reach the server 0.15-0.25 s after the image time, interleaved
out of stamp order across towers. A constant-velocity Kalman filter per bot (x, y and
heading each with its rate, white-acceleration process noise) takes every tower
estimate at its image stamp: a late one is inserted where it belongs and the filter
is replayed from the state just before it (`history` seconds of estimates are kept
for that), so no plausible detection is lost and towers that see the same bot
average instead of taking turns. An estimate newer than every other gives an output
at its stamp: outputs per bot are in stamp order and never repeat a stamp, so
differentiating them gives the bot's speed, not the towers' disagreement. A late
estimate corrects the next output instead.

Zero-velocity hypothesis: a constant-velocity filter keeps taking the towers' noise for
motion, so a bot standing still seems to creep at centimetres per second. At each
output the least-squares speed over the last `still_window` seconds of used estimates
is tested against `still_speed` (well above that fit's noise, a few mm/s, and below
the slowest driving, 0.05 m/s). Below it the output mixes what the standing hypothesis
estimates (the window's mean position, zero velocity) with the filter's state, weighted
1 - (speed / still_speed)^2, times 1 - (d / still_distance)^2 for the filter's distance
d from that mean (the filter follows a start at once, the window's fit only after a
while): a bot surely standing is output at its mean, and the first motion moves the
output over to the filter within about a tenth of a second, smoothly, not in one jump. The filter
itself runs on unchanged, so the first motion finds it up to date (no lag to catch
up when the hypothesis is dropped).

Gating: an estimate farther than `gate_sigma` standard deviations of the innovation
(and `gate_distance`) from the prediction is an outlier, counted and not used; after
`reset_after_outliers` outliers in a row, or `reset_gap` seconds without a used
estimate, the filter restarts from the latest estimate (a bot lifted and put down).
A tower most of whose kept estimates of the bot failed the gate is distrusted: its
estimates are used only within `distrust_sigma` innovation sigmas (no `gate_distance`
leeway), so a tower biased by about the gate (an unrefined tower's far PnP depths: 6-16 cm
in bench_localization_lab) cannot pull the bot with the few that happen to fall inside.

Tower offsets: a tower whose pose is a few mm to cm off (not refined by floor tags, or its
refinement still filling) puts every estimate of a bot off by about the same vector, which
the filter takes for fresh noise: the output moves toward whichever tower reported last
(0.3 m/s implied speed for a still bot on robotarium1). Each tower's offset on each bot is
learnt from the moments another tower saw the bot within `offset_window` (alone, a tower has
nothing to be compared with): a share `offset_gain` of its difference from the others, and
the weighted mean offset of the towers that saw the bot recently is removed, so the towers are
brought to agree without moving the bot. Estimates are corrected by their tower's offset when
they arrive. An offset is at most `offset_max`, so a tower farther off still meets the gate
(and FloorCheck, which uses the floor tags, still warns about it), and is forgotten after
`offset_memory` s without a used estimate of that bot. An estimate flagged not `settled` (its
tower's pose refinement still filling, drifting fit by fit) neither teaches nor carries an
offset, nor serves as the others' reference.
"""
import bisect
import math
from dataclasses import dataclass, replace

from city_rescue.common.angles import wrap_angle


@dataclass(frozen=True)
class EstimatorParams:
    acceleration_sigma: float = 0.2       # m/s^2: white-acceleration spectral density^0.5
    yaw_acceleration_sigma: float = 6.0   # rad/s^2
    initial_speed_sigma: float = 0.3      # m/s: velocity uncertainty of a new track
    initial_yaw_rate_sigma: float = 2.0   # rad/s
    history: float = 0.6                  # s of estimates kept for late ones (> max delay spread)
    gate_sigma: float = 5.0               # innovation beyond this many sigmas ...
    gate_distance: float = 0.08           # ... and beyond this distance (m) is an outlier
    gate_heading_deg: float = 45.0        # heading innovation beyond this is an outlier
    reset_after_outliers: int = 8         # outliers in a row restart the track
    reset_gap: float = 1.0                # s without a used estimate restart the track
    output_period: float = 0.05           # s of image time at least between two outputs
    still_window: float = 0.5             # s of used estimates the zero-velocity test fits
    still_speed: float = 0.02             # m/s: a fitted speed below this means standing still
    still_min_estimates: int = 6          # fewer in the window: no test
    still_distance: float = 0.005         # m: the filter this far from the window's mean: moving
    distrust_sigma: float = 3.0           # a tower most of whose kept estimates failed the
                                          # gate is used only this close (innovation sigmas)
    offset_gain: float = 0.02             # share of a co-observed difference learnt into the
                                          # tower's offset
    offset_max: float = 0.03              # m: a tower's learnt offset is at most this
    offset_window: float = 0.04           # s: another tower's used estimate this close in stamp
                                          # makes an estimate co-observed
    offset_memory: float = 2.0            # s without a used estimate of the bot: offset forgotten

    def __post_init__(self):
        numbers = {k: float(getattr(self, k)) for k in self.__dataclass_fields__}
        if not all(math.isfinite(v) and v > 0 for v in numbers.values()):
            raise ValueError("estimator parameters must be finite and > 0, got %r" % numbers)


@dataclass(frozen=True)
class BotState:
    """A bot's estimated pose and velocity at an image time (map frame)."""

    bot: int
    stamp: float
    x: float
    y: float
    heading: float        # rad
    vx: float             # m/s
    vy: float
    yaw_rate: float       # rad/s
    sigma: float          # 1-sigma position uncertainty, m
    towers: tuple         # towers whose estimates were used within `history`

    @property
    def speed(self):
        return math.hypot(self.vx, self.vy)


class _Axis:
    """One constant-velocity Kalman filter: value, rate and their covariance (a, b; b, c)."""

    __slots__ = ("value", "rate", "a", "b", "c")

    def __init__(self, value, rate, a, b, c):
        self.value, self.rate, self.a, self.b, self.c = value, rate, a, b, c

    def copy(self):
        return _Axis(self.value, self.rate, self.a, self.b, self.c)

    def predict(self, dt, q):
        if dt <= 0.0:
            return
        a, b, c = self.a, self.b, self.c
        self.value += self.rate * dt
        self.a = a + 2.0 * dt * b + dt * dt * c + q * dt ** 3 / 3.0
        self.b = b + dt * c + q * dt * dt / 2.0
        self.c = c + q * dt

    def update(self, innovation, variance):
        a, b = self.a, self.b
        s = a + variance
        k0, k1 = a / s, b / s
        self.value += k0 * innovation
        self.rate += k1 * innovation
        self.a, self.b, self.c = a - k0 * a, b - k0 * b, self.c - k1 * b


class _Filter:
    __slots__ = ("stamp", "x", "y", "heading")

    def __init__(self, stamp, x, y, heading):
        self.stamp, self.x, self.y, self.heading = stamp, x, y, heading

    def copy(self):
        return _Filter(self.stamp, self.x.copy(), self.y.copy(), self.heading.copy())


class _Track:
    """One bot: estimates of the last `history` s (by stamp) and the filter after each."""

    def __init__(self):
        self.stamps = []
        self.estimates = []
        self.states = []       # filter after estimates[i] (None: it was an outlier)
        self.used = []         # whether estimates[i] was used
        self.passes = []       # whether estimates[i] passed the gate (used unless distrusted)
        self.base = None       # filter before estimates[0]
        self.trimmed = False   # estimates older than estimates[0] were forgotten
        self.outliers_in_row = 0
        self.last_output = -math.inf


class _Offset:
    """A tower's learnt steady offset on one bot (m, map frame) relative to the other towers."""

    __slots__ = ("x", "y", "last_used", "weight")

    def __init__(self):
        self.x = self.y = 0.0
        self.last_used = -math.inf
        self.weight = 0.0


class StateEstimator:
    """Bot states from TowerEstimates (city_rescue.localization.fusion), any arrival order."""

    def __init__(self, params=EstimatorParams(), heading_sigma=lambda sigma: sigma / 0.0325):
        self.params = params
        self.heading_sigma = heading_sigma
        self._tracks = {}
        self._offsets = {}     # bot -> {tower: _Offset}

    def add(self, estimate):
        """Take one tower estimate; returns (BotState or None, reason when None).

        Reasons: "late" (used, corrects later outputs), "outlier", "too_late" (older
        than the kept history: not used)."""
        if not estimate.settled:
            self.forget_offset(estimate.bot, estimate.tower)
        offset = self._offset(estimate)
        estimate = replace(estimate, x=estimate.x - offset.x, y=estimate.y - offset.y)
        track = self._tracks.get(estimate.bot)
        newest = track.stamps[-1] if track and track.stamps else -math.inf
        if track is None or estimate.stamp > newest + self.params.reset_gap \
                or (track.outliers_in_row >= self.params.reset_after_outliers
                    and estimate.stamp > newest):
            last_output = track.last_output if track else -math.inf
            track = self._tracks[estimate.bot] = _Track()
            track.last_output = last_output
            track.base = self._initial(estimate)
        if track.stamps and estimate.stamp < track.stamps[0]:
            if track.trimmed:
                return None, "too_late"
            track.base = self._initial(estimate)    # a new track's first arrival was not its oldest
        index = bisect.bisect_right(track.stamps, estimate.stamp)
        track.stamps.insert(index, estimate.stamp)
        track.estimates.insert(index, estimate)
        track.states.insert(index, None)
        track.used.insert(index, False)
        track.passes.insert(index, False)
        self._replay(track, index)
        if track.used[index] and estimate.settled:
            self._learn_offset(track, index, offset)
        position = index - self._forget_old(track)
        if position < 0:
            return None, "too_late"
        is_newest = position == len(track.estimates) - 1
        if not track.used[position]:
            if is_newest:
                track.outliers_in_row += 1
            return None, "outlier"
        if is_newest:
            track.outliers_in_row = 0
        if not is_newest:
            return None, "late"
        if estimate.stamp < track.last_output + self.params.output_period:
            return None, "between_outputs"
        track.last_output = estimate.stamp
        state = self._state(estimate.bot, track, track.states[position])
        standing = self._standing(track, position)
        if standing is not None:
            x, y, weight = standing
            apart = ((state.x - x) ** 2 + (state.y - y) ** 2) / self.params.still_distance ** 2
            weight *= max(0.0, 1.0 - apart)
            moving = 1.0 - weight
            state = replace(state, x=weight * x + moving * state.x, y=weight * y + moving * state.y,
                            vx=moving * state.vx, vy=moving * state.vy)
        return state, None

    def state_at(self, bot, stamp):
        """The bot's latest filter state predicted to `stamp` (no measurement), or None."""
        track = self._tracks.get(bot)
        if track is None:
            return None
        latest = self._latest_filter(track, len(track.states))
        state = latest.copy()
        self._predict(state, stamp)
        return self._state(bot, track, state)

    def offset(self, bot, tower):
        """(dx, dy) learnt for `tower`'s estimates of `bot` (subtracted from them), m."""
        offset = self._offsets.get(bot, {}).get(tower)
        return (offset.x, offset.y) if offset is not None else (0.0, 0.0)

    def forget_offset(self, bot, tower):
        """The tower's estimates of the bot changed kind (its pose refined from the floor tags, or
        no longer): what was learnt of their offset no longer holds."""
        self._offsets.get(bot, {}).pop(tower, None)

    # ------------------------------------------------------------------ internals

    def _offset(self, estimate):
        towers = self._offsets.setdefault(estimate.bot, {})
        offset = towers.get(estimate.tower)
        if offset is None or estimate.stamp > offset.last_used + self.params.offset_memory:
            offset = towers[estimate.tower] = _Offset()
        return offset

    def _learn_offset(self, track, index, offset):
        """Move the tower's offset by a share of its difference from the other towers' used
        estimates within offset_window (the latest of each, moved to its stamp with the filter's
        velocity; no other tower: nothing to learn), then remove the weighted mean offset of the
        towers that saw the bot within offset_memory: the towers are brought to agree, the bot is
        not moved (a mean over only the towers seeing it now would shift the others')."""
        p = self.params
        estimate = track.estimates[index]
        offset.last_used = max(offset.last_used, estimate.stamp)
        offset.weight = 1.0 / estimate.sigma ** 2
        others = {}
        for j in range(bisect.bisect_left(track.stamps, estimate.stamp - p.offset_window),
                       bisect.bisect_right(track.stamps, estimate.stamp + p.offset_window)):
            other = track.estimates[j]
            if track.used[j] and other.settled and other.tower != estimate.tower:
                nearest = others.get(other.tower)
                if nearest is None or (abs(other.stamp - estimate.stamp)
                                       < abs(nearest.stamp - estimate.stamp)):
                    others[other.tower] = other
        if not others:
            return
        state = self._latest_filter(track, index + 1)
        total = x = y = 0.0
        for other in others.values():
            weight = 1.0 / other.sigma ** 2
            lead = estimate.stamp - other.stamp
            total += weight
            x += weight * (other.x + state.x.rate * lead)
            y += weight * (other.y + state.y.rate * lead)
        offset.x += p.offset_gain * (estimate.x - x / total)
        offset.y += p.offset_gain * (estimate.y - y / total)
        towers = [o for o in self._offsets[estimate.bot].values()
                  if o.last_used >= estimate.stamp - p.offset_memory]
        total = sum(o.weight for o in towers)
        mean_x = sum(o.weight * o.x for o in towers) / total
        mean_y = sum(o.weight * o.y for o in towers) / total
        for o in towers:
            o.x -= mean_x
            o.y -= mean_y
            size = math.hypot(o.x, o.y)
            if size > p.offset_max:
                o.x, o.y = o.x * p.offset_max / size, o.y * p.offset_max / size

    def _initial(self, estimate):
        p = self.params
        variance = estimate.sigma ** 2
        heading_variance = self.heading_sigma(estimate.sigma) ** 2
        speed = p.initial_speed_sigma ** 2
        return _Filter(estimate.stamp,
                       _Axis(estimate.x, 0.0, variance, 0.0, speed),
                       _Axis(estimate.y, 0.0, variance, 0.0, speed),
                       _Axis(estimate.heading, 0.0, heading_variance, 0.0,
                             p.initial_yaw_rate_sigma ** 2))

    def _latest_filter(self, track, before):
        for i in range(before - 1, -1, -1):
            if track.states[i] is not None:
                return track.states[i]
        return track.base

    def _predict(self, state, stamp):
        dt = stamp - state.stamp
        if dt > 0.0:
            q = self.params.acceleration_sigma ** 2
            state.x.predict(dt, q)
            state.y.predict(dt, q)
            state.heading.predict(dt, self.params.yaw_acceleration_sigma ** 2)
            state.stamp = stamp

    def _replay(self, track, start):
        # States are never changed once stored: each step works on a copy of the one before.
        state = self._latest_filter(track, start)
        tally = {}             # tower -> [estimates failing the gate, passing it] so far
        for i in range(start):
            tally.setdefault(track.estimates[i].tower, [0, 0])[track.passes[i]] += 1
        for i in range(start, len(track.estimates)):
            estimate = track.estimates[i]
            candidate = state.copy()
            self._predict(candidate, estimate.stamp)
            passes = track.passes[i] = self._fits(candidate, estimate)
            verdicts = tally.setdefault(estimate.tower, [0, 0])
            verdicts[passes] += 1
            if passes and (verdicts[0] <= verdicts[1]
                           or self._fits(candidate, estimate, self.params.distrust_sigma)):
                self._update(candidate, estimate)
                track.used[i] = True
                state = track.states[i] = candidate
            else:
                track.states[i] = None
                track.used[i] = False

    def _standing(self, track, last):
        """(mean x, mean y, weight) of the used estimates up to `last` within still_window
        when their least-squares speed v is below still_speed, weight 1 - (v / still_speed)^2
        (1: surely standing, 0: at the threshold); None otherwise."""
        p = self.params
        start = track.stamps[last] - p.still_window
        points = []
        for j in range(last, -1, -1):
            if track.stamps[j] < start:
                break
            if track.used[j]:
                e = track.estimates[j]
                points.append((e.stamp, e.x, e.y))
        n = len(points)
        if n < p.still_min_estimates:
            return None
        mean_t = sum(q[0] for q in points) / n
        mean_x = sum(q[1] for q in points) / n
        mean_y = sum(q[2] for q in points) / n
        stt = sxt = syt = 0.0
        for t, x, y in points:
            dt = t - mean_t
            stt += dt * dt
            sxt += dt * (x - mean_x)
            syt += dt * (y - mean_y)
        if stt < (0.25 * p.still_window) ** 2 * n / 3.0:
            return None           # the estimates bunch in a fraction of the window
        ratio = (sxt * sxt + syt * syt) / (p.still_speed * stt) ** 2
        if ratio >= 1.0:
            return None
        return mean_x, mean_y, 1.0 - ratio

    def _fits(self, state, estimate, distrust_sigma=None):
        """Whether the estimate passes the gate (or, with distrust_sigma, that many innovation
        sigmas without gate_distance's leeway)."""
        p = self.params
        dx, dy = estimate.x - state.x.value, estimate.y - state.y.value
        distance_sq = dx * dx + dy * dy
        if distrust_sigma is not None or distance_sq > p.gate_distance ** 2:
            spread = 0.5 * (state.x.a + state.y.a) + estimate.sigma ** 2
            if distance_sq > (distrust_sigma or p.gate_sigma) ** 2 * spread:
                return False
        dheading = wrap_angle(estimate.heading - state.heading.value)
        return abs(dheading) <= math.radians(p.gate_heading_deg)

    def _update(self, state, estimate):
        variance = estimate.sigma ** 2
        state.x.update(estimate.x - state.x.value, variance)
        state.y.update(estimate.y - state.y.value, variance)
        state.heading.update(wrap_angle(estimate.heading - state.heading.value),
                             self.heading_sigma(estimate.sigma) ** 2)
        state.heading.value = wrap_angle(state.heading.value)

    def _forget_old(self, track):
        cutoff = track.stamps[-1] - self.params.history
        drop = 0
        while drop < len(track.stamps) - 1 and track.stamps[drop] < cutoff:
            drop += 1
        if drop:
            track.trimmed = True
            track.base = self._latest_filter(track, drop)
            del track.stamps[:drop], track.estimates[:drop], track.states[:drop], track.used[:drop]
            del track.passes[:drop]
        return drop

    def _state(self, bot, track, state):
        towers = tuple(sorted({e.tower for e, used in zip(track.estimates, track.used) if used}))
        return BotState(bot, state.stamp, state.x.value, state.y.value,
                        wrap_angle(state.heading.value), state.x.rate, state.y.rate,
                        state.heading.rate, math.sqrt(0.5 * (state.x.a + state.y.a)), towers)

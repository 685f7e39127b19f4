"""The per-bot state estimator: delayed, interleaved tower estimates in, smooth poses in stamp order."""
import math

import numpy as np
import pytest

from city_rescue.localization.estimator import EstimatorParams, StateEstimator
from city_rescue.localization.fusion import TowerEstimate


def lab_stream(speed=0.06, duration=20.0, seed=1, sigma=0.008, bias=0.01, turn_rate=0.0,
               claimed=None):
    """Two towers (15 and 20 Hz) see a bot; each estimate arrives 0.15-0.25 s after its image
    time, so the arrival order interleaves the towers out of stamp order. Tower B is biased
    by `bias` m; estimates claim a sigma of `claimed` (None: sigma). Returns
    (arrival-ordered estimates, truth(t) -> (x, y, heading))."""
    rng = np.random.default_rng(seed)

    def truth(t):
        heading = 0.3 + turn_rate * t
        return speed * t * math.cos(0.3), speed * t * math.sin(0.3), heading

    arrivals = []
    for tower, rate, offset in (("watchtower01", 15.0, 0.0), ("watchtower02", 20.0, bias)):
        for stamp in np.arange(rng.uniform(0, 0.05), duration, 1.0 / rate):
            x, y, heading = truth(stamp)
            estimate = TowerEstimate(1, tower, float(stamp), x + offset + rng.normal(0, sigma),
                                     y + rng.normal(0, sigma), heading + rng.normal(0, 0.03),
                                     claimed or sigma)
            arrivals.append((stamp + rng.uniform(0.15, 0.25), estimate))
    arrivals.sort(key=lambda a: a[0])
    return [e for _, e in arrivals], truth


def run(estimates, params=EstimatorParams()):
    estimator = StateEstimator(params)
    outputs, reasons = [], []
    for estimate in estimates:
        state, reason = estimator.add(estimate)
        reasons.append(reason)
        if state is not None:
            outputs.append(state)
    return outputs, reasons


def test_every_estimate_is_used_and_outputs_are_in_stamp_order():
    estimates, _ = lab_stream()
    outputs, reasons = run(estimates)
    assert not [r for r in reasons if r not in (None, "late", "between_outputs")]
    assert all(b.stamp >= a.stamp + 0.05 for a, b in zip(outputs, outputs[1:]))
    assert len(outputs) > 0.9 * 20.0 / 0.05 * 0.5


def test_implied_speed_of_a_slow_bot_stays_near_its_speed():
    """The fusion of 2019-style outputs jumped between towers: 1.3 m/s for a bot under 0.1 m/s."""
    estimates, _ = lab_stream(speed=0.06)
    outputs, _ = run(estimates)
    implied = [math.hypot(b.x - a.x, b.y - a.y) / (b.stamp - a.stamp)
               for a, b in zip(outputs[20:], outputs[21:])]
    assert max(implied) < 0.5
    assert np.median([s.speed for s in outputs[20:]]) == pytest.approx(0.06, abs=0.02)


def test_still_bot_estimate_is_quiet():
    estimates, _ = lab_stream(speed=0.0)
    outputs, _ = run(estimates)
    implied = [math.hypot(b.x - a.x, b.y - a.y) / (b.stamp - a.stamp)
               for a, b in zip(outputs[20:], outputs[21:])]
    assert max(implied) < 0.4
    assert np.median([s.speed for s in outputs[20:]]) < 0.05


def test_pose_error_is_below_a_single_detections():
    estimates, truth = lab_stream(speed=0.19, bias=0.0)
    outputs, _ = run(estimates)
    errors = [math.hypot(s.x - truth(s.stamp)[0], s.y - truth(s.stamp)[1]) for s in outputs[20:]]
    assert np.median(errors) < 0.008     # one detection: 1.18 sigma = 0.0094 m


def test_outlier_is_not_used_and_a_moved_bot_is_picked_up_again():
    estimates, _ = lab_stream(speed=0.0, duration=4.0)
    estimator = StateEstimator()
    for estimate in sorted(estimates, key=lambda e: e.stamp):
        estimator.add(estimate)
    last = max(e.stamp for e in estimates)
    wild = TowerEstimate(1, "watchtower01", last + 0.05, 1.0, 1.0, 0.3, 0.008)
    assert estimator.add(wild) == (None, "outlier")
    state = None
    for k in range(1, 12):    # the bot was carried to (1, 1): after a few outliers in a row, follow
        state, _ = estimator.add(TowerEstimate(1, "watchtower01", last + 0.05 + 0.06 * k, 1.0, 1.0,
                                               0.3, 0.008))
    assert state is not None and math.hypot(state.x - 1.0, state.y - 1.0) < 0.02


def test_estimates_older_than_the_history_are_not_used():
    estimator = StateEstimator(EstimatorParams(history=0.5))
    for k in range(20):
        estimator.add(TowerEstimate(1, "watchtower01", 0.1 * k, 0.0, 0.0, 0.0, 0.01))
    assert estimator.add(TowerEstimate(1, "watchtower02", 0.5, 0.0, 0.0, 0.0, 0.01)) == (None,
                                                                                         "too_late")


def test_params_are_checked():
    with pytest.raises(ValueError):
        EstimatorParams(history=0.0)


def test_a_new_tracks_first_arrival_need_not_be_its_oldest():
    estimator = StateEstimator()
    estimator.add(TowerEstimate(1, "watchtower01", 10.10, 0.0, 0.0, 0.0, 0.01))
    assert estimator.add(TowerEstimate(1, "watchtower02", 10.05, 0.0, 0.0, 0.0, 0.01)) == (None,
                                                                                           "late")


def implied_speeds(outputs):
    return [math.hypot(b.x - a.x, b.y - a.y) / (b.stamp - a.stamp)
            for a, b in zip(outputs[20:], outputs[21:])]


def test_a_standing_bot_looks_still_under_the_zero_velocity_hypothesis():
    """Towers refined from the floor tags see a bot to a few mm (their estimates still claim
    the 1 cm-at-1 m sigma of PnP): a constant-velocity filter alone makes it creep at
    centimetres per second; standing, it is output at its mean."""
    estimates, _ = lab_stream(speed=0.0, sigma=0.002, bias=0.002, claimed=0.015)
    outputs, _ = run(estimates)
    assert max(implied_speeds(outputs)) < 0.05
    assert np.median([s.speed for s in outputs[20:]]) < 0.001
    without, _ = run(estimates, EstimatorParams(still_speed=1e-6))
    assert np.median([s.speed for s in without[20:]]) > 0.004


def test_a_crawling_bot_is_not_taken_for_standing():
    estimates, truth = lab_stream(speed=0.05, sigma=0.002, bias=0.002, claimed=0.015)
    outputs, _ = run(estimates)
    assert np.median([s.speed for s in outputs[20:]]) == pytest.approx(0.05, abs=0.01)
    assert max(implied_speeds(outputs)) < 0.15
    errors = [math.hypot(s.x - truth(s.stamp)[0], s.y - truth(s.stamp)[1]) for s in outputs[20:]]
    assert np.median(errors) < 0.003


def towers_stream(towers, duration=12.0, seed=3):
    """A still bot at the origin seen by towers [(name, rate Hz, (dx, dy) bias, noise m)], each
    estimate delivered 0.15-0.25 s late (interleaved out of stamp order)."""
    rng = np.random.default_rng(seed)
    arrivals = []
    for name, rate, (dx, dy), noise in towers:
        for stamp in np.arange(rng.uniform(0, 0.05), duration, 1.0 / rate):
            arrivals.append((stamp + rng.uniform(0.15, 0.25), TowerEstimate(
                1, name, float(stamp), dx + rng.normal(0, noise), dy + rng.normal(0, noise),
                0.3 + rng.normal(0, 0.03), 0.012)))
    arrivals.sort(key=lambda a: a[0])
    return [e for _, e in arrivals]


def test_a_tower_biased_near_the_gate_does_not_pull_a_still_bot():
    """An unrefined tower's far PnP estimates, 6-16 cm off a still bot (bench_localization_lab,
    TTIC_large_loop seed 5): the few that fell inside the gate pulled the bot by centimetres at
    once (0.24 m/s implied). Mostly outside the gate, the tower is used only within 3 sigmas:
    the bot is output as the two good towers alone give it."""
    good = [("watchtower01", 15.0, (0.0, 0.0), 0.004), ("watchtower02", 20.0, (0.0, 0.0), 0.004)]
    biased = good + [("watchtower12", 18.0, (0.045, -0.09), 0.02)]

    def figures(towers, params=EstimatorParams()):
        outputs = [s for s in run(towers_stream(towers), params)[0] if s.stamp > 1.0]
        return max(implied_speeds(outputs)), max(math.hypot(s.x, s.y) for s in outputs)
    speed, farthest = figures(biased)
    alone_speed, alone_farthest = figures(good)
    assert speed <= alone_speed * 1.1 and farthest <= alone_farthest * 1.1 + 0.001
    speed, farthest = figures(biased, EstimatorParams(distrust_sigma=1e3))   # no distrust
    assert speed > 3.0 * alone_speed and farthest > 0.03


def test_towers_that_disagree_by_a_steady_offset_do_not_make_a_still_bot_jump():
    """Towers whose poses are a few cm off (no floor tag refines them) each pull the filter
    their way as their estimates arrive: the bot seemed to move at 0.3 m/s (robotarium1).
    Learnt from the moments two of them see the bot, their offsets bring them together; the
    bot stays where the towers put it on average."""
    biased = [("watchtower01", 15.0, (0.015, 0.010), 0.002),
              ("watchtower02", 20.0, (-0.012, -0.008), 0.002),
              ("watchtower03", 17.0, (0.0, -0.005), 0.002)]

    def figures(params):
        outputs = [s for s in run(towers_stream(biased), params)[0] if s.stamp > 3.0]
        return (max(implied_speeds(outputs)), np.mean([s.x for s in outputs]),
                np.mean([s.y for s in outputs]))
    speed, x, y = figures(EstimatorParams())
    without, x_without, y_without = figures(EstimatorParams(offset_max=1e-9))
    assert speed < 0.5 * without
    assert math.hypot(x - x_without, y - y_without) < 0.002


def test_a_towers_learnt_offset_is_bounded_and_only_learnt_when_another_tower_sees_the_bot():
    far_off = [("watchtower01", 15.0, (0.0, 0.0), 0.002), ("watchtower02", 20.0, (0.0, 0.0), 0.002),
               ("watchtower03", 17.0, (0.06, 0.0), 0.002)]
    estimator = StateEstimator()
    for estimate in towers_stream(far_off, duration=6.0):
        estimator.add(estimate)
    assert math.hypot(*estimator.offset(1, "watchtower03")) <= EstimatorParams().offset_max + 1e-9
    alone = StateEstimator()
    for estimate in towers_stream([("watchtower03", 17.0, (0.06, 0.0), 0.002)], duration=6.0):
        alone.add(estimate)
    assert alone.offset(1, "watchtower03") == (0.0, 0.0)


def test_a_forgotten_offset_is_learnt_again_from_nothing():
    towers = [("watchtower01", 15.0, (0.0, 0.0), 0.002), ("watchtower02", 20.0, (0.02, 0.0), 0.002)]
    estimator = StateEstimator()
    for estimate in towers_stream(towers, duration=6.0):
        estimator.add(estimate)
    assert estimator.offset(1, "watchtower02")[0] > 0.005
    estimator.forget_offset(1, "watchtower02")
    assert estimator.offset(1, "watchtower02") == (0.0, 0.0)

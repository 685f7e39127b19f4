"""Tower poses refined online from the floor tags, and the simulated fleet (names, mounts)."""
import functools
import math
import os
import re

import numpy as np

from city_rescue.common.city_map import CityMap
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.common.watchtowers import load_watchtowers
from city_rescue.localization.localizer import InputRejected, Localizer, LocalizerParams
from city_rescue.localization.tag_mapping import load_tag_mapping
from city_rescue.localization.tower_refinement import TowerRefinementParams
from city_rescue.sim.calibration_error import CalibrationError, miscalibrated
from city_rescue.sim.tower_observer import ObserverParams, TowerObserver

LAB_MAP = os.path.join(PACKAGE_ROOT, "maps", "ethz_amod_lab_k31.yaml")
LAB_TOWERS = os.path.join(PACKAGE_ROOT, "config", "watchtowers", "ethz_amod_lab_k31.yaml")
FLEET = os.path.join(PACKAGE_ROOT, "config", "sim_fleet.yaml")


BOT = (1, 2.0, 3.2, 0.0)       # fleet bot 1 (a DB21), standing


@functools.lru_cache(maxsize=2)
def lab_detections(seconds=3.0, floor_tag_every=1):
    """The lab's towers see the standing DB21 and the floor tags (in every floor_tag_every-th
    frame) for `seconds`: detections in delivery order."""
    observer = TowerObserver(load_watchtowers(LAB_TOWERS), ObserverParams(floor_tag_every=floor_tag_every), seed=2,
                             start_time=100.0, floor_tags=CityMap.load(LAB_MAP).floor_tags,
                             fleet=load_tag_mapping(FLEET))
    delivered, now = [], 100.0
    while now < 100.0 + seconds:
        observer.capture(now, [BOT])
        delivered.extend(observer.deliver(now))
        now = round(now + 0.02, 6)
    return tuple(delivered)


def miscalibrated_lab_localizer(params, tag_mapping):
    """A localizer of the lab's floor tags that knows its towers 2 cm / 1 deg off (seed 2)."""
    localizer = Localizer(params, tag_mapping=tag_mapping,
                          floor_tags=CityMap.load(LAB_MAP).floor_tags)
    for tower in miscalibrated(load_watchtowers(LAB_TOWERS), CalibrationError(), 2):
        localizer.set_tower_pose(tower.name, "config", tower.map_from_camera)
    return localizer


def processed(localizer, floor_tag_every=1):
    """(detection, result) of each of lab_detections the localizer accepts, in delivery order."""
    for d in lab_detections(floor_tag_every=floor_tag_every):
        try:
            yield d, localizer.process(d.tower, d.tag_id, d.stamp, d.translation.tolist(),
                                       list(d.quaternion()), d.pose_error, d.deliver_at)
        except InputRejected:
            continue


def lab_run(floor, fleet_for_localizer):
    """lab_detections through a localizer that knows the towers 2 cm / 1 deg off. Returns
    (localizer, bot estimates after 1.5 s {tower: [(x, y)]}, truth)."""
    localizer = miscalibrated_lab_localizer(
        LocalizerParams(tower_refinement=TowerRefinementParams(enabled=floor),
                        floor_correction=False), fleet_for_localizer)
    estimates = {}
    for d, result in processed(localizer):
        if d.stamp > 101.5:
            estimates.setdefault(d.tower, []).append((result.estimate.x, result.estimate.y))
    return localizer, estimates, BOT


def spread(estimates, bot):
    """Largest distance of a tower's median estimate from the truth, and the number of towers."""
    worst = max(math.hypot(*(np.median(np.asarray(v), axis=0) - np.array(bot[1:3])))
                for v in estimates.values())
    return worst, len(estimates)


def test_floor_tags_refine_the_towers_so_that_they_agree_on_a_bot():
    localizer, estimates, bot = lab_run(True, load_tag_mapping(FLEET))
    worst, towers = spread(estimates, bot)
    assert towers >= 2
    assert worst < 0.005
    true_towers = {t.name: t for t in load_watchtowers(LAB_TOWERS)}
    for tower in estimates:
        refined = localizer.refinement.pose(tower, localizer.tower_pose(tower).map_from_camera)
        assert refined is not None
        assert np.linalg.norm(refined[:3, 3] - true_towers[tower].map_from_camera[:3, 3]) < 0.01


def test_without_the_refinement_the_calibration_error_shows():
    _, estimates, bot = lab_run(False, load_tag_mapping(FLEET))
    assert spread(estimates, bot)[0] > 0.01


def test_the_fleet_mount_puts_a_db21_on_its_axis():
    """A DB21's tag is 8.4 cm behind the axis: a localizer that takes it for a DB19 is that far off."""
    _, estimates, bot = lab_run(True, load_tag_mapping(""))   # no database: DB19 mount, tag 400
    assert spread(estimates, bot)[0] > 0.07


def test_sim_lab_launch_names_the_bot_nodes_as_the_fleet_does():
    with open(os.path.join(PACKAGE_ROOT, "launch", "sim_lab.launch")) as stream:
        default = re.search(r'<arg name="names" default="\$\(eval \'([^\']*)\'', stream.read()).group(1)
    fleet = load_tag_mapping(FLEET)
    assert default.split() == [fleet.name_for_number(n) for n in range(1, 13)]
    models = {v.model for v in fleet.vehicles()}
    assert models == {"DB19", "DB21"}
    assert not any(v.name.startswith("autobot") for v in fleet.vehicles())


def refined_run(params):
    """lab_detections through a localizer with `params`: (localizer, towers whose offsets it
    forgot, in order, {tower: [settled flag of each of its bot estimates with a refined pose]})."""
    localizer = miscalibrated_lab_localizer(params, load_tag_mapping(FLEET))
    estimator, forgotten, settled = localizer.fusion, [], {}
    forget = estimator.forget_offset
    estimator.forget_offset = lambda bot, tower: (forgotten.append(tower), forget(bot, tower))
    for d, result in processed(localizer):
        if localizer.refinement.pose(d.tower, localizer.tower_pose(d.tower).map_from_camera) \
                is not None:
            settled.setdefault(d.tower, []).append(result.estimate.settled)
    return localizer, forgotten, settled


def test_a_towers_learnt_offset_is_forgotten_when_its_pose_is_refined():
    """Unrefined, a tower's estimates are PnP through its calibrated pose (cm off); refined,
    ray-plane through the floor tags' fit (mm off): an offset learnt before the switch is
    wrong after it."""
    _, forgotten, settled = refined_run(LocalizerParams(
        tower_refinement=TowerRefinementParams(settled_samples=1)))
    assert settled and sorted(forgotten) == sorted(settled)


def test_a_tower_teaches_no_offset_until_its_refinement_has_settled():
    """A tower's first fits average a few frames of each floor tag and leave it up to ~2 cm off
    at a bot's tag height, drifting fit by fit (TTIC_large_loop seed 5: offsets learnt then made
    a still bot jump at 0.09 m/s once the fits had settled): until its fit averages
    settled_samples frames of each tag its estimates are flagged, and carry no offset."""
    _, forgotten, settled = refined_run(LocalizerParams())
    assert any(flags[-1] for flags in settled.values())     # 3 s: 45-60 frames of each tag
    for tower, flags in settled.items():
        assert not flags[0] and flags == sorted(flags), tower     # settled once, for good
    assert set(forgotten) == set(settled)


def settling(floor_tag_every, floor_tag_weight):
    """(image time at which each tower's refinement fit first settled {tower: stamp}, bot
    estimates after 1.5 s {tower: [(x, y)]}) with floor tags in every floor_tag_every-th frame."""
    localizer = miscalibrated_lab_localizer(
        LocalizerParams(floor_correction=False, floor_tag_weight=floor_tag_weight), load_tag_mapping(FLEET))
    settled, estimates = {}, {}
    for d, result in processed(localizer, floor_tag_every):
        if localizer.refinement.fit_settled(d.tower):
            settled.setdefault(d.tower, d.stamp)
        if d.stamp > 101.5:
            estimates.setdefault(d.tower, []).append((result.estimate.x, result.estimate.y))
    return settled, estimates


def test_floor_tags_in_every_4th_frame_weighted_by_4_settle_as_fast_and_refine_as_well():
    """The simulated lab's fast mode (demo.launch fast:=true): floor tags in every 4th frame,
    each standing for 4 frames (~floor_tag_weight), so the towers' averages fill in the same
    image time as with every frame; unweighted they would take 4 times as long."""
    every_frame, _ = settling(1, 1)
    fast, estimates = settling(4, 4)
    unweighted, _ = settling(4, 1)
    assert every_frame and set(fast) == set(every_frame)
    assert all(abs(fast[t] - every_frame[t]) <= 0.6 for t in every_frame)   # a fit is due every 0.5 s
    assert not unweighted
    worst, towers = spread(estimates, BOT)
    assert towers >= 2 and worst < 0.005

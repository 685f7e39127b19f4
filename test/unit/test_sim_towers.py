"""Simulated watchtowers and cslam: the localization inputs must look like a real lab's."""
import math

import numpy as np
import pytest

from city_rescue.common.params import from_dict
from city_rescue.common.angles import wrap_angle
from city_rescue.sim.cslam_emulator import CslamEmulator, CslamParams
from city_rescue.sim.tower_observer import ObserverParams, TowerObserver, heading_from_tag_rotation
from city_rescue.common.watchtowers import Watchtower


def tower(name="watchtower101", position=(1.0, 1.0, 0.62), yaw_deg=90.0, pitch_deg=70.0):
    """A tower with the default 640 x 480 calibration of docs/watchtowers.md."""
    return Watchtower(name, position, yaw_deg, pitch_deg)


def look_point(camera, height=0.13):
    """Where the optical axis meets the plane of the roof tags."""
    transform = camera.map_from_camera
    axis, origin = transform[:3, 2], transform[:3, 3]
    return origin + (origin[2] - height) / -axis[2] * axis


def bot_pose_from(detection, camera, params):
    """The full chain a localization runs: T_map_tag = T_map_cam * T_cam_tag."""
    transform = camera.map_from_camera
    position = transform[:3, :3] @ detection.translation + transform[:3, 3]
    heading = heading_from_tag_rotation(transform[:3, :3] @ detection.rotation, params)
    return position, heading


def test_full_chain_gives_back_the_true_pose_within_centimetres():
    camera = tower()
    observer = TowerObserver([camera], seed=3)
    state = observer._towers[0]
    x, y, _ = look_point(camera)
    position_errors, heading_errors = [], []
    for k in range(200):
        theta = -math.pi + 2.0 * math.pi * k / 200.0
        detection = observer.observe(state, 7, x + 0.1, y - 0.05, theta, stamp=1.0)
        position, heading = bot_pose_from(detection, camera, observer.params)
        position_errors.append(math.hypot(position[0] - x - 0.1, position[1] - y + 0.05))
        heading_errors.append(abs(wrap_angle(heading - theta)))
        assert position[2] == pytest.approx(0.13, abs=0.03)
    assert np.median(position_errors) < 0.01
    assert np.percentile(position_errors, 90) < 0.02
    assert math.degrees(np.median(heading_errors)) < 3.0


def test_simple_localization_reads_the_detections_back_with_its_default_mount():
    """The contract with city_rescue.localization.bot_pose: same tag frame, same mount on the bot."""
    from city_rescue.localization.bot_pose import TagMount, full_chain_pose
    from city_rescue.common.pose_math import make_transform
    camera = tower()
    observer = TowerObserver([camera], seed=8)
    x, y, _ = look_point(camera)
    for theta in (-2.5, -1.0, 0.0, 0.7, 2.0, 3.1):
        detection = observer.observe(observer._towers[0], 3, x, y + 0.05, theta, stamp=0.0)
        camera_from_tag = make_transform(detection.rotation, detection.translation)
        pose = full_chain_pose(camera.map_from_camera, camera_from_tag, TagMount())
        assert math.hypot(pose.x - x, pose.y - y - 0.05) < 0.02
        assert abs(math.degrees(wrap_angle(pose.heading - theta))) < 5.0


def test_detection_carries_every_apriltag_field_in_library_conventions():
    camera = tower()
    observer = TowerObserver([camera], seed=1)
    x, y, _ = look_point(camera)
    detection = observer.observe(observer._towers[0], 26, x, y, 0.4, stamp=12.5)
    assert detection.tag_id == 425 and detection.bot_number == 26
    assert detection.tower == "watchtower101" and detection.stamp == 12.5
    assert detection.hamming == 0 and detection.family == "tag36h11"
    assert detection.decision_margin > 0.0
    assert 0.0 < detection.pose_error < 1e-4
    # The homography maps the ideal tag (-1, 1), (1, 1), (1, -1), (-1, -1) onto the corners.
    for ideal, corner in zip([(-1, 1), (1, 1), (1, -1), (-1, -1)], detection.corners):
        mapped = detection.homography @ np.array([ideal[0], ideal[1], 1.0])
        assert mapped[:2] / mapped[2] == pytest.approx(corner, abs=1e-3)
    assert detection.center == pytest.approx(detection.corners.mean(axis=0), abs=1.0)
    # Roof tag seen from above: the tag z axis (into the tag) points away from the camera.
    assert detection.rotation[:, 2] @ detection.translation > 0.0
    q = detection.quaternion()
    assert np.linalg.norm(q) == pytest.approx(1.0)


def test_visible_set_follows_the_field_of_view():
    camera = tower()
    observer = TowerObserver([camera], seed=0)
    x, y, _ = look_point(camera)
    assert observer.visible("watchtower101", x, y, 0.0)
    assert observer.visible("watchtower101", x + 0.3, y + 0.2, 1.0)
    assert not observer.visible("watchtower101", 1.0, 0.7, 0.0)      # behind the tower
    assert not observer.visible("watchtower101", x + 1.5, y, 0.0)    # far to the side
    assert not observer.visible("watchtower101", x, y + 3.0, 0.0)    # far ahead: too small, too oblique


def test_grazing_views_are_not_detected():
    camera = tower(pitch_deg=12.0)
    observer = TowerObserver([camera], seed=0, params=ObserverParams(max_obliquity_deg=70.0))
    x, y, _ = look_point(camera)
    assert not observer.visible("watchtower101", x, y, 0.0)


def run(observer, duration=10.0, dt=0.02, bots=((5, 0.0, 0.0, 0.0),)):
    delivered = []
    for k in range(int(duration / dt)):
        now = k * dt
        moving = [(n, bx, by + 0.01 * now, th) for n, bx, by, th in bots]
        delivered.extend((now, d) for d in observer.step(now, moving))
    return delivered


def two_towers():
    first = tower("watchtower101")
    second = tower("watchtower102", position=(1.0, 1.6, 0.62), yaw_deg=-90.0)
    return first, second


def test_noise_is_seeded_and_deterministic():
    first, second = two_towers()
    x, y, _ = look_point(first)
    bots = ((5, x, y, 0.0),)
    run_a = run(TowerObserver([first, second], seed=11), bots=bots)
    run_b = run(TowerObserver([first, second], seed=11), bots=bots)
    run_c = run(TowerObserver([first, second], seed=12), bots=bots)
    assert len(run_a) > 100
    assert [(t, d.tower, d.stamp) for t, d in run_a] == [(t, d.tower, d.stamp) for t, d in run_b]
    assert all(np.array_equal(a.corners, b.corners) for (_, a), (_, b) in zip(run_a, run_b))
    assert not all(np.array_equal(a.corners, c.corners) for (_, a), (_, c) in zip(run_a, run_c))


def test_rates_latency_and_out_of_order_delivery():
    first, second = two_towers()
    x, y, _ = look_point(first)
    bots = ((5, x, y, 0.0), (6, x, 1.45, math.pi))
    delivered = run(TowerObserver([first, second], seed=4), duration=20.0, bots=bots)
    for name in ("watchtower101", "watchtower102"):
        stamps = sorted({d.stamp for _, d in delivered if d.tower == name})
        rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
        assert 14.0 < rate < 21.0, (name, rate)
    latencies = [now - d.stamp for now, d in delivered]
    assert 0.15 <= min(latencies) and max(latencies) <= 0.25 + 0.02
    delivery_stamps = [d.stamp for _, d in delivered]
    assert any(later < earlier for earlier, later in zip(delivery_stamps, delivery_stamps[1:]))


def test_unknown_observer_keys_are_refused():
    with pytest.raises(ValueError, match="tag_sise"):
        from_dict(ObserverParams, {"tag_sise": 0.065}, "observer")
    assert from_dict(ObserverParams, {"rate_hz": [10, 12]}, "observer").rate_hz == (10.0, 12.0)
    with pytest.raises(ValueError, match="observer: rate_hz must be \\[low, high\\]"):
        from_dict(ObserverParams, {"rate_hz": [20, 12]}, "observer")


def test_cslam_towers_are_a_few_centimetres_and_degrees_off():
    cameras = [tower("watchtower%d" % (101 + k), position=(0.5 * k, 1.0, 0.62)) for k in range(12)]
    cslam = CslamEmulator(cameras, seed=2)
    position_errors, angle_errors = [], []
    for camera, estimate in zip(cameras, cslam.towers):
        assert estimate.name == camera.name and estimate.number == camera.number
        true_pose = camera.map_from_camera
        position_errors.append(np.linalg.norm(estimate.position - true_pose[:3, 3]))
        relative = estimate.rotation @ true_pose[:3, :3].T
        angle_errors.append(math.degrees(math.acos(np.clip((np.trace(relative) - 1.0) / 2.0, -1.0, 1.0))))
    assert 0.01 < np.median(position_errors) < 0.12
    assert 1.0 < np.median(angle_errors) < 12.0


def test_cslam_bot_poses_are_stale_and_refreshed_every_five_seconds():
    cslam = CslamEmulator([], CslamParams(bot_position_error_m=0.0, bot_heading_error_deg=0.0), seed=5)
    refreshes = []
    for k in range(3000):
        now = k * 0.01
        if cslam.step(now, [(3, 0.1 * now, 1.0, 0.0)]):
            (estimate,) = cslam.bots
            assert 2.0 <= now - estimate.stamp <= 4.01
            assert estimate.x == pytest.approx(0.1 * estimate.stamp)
            refreshes.append(now)
    assert len(refreshes) == 5
    gaps = np.diff(refreshes)
    assert np.all(gaps > 2.9) and np.all(gaps < 7.1)


def test_floor_tags_come_in_the_same_frames_as_the_bots():
    camera = tower()
    x, y, _ = look_point(camera, height=0.0)
    floor = [{"tag_id": 312, "x": x, "y": y + 0.1, "theta_deg": 30.0}]
    observer = TowerObserver([camera], seed=2, floor_tags=floor)
    bx, by, _ = look_point(camera)
    seen = []
    for k in range(40):
        seen += observer.step(1.0 + 0.02 * k, [(7, bx, by - 0.1, 0.0)])
    floor_seen = [d for d in seen if d.tag_id == 312]
    bots_seen = [d for d in seen if d.tag_id == 406]
    assert floor_seen and bots_seen
    frames = sorted({d.stamp for d in bots_seen})
    assert {d.stamp for d in floor_seen} == set(frames[::ObserverParams().floor_tag_every])
    assert all(d.bot_number == 0 for d in floor_seen)
    transform = camera.map_from_camera
    position = transform[:3, :3] @ floor_seen[0].translation + transform[:3, 3]
    assert math.hypot(position[0] - x, position[1] - (y + 0.1)) < 0.03 and abs(position[2]) < 0.03


def test_the_linear_floor_model_gives_a_detectors_corners_and_ippes_pose():
    """floor_model linear draws the same noise as ippe (the corners, and every later bot
    detection, are the same) and puts each floor tag within a few mm of IPPE's answer."""
    camera = tower()
    x, y, _ = look_point(camera, height=0.0)
    floor = [{"tag_id": 312, "x": x, "y": y + 0.1, "theta_deg": 30.0},
             {"tag_id": 313, "x": x - 0.2, "y": y, "theta_deg": 0.0}]
    bx, by, _ = look_point(camera)

    def run(model):
        observer = TowerObserver([camera], ObserverParams(floor_model=model), seed=2, floor_tags=floor)
        seen = []
        for k in range(40):
            seen += observer.step(1.0 + 0.02 * k, [(7, bx, by - 0.1, 0.0)])
        return seen

    ippe, linear = run("ippe"), run("linear")
    assert [(d.tag_id, d.stamp) for d in ippe] == [(d.tag_id, d.stamp) for d in linear]
    floor_pairs = [(a, b) for a, b in zip(ippe, linear) if a.bot_number == 0]
    assert len(floor_pairs) > 20
    for a, b in zip(ippe, linear):
        np.testing.assert_array_equal(a.corners, b.corners)
        if a.bot_number:
            np.testing.assert_array_equal(a.translation, b.translation)
    shifts = [np.linalg.norm(a.translation - b.translation) for a, b in floor_pairs]
    assert np.median(shifts) < 0.003
    directions = [np.degrees(np.arccos(np.clip(a.translation @ b.translation / np.linalg.norm(a.translation)
                                               / np.linalg.norm(b.translation), -1.0, 1.0)))
                  for a, b in floor_pairs]
    assert max(directions) < 0.05

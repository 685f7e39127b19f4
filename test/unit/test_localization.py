"""simple_localization core: the full chain recovers the true pose, legacy mode shows the
2019 bias of docs/watchtowers.md, and malformed detections are rejected, never crash."""
import math

import numpy as np
import pytest

from city_rescue.common.angles import wrap_angle
from city_rescue.localization.bot_pose import (
    APRILTAG_ROS_TO_LIBRARY, MOUNTS, TagMount, camera_from_tag_for, full_chain_pose, legacy_pose)
from city_rescue.localization.localizer import MALFORMED, InputRejected, Localizer, LocalizerParams
from city_rescue.localization.offset_calibration import Offset, OffsetStore
from city_rescue.common.pose_math import (
    make_transform, matrix_to_quaternion, rot_x, rot_z, transform_from_translation_quaternion)
from city_rescue.localization.tag_mapping import TagMapping, Vehicle
from city_rescue.localization.tower_refinement import TowerRefinementParams
from city_rescue.common.watchtowers import Watchtower

NOW = 1700000000.25
TOWER = Watchtower("watchtower101", (1.0, 0.5, 0.6), yaw_deg=90.0, pitch_deg=70.0)


def detection(tower, x, y, heading, mount=TagMount()):
    """(translation, quaternion) a perfect detector reports for a bot at (x, y, heading)."""
    camera_from_tag = camera_from_tag_for(tower.map_from_camera, x, y, heading, mount)
    return camera_from_tag[:3, 3].tolist(), matrix_to_quaternion(camera_from_tag[:3, :3]).tolist()


def points_in_view(tower, count=40, seed=0):
    rng = np.random.default_rng(seed)
    points = []
    while len(points) < count:
        x, y = rng.uniform(-1.5, 1.5, 2) + tower.position[:2]
        if tower.sees([(x, y, 0.13)], 40)[0]:
            points.append((x, y, rng.uniform(-math.pi, math.pi)))
    return points


def localizer(mode="full_chain", tower=TOWER, offsets=None, **params):
    loc = Localizer(LocalizerParams(mode=mode, **params), offsets=offsets)
    loc.set_tower_pose(tower.name, "config", tower.map_from_camera)
    return loc


@pytest.mark.parametrize("yaw,pitch,roll", [(90, 70, 0), (-30, 62, 0), (200, 78, 4)])
def test_full_chain_recovers_the_pose_exactly_across_the_view(yaw, pitch, roll):
    tower = Watchtower("watchtower05", (1.0, 1.0, 0.61), yaw, pitch, roll)
    for x, y, heading in points_in_view(tower):
        t, q = detection(tower, x, y, heading)
        pose = full_chain_pose(tower.map_from_camera, transform_from_translation_quaternion(t, q),
                               TagMount())
        assert (pose.x, pose.y, pose.z) == pytest.approx((x, y, 0.0), abs=1e-9)
        assert wrap_angle(pose.heading - heading) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("pitch,low,high", [(60, 0.22, 0.42), (70, 0.15, 0.215), (80, 0.075, 0.095)])
def test_legacy_recipe_is_biased_toward_the_tower_as_watchtowers_md(pitch, low, high):
    tower = Watchtower("watchtower05", (0.0, 0.0, 0.6), 0.0, pitch)
    psi = math.radians(tower.planar_yaw_deg)
    for x, y, heading in points_in_view(tower):
        camera_from_tag = camera_from_tag_for(tower.map_from_camera, x, y, heading)
        pose = legacy_pose(0.0, 0.0, psi, camera_from_tag)
        along, across = pose.x - x, pose.y - y      # the tower looks along +x
        assert low <= -along <= high
        assert abs(across) < 1e-9
        assert wrap_angle(pose.heading - heading) == pytest.approx(0.0, abs=1e-6)


def test_mount_height_and_offset_are_parameters():
    mount = TagMount(x=-0.02, y=0.01, height=0.11, yaw_deg=0.0)
    t, q = detection(TOWER, 1.1, 1.0, 0.4, mount)
    loc = localizer(mount=mount)
    fused = loc.process("watchtower101", 425, NOW, t, q, 1e-7, NOW).fused
    assert (fused.x, fused.y, fused.heading) == pytest.approx((1.1, 1.0, 0.4), abs=1e-9)
    wrong = localizer().process("watchtower101", 425, NOW, t, q, 1e-7, NOW).fused
    assert math.hypot(wrong.x - 1.1, wrong.y - 1.0) > 0.005


def test_upright_footprint_survives_a_tilted_tag_estimate():
    camera_from_tag = camera_from_tag_for(TOWER.map_from_camera, 1.0, 1.0, 0.0)
    tilted = camera_from_tag @ make_transform(rot_x(math.radians(15.0)))  # AprilTag flip
    upright = full_chain_pose(TOWER.map_from_camera, tilted, TagMount(), upright=True)
    plain = full_chain_pose(TOWER.map_from_camera, tilted, TagMount(), upright=False)
    assert math.hypot(upright.x - 1.0, upright.y - 1.0) < 1e-9
    assert math.hypot(plain.x - 1.0, plain.y - 1.0) > 0.02


def test_apriltag_ros_tag_frames_are_converted():
    camera_from_tag = camera_from_tag_for(TOWER.map_from_camera, 1.2, 1.1, 1.0)
    ros_frame = camera_from_tag @ APRILTAG_ROS_TO_LIBRARY
    loc = localizer(tag_frame="apriltag_ros")
    fused = loc.process("watchtower101", 401, NOW, ros_frame[:3, 3],
                        matrix_to_quaternion(ros_frame[:3, :3]), 0.0, NOW).fused
    assert (fused.x, fused.y, fused.heading) == pytest.approx((1.2, 1.1, 1.0), abs=1e-9)


def test_output_carries_bot_number_tower_and_image_stamp():
    t, q = detection(TOWER, 1.0, 1.0, 0.0)
    result = localizer().process("/watchtower101/camera", 425, NOW - 0.2, t, q, 1e-7, NOW)
    assert result.fused.bot == 26 and result.fused.towers == ("watchtower101",)
    assert result.fused.stamp == NOW - 0.2


@pytest.mark.parametrize("frame,tag,translation,quaternion,reason", [
    ("camera", 425, [0, 0, 0.5], [0, 0, 0, 1], "unknown_tower"),
    ("watchtower1", 425, [0, 0, 0.5], [0, 0, 0, 1], "unknown_tower"),
    ("watchtower101", 9999, [0, 0, 0.5], [0, 0, 0, 1], "unknown_tag"),
    ("watchtower101", 250, [0, 0, 0.5], [0, 0, 0, 1], "unknown_tag"),
    ("watchtower101", 301, [0, 0, 0.5], [0, 0, 0, 1], "floor_tag"),
    ("watchtower101", 425, [0, float("nan"), 0.5], [0, 0, 0, 1], "bad_transform"),
    ("watchtower101", 425, [0, 0, 0.5], [0, 0, 0, 0], "zero_quaternion"),
    ("watchtower101", 425, [0, 0, 0.5], [1, 2, 3, 4], "bad_quaternion"),
    ("watchtower101", 425, [0, 0, 0.5], [0, 0, 0.5, 0.5], "bad_quaternion"),
    ("watchtower101", 425, [0, 0, 0.5], [float("nan"), 0, 0, 1], "bad_transform"),
    ("watchtower101", 425, [0, 0, -0.5], [0, 0, 0, 1], "bad_transform"),
    ("watchtower102", 425, [0, 0, 0.5], [0, 0, 0, 1], "no_tower_pose"),
    ("watchtower101", 425, [0, 0, 0.5], [0.7071068, 0, 0, 0.7071068], "implausible"),
])
def test_malformed_detections_are_rejected_with_a_reason(frame, tag, translation, quaternion,
                                                         reason):
    with pytest.raises(InputRejected) as error:
        localizer().process(frame, tag, NOW, translation, quaternion, 0.0, NOW)
    assert error.value.reason == reason
    assert str(error.value)


def test_tag_ttl_compares_full_stamps():
    t, q = detection(TOWER, 1.0, 1.0, 0.0)
    loc = localizer(tag_ttl=2.0)
    now = 1000.9
    assert loc.process("watchtower101", 425, 999.0, t, q, 0.0, now).fused is not None  # 1.9 s
    with pytest.raises(InputRejected) as error:
        loc.process("watchtower101", 425, 998.8, t, q, 0.0, now)                      # 2.1 s
    assert error.value.reason == "stale"
    with pytest.raises(InputRejected) as error:
        loc.process("watchtower101", 425, now + 5.0, t, q, 0.0, now)
    assert error.value.reason == "future"


def test_legacy_mode_publishes_only_calibrated_towers_with_their_offset():
    t, q = detection(TOWER, 1.0, 1.0, 0.0)
    loc = localizer("legacy")
    result = loc.process("watchtower101", 425, NOW, t, q, 0.0, NOW)
    assert result.fused is None and result.dropped == "uncalibrated"
    assert result.estimate.y == pytest.approx(1.0 - 0.191, abs=0.005)  # the 2019 bias
    offsets = OffsetStore()
    offsets.set("legacy", "watchtower101", Offset(0.0, -0.191, 0.0))
    calibrated = localizer("legacy", offsets=offsets)
    fused = calibrated.process("watchtower101", 425, NOW, t, q, 0.0, NOW).fused
    assert (fused.x, fused.y) == pytest.approx((1.0, 1.0), abs=0.005)


def test_full_chain_publishes_uncalibrated_towers():
    loc = localizer()
    assert loc.publishes("watchtower101") and not loc.is_calibrated("watchtower101")


def test_tower_pose_sources_are_taken_best_first():
    loc = Localizer()
    loc.set_planar_tower_pose("watchtower05", 1.0, 0.5, 0.0, 0.0)
    assert loc.tower_pose("watchtower05").source == "cslam"
    assert loc.tower_pose("watchtower05").map_from_camera[2, 3] == 0.6  # nominal height
    loc.set_tower_pose("watchtower05", "config", TOWER.map_from_camera)
    assert loc.tower_pose("watchtower05").source == "config"
    loc.set_tower_pose("watchtower05", "tf", TOWER.map_from_camera)
    assert loc.tower_pose("watchtower05").source == "tf"
    loc.forget_tower_pose("watchtower05", "tf")
    assert loc.tower_pose("watchtower05").source == "config"
    assert Localizer(LocalizerParams(pose_sources=("cslam",))).tower_pose("watchtower05") is None


def test_cslam_markers_give_a_full_pose_when_they_carry_the_camera_orientation():
    loc = Localizer()
    loc.set_cslam_tower_pose("watchtower101", TOWER.position,
                             matrix_to_quaternion(TOWER.map_from_camera[:3, :3]))
    full = loc.tower_pose("watchtower101")
    assert full.six_dof and full.source == "cslam"
    np.testing.assert_allclose(full.map_from_camera, TOWER.map_from_camera, atol=1e-12)
    loc.set_cslam_tower_pose("watchtower101", (1.0, 0.5, 0.0), [0.0, 0.0, 0.0, 1.0])
    planar = loc.tower_pose("watchtower101")
    assert not planar.six_dof and planar.planar == (1.0, 0.5, 0.0)
    with pytest.raises(ValueError):
        loc.set_cslam_tower_pose("watchtower101", (1.0, 0.5, 0.0), [0.0, 0.0, 0.0, 0.0])


def test_cslam_only_tower_gives_the_2019_estimate_with_a_larger_sigma():
    t, q = detection(TOWER, 1.0, 1.0, 0.3)
    loc = Localizer()
    loc.set_planar_tower_pose("watchtower101", 1.0, 0.5, 0.6, math.radians(TOWER.planar_yaw_deg))
    cslam = loc.process("watchtower101", 425, NOW, t, q, 0.0, NOW).estimate
    exact = localizer().process("watchtower101", 425, NOW, t, q, 0.0, NOW).estimate
    legacy = legacy_pose(1.0, 0.5, math.radians(TOWER.planar_yaw_deg),
                         camera_from_tag_for(TOWER.map_from_camera, 1.0, 1.0, 0.3))
    assert (cslam.x, cslam.y) == pytest.approx((legacy.x, legacy.y), abs=1e-9)
    assert cslam.sigma == pytest.approx(3.0 * exact.sigma)


def test_sigma_grows_with_distance_and_pose_error():
    loc = localizer()
    near, far = (detection(TOWER, 1.0, y, 0.0) for y in (0.7, 1.3))
    sigma = [loc.process("watchtower101", 425, NOW + i * 0.1, t, q, e, NOW + 1).estimate.sigma
             for i, (t, q, e) in enumerate([(*near, 0.0), (*far, 0.0), (*near, 1e-4)])]
    assert sigma[0] < sigma[1] and sigma[0] < sigma[2]


def test_mapping_file_overrides_the_convention():
    t, q = detection(TOWER, 1.0, 1.0, 0.0)
    loc = Localizer(tag_mapping=TagMapping({7: 3}, "test"))
    loc.set_tower_pose("watchtower101", "config", TOWER.map_from_camera)
    assert loc.process("watchtower101", 7, NOW, t, q, 0.0, NOW).fused.bot == 3
    with pytest.raises(InputRejected):
        loc.process("watchtower101", 425, NOW, t, q, 0.0, NOW)


def test_each_vehicle_gets_its_models_tag_mount():
    """A DB21's tag is 8.4 cm behind the wheel axis: with the model in the database the
    footprint is right, with the default mount it would be 8.4 cm off."""
    t, q = detection(TOWER, 1.0, 1.0, 0.7, MOUNTS["DB21"])
    loc = Localizer(tag_mapping=TagMapping({401: Vehicle("bwstod", 2, "DB21")}, "test"))
    loc.set_tower_pose("watchtower101", "config", TOWER.map_from_camera)
    fused = loc.process("watchtower101", 401, NOW, t, q, 0.0, NOW).fused
    assert fused.bot == 2
    assert (fused.x, fused.y, fused.heading) == pytest.approx((1.0, 1.0, 0.7), abs=1e-6)
    plain = localizer().process("watchtower101", 401, NOW, t, q, 0.0, NOW).fused
    assert math.hypot(plain.x - 1.0, plain.y - 1.0) > 0.08


def test_a_flipped_tag_pose_gives_the_same_footprint():
    """IPPE's other solution of a roof tag seen obliquely: the normal mirrored about the
    line of sight (the tag turned 180 deg about that line and flipped over keeps its image
    to first order). Upright bots take the heading from the image-plane axes: unchanged."""
    camera_from_tag = camera_from_tag_for(TOWER.map_from_camera, 1.3, 1.4, 0.5)
    sight = camera_from_tag[:3, 3] / np.linalg.norm(camera_from_tag[:3, 3])
    normal = camera_from_tag[:3, 2]
    mirrored = 2.0 * (normal @ sight) * sight - normal
    axis = np.cross(normal, mirrored)
    angle = math.asin(min(1.0, np.linalg.norm(axis)))
    if normal @ mirrored < 0:
        angle = math.pi - angle
    axis = axis / np.linalg.norm(axis)
    skew = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    turn = np.eye(3) + math.sin(angle) * skew + (1 - math.cos(angle)) * skew @ skew
    flipped = camera_from_tag.copy()
    flipped[:3, :3] = turn @ camera_from_tag[:3, :3]
    pose = full_chain_pose(TOWER.map_from_camera, flipped, TagMount(), upright=True)
    assert pose.tilt > math.radians(20.0)
    assert (pose.x, pose.y) == pytest.approx((1.3, 1.4), abs=0.003)
    assert abs(wrap_angle(pose.heading - 0.5)) < math.radians(3.0)


def test_offset_measurement_feeds_only_the_measured_tower_and_bot():
    t, q = detection(TOWER, 1.0, 1.0, 0.0)
    loc = localizer("legacy")
    loc.start_measurement("watchtower101", 26)
    for i in range(5):
        stamp = NOW - 1.0 + 0.05 * i
        loc.process("watchtower101", 425, stamp, t, q, 0.0, NOW)
        loc.process("watchtower101", 426, stamp, t, q, 0.0, NOW)
        assert loc.add_reference(26, stamp + 0.01, 1.0, 1.0, 0.0)
    assert not loc.add_reference(27, NOW - 1.0, 1.0, 1.0, 0.0)
    offset = loc.commit_measurement()
    assert (offset.dx, offset.dy, offset.samples) == pytest.approx((0.0, -0.191, 5), abs=0.005)
    assert loc.is_calibrated("watchtower101") and loc.measurement is None
    fused = loc.process("watchtower101", 425, NOW, t, q, 0.0, NOW).fused
    assert (fused.x, fused.y) == pytest.approx((1.0, 1.0), abs=1e-6)


def test_bad_params_are_refused():
    with pytest.raises(ValueError):
        LocalizerParams(mode="fancy")
    with pytest.raises(ValueError):
        LocalizerParams(tag_frame="opencv")
    with pytest.raises(ValueError):
        LocalizerParams(pose_sources=("gps",))


def floor_tag_detection(tower, x, y, theta):
    """A floor tag at (x, y) turned theta, as the tower sees it (library frame, z down)."""
    map_from_tag = make_transform(rot_z(theta) @ np.diag([1.0, -1.0, -1.0]), (x, y, 0.0))
    camera_from_tag = np.linalg.inv(tower.map_from_camera) @ map_from_tag
    return camera_from_tag[:3, 3].tolist(), matrix_to_quaternion(camera_from_tag[:3, :3]).tolist()


def test_floor_tags_check_the_towers_pose_and_are_never_bad_input():
    floor = [{"tag_id": 310, "x": 1.0, "y": 1.2}, {"tag_id": 311, "x": 1.3, "y": 1.0}]
    loc = Localizer(floor_tags=floor)
    loc.set_tower_pose("watchtower101", "config", TOWER.map_from_camera)
    moved = make_transform(np.eye(3), (0.06, 0.0, 0.0)) @ TOWER.map_from_camera
    loc.set_tower_pose("watchtower102", "config", moved)   # bumped 6 cm since its calibration
    for tag in floor:
        t, q = floor_tag_detection(TOWER, tag["x"], tag["y"], 0.4)
        for tower in ("watchtower101", "watchtower102"):
            with pytest.raises(InputRejected) as seen:
                loc.process(tower, tag["tag_id"], NOW, t, q, 0.0, NOW)
            assert seen.value.reason == "floor_tag"
    assert "floor_tag" not in MALFORMED
    assert loc.floor_check.misfit("watchtower101") < 0.005
    assert not loc.floor_check.disagrees("watchtower101")
    assert loc.floor_check.misfit("watchtower102") == pytest.approx(0.06, abs=0.005)
    assert loc.floor_check.disagrees("watchtower102")


def test_floor_tags_around_a_bot_correct_a_miscalibrated_towers_estimate():
    """A tower calibrated 5 cm off puts floor tags and bots 5 cm off alike: the floor tags'
    misfit, subtracted, brings the bot back (the map is the reference)."""
    floor = [{"tag_id": 310, "x": 0.9, "y": 1.2}, {"tag_id": 311, "x": 1.3, "y": 1.0},
             {"tag_id": 312, "x": 1.1, "y": 1.4}]
    believed = make_transform(np.eye(3), (0.05, 0.0, 0.0)) @ TOWER.map_from_camera
    loc = Localizer(LocalizerParams(tag_position="pnp"), floor_tags=floor)
    loc.set_tower_pose("watchtower101", "config", believed)
    t, q = detection(TOWER, 1.1, 1.1, 0.3)
    before = loc.process("watchtower101", 425, NOW, t, q, 0.0, NOW).estimate
    assert before.x == pytest.approx(1.15, abs=0.002)
    for k in range(3):          # floor_tag_period apart: each is used
        for tag in floor:
            ft, fq = floor_tag_detection(TOWER, tag["x"], tag["y"], 0.4)
            with pytest.raises(InputRejected):
                loc.process("watchtower101", tag["tag_id"], NOW + 0.2 * k, ft, fq, 0.0, NOW + 0.2 * k)
    after = loc.process("watchtower101", 425, NOW + 0.45, t, q, 0.0, NOW + 0.45).estimate
    assert (after.x, after.y) == pytest.approx((1.1, 1.1), abs=0.002)


def test_a_settled_floor_tag_is_thinned_and_its_average_keeps_its_pace():
    """Once a tower's average of a floor tag is full, one detection per
    floor_tag_settled_period is used (the stream is mostly floor tags), standing for the
    frames skipped: a tag that moves in the image is followed as fast as without thinning."""
    floor = [{"tag_id": 310, "x": 1.0, "y": 1.2, "theta_deg": 0.0},
             {"tag_id": 311, "x": 1.3, "y": 1.0, "theta_deg": 0.0}]

    def feed(settled_period):
        loc = Localizer(LocalizerParams(floor_tag_settled_period=settled_period,
                                        tower_refinement=TowerRefinementParams(samples=40)),
                        floor_tags=floor)
        loc.set_tower_pose("watchtower101", "config", TOWER.map_from_camera)
        used = []
        for frame in range(200):             # 10 s at 20 Hz; the tags seem to move 2 cm at 5 s
            shift = 0.02 if frame >= 100 else 0.0
            stamp = NOW + 0.05 * frame
            for tag in floor:
                t, q = floor_tag_detection(TOWER, tag["x"] + shift, tag["y"], 0.0)
                used.append((frame, loc.floor_tag("watchtower101", tag["tag_id"], stamp, t, q)))
        corners = loc.refinement._seen["watchtower101"][310].mean
        return used, corners

    all_used, all_corners = feed(0.0)
    thinned, thinned_corners = feed(0.2)
    assert all(u for _, u in all_used)
    assert all(u for frame, u in thinned if frame < 40)           # until the average is full
    late = [u for frame, u in thinned if frame >= 60]
    assert len(late) / 5 - 2 <= sum(late) <= len(late) / 4 + 2     # 0.2 s at 20 Hz: 1 in 4 or 5
    # The move is 0.02 in normalised units; unweighted, the thinned average would lag 60 % of it.
    assert thinned_corners == pytest.approx(all_corners, abs=1e-3)


def test_a_tilted_unrefined_towers_floor_misfit_corrects_its_pnp_estimates():
    """A tower calibrated 1.5 deg off in pitch that sees a single floor tag (too few to refine
    its pose): tag_position auto puts bots by PnP there, so the floor tag's misfit must be
    measured by PnP too (a ray-plane misfit, 1 / sin(elevation) larger, over-corrected the
    bot by cm: TTIC_large_loop seed 5's watchtower12 was 11 cm off and never used)."""
    floor = [{"tag_id": 310, "x": 1.05, "y": 1.25}]
    tilt = make_transform(rot_x(math.radians(1.5)), (0.0, 0.0, 0.0))
    believed = TOWER.map_from_camera @ tilt
    loc = Localizer(floor_tags=floor)
    loc.set_tower_pose("watchtower101", "config", believed)
    t, q = detection(TOWER, 1.1, 1.2, 0.3)
    before = loc.process("watchtower101", 425, NOW, t, q, 0.0, NOW).estimate
    assert math.hypot(before.x - 1.1, before.y - 1.2) > 0.01
    for k in range(3):
        ft, fq = floor_tag_detection(TOWER, 1.05, 1.25, 0.4)
        with pytest.raises(InputRejected):
            loc.process("watchtower101", 310, NOW + 0.2 * k, ft, fq, 0.0, NOW + 0.2 * k)
    after = loc.process("watchtower101", 425, NOW + 0.45, t, q, 0.0, NOW + 0.45).estimate
    assert math.hypot(after.x - 1.1, after.y - 1.2) < 0.005     # ray-plane misfit: 3 cm


def test_an_unrefined_towers_estimates_carry_its_pose_error():
    """A tower not refined from floor tags is off by its calibration's error, centimetres, on
    every estimate alike: its sigma says so, so that refined towers (off by millimetres)
    outweigh it in the estimator."""
    t, q = detection(TOWER, 1.0, 1.0, 0.3)
    plain = localizer(unrefined_tower_sigma=0.0).process("watchtower101", 425, NOW, t, q, 0.0,
                                                         NOW).estimate
    default = localizer().process("watchtower101", 425, NOW, t, q, 0.0, NOW).estimate
    assert default.sigma == pytest.approx(math.hypot(plain.sigma, 0.04))

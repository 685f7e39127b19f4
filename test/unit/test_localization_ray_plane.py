"""tag_position ray_plane: for upright bots the tag centre is where the camera ray through
it meets the plane of the mount height, so a PnP depth error (the weak part for small
far tags) no longer moves the footprint; implausible intersections fall back to PnP."""
import math

import numpy as np
import pytest

from city_rescue.common.angles import wrap_angle
from city_rescue.localization.bot_pose import (
    RayPlaneGuard, TagMount, camera_from_tag_for, full_chain_pose, legacy_pose,
    ray_plane_tag_position)
from city_rescue.localization.localizer import Localizer, LocalizerParams
from city_rescue.common.pose_math import make_transform, matrix_to_quaternion
from city_rescue.common.watchtowers import Watchtower

NOW = 1700000000.25
TOWERS = [Watchtower("watchtower101", (1.0, 0.5, 0.6), yaw_deg=90.0, pitch_deg=70.0),
          Watchtower("watchtower05", (0.0, 0.0, 0.62), yaw_deg=30.0, pitch_deg=58.0, roll_deg=3.0)]


def far_points(tower, count=12, seed=3):
    """Bot poses whose roof tag the tower sees at least 0.9 m away."""
    rng = np.random.default_rng(seed)
    points = []
    while len(points) < count:
        x, y = rng.uniform(-1.6, 1.6, 2) + tower.position[:2]
        tag = np.array([x, y, TagMount().height])
        if tower.sees([tag], 40)[0] and np.linalg.norm(tag - tower.position) > 0.9:
            points.append((x, y, rng.uniform(-math.pi, math.pi)))
    return points


def detection_with_depth_error(tower, x, y, heading, depth_factor):
    """A detection whose orientation is exact but whose PnP depth is scaled along the ray."""
    camera_from_tag = camera_from_tag_for(tower.map_from_camera, x, y, heading)
    return (camera_from_tag[:3, 3] * depth_factor).tolist(), \
        matrix_to_quaternion(camera_from_tag[:3, :3]).tolist()


def estimate(tower, translation, quaternion, **params):
    loc = Localizer(LocalizerParams(**params))
    loc.set_tower_pose(tower.name, "config", tower.map_from_camera)
    return loc.process(tower.name, 425, NOW, translation, quaternion, 1e-7, NOW).estimate


@pytest.mark.parametrize("tower", TOWERS, ids=lambda t: t.name)
def test_a_5_percent_depth_error_leaves_the_ray_plane_footprint_within_1mm(tower):
    for x, y, heading in far_points(tower):
        t, q = detection_with_depth_error(tower, x, y, heading, 1.05)
        ray_plane = estimate(tower, t, q, tag_position="ray_plane")
        pnp = estimate(tower, t, q, tag_position="pnp")
        assert math.hypot(ray_plane.x - x, ray_plane.y - y) < 0.001
        assert wrap_angle(ray_plane.heading - heading) == pytest.approx(0.0, abs=1e-9)
        assert math.hypot(pnp.x - x, pnp.y - y) > 0.01
        assert wrap_angle(pnp.heading - heading) == pytest.approx(0.0, abs=1e-9)


def test_ray_plane_applies_to_upright_bots_only():
    """The default is auto: ray-plane on towers whose pose the floor tags refined; with only a
    calibrated pose the ray's pitch error costs more than PnP's depth error
    (bench_localization_lab, README)."""
    assert LocalizerParams().tag_position == "auto"
    tower = TOWERS[0]
    x, y, heading = far_points(tower, count=1)[0]
    t, q = detection_with_depth_error(tower, x, y, heading, 1.05)
    default = estimate(tower, t, q, tag_position="ray_plane")
    assert math.hypot(default.x - x, default.y - y) < 0.001
    not_upright = estimate(tower, t, q, upright=False)
    assert not_upright == estimate(tower, t, q, upright=False, tag_position="pnp")
    assert math.hypot(not_upright.x - x, not_upright.y - y) > 0.01


def test_exact_detections_give_the_same_pose_with_both_tag_positions():
    tower = TOWERS[1]
    for x, y, heading in far_points(tower):
        t, q = detection_with_depth_error(tower, x, y, heading, 1.0)
        a = estimate(tower, t, q, tag_position="ray_plane")
        b = estimate(tower, t, q, tag_position="pnp")
        assert (a.x, a.y, a.heading) == pytest.approx((b.x, b.y, b.heading), abs=1e-9)


def test_an_intersection_far_from_the_pnp_position_falls_back_to_pnp():
    tower = TOWERS[0]
    x, y, heading = far_points(tower, count=1)[0]
    t, q = detection_with_depth_error(tower, x, y, heading, 1.5)   # > 0.3 m along the ray
    loose = dict(max_height_error=1.0)                             # let the bad depth through
    assert (estimate(tower, t, q, tag_position="ray_plane", **loose)
            == estimate(tower, t, q, tag_position="pnp", **loose))


def test_guard_refuses_parallel_rays_points_behind_the_camera_and_large_shifts():
    guard = RayPlaneGuard(min_angle_deg=5.0, max_shift=0.3)
    level_camera = make_transform(np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]),
                                  (0.0, 0.0, 0.2))      # optical axis along +x, horizontal
    ahead = make_transform(translation=(0.0, 0.05, 1.0))   # 2.9 deg below the horizon
    assert ray_plane_tag_position(level_camera, ahead, 0.13, guard) is None
    steeper = make_transform(translation=(0.0, 0.07, 0.5))  # 8 deg below: hits z = 0.13
    np.testing.assert_allclose(ray_plane_tag_position(level_camera, steeper, 0.13, guard),
                               [0.5, 0.0, 0.13], atol=1e-12)
    low_camera = make_transform(np.diag([1.0, -1.0, -1.0]), (0.0, 0.0, 0.1))  # looks down
    below = make_transform(translation=(0.0, 0.0, 0.05))  # the plane z = 0.13 is behind it
    assert ray_plane_tag_position(low_camera, below, 0.13, guard) is None
    high_camera = make_transform(np.diag([1.0, -1.0, -1.0]), (0.0, 0.0, 0.6))
    short = make_transform(translation=(0.0, 0.0, 0.1))   # PnP 0.37 m above the plane
    assert ray_plane_tag_position(high_camera, short, 0.13, guard) is None
    assert ray_plane_tag_position(high_camera, short, 0.13, RayPlaneGuard(max_shift=0.5)) \
        == pytest.approx([0.0, 0.0, 0.13])


def test_floor_pose_tells_which_tag_position_was_used():
    tower = TOWERS[0]
    x, y, heading = far_points(tower, count=1)[0]
    camera_from_tag = camera_from_tag_for(tower.map_from_camera, x, y, heading)
    camera_from_tag[:3, 3] *= 1.05
    used = full_chain_pose(tower.map_from_camera, camera_from_tag, TagMount(),
                           ray_plane=RayPlaneGuard())
    assert used.ray_plane and math.hypot(used.x - x, used.y - y) < 0.001
    assert used.z == pytest.approx(full_chain_pose(tower.map_from_camera, camera_from_tag,
                                                   TagMount()).z)   # the height check keeps PnP
    camera_from_tag[:3, 3] *= 1.5
    assert not full_chain_pose(tower.map_from_camera, camera_from_tag, TagMount(),
                               ray_plane=RayPlaneGuard()).ray_plane


def test_legacy_mode_is_unchanged():
    tower = TOWERS[0]
    x, y, heading = far_points(tower, count=1)[0]
    t, q = detection_with_depth_error(tower, x, y, heading, 1.05)
    legacy = estimate(tower, t, q, mode="legacy", tag_position="ray_plane")
    camera_from_tag = camera_from_tag_for(tower.map_from_camera, x, y, heading)
    camera_from_tag[:3, 3] *= 1.05
    psi = math.atan2(tower.map_from_camera[1, 0], tower.map_from_camera[0, 0])
    expected = legacy_pose(tower.position[0], tower.position[1], psi, camera_from_tag)
    assert (legacy.x, legacy.y, legacy.heading) == pytest.approx(
        (expected.x, expected.y, expected.heading), abs=1e-9)


def test_a_yaw_only_cslam_tower_keeps_pnp():
    """Its straight-down stand-in camera has a guessed height: its rays mean nothing."""
    tower = TOWERS[0]
    x, y, heading = far_points(tower, count=1)[0]
    t, q = detection_with_depth_error(tower, x, y, heading, 1.0)
    results = []
    for tag_position in ("ray_plane", "pnp"):
        loc = Localizer(LocalizerParams(tag_position=tag_position))
        loc.set_planar_tower_pose(tower.name, 1.0, 0.5, 0.0, math.radians(tower.planar_yaw_deg))
        results.append(loc.process(tower.name, 425, NOW, t, q, 1e-7, NOW).estimate)
    assert results[0] == results[1]


def test_bad_tag_position_is_refused():
    with pytest.raises(ValueError):
        LocalizerParams(tag_position="centre_pixel")
    with pytest.raises(ValueError):
        LocalizerParams(ray_plane_max_shift=0.0)

"""Transform helpers: quaternion conversions agree both ways and refuse malformed input."""
import math

import numpy as np
import pytest

from city_rescue.common.angles import wrap_angle, wrap_degrees
from city_rescue.common.pose_math import (
    invert_transform, make_transform, matrix_to_quaternion, quaternion_to_matrix,
    rotation_from_rpy, transform_from_translation_quaternion, yaw_of, yaw_quaternion)


def random_rotations(count, seed=1):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield rotation_from_rpy(*rng.uniform(-math.pi, math.pi, 3))


def test_quaternion_round_trip_for_random_and_half_turn_rotations():
    rotations = list(random_rotations(200)) + [np.diag([1.0, -1.0, -1.0]),
                                               np.diag([-1.0, 1.0, -1.0]),
                                               np.diag([-1.0, -1.0, 1.0])]
    for rotation in rotations:
        q = matrix_to_quaternion(rotation)
        assert np.linalg.norm(q) == pytest.approx(1.0)
        np.testing.assert_allclose(quaternion_to_matrix(q), rotation, atol=1e-12)


def test_yaw_quaternion_is_a_rotation_about_z():
    np.testing.assert_allclose(quaternion_to_matrix(yaw_quaternion(0.7))[:2, :2],
                               [[math.cos(0.7), -math.sin(0.7)], [math.sin(0.7), math.cos(0.7)]])
    assert yaw_of(quaternion_to_matrix(yaw_quaternion(-2.5))) == pytest.approx(-2.5)


def test_unnormalised_quaternion_is_normalised():
    np.testing.assert_allclose(quaternion_to_matrix([0.0, 0.0, 0.0, 3.0]), np.eye(3))


@pytest.mark.parametrize("quaternion", [[0, 0, 0, 0], [float("nan"), 0, 0, 1],
                                        [0, 0, float("inf"), 1], [1, 2, 3]])
def test_malformed_quaternion_raises(quaternion):
    with pytest.raises(ValueError):
        quaternion_to_matrix(quaternion)


def test_nan_translation_raises():
    with pytest.raises(ValueError):
        transform_from_translation_quaternion([0.0, float("nan"), 1.0], [0, 0, 0, 1])


def test_invert_transform():
    for rotation in random_rotations(20, seed=2):
        transform = make_transform(rotation, [0.3, -1.2, 2.0])
        np.testing.assert_allclose(invert_transform(transform) @ transform, np.eye(4), atol=1e-12)


def test_wrapping_keeps_half_open_ranges():
    assert wrap_angle(math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert wrap_degrees(-180.0) == pytest.approx(180.0)
    assert wrap_degrees(190.0) == pytest.approx(-170.0)

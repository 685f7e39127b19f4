"""A detection that reaches simple_localization twice (AprilTagExtended on
/poses_acquisition/poses and the tower's AprilTagDetectionArray of the same image) is
processed once: one output, one weight in the fusion, the copy dropped silently."""
import pytest

from city_rescue.localization.bot_pose import camera_from_tag_for
from city_rescue.localization.localizer import (
    MALFORMED, InputRejected, Localizer, LocalizerParams, RecentDetections)
from city_rescue.common.pose_math import matrix_to_quaternion
from city_rescue.common.watchtowers import Watchtower

NOW = 1700000000.25
TOWER = Watchtower("watchtower101", (1.0, 0.5, 0.6), yaw_deg=90.0, pitch_deg=70.0)
OTHER = Watchtower("watchtower102", (1.4, 0.5, 0.6), yaw_deg=100.0, pitch_deg=68.0)


def detection(tower, x=1.0, y=1.0, heading=0.3):
    camera_from_tag = camera_from_tag_for(tower.map_from_camera, x, y, heading)
    return camera_from_tag[:3, 3].tolist(), matrix_to_quaternion(camera_from_tag[:3, :3]).tolist()


def localizer(**params):
    loc = Localizer(LocalizerParams(**params))
    for tower in (TOWER, OTHER):
        loc.set_tower_pose(tower.name, "config", tower.map_from_camera)
    return loc


def test_the_same_detection_from_both_inputs_gives_exactly_one_output():
    loc = localizer()
    t, q = detection(TOWER)
    first = loc.process("watchtower101", 425, NOW - 0.2, t, q, 1e-7, NOW)
    assert first.fused is not None
    with pytest.raises(InputRejected) as copy:
        loc.process("/watchtower101/camera", 425, NOW - 0.2, t, q, 1e-7, NOW + 0.01)
    assert copy.value.reason == "duplicate"
    assert "duplicate" not in MALFORMED          # counted, never warned about


def test_a_copy_does_not_count_twice_in_the_fusion():
    loc = localizer(estimator="fusion")
    t, q = detection(TOWER, 1.0, 1.0)
    loc.process("watchtower101", 425, NOW, t, q, 1e-7, NOW)
    with pytest.raises(InputRejected):
        loc.process("watchtower101", 425, NOW, t, q, 1e-7, NOW)
    t2, q2 = detection(OTHER, 1.0, 1.0)
    fused = loc.process("watchtower102", 425, NOW + 0.01, t2, q2, 1e-7, NOW).fused
    assert fused.towers == ("watchtower101", "watchtower102")


@pytest.mark.parametrize("tower,tag,stamp", [
    ("watchtower102", 425, NOW),          # another tower, same image time
    ("watchtower101", 426, NOW),          # another tag in the same image
    ("watchtower101", 425, NOW + 0.05),   # the next image
])
def test_detections_differing_in_tower_tag_or_stamp_are_all_processed(tower, tag, stamp):
    loc = localizer()
    t, q = detection(TOWER)
    loc.process("watchtower101", 425, NOW, t, q, 1e-7, NOW + 0.1)
    if tower != "watchtower101":
        t, q = detection(OTHER)
    result = loc.process(tower, tag, stamp, t, q, 1e-7, NOW + 0.1)
    assert result.dropped in (None, "between_outputs")    # used by the estimator


def test_a_rejected_copy_does_not_hide_the_good_one():
    loc = localizer()
    t, q = detection(TOWER)
    with pytest.raises(InputRejected) as bad:
        loc.process("watchtower101", 425, NOW, t, [0.0, 0.0, 0.0, 0.0], 1e-7, NOW)
    assert bad.value.reason == "zero_quaternion"
    assert loc.process("watchtower101", 425, NOW, t, q, 1e-7, NOW).fused is not None


def test_memory_is_bounded_by_the_window_and_the_capacity():
    recent = RecentDetections(window=2.0, capacity=1000)
    for i in range(20000):                 # 100 s of 200 detections per second
        stamp = 100.0 + 0.005 * i
        assert not recent.seen_before(("watchtower101", stamp, 425), stamp, stamp + 0.2)
    assert len(recent) <= 2.2 / 0.005 + 1
    burst = RecentDetections(window=2.0, capacity=1000)
    for tag in range(5000):                # one image with far too many tags
        burst.seen_before(("watchtower101", 100.0, tag), 100.0, 100.2)
    assert len(burst) == 1000


def test_copies_are_remembered_for_the_tag_ttl():
    loc = localizer(tag_ttl=2.0)
    t, q = detection(TOWER)
    loc.process("watchtower101", 425, NOW, t, q, 1e-7, NOW)
    with pytest.raises(InputRejected) as late_copy:
        loc.process("watchtower101", 425, NOW, t, q, 1e-7, NOW + 1.9)
    assert late_copy.value.reason == "duplicate"
    with pytest.raises(InputRejected) as stale_copy:
        loc.process("watchtower101", 425, NOW, t, q, 1e-7, NOW + 2.1)
    assert stale_copy.value.reason == "stale"


def test_a_clock_that_goes_back_forgets_what_it_saw():
    """A looped bag or a restarted simulation replays the same stamps: not copies."""
    loc = localizer()
    t, q = detection(TOWER)
    loc.process("watchtower101", 425, NOW, t, q, 1e-7, NOW + 0.2)
    assert loc.process("watchtower101", 425, NOW, t, q, 1e-7, NOW + 0.1).estimate is not None

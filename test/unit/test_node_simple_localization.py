"""simple_localization's callbacks, driven through city_rescue.nodes.simple_localization
without a master: a tag detection in -> the bot pose on /simple_loc_bots (the 2019 format), and
a tower frame's poses together on /simple_loc_bots_batch; a tower whose floor tags disagree
with its pose is warned about and drawn in the misfit colour."""
import dataclasses
import math
import os
import re

import numpy as np
import pytest
import yaml

from city_rescue.cameras.camera_render import floor_tag_transform
from city_rescue.common import topics
from city_rescue.common.city_map import CityMap
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.common.watchtowers import load_watchtowers
from city_rescue.localization.bot_pose import camera_from_tag_for
from city_rescue.msg import AprilTagDetection, AprilTagDetectionArray, AprilTagExtended
from city_rescue.nodes import simple_localization
from city_rescue.ros.conversions import set_transform
from fake_rospy import FakeRos
import rospy

TOWERS = os.path.join(PACKAGE_ROOT, "test", "data", "localization_towers.yaml")
LAB_MAP = os.path.join(PACKAGE_ROOT, "maps", "ethz_amod_lab_k31.yaml")
BOT_TAG = 425            # autobot26 (tag 399 + N)


@pytest.fixture
def node(monkeypatch, tmp_path, request):
    with open(os.path.join(PACKAGE_ROOT, "config", "simple_localization.yaml")) as stream:
        params = yaml.safe_load(stream)
    params.update(getattr(request, "param", {}))
    params.update(watchtowers_file=TOWERS, offsets_file=str(tmp_path / "offsets.yaml"),
                  config_file="simple_localization.yaml")
    ros = FakeRos(params=params, now=1000.0).install(monkeypatch, "/simple_localization/loc_node")
    return ros, simple_localization.SimpleLocalizationNode()


def detection(tower, x, y, heading, stamp, tag_id=BOT_TAG):
    msg = AprilTagExtended(tag_id=tag_id, tag_family="tag36h11", pose_error=1e-7)
    msg.header.stamp, msg.header.frame_id = rospy.Time.from_sec(stamp), tower.name
    set_transform(msg.transform, camera_from_tag_for(tower.map_from_camera, x, y, heading))
    return msg


def test_a_detection_gives_the_bot_pose_in_the_2019_format(node):
    ros, _ = node
    tower = load_watchtowers(TOWERS).get("watchtower05")
    stamp = ros.now - 0.2
    ros.deliver(topics.TAG_DETECTIONS, detection(tower, 1.0, 0.75, math.radians(30.0), stamp))
    [out] = ros.published(topics.SIMPLE_LOC_BOTS)
    bot, x, y, heading_deg, secs, nsecs = out.data
    assert bot == 26
    assert math.hypot(x - 1.0, y - 0.75) < 0.01
    assert heading_deg == pytest.approx(30.0, abs=1.0)
    assert secs + nsecs * 1e-9 == pytest.approx(stamp, abs=1e-6)
    [marker] = ros.published(topics.LOCALIZATION_MARKERS)
    assert (marker.ns, marker.id, marker.pose.position.x) == ("simple_loc", 26, pytest.approx(x))


def test_a_frame_of_two_bots_gives_one_batch_of_their_rows(node):
    ros, _ = node
    tower = load_watchtowers(TOWERS).get("watchtower05")
    stamp = ros.now - 0.2
    frame = AprilTagDetectionArray()
    frame.header.stamp, frame.header.frame_id = rospy.Time.from_sec(stamp), tower.name
    for tag, x in ((BOT_TAG, 1.0), (BOT_TAG - 1, 1.3)):
        single = detection(tower, x, 0.75, 0.0, stamp, tag)
        frame.detections.append(AprilTagDetection(transform=single.transform, tag_id=tag,
                                                  tag_family=single.tag_family, pose_error=1e-7))
    ros.deliver("/watchtower05/apriltag_detector_node/detections", frame)
    rows = [m.data for m in ros.published(topics.SIMPLE_LOC_BOTS)]
    [batch] = ros.published(topics.SIMPLE_LOC_BOTS_BATCH)
    assert [row[0] for row in rows] == [26, 25]
    assert list(batch.rows) == [value for row in rows for value in row]
    assert batch.header.stamp == frame.header.stamp


def test_a_stale_detection_is_dropped_and_counted(node):
    ros, loc = node
    tower = load_watchtowers(TOWERS).get("watchtower05")
    ros.deliver(topics.TAG_DETECTIONS, detection(tower, 1.0, 0.75, 0.0, ros.now - 10.0))
    assert ros.published(topics.SIMPLE_LOC_BOTS) == []
    assert ros.published(topics.SIMPLE_LOC_BOTS_BATCH) == []
    assert loc.drops.counts["stale"] == 1


def test_a_tower_without_a_pose_is_warned_about_once_per_period(node):
    ros, _ = node
    tower = load_watchtowers(TOWERS).get("watchtower05")
    for _ in range(3):
        msg = detection(tower, 1.0, 0.75, 0.0, ros.now - 0.2)
        msg.header.frame_id = "watchtower77"
        ros.deliver(topics.TAG_DETECTIONS, msg)
    warnings = [w for w in ros.warnings() if "watchtower77" in w]
    assert len(warnings) == 1 and "dropped 1 detection" in warnings[0]


@pytest.mark.parametrize("node", [{"estimator": "kalman"}, {"estimator": "fusion"}], indirect=True)
def test_tf_gets_each_bot_frame_in_increasing_stamp_order_only(node):
    """Two towers see the same frame and a detection arrives late: TF listeners (rviz,
    tf_echo) must get no repeated or older stamp of the bot frame (TF_REPEATED_DATA)."""
    ros, loc = node
    tower = load_watchtowers(TOWERS).get("watchtower05")
    twin = dataclasses.replace(tower, name="watchtower06")   # a second tower, the same view
    loc.localizer.set_tower_pose(twin.name, "config", twin.map_from_camera)
    t0 = ros.now - 0.4
    for source, stamp in ((tower, t0), (twin, t0), (tower, t0 + 0.2), (twin, t0 + 0.1),
                          (twin, t0 + 0.2), (tower, t0 + 0.3)):
        ros.deliver(topics.TAG_DETECTIONS, detection(source, 1.0, 0.75, 0.0, stamp))
    assert len(ros.published(topics.SIMPLE_LOC_BOTS)) >= 3
    sent = [t.header.stamp.to_sec() for message in ros.published("/tf") for t in message.transforms]
    assert sent == sorted(set(sent)) and sent[0] == pytest.approx(t0)


@pytest.mark.parametrize("key, value, message", [
    ("tag_tll", 2.0, "unknown keys \\['tag_tll'\\]"),
    ("queue_size", 0, "queue_size must be >= 1"),
    ("kalman", {"gate_sigmaa": 1.0}, "kalman: unknown keys \\['gate_sigmaa'\\]"),
])
def test_a_typo_or_bad_value_stops_the_node_naming_the_file_and_key(monkeypatch, key, value, message):
    ros = FakeRos(params={"config_file": "simple_localization.yaml", key: value}).install(
        monkeypatch, "/simple_localization/loc_node")
    with pytest.raises(SystemExit):
        simple_localization.SimpleLocalizationNode()
    [fatal] = [text for level, text in ros.logs if level == "logfatal"]
    assert "simple_localization.yaml" in fatal
    assert re.search(message, fatal)


def test_a_bad_offset_request_while_running_is_ignored_with_a_warning(node):
    ros, loc = node
    ros.params["offset_tower_id"] = "five"
    loc.poll_calibration_params()
    assert loc.localizer.measurement is None
    assert any("offset_tower_id must be a number" in text for text in ros.warnings())


def floor_frame(tower, map_from_camera, tags, stamp):
    """The frame of `tower` seeing the map's floor `tags` from its true pose map_from_camera."""
    frame = AprilTagDetectionArray()
    frame.header.stamp, frame.header.frame_id = rospy.Time.from_sec(stamp), tower
    for tag in tags:
        camera_from_tag = np.linalg.inv(map_from_camera) @ floor_tag_transform(
            tag["x"], tag["y"], tag["theta_deg"])
        detection = AprilTagDetection(tag_id=tag["tag_id"], tag_family="tag36h11", pose_error=1e-7)
        set_transform(detection.transform, camera_from_tag)
        frame.detections.append(detection)
    return frame


@pytest.mark.parametrize("node", [{"map_file": LAB_MAP}], indirect=True)
def test_a_tower_whose_floor_tags_disagree_with_its_pose_is_warned_about_and_drawn_orange(node):
    """watchtower101 was bumped 6 cm since its calibration (floor_tolerance: 4 cm), watchtower05
    was not: only watchtower101 is warned about and drawn in the misfit colour."""
    ros, loc = node
    towers = load_watchtowers(TOWERS)
    bumped = np.eye(4)
    bumped[:3, 3] = (0.06, 0.0, 0.0)
    seen = {"watchtower05": (towers.get("watchtower05").map_from_camera, (333, 330, 317)),
            "watchtower101": (bumped @ towers.get("watchtower101").map_from_camera, (331, 340, 341))}
    floor = {tag["tag_id"]: tag for tag in CityMap.load(LAB_MAP).floor_tags}
    for k in range(5):
        for tower, (true_pose, tags) in seen.items():
            ros.deliver(topics.tower_detections(tower), floor_frame(
                tower, true_pose, [floor[t] for t in tags], ros.now - 0.2 + 0.05 * k))
    ros.run_timers()
    misfits = [w for w in ros.warnings() if "floor tags" in w]
    assert len(misfits) == 1 and "watchtower101" in misfits[0] and "6.0 cm" in misfits[0]
    colours = {m.id: m.color for m in ros.published(topics.LOCALIZATION_MARKERS)
               if m.id > simple_localization.TOWER_MARKER_ID_OFFSET}
    offset = simple_localization.TOWER_MARKER_ID_OFFSET
    assert colours[offset + 101] == simple_localization.MISFIT
    assert colours[offset + 5] != simple_localization.MISFIT
    assert not any("tag 3" in w for w in ros.warnings()), "a floor tag was warned about"

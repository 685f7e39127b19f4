"""sim_watchtowers' callbacks without a master: however fast city_sim runs (it steps on as soon
as the towers answer a ground truth: the lockstep), every detection is out 0.15-0.25 s after its
image time, before the answer to the truth at which it is due, one message per tower frame; the
towers' calibration (true poses plus the seeded error) is on /tf_static."""
import math
import os

import pytest
import yaml

from city_rescue.common import topics
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.common.watchtowers import load_watchtowers
from city_rescue.msg import SimBotTruth, SimGroundTruth
from city_rescue.nodes import sim_watchtowers
from city_rescue.sim.calibration_error import configured_calibration_error, miscalibrated
from fake_rospy import FakeRos
import rospy

TOWERS = os.path.join(PACKAGE_ROOT, "config", "watchtowers", "ethz_amod_lab_k31.yaml")
TRUTH_PERIOD = 0.04     # city_sim: 50 Hz physics, a truth every second step


def look_point(tower):
    transform = tower.map_from_camera
    axis, origin = transform[:3, 2], transform[:3, 3]
    return origin + (origin[2] - 0.13) / -axis[2] * axis


@pytest.fixture
def node(monkeypatch):
    with open(os.path.join(PACKAGE_ROOT, "config", "sim_watchtowers.yaml")) as stream:
        params = yaml.safe_load(stream)
    params.update(watchtowers_file=TOWERS, seed=3, config_file="sim_watchtowers.yaml")
    ros = FakeRos(params=params, now=100.0).install(monkeypatch, "/sim_watchtowers")
    towers = sim_watchtowers.SimWatchtowersNode()
    events = []     # every message the node sends, in order
    for publishers in ros.publishers.values():
        for publisher in publishers:
            publisher.publish = lambda msg, name=publisher.name: events.append((name, msg))
    return ros, towers, events


def truth(stamp, x, y):
    msg = SimGroundTruth(bots=[SimBotTruth(veh="autobot05", bot_number=5, x=x, y=y, theta=0.3)])
    msg.header.stamp = rospy.Time.from_sec(stamp)
    return msg


def test_every_frame_is_out_on_time_before_city_sim_may_step_past_it(node):
    ros, _, events = node
    x, y, _ = look_point(next(iter(load_watchtowers(TOWERS))))
    answered = -math.inf
    latencies = []
    for k in range(150):
        now = 100.0 + TRUTH_PERIOD * k
        ros.now = now
        ros.deliver(topics.SIM_GROUND_TRUTH, truth(now, x + 0.001 * k, y))
        for topic, msg in events:
            if topic == topics.SIM_GROUND_TRUTH_DONE:
                answered = msg.data.to_sec()
            elif topic.endswith("/apriltag_detector_node/detections"):
                image_time = msg.header.stamp.to_sec()
                # Sent while the truth `now` was handled and before it was answered.
                assert answered < now
                latencies.append(now - image_time)
        assert answered == pytest.approx(now)
        events.clear()
    assert len(latencies) > 50
    assert min(latencies) >= 0.15 and max(latencies) <= 0.25 + TRUTH_PERIOD


@pytest.mark.parametrize("publish", [True, False])
def test_the_labs_calibration_of_its_towers_is_on_tf_static_unless_exact(monkeypatch, publish):
    """The lab server prefers TF to its watchtower file: by default it gets the true poses plus
    the seeded calibration error, as a lab's calibration leaves them; exact: nothing."""
    with open(os.path.join(PACKAGE_ROOT, "config", "sim_watchtowers.yaml")) as stream:
        params = yaml.safe_load(stream)
    params.update(watchtowers_file=TOWERS, seed=3, config_file="sim_watchtowers.yaml",
                  publish_calibration=publish)
    ros = FakeRos(params=params, now=100.0).install(monkeypatch, "/sim_watchtowers")
    sim_watchtowers.SimWatchtowersNode()
    sent = {t.child_frame_id: t for m in ros.published("/tf_static") for t in m.transforms}
    if not publish:
        assert sent == {}
        return
    true = load_watchtowers(TOWERS)
    calibrated = miscalibrated(true, configured_calibration_error(), 3)
    assert set(sent) == {tower.optical_frame for tower in true}
    for tower, known in zip(true, calibrated):
        t = sent[tower.optical_frame].transform.translation
        assert sent[tower.optical_frame].header.frame_id == "map"
        assert (t.x, t.y, t.z) == pytest.approx(tuple(known.map_from_camera[:3, 3]), abs=1e-9)
    shifts = [math.dist(known.position, tower.position) for tower, known in zip(true, calibrated)]
    assert 0.005 < max(shifts) < 0.1

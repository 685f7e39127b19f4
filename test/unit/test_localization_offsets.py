"""Offset calibration: cslam poses are paired with the tower's estimates of the same
moment, and committed offsets survive a restart through the offsets file."""
import math

import pytest

from city_rescue.localization.offset_calibration import (
    Offset, OffsetFileError, OffsetMeasurement, OffsetStore, load_offsets, save_offsets)


def test_a_moving_bot_calibrates_because_pairs_are_time_aligned():
    measurement = OffsetMeasurement("watchtower101", 26, match_window=0.1)
    true_offset = (0.12, -0.05)
    for i in range(100):                      # bot drives at 0.2 m/s, 20 Hz
        t = 100.0 + 0.05 * i
        measurement.add_estimate(t, 0.2 * (t - 100.0) + true_offset[0], 1.0 + true_offset[1], 0.0)
    for lagged in (101.0, 102.0, 103.0, 104.0):   # cslam arrives seconds later, own stamps
        assert measurement.add_reference(lagged + 0.01, 0.2 * (lagged + 0.01 - 100.0), 1.0, 0.0)
    offset = measurement.offset()
    assert (offset.dx, offset.dy) == pytest.approx(true_offset, abs=0.003)
    assert offset.samples == 4 and offset.bot == 26


def test_references_without_a_close_estimate_or_repeated_are_not_paired():
    measurement = OffsetMeasurement("watchtower101", 26, match_window=0.1)
    assert not measurement.add_reference(5.0, 0, 0, 0)
    measurement.add_estimate(5.0, 0.1, 0.0, 0.0)
    assert not measurement.add_reference(5.5, 0, 0, 0)
    assert measurement.add_reference(5.05, 0, 0, 0)
    assert not measurement.add_reference(5.05, 0, 0, 0)
    assert measurement.offset().dx == pytest.approx(0.1)


def test_median_ignores_a_bad_pair():
    measurement = OffsetMeasurement("watchtower101", 26)
    for i, dx in enumerate([0.10, 0.11, 0.09, 0.80, 0.10]):
        measurement.add_estimate(float(i), dx, 0.0, 0.0)
        measurement.add_reference(float(i), 0.0, 0.0, 0.0)
    assert measurement.offset().dx == pytest.approx(0.10)


def test_offset_is_subtracted():
    x, y, heading = Offset(0.1, -0.2, math.radians(10.0)).apply(1.0, 1.0, math.radians(175.0))
    assert (x, y, math.degrees(heading)) == pytest.approx((0.9, 1.2, 165.0))


def test_offsets_file_round_trip_per_mode(tmp_path):
    path = str(tmp_path / "sub" / "offsets.yaml")
    store = OffsetStore()
    store.set("legacy", "watchtower101", Offset(0.12, -0.03, math.radians(1.5), 40, 26))
    store.set("full_chain", "watchtower05", Offset(0.01, 0.0, 0.0, 3, 1))
    save_offsets(store, path)
    again = load_offsets(path)
    assert again.calibrated("legacy") == {"watchtower101"}
    assert again.calibrated("full_chain") == {"watchtower05"}
    legacy = again.get("legacy", "watchtower101")
    assert (legacy.dx, legacy.dy, math.degrees(legacy.dtheta), legacy.samples) == \
        pytest.approx((0.12, -0.03, 1.5, 40))


def test_missing_offsets_file_means_nothing_calibrated(tmp_path):
    assert load_offsets(str(tmp_path / "none.yaml")).calibrated("legacy") == set()


@pytest.mark.parametrize("text", [
    "offsets: [1, 2]\n",
    "offsets: {fancy: {}}\n",
    "offsets: {legacy: {tower1: {dx: 0, dy: 0, dtheta_deg: 0}}}\n",
    "offsets: {legacy: {watchtower01: {dx: 0, dtheta_deg: 0}}}\n",
    "offsets: {legacy: {watchtower01: {dx: .nan, dy: 0, dtheta_deg: 0}}}\n",
    "offsets: {legacy: [unclosed\n",
])
def test_bad_offsets_file_is_refused_naming_it(tmp_path, text):
    path = tmp_path / "offsets.yaml"
    path.write_text(text)
    with pytest.raises(OffsetFileError, match="offsets.yaml: "):
        load_offsets(str(path))

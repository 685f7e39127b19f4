"""Fusion: towers seeing one bot at once give one estimate; outliers, late frames and
frames from other moments do not pull it."""
import math

import pytest

from city_rescue.localization.fusion import Fusion, FusionParams, TowerEstimate


def est(tower, stamp, x, y, heading=0.0, sigma=0.01, bot=26):
    return TowerEstimate(bot, tower, stamp, x, y, heading, sigma)


def test_single_tower_passes_through():
    fused, reason = Fusion().add(est("watchtower01", 10.0, 1.0, 2.0, 0.5))
    assert reason is None
    assert (fused.x, fused.y, fused.heading, fused.stamp) == (1.0, 2.0, 0.5, 10.0)
    assert fused.sigma == pytest.approx(0.01)


def test_two_towers_are_weighted_by_their_sigma():
    fusion = Fusion()
    fusion.add(est("watchtower01", 10.00, 1.00, 2.0, sigma=0.01))
    fused, _ = fusion.add(est("watchtower02", 10.02, 1.03, 2.0, sigma=0.02))
    assert fused.x == pytest.approx(1.00 + 0.03 * 0.25 / 1.25)
    assert fused.towers == ("watchtower01", "watchtower02")
    assert fused.sigma < 0.01 and fused.stamp == 10.02


def test_headings_are_averaged_on_the_circle():
    fusion = Fusion()
    fusion.add(est("watchtower01", 10.0, 1.0, 2.0, heading=math.radians(179.0)))
    fused, _ = fusion.add(est("watchtower02", 10.0, 1.0, 2.0, heading=math.radians(-179.0)))
    assert abs(math.degrees(fused.heading)) == pytest.approx(180.0)


def test_an_outlier_among_three_towers_is_rejected():
    fusion = Fusion()
    fusion.add(est("watchtower01", 10.00, 1.00, 2.00))
    fusion.add(est("watchtower02", 10.01, 1.01, 2.00))
    fused, reason = fusion.add(est("watchtower03", 10.02, 1.40, 2.00, sigma=0.005))
    assert fused is None and reason == "outlier"
    fused, _ = fusion.add(est("watchtower01", 10.03, 1.00, 2.01))
    assert "watchtower03" not in fused.towers and fused.x == pytest.approx(1.005, abs=1e-3)


def test_heading_disagreement_is_an_outlier_too():
    fusion = Fusion(FusionParams(outlier_heading_deg=30.0))
    fusion.add(est("watchtower01", 10.0, 1.0, 2.0, heading=0.0, sigma=0.01))
    fused, reason = fusion.add(est("watchtower02", 10.0, 1.0, 2.0, heading=math.pi, sigma=0.02))
    assert reason == "outlier"


def test_estimates_outside_the_window_are_not_fused():
    fusion = Fusion(FusionParams(window=0.06))
    fusion.add(est("watchtower01", 10.0, 1.0, 2.0))
    fused, _ = fusion.add(est("watchtower02", 10.2, 1.1, 2.0))
    assert fused.towers == ("watchtower02",) and fused.x == 1.1


def test_out_of_order_frames_do_not_move_the_output_backwards():
    fusion = Fusion()
    fusion.add(est("watchtower01", 10.10, 1.0, 2.0))
    fused, reason = fusion.add(est("watchtower02", 10.09, 1.0, 2.0))
    assert fused is None and reason == "out_of_order"
    fused, _ = fusion.add(est("watchtower01", 10.12, 1.0, 2.0))
    assert fused.towers == ("watchtower01", "watchtower02")  # the late frame still counts
    assert fusion.last_output_stamp(26) == 10.12


def test_same_image_stamp_from_two_towers_publishes_both():
    fusion = Fusion()
    assert fusion.add(est("watchtower01", 10.0, 1.0, 2.0))[0] is not None
    assert fusion.add(est("watchtower02", 10.0, 1.0, 2.0))[0] is not None


def test_bots_are_fused_separately():
    fusion = Fusion()
    fusion.add(est("watchtower01", 10.0, 1.0, 2.0, bot=1))
    fused, _ = fusion.add(est("watchtower02", 10.0, 3.0, 2.0, bot=2))
    assert fused.towers == ("watchtower02",) and fused.bot == 2

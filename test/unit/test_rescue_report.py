"""The rescue report: figures per class, tile and map, modes side by side, with plots."""
import os

import pytest

from city_rescue.monitoring.rescue_report import percentile, summarize, write_report


def trial(mode, cls, success, time_s, tile="straight", map_name="lab", collisions=0):
    return {"mode": mode, "map": map_name, "class": cls, "tile": tile, "success": success,
            "time_s": time_s if success else None, "collisions": collisions}


def test_percentiles_interpolate():
    assert percentile([1.0, 2.0, 3.0, 4.0], 50) == pytest.approx(2.5)
    assert percentile([5.0], 95) == 5.0
    assert percentile([], 50) is None


def test_summary_per_mode_counts_failures_and_times_of_successes_only():
    trials = [trial("closed_loop", "OUT_OF_LANE", True, 2.0),
              trial("closed_loop", "OUT_OF_LANE", False, None),
              trial("faithful_2019", "OUT_OF_LANE", True, 20.0, collisions=1)]
    summary = summarize(trials, "class")
    assert summary[("OUT_OF_LANE", "closed_loop")]["rate"] == 0.5
    assert summary[("OUT_OF_LANE", "closed_loop")]["median_s"] == 2.0
    assert summary[("OUT_OF_LANE", "faithful_2019")]["collisions"] == 1


def test_report_has_a_table_and_a_plot_per_grouping(tmp_path):
    trials = [trial(mode, cls, k % 3 != 0, 1.0 + k, tile, "map%d" % (k % 2))
              for mode in ("closed_loop", "faithful_2019")
              for k, (cls, tile) in enumerate([("OUT_OF_LANE", "straight"), ("OUT_OF_LANE", "curve"),
                                               ("WRONG_HEADING", "straight"), ("STUCK_GENERAL", "curve")])]
    path = str(tmp_path / "bench.md")
    text = write_report(trials, path, "Bench", notes=["seeds 1-4"])
    for heading in ("## Per distress class", "## Per tile kind", "## Per map"):
        assert heading in text
    assert "| OUT_OF_LANE | 1/2 (50 %), 2.0, 2.0 | 1/2 (50 %), 2.0, 2.0 |" in text
    for key in ("class", "tile", "map"):
        png = tmp_path / ("bench_%s.png" % key)
        assert png.exists() and png.stat().st_size > 1000
        assert "(bench_%s.png)" % key in text
    assert open(path).read() == text

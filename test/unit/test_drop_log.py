"""Dropped detections: one warning per kind and period, and none of the counts lost."""
from city_rescue.localization.drop_log import DropLog


def test_malformed_drops_warn_once_per_period_and_the_rest_are_summarised():
    now, warnings = [0.0], []
    drops = DropLog(5.0, lambda: now[0], warnings.append)
    for k in range(33):
        now[0] = 0.1 * k
        drops.drop("unknown_tower", "frame %d" % k)
    drops.drop("duplicate", "again")               # counted, never warned about
    assert len(warnings) == 1 and "dropped 1 detection(s) [unknown_tower]" in warnings[0]
    now[0] = 6.0
    drops.summarise()
    assert "dropped 32 detection(s) [unknown_tower]" in warnings[1] and "frame 32" in warnings[1]
    assert drops.counts == {"unknown_tower": 33, "duplicate": 1} and len(warnings) == 2

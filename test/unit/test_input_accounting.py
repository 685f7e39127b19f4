"""Messages lost before simple_localization saw them (queue overflow) are counted per input
from the gaps in each publisher's header.seq, and reported as totals and rates."""
from city_rescue.localization.input_accounting import InputAccounting

TOPIC = "/poses_acquisition/poses"


def test_gaps_in_each_publishers_numbers_are_counted_as_lost():
    accounting = InputAccounting()
    for seq in (1, 2, 3, 7, 8):                  # 4, 5, 6 dropped by a full queue
        accounting.on_message(TOPIC, "/tower_a", seq)
    for seq in (10, 11, 12):                     # another publisher, no gap
        accounting.on_message(TOPIC, "/tower_b", seq)
    accounting.on_message(TOPIC, "/tower_a", 1)  # restarted publisher: not a loss
    report = accounting.report(10.0)[TOPIC]
    assert (report["received"], report["lost"]) == (9, 3)
    assert report["lost_fraction"] == round(3 / 12, 4)


def test_rates_are_over_the_last_period():
    accounting = InputAccounting()
    accounting.report(0.0)
    for seq in range(0, 2000, 2):                # every second message lost
        accounting.on_message(TOPIC, "/flood", seq)
    report = accounting.report(1.0)[TOPIC]
    assert report["received_per_s"] == 1000.0 and report["lost_per_s"] == 999.0
    quiet = accounting.report(2.0)[TOPIC]
    assert quiet["lost_per_s"] == 0.0 and quiet["lost"] == 999

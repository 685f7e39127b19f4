"""The rescue_status table shows every bot, pose-less ones included."""
from types import SimpleNamespace

from city_rescue.monitoring.status_table import format_table


def bot(**fields):
    base = dict(veh="autobot26", monitored=True, fsm_state="LANE_RECOVERY", pose_valid=True,
                x=1.234, y=2.0, heading_deg=-90.0, on_road=False, distress_name="OUT_OF_LANE",
                in_rescue=True, rescue_since=90.0, last_moved=80.0, last_seen=99.0)
    base.update(fields)
    return SimpleNamespace(**base)


def test_table_has_a_header_and_one_line_per_bot():
    text = format_table([bot(), bot(veh="autobot05", pose_valid=False, in_rescue=False,
                                    monitored=False, distress_name="NORMAL_OPERATION")], 100.0)
    lines = text.splitlines()
    assert lines[0].split()[:3] == ["BOT", "MON", "FSM"]
    assert lines[1].split() == ["autobot26", "yes", "LANE_RECOVERY", "1.23", "2.00", "-90", "no",
                                "OUT_OF_LANE", "yes", "10s", "20s", "1s"]
    assert lines[2].split()[:2] == ["autobot05", "no"]
    assert "-" in lines[2].split()


def test_empty_status():
    assert "no bots" in format_table([], 0.0)


def test_an_out_of_sight_bot_shows_since_when_it_is_unseen():
    lost = bot(distress_name="OUT_OF_SIGHT, lost inside the map", in_rescue=False, last_seen=88.0)
    row = format_table([lost], 100.0).splitlines()[1].split()
    assert "OUT_OF_SIGHT," in row and row[-1] == "12s"

"""Drop rates as diagnostics: an operator sees which input loses or rejects messages."""
from city_rescue.localization.input_accounting import InputAccounting
from city_rescue.monitoring.input_health import OK, WARN, RejectionRates, from_accounting


def test_a_topic_losing_messages_is_a_warning_with_its_rate():
    inputs = InputAccounting()
    inputs.report(0.0)
    for seq in list(range(10)) + list(range(20, 30)):      # 10 lost in the gap
        inputs.on_message("/poses", "/tower", seq)
    inputs.on_message("/other", "/tower", 0)
    statuses = {s.name: s for s in from_accounting("loc", inputs.report(2.0))}
    lossy, fine = statuses["loc: /poses"], statuses["loc: /other"]
    assert lossy.level == WARN and "losing 5 of 15 messages/s" in lossy.message
    assert dict(lossy.values)["lost"] == "10"
    assert fine.level == OK


def test_rejections_warn_while_they_happen_and_clear_after():
    rates = RejectionRates("centre", ["/simple_loc_bots", "/cslam_markers"])
    first = {s.name: s for s in rates.statuses({}, 0.0)}
    assert all(s.level == OK for s in first.values()) and len(first) == 2
    counts = {("/simple_loc_bots", "stamp_future"): 4}
    busy = {s.name: s for s in rates.statuses(counts, 2.0)}["centre: /simple_loc_bots"]
    assert busy.level == WARN and "2.0 messages/s (stamp_future)" in busy.message
    quiet = {s.name: s for s in rates.statuses(counts, 4.0)}["centre: /simple_loc_bots"]
    assert quiet.level == OK and dict(quiet.values)["rejected"] == "4"

"""bench_rescue's crash-pair table: touched and stood, touched briefly, or stopped before contact."""
from city_rescue.tools.bench_rescue import crash_pair_lines, crash_pairs


def record(bot, other, detected_at, name, crashed_at=None, ended=130.0):
    return {"kind": "crash", "bot": bot, "other_bot": other, "injected_at": 100.0, "effective_at": 100.0,
            "detected": detected_at is not None, "detection_delay_s": None if detected_at is None
            else detected_at - 100.0, "detected_name": name, "crashed_at": crashed_at,
            "rescue_ended_at": ended, "success": True, "result": "success"}


def run(faults, collisions, ends):
    return {"mode": "closed_loop", "map": "m", "seed": 1, "faults": faults, "collisions": collisions,
            "contact_ends": ends}


def test_pairs_are_told_apart_by_their_contact_and_its_length():
    results = [
        run([record("autobot01", "autobot02", 101.5, "CRASHED", 101.5),
             record("autobot02", "autobot01", 100.4, "WRONG_HEADING", 101.6)],
            [[100.5, 1, 2]], [[104.0, 1, 2]]),                  # stood touching 3.5 s
        run([record("autobot03", "autobot04", 100.4, "WRONG_HEADING"),
             record("autobot04", "autobot03", 100.5, "OUT_OF_LANE")], [], []),   # never touched
        run([record("autobot05", "autobot06", 100.4, "WRONG_HEADING"),
             record("autobot06", "autobot05", 112.0, "STUCK_GENERAL")],
            [[101.0, 6, 5], [101.2, 5, 1]], [[101.3, 5, 6]]),   # 0.3 s: one drove on
    ]
    stood, apart, brief = crash_pairs(results, stood_s=1.0)
    assert stood["stood_touching"] and stood["both_crashed"]
    assert abs(stood["crashed_delay_s"] - 1.1) < 1e-9 and stood["before_contact"] == [False, True]
    assert not apart["touched"] and apart["before_contact"] == [True, True]
    assert brief["touched"] and not brief["stood_touching"] and not brief["both_crashed"]
    assert not brief["third_bot_first"]              # bot 1 was hit after the pair's contact
    lines = "\n".join(crash_pair_lines([stood, apart, brief], ["closed_loop"]))
    assert "stood touching >= crash_contact_time 1: both CRASHED 1/1" in lines
    assert "stopped before contact 1: rescued 1/1, first classes WRONG_HEADING 1, OUT_OF_LANE 1" in lines
    assert "touched briefly, not both CRASHED: m seed 1 autobot05 + autobot06" in lines
    assert "after it: STUCK_GENERAL 1 (11.00-11.00 s)" in lines     # stopped by the fault, found stuck

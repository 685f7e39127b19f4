"""The other bots' velocities from their poses (the closed loop's guard moves them on)."""
import pytest

from city_rescue.rescue.others_motion import OthersMotion


def test_a_driving_bot_gets_its_velocity_and_a_standing_one_none():
    motion = OthersMotion()
    for k in range(12):
        t = 0.05 * k
        motion.update("driving", t, 1.0 + 0.2 * t, 2.0, 0.0)
        motion.update("standing", t, 3.0 + (0.01 if k % 2 else -0.01), 1.0, 1.0)   # 1 cm of pose noise
    x, y, heading, vx, vy, stamp = motion.pose("driving")
    assert (x, stamp) == (pytest.approx(1.0 + 0.2 * 0.55), pytest.approx(0.55))
    assert vx == pytest.approx(0.2) and vy == pytest.approx(0.0)
    assert motion.pose("standing")[3:5] == (0.0, 0.0)


def test_too_few_poses_a_repeated_stamp_and_a_jump_give_no_velocity():
    motion = OthersMotion()
    motion.update(1, 0.0, 0.0, 0.0, 0.0)
    motion.update(1, 0.1, 0.02, 0.0, 0.0)          # 0.1 s apart only
    assert motion.pose(1)[3:5] == (0.0, 0.0)
    motion.update(1, 0.1, 5.0, 5.0, 0.0)           # the same image again: ignored
    assert motion.pose(1)[:2] == (0.02, 0.0)
    motion.update(1, 0.3, 1.0, 0.0, 0.0)           # 1 m in 0.3 s: a localization jump
    assert motion.pose(1)[3:5] == (0.0, 0.0)


def test_bots_no_longer_listed_are_forgotten():
    motion = OthersMotion()
    motion.update("a", 0.0, 0.0, 0.0, 0.0)
    motion.update("b", 0.0, 1.0, 0.0, 0.0)
    motion.forget({"b"})
    assert motion.pose("a") is None and motion.pose("b")[:2] == (1.0, 0.0)

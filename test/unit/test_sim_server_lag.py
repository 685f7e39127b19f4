"""city_sim waits for the slowest bot the lab server still localizes, not only its freshest one."""
from city_rescue.sim.server_lag import ServerLag


def test_a_bot_behind_holds_time_although_another_is_fresh():
    lag = ServerLag(max_lag=0.6, active_timeout=1.0)
    lag.on_pose(1, stamp=10.0, wall=0.0)
    lag.on_pose(2, stamp=8.5, wall=0.0)
    assert lag.lagging(now=10.2, wall=0.1) == [2]
    lag.on_pose(2, stamp=9.8, wall=0.2)
    assert lag.lagging(now=10.2, wall=0.3) == []


def test_a_bot_no_longer_seen_is_not_waited_for():
    lag = ServerLag(max_lag=0.6, active_timeout=1.0)
    lag.on_pose(1, stamp=10.0, wall=0.0)
    assert lag.lagging(now=11.0, wall=0.5) == [1]
    assert lag.lagging(now=11.0, wall=1.5) == []
    lag.on_pose(1, stamp=10.9, wall=1.6)             # seen again: counts again
    assert lag.lagging(now=11.6, wall=1.7) == [1]


def test_an_older_pose_changes_nothing():
    lag = ServerLag(max_lag=0.6, active_timeout=1.0)
    assert lag.on_pose(1, stamp=10.0, wall=0.0)
    assert not lag.on_pose(1, stamp=9.0, wall=0.9)    # another tower's late frame
    assert lag.lagging(now=10.7, wall=1.5) == []      # its arrival did not keep the bot active

"""How far the lab server's localization is behind the simulator, bot by bot.

city_sim's lockstep lets time run on only while the server keeps up. The newest pose of
any bot is not enough: the localization handles each tower's frames on its own thread,
and under load some bots' poses came 2 s late while others' were fresh (the rescue agent
then stopped on 'pose older than 1 s' for most of a rescue). So every bot counts whose
poses still arrive; a bot that got no newer pose for `active_timeout` wall s (hidden, out
of every tower's view) is not waited for until its next one.
"""


class ServerLag:
    def __init__(self, max_lag, active_timeout):
        """max_lag: sim s a seen bot's newest pose may be behind; active_timeout: wall s."""
        self.max_lag = max_lag
        self.active_timeout = active_timeout
        self._newest = {}          # bot -> (newest pose stamp, wall time it arrived)

    def on_pose(self, bot, stamp, wall):
        """A pose the server published; True when it is the bot's newest."""
        newest = self._newest.get(bot)
        if newest is not None and stamp <= newest[0]:
            return False
        self._newest[bot] = (stamp, wall)
        return True

    def lagging(self, now, wall):
        """Bots still seen whose newest pose is more than max_lag behind sim time `now`."""
        return sorted(bot for bot, (stamp, arrived) in self._newest.items()
                      if now - stamp > self.max_lag and wall - arrived <= self.active_timeout)

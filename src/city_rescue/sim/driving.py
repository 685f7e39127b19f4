"""How fast a simulated bot drives its lane: normal, crawling, or stopping and going.

Real bots are not all tuned alike: some crawl (0.05-0.07 m/s against the 0.19 m/s
default), some stop for a few seconds now and then (the real lab log's bot stood 8 s,
then drove on at 0.07 m/s). Neither is a distress: the rescue centre must not rescue
them. A profile scales the lane controller's speed; it never steers.
"""
import math
from dataclasses import dataclass


@dataclass(frozen=True)
class DrivingProfile:
    speed_scale: float = 1.0   # fraction of the lane controller's v_bar while driving
    stop: float = 0.0          # s standing still per cycle (0: never stops)
    go: float = 0.0            # s driving per cycle (with stop > 0)

    def scale_at(self, elapsed):
        """Speed scale `elapsed` s into the cycle (a cycle drives `go` s, then stops)."""
        if self.stop <= 0.0:
            return self.speed_scale
        phase = math.fmod(max(0.0, elapsed), self.stop + self.go)
        return self.speed_scale if phase < self.go else 0.0


# v_bar 0.19 m/s: crawl 0.05 m/s; stop_and_go stands 8 s, then drives 0.07 m/s for 6 s.
PROFILES = {
    "normal": DrivingProfile(),
    "crawl": DrivingProfile(speed_scale=0.265),
    "stop_and_go": DrivingProfile(speed_scale=0.37, stop=8.0, go=6.0),
}


def parse_driving(value, bot_numbers, number_of, source="~driving"):
    """{bot number: DrivingProfile} from {bot name or number: profile name}; others drive normally.

    number_of: bot name -> number (None when it names no bot). A bot number that is not
    simulated is skipped (config/sim.yaml's default profiles name bots a small lab does
    not run); a name that is no bot is an error."""
    if not isinstance(value, dict):
        raise ValueError("%s must be a mapping bot -> profile (%s)" % (source, ", ".join(PROFILES)))
    profiles = {}
    for key, name in value.items():
        number = int(key) if str(key).isdigit() else number_of(str(key))
        if number is None:
            raise ValueError("%s: %r is not a bot number or vehicle name" % (source, key))
        if name not in PROFILES:
            raise ValueError("%s: %s: unknown profile %r (profiles: %s)"
                             % (source, key, name, ", ".join(PROFILES)))
        if number in bot_numbers:
            profiles[number] = PROFILES[name]
    return profiles

"""How scripts/replay plays a recorded lab into a fresh server (no ROS here).

Three things a bag alone does not reproduce, and what the replay does about them:

- the lab's rescue agents were running long before any rescue, while a fresh centre
  starts one per bot when it first sees it: the replay plays up to the recorded first
  pose of every monitored bot (plus WARMUP_MARGIN), then on in WARMUP_STEP steps until
  the fresh centre has seen every bot (its own localization may take a little longer),
  waits for the agents with the clock stopped, then goes on;
- a DEBUG rescue was started by an operator setting the manual trigger parameter,
  which is on no topic: the replay sets it TRIGGER_LEAD before each recorded DEBUG
  rescue (the centre polls its parameters at 4 Hz);
- on the recorded lab a bot enters LANE_RECOVERY because the server told it to: that
  FSM state is the server's effect, not its input, and played back it would reach the
  fresh centre at the very moment it decides. Those messages are left out.
"""
from dataclasses import dataclass
from typing import Optional, Tuple

WARMUP_MARGIN = 0.5       # bag s played after the last bot's first pose
DEFAULT_WARMUP = 1.0      # bag s of warm-up when the bag has no poses to go by
WARMUP_STEP = 1.0         # bag s played at a time while the centre has not seen every bot
MAX_WARMUP_STEPS = 10
TRIGGER_LEAD = 0.3        # bag s before a recorded DEBUG rescue its trigger is set
SERVER_EFFECT_STATES = ("LANE_RECOVERY",)


@dataclass(frozen=True)
class Segment:
    """A stretch of the bag to play (offsets in s from the start of the played bag)."""
    start: float
    end: Optional[float] = None          # None: to the end of the bag
    wait_for_agents: bool = False        # before playing: wait for every rescue agent
    triggers: Tuple[int, ...] = ()       # before playing: set these bots' manual trigger


def warmup_segments(first_pose_offsets):
    """Warm-up stretches to play one after the other until the centre saw every bot:
    up to the recorded first poses (offsets of each bot's first pose), then steps."""
    end = max(first_pose_offsets) + WARMUP_MARGIN if first_pose_offsets else DEFAULT_WARMUP
    plan = [Segment(0.0, end)]
    for _ in range(MAX_WARMUP_STEPS):
        plan.append(Segment(end, end + WARMUP_STEP))
        end += WARMUP_STEP
    return plan


def segments(warmup, trigger_offsets):
    """The rest of the bag after a warm-up ending at `warmup`, cut before each manual
    trigger; the first segment waits for the agents.

    trigger_offsets: [(offset of a recorded DEBUG rescue, bot number)].
    """
    points = sorted((max(offset - TRIGGER_LEAD, warmup), bot) for offset, bot in trigger_offsets)
    plan = []
    begin, wait, triggers = warmup, True, []
    for offset, bot in points:
        if offset > begin:
            plan.append(Segment(begin, offset, wait, tuple(triggers)))
            begin, wait, triggers = offset, False, []
        triggers.append(bot)
    plan.append(Segment(begin, None, wait, tuple(triggers)))
    return plan


def is_server_effect(topic, message):
    """An FSM state the bot entered because of the server (see the module docstring)."""
    return topic.endswith("/fsm_mode") and getattr(message, "state", "") in SERVER_EFFECT_STATES

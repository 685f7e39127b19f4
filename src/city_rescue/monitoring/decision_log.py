"""The rescue server's decisions in a recording, and whether two recordings agree.

A decision is what the server tells a bot: a rescue trigger (`recovery_mode`), a
distress class (`distress_classification`), a rescue outcome (`rescueDone`,
`rescueStopped`) or a command (`lane_recovery_node/car_cmd`). scripts/replay reads
them from the recorded bag and from the bag of a fresh server fed the same inputs.

Decisions are grouped into rescues: a rescue starts with its distress class (the
centre publishes the class, the trigger and a stop command together) and holds every
decision until the next one. compare() pairs the rescues of a bot in time order and
says they differ beyond the tolerances when:

- a rescue starts on one side with no rescue on the other within `event_time` s;
- the class, the trigger (recovery_mode True) or the outcome (done, stopped, none)
  differ, or the outcome / release comes later or earlier than `event_time` s plus
  `time_drift` times the rescue's duration (the agent's 0.3 s + 1 s cycle runs on
  timers whose small overshoots add up over a long rescue);
- the numbers of driving (non-zero) or of stop commands differ by more than
  `command_count_abs`, or `command_count_rel` of the recorded number if larger;
- fewer than `command_match_fraction` of the recorded driving commands agree with the
  replayed command of the same rank within `command_v` m/s and `command_omega` rad/s
  plus `command_omega_rel` of the recorded |omega| (the PI command is proportional to
  the pose error, and a pose a few updates older changes it in proportion).

With `commands: false` only the decisions a user acts on are compared: which bot, which
class, the trigger, the outcome and the release, at the times above; commands are not.
That is how a replay through today's localization (`--stage full`) is judged: its poses
are re-estimated from the recorded detections and differ by centimetres and tenths of a
second, which moves the stuck timers and every command of the loop, not the decisions.

The replayed server sees the recorded poses open-loop, so it computes its commands
from the same poses: equal decisions up to timer jitter, which is what these
tolerances allow.
"""
import math
import re
from dataclasses import dataclass, field, fields
from typing import List, Optional

from city_rescue.common import topics
from city_rescue.rescue import distress

RECOVERY_MODE, DISTRESS, RESCUE_DONE, RESCUE_STOPPED, COMMAND = (
    "recovery_mode", "distress", "rescue_done", "rescue_stopped", "command")


def _bot_topic_pattern(topic_of):
    """Regex of topic_of(veh) for every vehicle name, the name as group 1."""
    return re.compile("^" + re.escape(topic_of("@")).replace("@", r"([A-Za-z][A-Za-z0-9_]*)") + "$")


_TOPICS = [
    (_bot_topic_pattern(topics.recovery_mode), RECOVERY_MODE),
    (_bot_topic_pattern(topics.distress_classification), DISTRESS),
    (_bot_topic_pattern(topics.rescue_done), RESCUE_DONE),
    (_bot_topic_pattern(topics.rescue_stopped), RESCUE_STOPPED),
    (_bot_topic_pattern(topics.recovery_car_cmd), COMMAND),
]
DISTRESS_NAMES = distress.NAMES


@dataclass(frozen=True)
class Decision:
    time: float      # s, on the clock of the recording
    veh: str
    kind: str
    value: object    # bool, distress class (int) or command (v, omega)


@dataclass(frozen=True)
class Tolerances:
    event_time: float = 1.0
    time_drift: float = 0.05
    command_v: float = 0.05
    command_omega: float = 1.0
    command_omega_rel: float = 0.25
    command_count_abs: int = 2
    command_count_rel: float = 0.25
    command_match_fraction: float = 0.8
    commands: bool = True      # compare the commands too (counts, values); false: decisions only

    @classmethod
    def from_dict(cls, values):
        """From a config mapping; a ValueError names an unknown or bad entry."""
        known = {f.name: f.default for f in fields(cls)}
        parsed = {}
        for name, value in (values or {}).items():
            if name not in known:
                raise ValueError("unknown replay tolerance %r (known: %s)"
                                 % (name, ", ".join(sorted(known))))
            if isinstance(known[name], bool):
                if not isinstance(value, bool):
                    raise ValueError("replay tolerance %s must be true or false, got %r" % (name, value))
                parsed[name] = value
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                    not math.isfinite(value) or value < 0:
                raise ValueError("replay tolerance %s must be a number >= 0, got %r"
                                 % (name, value))
            parsed[name] = int(value) if isinstance(known[name], int) else float(value)
        return cls(**parsed)


def topic_kind(topic):
    """(veh, kind) of a decision topic, or None for any other topic."""
    for pattern, kind in _TOPICS:
        match = pattern.match(topic)
        if match:
            return match.group(1), kind
    return None


def decision_from_message(topic, time, message):
    """The Decision a message on a decision topic carries, or None (other topic, bad
    value). message: BoolStamped (.data), std_msgs/String (.data: class number) or
    Twist2DStamped (.v, .omega)."""
    kind_of = topic_kind(topic)
    if kind_of is None:
        return None
    veh, kind = kind_of
    if kind == COMMAND:
        value = (round(float(message.v), 4), round(float(message.omega), 4))
        if not all(math.isfinite(v) for v in value):
            return None
    elif kind == DISTRESS:
        try:
            value = int(str(message.data).strip())
        except ValueError:
            return None
    else:
        value = bool(message.data)
    return Decision(float(time), veh, kind, value)


START_SLACK = 0.05   # s: the centre's stop command may be recorded just before the class


@dataclass
class Rescue:
    """One rescue of one bot as the server decided it."""
    veh: str
    start: float                       # time of the distress class
    distress: int
    triggered: bool = False            # recovery_mode True published
    outcome: str = ""                  # RESCUE_DONE, RESCUE_STOPPED or "" (none yet)
    outcome_time: Optional[float] = None
    released_time: Optional[float] = None      # recovery_mode False
    drive: List[Decision] = field(default_factory=list)
    stops: int = 0

    def describe(self, origin=0.0):
        end = ("%s at %.2f s" % (self.outcome.replace("rescue_", ""), self.outcome_time - origin)
               if self.outcome else "no outcome")
        return "%.2f s %s, %s, %d+%d cmds" % (self.start - origin, DISTRESS_NAMES.get(
            self.distress, str(self.distress)), end, len(self.drive), self.stops)


def rescues(decisions, veh):
    """(rescues in time order, decisions of veh before its first rescue)."""
    mine = sorted((d for d in decisions if d.veh == veh), key=lambda d: d.time)
    starts = [d.time for d in mine if d.kind == DISTRESS]
    result = [Rescue(veh, d.time, d.value) for d in mine if d.kind == DISTRESS]
    before = []
    for decision in mine:
        index = sum(1 for t in starts if decision.time >= t - START_SLACK) - 1
        if index < 0:
            before.append(decision)
            continue
        rescue = result[index]
        if decision.kind == COMMAND:
            if is_stop(decision.value):
                rescue.stops += 1
            else:
                rescue.drive.append(decision)
        elif decision.kind == RECOVERY_MODE:
            if decision.value:
                rescue.triggered = True
            elif rescue.released_time is None:
                rescue.released_time = decision.time
        elif decision.kind in (RESCUE_DONE, RESCUE_STOPPED) and not rescue.outcome:
            rescue.outcome, rescue.outcome_time = decision.kind, decision.time
    return result, before


LATCHED_SLACK = 0.5  # s: a latched message stamped this much before the recording began is old


def rescues_under_way(first_triggers, start_time, end_time):
    """{veh: time its rescue is over} for the rescues already under way when the recording
    began: the recorder got their latched recovery_mode True at its start although the
    centre published it earlier (its stamp says when), and no decision of that rescue
    before the recording can be compared.

    first_triggers: {veh: [(bag time, header stamp, value), ...]} of /<veh>/recovery_mode in
    time order; a rescue is over at its first recovery_mode False (or the end)."""
    under_way = {}
    for veh, messages in first_triggers.items():
        if not messages:
            continue
        _, stamp, value = messages[0]
        if value and stamp < start_time - LATCHED_SLACK:
            under_way[veh] = next((t for t, _, v in messages[1:] if not v), end_time)
    return under_way


def without_rescues_under_way(decisions, under_way, slack):
    """The decisions, less those of each bot in `under_way` up to its end plus `slack` s
    (applied alike to the recorded and the replayed side)."""
    return [d for d in decisions if not (d.veh in under_way and d.time <= under_way[d.veh] + slack)]


def is_stop(command):
    return command == (0.0, 0.0)


@dataclass
class Comparison:
    """Outcome of compare(): rows for a side-by-side listing and the problems found."""
    rows: List[tuple] = field(default_factory=list)   # (veh, recorded, replayed, note); Rescue or None
    problems: List[str] = field(default_factory=list)

    @property
    def same(self):
        return not self.problems


def compare(recorded, replayed, tolerances=Tolerances(), origin=0.0):
    """Compare two decision lists; see the module docstring for the rules. Times in the
    problems are given from `origin` (the start of the recording), as in the table."""
    result = Comparison()
    for veh in sorted({d.veh for d in recorded} | {d.veh for d in replayed}):
        mine, mine_before = rescues(recorded, veh)
        theirs, theirs_before = rescues(replayed, veh)
        _compare_counts(veh, "before any rescue", mine_before, theirs_before, tolerances, result)
        unmatched = list(theirs)
        for rescue in mine:
            near = [r for r in unmatched if abs(r.start - rescue.start) <= tolerances.event_time]
            if not near:
                result.rows.append((veh, rescue, None, "MISSING in replay"))
                result.problems.append("%s: %s rescue at %.2f s not made by the replayed server "
                                       "within %.1f s" % (veh, DISTRESS_NAMES.get(rescue.distress),
                                                         rescue.start - origin, tolerances.event_time))
                continue
            match = min(near, key=lambda r: abs(r.start - rescue.start))
            unmatched.remove(match)
            problems = _compare_rescue(rescue, match, tolerances, origin)
            result.rows.append((veh, rescue, match, "ok" if not problems else "DIFFERENT"))
            result.problems += problems
        for extra in unmatched:
            result.rows.append((veh, None, extra, "EXTRA in replay"))
            result.problems.append("%s: replayed server started a %s rescue at %.2f s, not in the "
                                   "recording" % (veh, DISTRESS_NAMES.get(extra.distress),
                                                  extra.start - origin))
    return result


def _compare_rescue(mine, theirs, tol, origin):
    where = "%s rescue at %.2f s" % (mine.veh, mine.start - origin)
    problems = []
    if mine.distress != theirs.distress:
        problems.append("%s: class %s recorded, %s replayed" % (
            where, DISTRESS_NAMES.get(mine.distress), DISTRESS_NAMES.get(theirs.distress)))
    if mine.triggered != theirs.triggered:
        problems.append("%s: recovery_mode True %s recorded, %s replayed" % (
            where, _yes(mine.triggered), _yes(theirs.triggered)))
    if mine.outcome != theirs.outcome:
        problems.append("%s: outcome %s recorded, %s replayed" % (
            where, mine.outcome or "none", theirs.outcome or "none"))
    for what, a, b in (("outcome", mine.outcome_time, theirs.outcome_time),
                       ("release", mine.released_time, theirs.released_time)):
        if (a is None) != (b is None):
            problems.append("%s: %s %s recorded, %s replayed" % (where, what, _yes(a is not None),
                                                                  _yes(b is not None)))
        elif a is not None:
            allowed = tol.event_time + tol.time_drift * (a - mine.start)
            if abs((b - theirs.start) - (a - mine.start)) > allowed:
                problems.append("%s: %s %.2f s after the start recorded, %.2f s replayed "
                                "(tolerance %.2f s)" % (where, what, a - mine.start,
                                                        b - theirs.start, allowed))
    if not tol.commands:
        return problems
    problems += _count_problems(where, len(mine.drive), len(theirs.drive), "driving commands", tol)
    problems += _count_problems(where, mine.stops, theirs.stops, "stop commands", tol)
    pairs = list(zip(mine.drive, theirs.drive))
    agreeing = sum(1 for a, b in pairs if abs(a.value[0] - b.value[0]) <= tol.command_v
                   and abs(a.value[1] - b.value[1]) <=
                   tol.command_omega + tol.command_omega_rel * abs(a.value[1]))
    if mine.drive and agreeing < tol.command_match_fraction * len(mine.drive):
        problems.append("%s: %d of %d driving commands agree with the replayed one of the same "
                        "rank (%.2f m/s, %.2f rad/s + %.0f%%; need %.0f%%)"
                        % (where, agreeing, len(mine.drive), tol.command_v, tol.command_omega,
                           100 * tol.command_omega_rel, 100 * tol.command_match_fraction))
    return problems


def _compare_counts(veh, where, mine, theirs, tol, result):
    counted = [("driving commands", lambda d: d.kind == COMMAND and not is_stop(d.value)),
               ("stop commands", lambda d: d.kind == COMMAND and is_stop(d.value))] if tol.commands else []
    for what, select in counted + [("events", lambda d: d.kind != COMMAND)]:
        result.problems += _count_problems("%s %s" % (veh, where), sum(map(select, mine)),
                                           sum(map(select, theirs)), what, tol)


def _count_problems(where, mine, theirs, what, tol):
    allowed = max(tol.command_count_abs, tol.command_count_rel * mine)
    if abs(theirs - mine) > allowed:
        return ["%s: %d %s recorded, %d replayed (tolerance %.0f)"
                % (where, mine, what, theirs, allowed)]
    return []


def _yes(flag):
    return "yes" if flag else "no"


def format_comparison(comparison, start_time=0.0):
    """Text table: recorded rescue | replayed rescue | verdict, then the verdict."""
    lines = ["%-10s %-56s %-56s %s" % ("bot", "recorded rescue", "replayed rescue", "")]
    for veh, mine, theirs, note in comparison.rows:
        lines.append("%-10s %-56s %-56s %s" % (
            veh, mine.describe(start_time) if mine else "-",
            theirs.describe(start_time) if theirs else "-", note))
    if comparison.same:
        lines.append("replay: SAME decisions within tolerances")
    else:
        lines.append("replay: DIFFERENT decisions:")
        lines += ["  " + problem for problem in comparison.problems]
    return "\n".join(lines)

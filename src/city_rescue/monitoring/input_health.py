"""Per-input drop rates as diagnostics (no ROS): what a node received, lost and rejected.

Load shedding is only safe when it is visible. ROS tools already show /diagnostics
(`rostopic echo /diagnostics`, rqt_runtime_monitor), so each node reports there, one status
per input topic, besides its own detailed topics. Levels follow diagnostic_msgs.
"""
from dataclasses import dataclass

OK, WARN = 0, 1


@dataclass(frozen=True)
class InputHealth:
    name: str          # "<node>: <topic>"
    level: int
    message: str
    values: tuple      # ((key, text), ...)


def from_accounting(node, report):
    """One status per topic of an InputAccounting report (queue overflow and seq gaps)."""
    statuses = []
    for topic, entry in sorted(report.items()):
        lost_per_s = entry.get("lost_per_s", 0.0)
        level = WARN if lost_per_s else OK
        message = ("losing %.0f of %.0f messages/s (queue full: the oldest go)"
                   % (lost_per_s, lost_per_s + entry.get("received_per_s", 0.0))
                   if level else "no messages lost")
        values = tuple((key, str(entry[key])) for key in
                       ("received", "lost", "received_per_s", "lost_per_s", "lost_fraction")
                       if key in entry)
        statuses.append(InputHealth("%s: %s" % (node, topic), level, message, values))
    return statuses


class RejectionRates:
    """Statuses from the cumulative (topic, reason) -> count of rejected inputs, with the rate
    of each since the previous call; topics that never rejected anything stay listed as OK."""

    def __init__(self, node, topics):
        self.node = node
        self.topics = tuple(topics)
        self._previous = {}
        self._previous_time = None

    def statuses(self, counts, now):
        period = None if self._previous_time is None else now - self._previous_time
        statuses = []
        for topic in sorted(set(self.topics) | {t for t, _ in counts}):
            reasons = sorted(reason for t, reason in counts if t == topic)
            rates = {}
            for reason in reasons:
                new = counts[(topic, reason)] - self._previous.get((topic, reason), 0)
                rates[reason] = new / period if period else 0.0
            recent = sum(rates.values())
            values = [("rejected", str(sum(counts[(topic, r)] for r in reasons)))]
            values += [("rejected_per_s %s" % r, "%.1f" % rates[r]) for r in reasons]
            message = ("rejecting %.1f messages/s (%s)" % (recent, ", ".join(
                r for r in reasons if rates[r])) if recent else "no input rejected recently")
            statuses.append(InputHealth("%s: %s" % (self.node, topic), WARN if recent else OK,
                                        message, tuple(values)))
        self._previous = dict(counts)
        self._previous_time = now
        return statuses

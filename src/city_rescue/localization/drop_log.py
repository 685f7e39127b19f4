"""Dropped detections of the localization, counted by reason, with rate-limited warnings
(no ROS: the node passes its clock and its logger)."""
import collections
import math
import threading

from city_rescue.localization.localizer import MALFORMED


class DropLog:
    """Counts dropped detections; warns about malformed input at most once per period and kind
    (`warn(text)`; `clock()` gives the node's time), and a timer's summarise() reports what was
    held back, so no count is lost."""

    def __init__(self, period, clock, warn):
        self.period = period
        self._clock = clock
        self._warn_text = warn
        self.counts = collections.Counter()
        self._unreported = collections.Counter()
        self._latest = {}
        self._last_warning = {}
        self._lock = threading.Lock()

    def drop(self, reason, detail):
        with self._lock:
            self.counts[reason] += 1
            if reason not in MALFORMED:
                return
            self._unreported[reason] += 1
            self._latest[reason] = detail
            now = self._clock()
            last = self._last_warning.get(reason)
            if last is not None and 0.0 <= now - last < self.period:
                return
            count = self._take(reason, now)
        self._warn(count, reason, detail)

    def summarise(self, _event=None):
        """Warn about drops held back since the last warning (timer: they are never lost)."""
        now = self._clock()
        with self._lock:
            due = [(self._take(reason, now), reason, self._latest[reason])
                   for reason, count in self._unreported.items()
                   if count and not 0.0 <= now - self._last_warning.get(reason, -math.inf)
                   < self.period]
        for count, reason, detail in due:
            self._warn(count, reason, detail)

    def _take(self, reason, now):
        count, self._unreported[reason] = self._unreported[reason], 0
        self._last_warning[reason] = now
        return count

    def _warn(self, count, reason, detail):
        self._warn_text("simple_localization: dropped %d detection(s) [%s] since the last warning; "
                        "latest: %s" % (count, reason, detail))

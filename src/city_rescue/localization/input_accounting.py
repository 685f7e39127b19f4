"""Load shedding made visible: what each localization input received and lost (no ROS).

rospy keeps at most `queue_size` messages per subscriber and drops the oldest when a
burst outruns the node (the newest detections are kept: they are the ones worth a pose).
Those drops are silent; a publisher numbers its messages (header.seq), so a gap in one
publisher's numbers is that many messages lost on the way, queue overflow included.
InputAccounting counts, per input topic, messages received and lost, and reports totals and
the rates over the last period.
"""
import threading


class InputAccounting:
    def __init__(self):
        self._lock = threading.Lock()
        self._last_seq = {}       # (topic, publisher) -> last header.seq
        self.received = {}        # topic -> count
        self.lost = {}            # topic -> count (seq gaps)
        self._previous = {}       # topic -> (received, lost) at the last report
        self._previous_time = None

    def on_message(self, topic, publisher, seq):
        """A message of `publisher` (its caller id) numbered `seq` arrived on `topic`."""
        with self._lock:
            self.received[topic] = self.received.get(topic, 0) + 1
            key = (topic, publisher)
            last = self._last_seq.get(key)
            if last is not None and seq > last + 1:
                self.lost[topic] = self.lost.get(topic, 0) + seq - last - 1
            self._last_seq[key] = seq     # a smaller seq: the publisher restarted

    def report(self, now):
        """{topic: {received, lost, received_per_s, lost_per_s, lost_fraction}} since
        the start (totals) and since the previous report (rates)."""
        with self._lock:
            period = None if self._previous_time is None else now - self._previous_time
            report = {}
            for topic in sorted(self.received):
                received, lost = self.received.get(topic, 0), self.lost.get(topic, 0)
                before = self._previous.get(topic, (0, 0))
                new_received, new_lost = received - before[0], lost - before[1]
                entry = {"received": received, "lost": lost,
                         "lost_fraction": round(new_lost / (new_received + new_lost), 4)
                         if new_received + new_lost else 0.0}
                if period:
                    entry["received_per_s"] = round(new_received / period, 1)
                    entry["lost_per_s"] = round(new_lost / period, 1)
                report[topic] = entry
                self._previous[topic] = (received, lost)
            self._previous_time = now
            return report

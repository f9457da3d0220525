"""The simulator node's resume gate (parameter ``resume_when_matched``): ``~/resume``
takes effect only once the simulator's own endpoints are matched with the listed
subscribers, so that nothing published after the start is lost.

Seeing a subscription in the ROS graph (what ``vsim launch --wait-for`` and the recorder
gate look at) does not mean that the publisher has matched it yet: discovery of the graph
and matching of the endpoints are separate steps of DDS, and a message published in
between never reaches that subscriber. So the launcher lists what it waited for in the
graph, ``TOPIC:COUNT`` entries separated by commas (e.g. ``/vehicle/odom:2,/clock:1``), and
the node resumes when, for each, its publisher of TOPIC reports at least COUNT matched
subscriptions (``get_subscription_count``; for its command subscription: at least COUNT
matched publishers) -- or after ``RESUME_MATCH_TIMEOUT`` wall s, with a warning naming
what is still unmatched.
"""

from __future__ import annotations

import time

#: wall s a resume waits for the listed matches before it goes ahead anyway
RESUME_MATCH_TIMEOUT = 20.0


class ResumeGateError(ValueError):
    pass


def parse(text):
    """'topic:count,...' -> {topic: count} (raises ResumeGateError naming the bad entry)."""
    out = {}
    for entry in (e.strip() for e in str(text or "").split(",")):
        if not entry:
            continue
        topic, _, count = entry.rpartition(":")
        if not topic.startswith("/") or not count.isdigit():
            raise ResumeGateError(f"parameter 'resume_when_matched' entry {entry!r}: expected /TOPIC:COUNT")
        out[topic] = max(out.get(topic, 0), int(count))
    return out


class ResumeGate:
    """``counts``: {topic: required matches}; ``publishers``: {topic: rclpy Publisher};
    ``subscriptions``: {topic: rclpy Subscription} (matched publishers are counted)."""

    def __init__(self, counts, publishers, subscriptions, log):
        self.counts, self.log = counts, log
        self.publishers, self.subscriptions = publishers, subscriptions
        unknown = [t for t in counts if t not in publishers and t not in subscriptions]
        if unknown:
            log.warning(f"resume_when_matched: the simulator has no endpoint on {', '.join(unknown)} (ignored)")
        self.pending_since = None

    def matched(self, topic):
        if topic in self.publishers:
            return self.publishers[topic].get_subscription_count()
        if topic in self.subscriptions:
            return self.subscriptions[topic].get_publisher_count()
        return None

    def unmatched(self):
        """[(topic, matched, required)] of the entries not yet matched."""
        out = []
        for topic, need in self.counts.items():
            n = self.matched(topic)
            if n is not None and n < need:
                out.append((topic, n, need))
        return out

    def request(self):
        """A ~/resume: True when it may take effect now, else it is pending (a repeated
        request, as a caller re-sends one whose answer was lost, keeps the first one's
        time: it does not postpone the timeout)."""
        if not self.unmatched():
            self.pending_since = None
            return True
        if self.pending_since is None:
            self.pending_since = time.monotonic()
        return False

    def ready(self):
        """While a resume is pending: True once everything listed is matched (or the
        timeout passed, with a warning)."""
        if self.pending_since is None:
            return False
        missing = self.unmatched()
        if missing and time.monotonic() - self.pending_since < RESUME_MATCH_TIMEOUT:
            return False
        if missing:
            self.log.warning("resuming without every listed subscriber matched after "
                             f"{RESUME_MATCH_TIMEOUT:g} s: " + ", ".join(f"{t} {n} of {k}" for t, n, k in missing))
        self.pending_since = None
        return True

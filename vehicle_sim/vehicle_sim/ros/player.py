"""``vsim play``: republish a recording with ``/clock``, like ``ros2 bag play``.

    vsim play FILE.mcap [--rate R] [--loop] [--topics T ...] [--no-clock]
    python -m vehicle_sim.ros.player FILE.mcap ...

The recorded CDR bytes are published unchanged (no deserialization), each at its log time
(relative to the first message) divided by ``--rate``.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time

from ..bag.format import NS, BagError
from ..bag.reader import BagReader
from .serialization import message_class

SUBSCRIBER_SETTLE_S = 0.5    # after --wait-for-subscribers sees every topic matched


def rclpy_qos(profiles, depth=100):
    """The QoS to publish with: reliable/transient-local if every recorded publisher was."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    rel = all(p.get("reliability", "reliable") == "reliable" for p in profiles) if profiles else True
    tl = bool(profiles) and all(p.get("durability") == "transient_local" for p in profiles)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if rel else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if tl else DurabilityPolicy.VOLATILE)


def play(path, rate=1.0, loop=False, topics=None, clock=True, clock_rate=100.0, start_offset=0.0,
         wait_for_subscribers=0.0, node_name="vsim_player", context=None, stop=None, log=print):
    """Republish a recording: raw bytes, each at its log_time (relative to the first
    message) divided by ``rate``; ``/clock`` (rosgraph_msgs/Clock) follows the playback
    time, published ``clock_rate`` times per wall second (when a tick is due at a message,
    with the message's time, just before it); the recorded /clock is not replayed when
    ``clock`` is on. Returns the number of messages published."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    if rate <= 0:
        raise BagError("play: --rate must be > 0")
    r = BagReader(path)
    names = [t for t, ti in r.topics.items() if ti.count and (topics is None or t in topics)]
    if clock and "/clock" in names:
        names.remove("/clock")
    own = context is None
    if own:
        rclpy.init()
        context = rclpy.get_default_context()
    node = rclpy.create_node(node_name, context=context)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    pubs, skipped = {}, []
    for t in names:
        ti = r.topics[t]
        try:
            cls = message_class(ti.type)
        except (ImportError, AttributeError):
            skipped.append(f"{t} ({ti.type}: message package not installed)")
            continue
        pubs[t] = node.create_publisher(cls, t, rclpy_qos(ti.qos))
    if skipped:
        log("play: not published: " + ", ".join(skipped))
    clock_pub = None
    if clock:
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock

        # deep: a reliable keep-last writer overwrites what a slow reader has not yet
        # acknowledged (a player catching up after a stall sends a burst)
        clock_pub = node.create_publisher(Clock, "/clock",
                                          QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
        from rclpy.serialization import serialize_message

        def clock_bytes(ns):
            c = Clock()
            c.clock.sec, c.clock.nanosec = int(ns // NS), int(ns % NS)
            return serialize_message(c)
    events = []
    for t in pubs:
        lt, datas = r.messages(t)
        events += [(int(a), t, d) for a, d in zip(lt, datas)]
    events.sort(key=lambda e: e[0])
    if not events:
        log("play: nothing to publish")
    t_first = events[0][0] if events else 0
    t0_bag = t_first + int(start_offset * NS)
    events = [e for e in events if e[0] >= t0_bag or r.topics[e[1]].qos and
              r.topics[e[1]].qos[0].get("durability") == "transient_local"]
    if wait_for_subscribers > 0:
        deadline = time.monotonic() + wait_for_subscribers
        while time.monotonic() < deadline and not all(p.get_subscription_count() for p in pubs.values()):
            ex.spin_once(timeout_sec=0.05)
        # the writer sees a reader before the reader has matched the writer: give the
        # other side of each match a moment, or the first messages can be dropped
        settle = time.monotonic() + SUBSCRIBER_SETTLE_S
        while time.monotonic() < settle:
            ex.spin_once(timeout_sec=0.05)
    published = 0
    try:
        while True:
            wall0 = time.monotonic()
            next_clock = t0_bag
            clock_step = max(1, int(NS * rate / clock_rate)) if clock_rate > 0 else None   # clock_rate: wall Hz
            for lt, t, d in events:
                target = max(lt, t0_bag)
                while True:
                    if stop is not None and stop():
                        return published
                    due = wall0 + (target - t0_bag) / NS / rate
                    now = time.monotonic()
                    if clock_pub is not None and clock_step and next_clock < target:
                        cdue = wall0 + (next_clock - t0_bag) / NS / rate
                        if cdue <= now:
                            clock_pub.publish(clock_bytes(next_clock))
                            next_clock += clock_step
                            continue
                        due = min(due, cdue)
                    if due <= now:
                        break
                    ex.spin_once(timeout_sec=min(0.05, due - now))
                if clock_pub is not None and next_clock <= target:
                    clock_pub.publish(clock_bytes(target))
                    next_clock = target + (clock_step or 0)
                pubs[t].publish(bytes(d))
                published += 1
            if not loop:
                break
        # reliable readers must have the last messages before this node goes away: an
        # exiting writer would take undelivered samples with it
        from rclpy.duration import Duration
        for pub in list(pubs.values()) + ([clock_pub] if clock_pub is not None else []):
            try:
                pub.wait_for_all_acked(Duration(seconds=2.0))
            except Exception:  # noqa: BLE001 - best effort at exit
                pass
    finally:
        ex.shutdown()
        node.destroy_node()
        if own:
            rclpy.try_shutdown()
    return published


def build_parser(prog="vsim play"):
    pp = argparse.ArgumentParser(prog=prog, description="republish a recording with /clock (like ros2 bag play)")
    pp.add_argument("file")
    pp.add_argument("--rate", "-r", type=float, default=1.0, help="playback speed factor (default 1)")
    pp.add_argument("--loop", "-l", action="store_true", help="start again at the end")
    pp.add_argument("--topics", nargs="+", help="only these topics")
    pp.add_argument("--no-clock", action="store_true", help="do not publish /clock (replays a recorded /clock)")
    pp.add_argument("--clock-rate", type=float, default=100.0,
                    help="/clock messages per wall second between messages (default 100)")
    pp.add_argument("--start-offset", type=float, default=0.0, help="skip this many seconds of the recording")
    pp.add_argument("--wait-for-subscribers", type=float, default=0.0, metavar="S",
                    help="wait up to S s until every topic has a subscriber before starting")
    return pp


def main(argv=None, prog="vsim play"):
    a = build_parser(prog).parse_args(argv)
    stop = {"flag": False}

    def on_sig(*_):
        stop["flag"] = True
    signal.signal(signal.SIGINT, on_sig)
    signal.signal(signal.SIGTERM, on_sig)
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    try:
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
        try:
            n = play(a.file, a.rate, a.loop, a.topics, not a.no_clock, a.clock_rate, a.start_offset,
                     a.wait_for_subscribers, context=rclpy.get_default_context(), stop=lambda: stop["flag"])
        finally:
            rclpy.try_shutdown()
    except BrokenPipeError:                 # output piped into head & co.
        return 0
    except (BagError, OSError) as e:
        print(f"{prog}: {e}", file=sys.stderr)
        return 1
    print(f"published {n} messages")
    return 0


if __name__ == "__main__":
    sys.exit(main())

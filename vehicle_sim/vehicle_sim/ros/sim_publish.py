"""The simulator node's publishers: one per published topic of the catalogue
(:mod:`vehicle_sim.sim.topics`), with its QoS class; state messages packed straight into
CDR bytes by the templates of :mod:`vehicle_sim.ros.sim_layouts`, published as bytes
and handed to in-process taps. A topic without a matched subscription (nor a tap) is
neither serialized nor published.

The messages of an instant are packed first and then sent back to back: a reader
process woken by the first is still awake for the next, which makes a send several
times cheaper than when packing comes between the sends.

Deferred publishing (``deferred = True``, the realtime loop), so that a publish instant
does not hold up the physics ticks after it. With a sender thread (``start_sender``,
:mod:`vehicle_sim.ros.sim_sender`) an instant packs its messages at once, hands them to
the taps and queues the bytes for the thread, which sends them in order without holding
the GIL; the loop waits for it only when it holds more than ``SENDER_BACKLOG`` messages.
Without one, the instant takes the values of its messages at once (they read the state)
and queues them; packing and sending happen in :meth:`Publishers.pump` in the slack
before the next physics deadline, none started after it. Either way each message has
the bytes it would have had at once, in the same order; from the loop, the queue is emptied
before the next instant's messages are queued (it lags by less than one publish period).
"""

from __future__ import annotations

import collections
import copy
import time

from ..bag import cdr
from ..bag.cdr import _set_path
from .serialization import RclpyTemplate
from ..sim.outputs import PUBLISH_ORDER
from ..sim.topics import PUBLISHED_KEYS, QOS, TOPICS, topic_name
from .sim_layouts import message_class, probe_values, state_layouts, tf_static_message


def qos_profile(qos_class, qos_depth):
    """The rclpy QoSProfile of a catalogue QoS class (``qos_depth`` for the state topics,
    at least that for the other streams: /tf, /clock)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    q = QOS[qos_class]
    depth = qos_depth if q.depth is None else max(q.depth, qos_depth) if q.stream else q.depth
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if q.reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if q.transient_local else DurabilityPolicy.VOLATILE)


def _slow_packer(tpl, paths):
    """Message objects and rclpy's serialization (when a template disagrees with rclpy)."""
    from rclpy.serialization import serialize_message

    def pack(*values):
        msg = copy.deepcopy(tpl.sample)
        for pth, v in zip(paths, values):
            _set_path(msg, pth, v)
        return serialize_message(msg)
    return pack


#: messages the sender thread may hold before a publish instant waits for it (it sends in
#: order whatever it holds; this only bounds the lag and the memory when it cannot keep up)
SENDER_BACKLOG = 500


class Publishers:
    """The node's publishers. ``taps``: callables (topic, type_name, data, stamp_ns)."""

    def __init__(self, node, ns, frame_ids, qos_depth, publish_tf, taps, log, noise=None, publish_clock=True):
        """``noise``: a ``sim.noise.Noise`` applied to the values before packing (None: off);
        ``publish_clock`` False: no /clock (a fleet's vehicles after the first)."""
        self.node, self.frame_ids, self.taps, self.log = node, frame_ids, taps, log
        self.noise = noise
        keys = [k for k in PUBLISHED_KEYS if (publish_tf or k not in ("tf", "tf_static"))
                and (publish_clock or k != "clock")]
        #: key -> (absolute name, message class, QoS class)
        self.topics = {k: (topic_name(k, ns), message_class(TOPICS[k].type), TOPICS[k].qos) for k in keys}
        self.qos = {q: qos_profile(q, qos_depth) for q in QOS}
        self.pub = {k: node.create_publisher(t, name, self.qos[q]) for k, (name, t, q) in self.topics.items()}
        # publish(bytes) without the per-call checks of rclpy.Publisher.publish (single thread;
        # the publishers live as long as the node)
        self._raw_publish = {}
        for k, pub in self.pub.items():
            inner = getattr(pub, "_Publisher__publisher", None)
            self._raw_publish[k] = inner.publish_raw if inner is not None and hasattr(inner, "publish_raw") \
                else pub.publish
        self.type_names = {k: TOPICS[k].type for k in self.topics}
        self._wanted, self._wanted_keys, self._wanted_checked = {}, frozenset(), -1.0
        self.pack, self.fast_cdr = {}, {}
        self.publish_s = 0.0          # wall time spent in publish_state and pump (values, packing, sending)
        self.send_max_s, self.slow_sends = 0.0, 0     # longest send; sends over 1 ms
        self.deferred = False         # queue the state messages (see the module docstring)
        self._queue = collections.deque()
        self.sender = None            # a sim_sender.SendThread while deferred with start_sender()
        covariance = {}
        if noise is not None:
            from ..sim.noise import covariances

            covariance = covariances(noise.cfg)
        for key, (sample, paths) in state_layouts(frame_ids).items():
            for pth, v in covariance.get(key, {}).items():      # constants matching the noise
                _set_path(sample, pth, v)
            if key in self.pub:
                self.pack[key], self.fast_cdr[key] = self._packer(key, sample, paths)

    def _packer(self, key, sample, paths):
        """The template's packer if its bytes are what rclpy deserializes, else the slow path."""
        tpl = RclpyTemplate(sample)
        ok = False
        try:
            ok = tpl.check(paths, probe_values(tpl, paths))
        except Exception as e:  # noqa: BLE001 - any failure means: use the slow path
            self.log.warning(f"{key}: CDR template check failed ({e})")
        if not ok:
            self.log.warning(f"{key}: CDR template differs from rclpy's serialization; using message objects")
            return _slow_packer(tpl, paths), False
        return tpl.packer(paths), True

    def emit(self, key, data, stamp_ns):
        self._raw_publish[key](data)
        for tap in self.taps:
            tap(self.topics[key][0], self.type_names[key], data, stamp_ns)

    def refresh_wanted(self, force=False):
        """Which state topics have matched subscriptions (or an in-process tap): the
        others are neither serialized nor published. Refreshed every 0.1 s of wall time
        (discovery is slower than that) and whenever the simulation (re)starts."""
        now = time.monotonic()
        if force or now - self._wanted_checked > 0.1:
            self._wanted_checked = now
            tapped = bool(self.taps)
            self._wanted = {k: tapped or self.pub[k].get_subscription_count() > 0 for k in self.pack}
            self._wanted_keys = frozenset(k for k, w in self._wanted.items() if w)
        return self._wanted

    def publish_state(self, session, full):
        """The session's publish callback: the state at its current step, every wanted state
        topic (full) or the partial ones (lockstep control instants, re-sends)."""
        t0 = time.perf_counter()
        if self._queue:
            self.flush()              # the previous instant's messages first
        self.refresh_wanted()
        t_ns = session.t_ns
        vals = session.outputs.values(session.k, t_ns, self._wanted_keys, full)
        if self.noise is not None:
            vals = self.noise.apply(vals, session.k)
        if self.deferred and self.sender is not None:
            if self.sender.pending > SENDER_BACKLOG:
                self.sender.drain()   # the thread cannot keep up: hold the loop, bound the lag
            pack, ptr, put = self.pack, self._pointers, self.sender.put
            for key in PUBLISH_ORDER:
                v = vals.get(key)
                if v is not None:
                    data = pack[key](*v)
                    put(ptr[key], data)
                    for tap in self.taps:
                        tap(self.topics[key][0], self.type_names[key], data, t_ns)
            self.publish_s += time.perf_counter() - t0
            return
        self._queue.extend([key, vals[key], t_ns, None] for key in PUBLISH_ORDER if vals.get(key) is not None)
        self.publish_s += time.perf_counter() - t0
        if not self.deferred:
            self.flush()

    def start_sender(self):
        """Deferred messages go to a sender thread from now on (False if it is unavailable)."""
        from .sim_sender import SendThread, rcl_pointer

        if self.sender is None and SendThread.available(self.pub.values()):
            self._pointers = {k: rcl_pointer(p) for k, p in self.pub.items()}
            self.sender = SendThread()
        return self.sender is not None

    def stop_sender(self):
        """Send what the sender thread holds, then stop it."""
        if self.sender is not None:
            self.sender.close()
            self.sender = None

    @property
    def pending(self):
        """State messages queued by a deferred publish, not sent yet."""
        return len(self._queue) + (self.sender.pending if self.sender is not None else 0)

    def pump(self, until=None):
        """Pack and send queued messages, one at a time while ``time.monotonic()`` is
        before ``until`` (None: all of them). True when the queue is empty."""
        q, pack, emit = self._queue, self.pack, self.emit
        t0 = time.perf_counter()
        # pack them all first, then send back to back: a reader woken by the first message
        # is still awake for the next (a send to a sleeping reader process costs 30-80 us
        # here, to an awake one about 5 us)
        for item in q:
            if item[3] is None:
                if until is not None and time.monotonic() >= until:
                    break
                item[3] = pack[item[0]](*item[1])
        while q and q[0][3] is not None and (until is None or time.monotonic() < until):
            key, _, t_ns, data = q.popleft()
            t1 = time.perf_counter()
            emit(key, data, t_ns)
            t1 = time.perf_counter() - t1
            if t1 > self.send_max_s:
                self.send_max_s = t1
            if t1 > 1e-3:
                self.slow_sends += 1
        self.publish_s += time.perf_counter() - t0
        return not q

    def flush(self):
        """Send every queued message now (wait for the sender thread to send its own)."""
        self.pump(None)
        if self.sender is not None:
            self.sender.drain()

    def publish_tf_static(self):
        if "tf_static" not in self.pub:
            return
        self.emit("tf_static", serialize(tf_static_message(self.frame_ids)), 0)


def serialize(msg):
    """CDR bytes with zeroed padding (``bag.cdr.serialize``), so that equal messages give
    equal bytes and recordings are byte-reproducible; rclpy's serializer for a type the
    templates do not support."""
    try:
        return cdr.serialize(msg)
    except (cdr.LayoutError, TypeError, ValueError):
        from rclpy.serialization import serialize_message

        return serialize_message(msg)

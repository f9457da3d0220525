"""The recorder: chosen (or all) topics into one rosbag2-format MCAP file.

    vsim record [-o FILE.mcap] [TOPIC ...] [--all] [--scenario S.yaml] [--metadata K=V ...]
    python -m vehicle_sim.recorder -o bags/run.mcap odom tire_states /tf --duration 30

* Subscriptions are raw (``raw=True``): the CDR bytes the publisher sent are written
  unchanged (no deserialization, no re-serialization).
* ``log_time = publish_time`` = the stamp the message carries, in ns of simulation time:
  ``header.stamp`` (or the first field's Time, or the first element's header stamp of a
  sequence such as tf2_msgs/TFMessage); for a type without a stamp, the last ``/clock``
  time received (the recorder follows ``/clock`` whenever it is published), else the wall
  clock at receipt.
* QoS per topic matched to what its publishers offer: reliable unless one of them is best
  effort, transient local if all of them are (e.g. ``/tf_static``), keep-last with a deep
  history (``--depth``, default 100000: memory is used only by a backlog) so that a burst
  in fast mode is absorbed, not dropped (the EventsExecutor takes a burst of raw messages
  at ~30,000/s here; the SingleThreadedExecutor manages ~3,500/s).
* Topics are found by polling the graph (``--poll``), so publishers that appear late are
  recorded too. Relative topic names are in ``--namespace`` (default ``/vehicle``).
* SIGINT, SIGTERM, ``--duration`` or an exception: the file is finished (chunks, summary,
  rosbag2 metadata). After SIGKILL: ``vsim bag recover`` keeps every complete chunk; each
  chunk is written through to the kernel when closed (``--chunk-size``, ``--chunk-interval``).
* Metadata record ``vehicle_sim``: version information (code version, git commit, physics
  source hash), the recorder's arguments, ``--metadata KEY=VALUE`` (``KEY=@FILE`` stores
  a file's text), ``--metadata-file`` (JSON or YAML mapping), and with ``--scenario`` the
  scenario's YAML text, the vehicle's YAML text and the resolved configuration. Record
  ``vehicle_sim.sim_node``: the simulator node's parameters (``--sim-node``, default: the
  first node named ``sim``), read over its parameter services, and the text of the
  vehicle and scenario files they name. ``vsim resim`` rebuilds the run from these.
* Message counts per topic are printed at the end (and written with ``--stats FILE.json``).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import signal
import sys
import threading
import time

from ..bag.format import METADATA_NAME, BagError
from ..bag.metadata import parse_metadata_args, read_text, scenario_metadata
from ..bag.msgdefs import MsgDefs, msgdef_text, stamp_reader, type_hash
from ..bag.versions import repo_root, version_info
from ..bag.writer import BagWriter
from . import util as rosutil
from .serialization import message_class, qos_from_rclpy
from .sim_parameters import SimParameters

DEFAULT_EXCLUDE = ("/rosout", "/parameter_events")


def resolve_topic(name, namespace):
    if name.startswith("/"):
        return name
    ns = "/" + namespace.strip("/") if namespace and namespace.strip("/") else ""
    return f"{ns}/{name}"


# ============================================================================ the recorder

class Recorder:
    """Records topics of a ROS graph into ``output`` (see the module docstring).

    ``Recorder(output, topics, context=ctx)``; ``start()``; ``spin_once()`` (or
    ``run(stop)``); ``close()`` finishes the file (idempotent)."""

    def __init__(self, output, topics=None, *, context=None, namespace="/vehicle", depth=100000,
                 exclude=DEFAULT_EXCLUDE, metadata=None, chunk_size=1 << 20, chunk_interval=1.0,
                 poll=0.5, sim_node="auto", node_name="vsim_recorder", executor="events", wait_topics=10.0,
                 gate="odom", log=None):
        self.output = os.fspath(output)
        self.namespace = namespace
        self.wanted = None if topics is None else [resolve_topic(t, namespace) for t in topics]
        self.exclude = set(exclude or ())
        self.gate = resolve_topic(gate, namespace) if gate else None
        self.wait_topics = float(wait_topics)
        self._t_start = time.monotonic()
        self.depth = int(depth)
        self.poll = float(poll)
        self.sim_node = sim_node
        self.context = context
        self.node_name = node_name
        self.executor_kind = executor
        self.log = log or (lambda m: print(f"[recorder] {m}", file=sys.stderr, flush=True))
        self.writer = BagWriter(self.output, chunk_size=chunk_size, chunk_interval=chunk_interval,
                                library=f"vehicle_sim recorder {version_info()['version']}")
        meta = dict(metadata or {})
        if "physics_hash" not in meta:
            meta = {**version_info(), **meta}
        self.writer.add_metadata(METADATA_NAME, meta)
        self.subs = {}
        self.counts = {}
        self._stamp = {}
        self._clock_ns = None
        self._clock_sub = None
        self._skipped = set()
        self._params = None        # SimParameters, once the node exists
        self._lock = threading.Lock()
        self.node = None
        self.executor = None
        self.closed = False
        self.first_wall = None

    # ---------------------------------------------------------------------- set-up
    def start(self):
        import rclpy

        self._rclpy = rclpy
        self.node = rclpy.create_node(self.node_name, context=self.context, start_parameter_services=False)
        self.executor = None
        if self.executor_kind == "events":
            try:
                from rclpy.experimental import EventsExecutor

                self.executor = EventsExecutor(context=self.context or rclpy.get_default_context())
            except Exception as e:  # noqa: BLE001 - the portable executor instead
                self.log(f"EventsExecutor unavailable ({e}); using SingleThreadedExecutor")
        if self.executor is None:
            from rclpy.executors import SingleThreadedExecutor

            self.executor = SingleThreadedExecutor(context=self.context or rclpy.get_default_context())
        self.executor.add_node(self.node)
        self._t_start = time.monotonic()
        if self.sim_node not in (None, "", "none"):
            self._params = SimParameters(self.node, self.sim_node, self._store_metadata, self.log)
        self.node.create_timer(self.poll, self._discover)
        self._discover()
        return self

    def _qos_for(self, infos):
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

        rel = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
        tl = all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=self.depth,
                          reliability=ReliabilityPolicy.RELIABLE if rel else ReliabilityPolicy.BEST_EFFORT,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL if tl else DurabilityPolicy.VOLATILE)

    def _discover(self):
        """Subscribe to every wanted topic that has a publisher (called every ``poll`` s)."""
        try:
            names = dict(self.node.get_topic_names_and_types())
        except Exception:  # noqa: BLE001 - context shutting down
            return
        gate_wait = []
        for topic, types in names.items():
            if topic in self.subs or topic in self._skipped:
                continue
            if topic == self.gate and self.wanted is not None:
                gate_wait.append((topic, types))
                continue
            if self.wanted is not None and topic not in self.wanted:
                if topic == "/clock" and self._clock_sub is None:
                    self._follow_clock(types)
                continue
            if self.wanted is None and (topic in self.exclude or "/_action/" in topic):
                if topic == "/clock":
                    self._follow_clock(types)
                continue
            infos = self.node.get_publishers_info_by_topic(topic)
            if not infos:
                continue
            self._subscribe(topic, types[0], infos)
        if self._params is not None:
            self._params.search()
        for topic, types in gate_wait:
            if self._gate_open(names):
                infos = self.node.get_publishers_info_by_topic(topic)
                if infos:
                    self._subscribe(topic, types[0], infos)

    def _gate_open(self, names):
        """The gate topic (``odom``, which the launcher counts subscribers of before it
        starts the simulation) is subscribed last: once every other wanted topic exists
        and is matched and the simulator node's parameters are stored, or ``wait_topics``
        s after start."""
        if time.monotonic() - self._t_start > self.wait_topics:
            return True
        if self._params is not None and self._params.busy:
            return False                       # the simulator's parameters first
        for t in self.wanted:
            if t == self.gate:
                continue
            sub = self.subs.get(t)
            if t in self._skipped:
                continue
            if sub is None or sub.get_publisher_count() < 1:
                return False
        return True

    def _follow_clock(self, types):
        if not self.node.get_publishers_info_by_topic("/clock"):
            return
        try:
            cls = message_class(types[0])
        except (ImportError, AttributeError):
            return
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        unpack = stamp_reader(types[0], MsgDefs().load_installed(types[0]))

        def cb(data):
            t = unpack(data)
            if t is not None:
                self._clock_ns = t
        self._clock_sub = self.node.create_subscription(
            cls, "/clock", cb, QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT), raw=True)

    def _subscribe(self, topic, type_name, infos):
        try:
            cls = message_class(type_name)
            defs = MsgDefs().load_installed(type_name)
            msgdef = msgdef_text(type_name, defs)
        except (ImportError, AttributeError, BagError) as e:
            self._skipped.add(topic)
            self.log(f"{topic}: not recorded ({type_name}: {e})")
            return
        qos_list = [qos_from_rclpy(i.qos_profile) for i in infos]
        hashes = [str(getattr(i, "topic_type_hash", "")) for i in infos]
        h = next((x for x in hashes if x.startswith("RIHS01_")), "") or type_hash(type_name)
        with self._lock:
            self.writer.add_topic(topic, type_name, qos=qos_list, type_hash_value=h, msgdef=msgdef)
        self._stamp[topic] = stamp_reader(type_name, defs)
        self.counts[topic] = 0
        is_clock = topic == "/clock"
        write, stamp, lock = self.writer.write, self._stamp[topic], self._lock
        counts = self.counts

        def cb(data, topic=topic):
            t = stamp(data) if stamp is not None else None
            if is_clock and t is not None:
                self._clock_ns = t
            if t is None:
                t = self._clock_ns if self._clock_ns is not None else time.time_ns()
            with lock:
                if not self.closed:
                    write(topic, data, t)
                    counts[topic] += 1
            if self.first_wall is None:
                self.first_wall = time.monotonic()
        qos = self._qos_for(infos)
        self.subs[topic] = self.node.create_subscription(cls, topic, cb, qos, raw=True)
        if is_clock and self._clock_sub is not None:
            self.node.destroy_subscription(self._clock_sub)
            self._clock_sub = None
        self.log(f"recording {topic} ({type_name}, {qos.reliability.name.lower()}, "
                 f"{qos.durability.name.lower()}, depth {qos.depth})")

    def _store_metadata(self, name, record):
        with self._lock:
            if not self.closed:
                self.writer.add_metadata(name, record)

    # --------------------------------------------------------------------- running
    def spin_once(self, timeout=0.1):
        rosutil.spin_once(self.executor, self.context, timeout)

    def run(self, stop, duration=None):
        t_end = float("inf") if duration is None else time.monotonic() + duration
        while not stop() and time.monotonic() < t_end:
            self.spin_once(0.1)

    def drain(self, quiet=0.1, limit=2.0):
        """Take what the middleware has already received (acknowledged to the publishers,
        so they will not send it again) until ``quiet`` s pass without a message, at most
        ``limit`` s: the last messages of a run (a simulator's final state, published just
        before it exits) are not lost when the recorder is stopped right after."""
        import rclpy

        if self.node is None or not (self.context or rclpy.get_default_context()).ok():
            return
        end = time.monotonic() + limit
        last, last_t = sum(self.counts.values()), time.monotonic()
        while time.monotonic() < end:
            try:
                self.spin_once(0.02)
            except Exception:  # noqa: BLE001 - stopping anyway
                return
            n = sum(self.counts.values())
            if n != last:
                last, last_t = n, time.monotonic()
            elif time.monotonic() - last_t >= quiet:
                return

    def close(self):
        """:meth:`finish`, then :meth:`teardown`; returns the counts per topic."""
        counts = self.finish()
        self.teardown()
        return counts

    def finish(self):
        """Take what has arrived (:meth:`drain`) and finish the file, before the teardown,
        which can hang (ros/util.shutdown_node); returns the counts per topic."""
        if self.closed:
            return dict(self.counts)
        try:
            self.drain()
        finally:
            with self._lock:
                self.closed = True
                self.writer.close()
        return dict(self.counts)

    def teardown(self):
        """Destroy the subscriptions, the executor and the node (best effort, at exit)."""
        steps = [lambda s=s: self.node.destroy_subscription(s) for s in self.subs.values()]  # (none without a node)
        steps += [self.executor.shutdown] if self.executor is not None else []
        steps += [self.node.destroy_node] if self.node is not None else []
        for step in steps:
            with contextlib.suppress(Exception):
                step()
        self.subs, self.executor, self.node = {}, None, None


class TapRecorder:
    """In-process recording of the simulator node, without DDS (nothing can be lost):

        rec = TapRecorder("bags/run.mcap", topics=None, metadata={...})
        sim_node.taps.append(rec)          # called (topic, type_name, data, stamp_ns)
        ...
        rec.close()

    ``topics``: absolute names to keep (None: all the node emits). Version information is
    added to ``metadata`` (the ``vehicle_sim`` record)."""

    def __init__(self, output, topics=None, metadata=None, **writer_kw):
        self.writer = BagWriter(output, library=f"vehicle_sim tap {version_info()['version']}", **writer_kw)
        self.writer.add_metadata(METADATA_NAME, {**version_info(), **(metadata or {})})
        self.topics = None if topics is None else set(topics)

    @classmethod
    def attach(cls, node, output, topics=None, metadata=None, **writer_kw):
        """Record ``node`` (a ``vehicle_sim.sim_node.SimNode``): stores its parameters and
        the text of its vehicle and scenario files (record ``vehicle_sim.sim_node``, as the
        DDS recorder does), then appends itself to ``node.taps``."""
        rec = cls(output, topics, metadata, **writer_kw)
        params = dict(node.p)
        sc = getattr(node, "scenario", None)
        params["scenario"] = sc.path if sc is not None else ""
        meta = {"node": node.node.get_fully_qualified_name(), "parameters": json.dumps(params, sort_keys=True)}
        try:
            from ..config import scenario as S
            from ..config import vehicle as C

            vpath = S.resolve_vehicle(params["vehicle"], os.getcwd(), "vehicle")
            meta.update(vehicle_yaml=C.resolved_yaml_text(vpath), vehicle_path=vpath)
        except Exception:  # noqa: BLE001 - then resim needs --vehicle
            pass
        if sc is not None and os.path.isfile(sc.path):
            meta.update(scenario=read_text(sc.path), scenario_path=sc.path)
        rec.writer.add_metadata("vehicle_sim.sim_node", meta)
        node.taps.append(rec)
        return rec

    def __call__(self, topic, type_name, data, stamp_ns):
        if self.topics is None or topic in self.topics:
            self.writer.tap(topic, type_name, data, stamp_ns)

    @property
    def counts(self):
        return {t: ti.count for t, ti in self.writer.topics.items()}

    def close(self):
        self.writer.close()
        return self.counts


def launch_argv(scenario, namespace, topics, output):
    """The recorder's command line for ``vsim launch`` (vehicle_sim.cli's recorder hook)."""
    argv = [sys.executable, "-m", "vehicle_sim.ros.recorder", "--scenario", scenario.path, "--namespace", namespace,
            *topics]
    if output:
        argv += ["--output", output]
    return argv


# ===================================================================================== main

def build_parser():
    p = argparse.ArgumentParser(prog="vsim record", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("topics", nargs="*", help="topics to record (relative names are in --namespace); "
                                             "none: the scenario's record.topics, else --all")
    p.add_argument("--topics", dest="topics_opt", action="append", default=[], metavar="A,B,...",
                   help="topics to record, comma separated (same as the positional arguments)")
    p.add_argument("--wait-topics", type=float, default=10.0, metavar="S",
                   help="subscribe to <namespace>/odom only once every other listed topic is matched, "
                        "or after S s (vsim launch starts the simulation when odom is subscribed)")
    p.add_argument("-o", "--output", help="the .mcap file (default: bags/<scenario or 'recording'>_<time>.mcap)")
    p.add_argument("--overwrite", action="store_true", help="replace OUTPUT if it exists")
    p.add_argument("-a", "--all", action="store_true", help="record every topic that appears (not /rosout, "
                                                             "/parameter_events)")
    p.add_argument("--namespace", default=None, help="namespace of relative topic names (default /vehicle "
                                                     "or the scenario's)")
    p.add_argument("--scenario", help="store this scenario (its text, vehicle YAML text, resolved configuration)")
    p.add_argument("--metadata", action="append", default=[], metavar="KEY=VALUE",
                   help="store KEY=VALUE in the vehicle_sim metadata record (KEY=@FILE stores the file's text)")
    p.add_argument("--metadata-file", action="append", default=[], metavar="FILE",
                   help="a JSON or YAML mapping to store in the vehicle_sim metadata record")
    p.add_argument("--sim-node", default="auto", help="simulator node whose parameters to store "
                                                      "('auto': the first node named sim; 'none')")
    p.add_argument("--duration", type=float, help="stop after this many wall seconds")
    p.add_argument("--depth", type=int, default=100000,
                   help="history depth of every subscription (default 100000; memory is used only by a backlog)")
    p.add_argument("--chunk-size", type=int, default=1 << 20, help="uncompressed bytes per chunk (default 1 MiB)")
    p.add_argument("--chunk-interval", type=float, default=1.0,
                   help="close a chunk at least every this many wall seconds (default 1; bounds a SIGKILL's loss)")
    p.add_argument("--poll", type=float, default=0.5, help="seconds between graph polls (default 0.5)")
    p.add_argument("--executor", choices=("events", "single"), default="events")
    p.add_argument("--stats", metavar="FILE.json", help="write the message counts per topic here at the end")
    return p


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        meta = {**version_info(), "recorder_args": json.dumps(sys.argv[1:] if argv is None else list(argv)),
                "created_unix": f"{time.time():.3f}"}
        sc = None
        if args.scenario:
            smeta, sc = scenario_metadata(args.scenario)
            meta.update(smeta)
        meta.update(parse_metadata_args(args.metadata, args.metadata_file))
    except (OSError, ValueError) as e:
        print(f"vsim record: {e}", file=sys.stderr)
        return 2
    namespace = args.namespace or (sc.namespace if sc else "/vehicle")
    listed = list(args.topics) + [t for item in args.__dict__.pop("topics_opt", []) for t in item.split(",") if t]
    topics = listed or (sc.record_topics if sc and sc.record_topics else None)
    if args.all:
        topics = None
    output = args.output
    if not output:
        stem = sc.name if sc else "recording"
        output = os.path.join("bags", f"{stem}_{time.strftime('%Y%m%d_%H%M%S')}.mcap")
    if os.path.exists(output) and not args.overwrite:
        print(f"vsim record: {output} exists (not overwritten; --overwrite replaces it)", file=sys.stderr)
        return 2

    import rclpy
    from rclpy.signals import SignalHandlerOptions

    stop = {"flag": False, "sig": None}

    def on_signal(signum, _frame):
        stop["flag"], stop["sig"] = True, signum
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    rec = None
    code = 0
    try:
        rec = Recorder(output, topics, namespace=namespace, depth=args.depth, metadata=meta,
                       chunk_size=args.chunk_size, chunk_interval=args.chunk_interval, poll=args.poll,
                       sim_node=args.sim_node, executor=args.executor, wait_topics=args.wait_topics)
        rec.start()
        rec.log(f"writing {output} ({'all topics' if topics is None else ', '.join(rec.wanted)})")
        rec.run(lambda: stop["flag"], args.duration)
    except Exception as e:  # noqa: BLE001 - finish the file, then report
        print(f"vsim record: {type(e).__name__}: {e}", file=sys.stderr)
        code = 1
    finally:
        counts = rec.finish() if rec is not None else {}
    total = sum(counts.values())
    print(f"recorded {total} messages to {output}" + (f" (stopped by signal {stop['sig']})" if stop["sig"] else ""),
          file=sys.stderr)
    for t, n in sorted(counts.items()):
        print(f"  {t}: {n}", file=sys.stderr)
    if args.stats:
        with open(args.stats, "w") as f:
            json.dump({"output": output, "counts": counts, "total": total}, f, indent=1)
    # the file and the report are complete: the middleware's teardown may not hang the exit
    rosutil.bound_exit(code)
    if rec is not None:
        rec.teardown()
    rclpy.try_shutdown()
    return code


if __name__ == "__main__":
    sys.exit(main())

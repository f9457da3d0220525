"""The ROS test harness: an isolated domain with an in-process node, processes started in
it, collectors of topics (see :mod:`vehicle_sim.testing`)."""

from __future__ import annotations

import contextlib
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..testing.expect import _has_stamp, message_class, stamp_s
from .isolation import ISOLATION, allocate_domain_id, isolated_env, release_domain_id
from .util import PendingCall

#: s a new service client spins after the service is ready, before its first request
#: (``RosTestEnv.call``: the server's discovery of the client's response reader)
SERVICE_SETTLE = 0.5
#: services whose repeated request is a no-op: ``RosTestEnv.call`` sends again while
#: no answer comes (ros/util.PendingCall). ``~/step`` and ``~/reset`` are not among them.
IDEMPOTENT_SERVICES = ("/resume", "/pause", "/get_parameters", "/list_parameters", "/set_parameters",
                       "/describe_parameters", "/get_parameter_types")


class Collector:
    """Messages of one topic with their wall-clock receive times: ``wall`` when the
    callback ran (``time.monotonic``), ``received`` when the middleware received the
    message (s, system clock; free of this process's executor backlog, so arrival
    rates measured on it do not depend on how busy the test process is).

    ``raw=True`` keeps the serialized CDR bytes (``data``) and deserializes lazily into
    ``messages``.

    Under an ``executor="events"`` environment ``received`` is the system time when the
    callback ran: rclpy 7.1's EventsExecutor fails on callbacks that take the message
    info (SystemError), so the middleware's receive stamp is not available there."""

    def __init__(self, env, topic, msg_type, qos, raw):
        self.topic, self.msg_type, self.raw = topic, msg_type, raw
        self.data: list = []
        self.wall: list[float] = []
        self.received: list[float] = []
        self._msgs_cache = None
        self.enabled = True
        cb = self._cb if env.executor_kind == "single" else self._cb_no_info
        self.sub = env.node.create_subscription(msg_type, topic, cb, qos, raw=raw)

    def _cb_no_info(self, m):
        if self.enabled:
            self.data.append(m)
            self.wall.append(time.monotonic())
            self.received.append(time.time())
            self._msgs_cache = None

    def _cb(self, m, info):
        # (rclpy passes the rmw message info to a two-argument callback)
        if self.enabled:
            self.data.append(m)
            self.wall.append(time.monotonic())
            self.received.append(info["received_timestamp"] * 1e-9)
            self._msgs_cache = None

    @property
    def messages(self):
        if not self.raw:
            return self.data
        if self._msgs_cache is None or len(self._msgs_cache) != len(self.data):
            from rclpy.serialization import deserialize_message

            self._msgs_cache = [deserialize_message(d, self.msg_type) for d in self.data]
        return self._msgs_cache

    def __len__(self):
        return len(self.data)

    def clear(self):
        self.data.clear()
        self.wall.clear()
        self.received.clear()
        self._msgs_cache = None

    def publisher_count(self):
        return self.sub.get_publisher_count()

    def stamps(self):
        """Header stamps (s) of the messages."""
        return [stamp_s(m) for m in self.messages]

    def last_stamp(self):
        return stamp_s(self.messages[-1]) if self.data else -math.inf

    def last(self):
        return self.messages[-1] if self.data else None

    def window(self, t0=-math.inf, t1=math.inf, by="sim"):
        """Messages whose stamp (by="sim") or receive time (by="wall", monotonic s) is in
        [t0, t1)."""
        if by == "sim":
            return [m for m in self.messages if t0 <= stamp_s(m) < t1]
        return [m for m, w in zip(self.messages, self.wall) if t0 <= w < t1]

    def unique_data(self):
        """The raw byte strings without consecutive repeats (lockstep re-sends)."""
        out = []
        for d in self.data:
            if not out or out[-1] != d:
                out.append(d)
        return out


class Proc:
    """A process started by :class:`RosTestEnv` (output captured in a log file)."""

    def __init__(self, name, argv, env, cwd=None):
        self.name, self.argv = name, list(argv)
        self.log_path = Path(tempfile.mkstemp(prefix=f"vsim-{name}-", suffix=".log")[1])
        self._log = open(self.log_path, "w")
        self.signalled = False
        self._final_output = None
        self.popen = subprocess.Popen(self.argv, env=env, cwd=cwd, stdout=self._log, stderr=subprocess.STDOUT,
                                      start_new_session=True)

    @property
    def pid(self):
        return self.popen.pid

    def poll(self):
        return self.popen.poll()

    @property
    def returncode(self):
        return self.popen.returncode

    def output(self):
        if self._final_output is not None:
            return self._final_output
        if not self._log.closed:
            self._log.flush()
        try:
            return self.log_path.read_text(errors="replace")
        except OSError:
            return ""

    def tail(self, n=30):
        return "\n".join(self.output().splitlines()[-n:])

    def signal(self, sig):
        self.signalled = True          # its exit is expected: check_processes ignores it
        if self.popen.poll() is None:
            os.kill(self.popen.pid, sig)

    def wait(self, timeout):
        try:
            return self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            raise AssertionError(f"process '{self.name}' still running after {timeout:g} s; "
                                 f"last output:\n{self.tail()}") from None

    def stop(self, timeout=10.0):
        """SIGINT, then SIGKILL after ``timeout``; returns the exit code."""
        self.signalled = True
        if self.popen.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(self.popen.pid, signal.SIGINT)
            try:
                self.popen.wait(timeout)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(self.popen.pid, signal.SIGKILL)
                self.popen.wait(5)
        self._log.close()
        return self.popen.returncode


class RosTestEnv:
    """An isolated ROS domain with an in-process node for observing and poking.

    ``domain_id``: use this id (e.g. from a pytest fixture); default: allocate one.
    ``executor``: "single" (rclpy's SingleThreadedExecutor; collectors record the
    middleware's receive stamps) or "events" (rclpy's EventsExecutor: a fraction of the
    CPU time per message, for benchmarks that collect thousands of messages a second).
    """

    def __init__(self, domain_id=None, node_name="vsim_test", cwd=None, executor="single"):
        if executor not in ("single", "events"):
            raise ValueError(f"executor = {executor!r}: expected 'single' or 'events'")
        self.executor_kind = executor
        self._own_domain = domain_id is None
        self.domain_id = allocate_domain_id() if domain_id is None else int(domain_id)
        self.env = isolated_env(self.domain_id)
        self.node_name = node_name
        self.cwd = cwd
        self.procs: list[Proc] = []
        self.collectors: list[Collector] = []
        self.context = None
        self._clients = {}          # (service, type) -> a client whose response path is discovered

    # ---- lifetime
    def __enter__(self):
        import rclpy
        from rclpy.context import Context
        os.environ.update(ISOLATION)
        os.environ.pop("ROS_LOCALHOST_ONLY", None)
        self.context = Context()
        rclpy.init(context=self.context, domain_id=self.domain_id)
        self.node = rclpy.create_node(self.node_name, context=self.context)
        self.executor = make_executor(self.context, self.executor_kind)
        self.executor.add_node(self.node)
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self):
        keep = os.environ.get("VSIM_KEEP_LOGS") == "1"
        for p in reversed(self.procs):
            failed = p.poll() not in (None, 0) and not p.signalled
            code = p.stop()
            failed = failed or code not in (0, None, -signal.SIGINT)
            if not keep and not failed:      # logs of failed processes stay (VSIM_KEEP_LOGS=1: all)
                p._final_output = p.output()    # still available through output()
                with contextlib.suppress(OSError):
                    p.log_path.unlink()
        if self.context is not None:
            with contextlib.suppress(Exception):
                self.executor.shutdown()
            with contextlib.suppress(Exception):
                self.node.destroy_node()
            self.context.try_shutdown()
            self.context = None
        if self._own_domain:
            release_domain_id(self.domain_id)

    # ---- processes
    def start(self, name, argv, cwd=None):
        """Start ``argv`` (a list) in this domain; returns a :class:`Proc`."""
        p = Proc(name, argv, self.env, cwd or self.cwd)
        self.procs.append(p)
        return p

    def sim(self, scenario=None, namespace="/vehicle", name="sim", peers=None, compose=(), **params):
        """The simulator node alone (``python -m vehicle_sim.sim_node``); keyword
        arguments become ``-p name:=value`` (use ``initial__x`` for ``initial.x``).
        ``compose``: nodes run in the simulator's process, on its executor
        (``vehicle_sim.ros.container``), each as (MODULE:CALLABLE, its ROS arguments), e.g.
        ``[env.driver_component(scenario)]``: the same messages, a lockstep run about 1.25x as
        fast.

        Started paused (``start_paused=True``), its ``~/resume`` takes effect only once its
        publishers have matched this environment's collectors (those subscribed so far on
        topics it publishes) and ``peers``, ``{topic: count}`` of other subscribers (or, on
        ``command``, publishers) to wait for, e.g. ``{"odom": 1, "command": 1}`` for a driver
        (relative names are in ``namespace``): nothing published after the resume is missed
        (see ``resume_when_matched``, vehicle_sim.ros.sim_resume)."""
        argv = [sys.executable, "-m", "vehicle_sim.ros.sim_node", "--ros-args", "-r", f"__ns:={namespace}",
                "-r", f"__node:={name}"]
        if scenario is not None:
            argv += ["-p", f"scenario:={os.path.abspath(scenario)}"]
        if params.get("start_paused") and "resume_when_matched" not in params:
            params["resume_when_matched"] = self.match_spec(namespace, peers)
        for k, v in params.items():
            argv += ["-p", f"{k.replace('__', '.')}:={_ros_value(v)}"]
        if compose:
            from .container import command_line

            argv = command_line(namespace, argv[3:], compose)
        return self.start(name, argv)

    def driver_component(self, scenario, namespace="/vehicle", name="driver", **params):
        """The driver node of :meth:`driver` as a component of the simulator's process
        (``sim(compose=[...])``)."""
        return ("driver_nodes.driver_node:DriverNode", self._driver_args(scenario, namespace, name, params))

    @staticmethod
    def _driver_args(scenario, namespace, name, params):
        args = ["--ros-args", "-r", f"__ns:={namespace}", "-r", f"__node:={name}",
                "-p", f"scenario:={os.path.abspath(scenario)}"]
        for k, v in params.items():
            args += ["-p", f"{k.replace('__', '.')}:={_ros_value(v)}"]
        return args

    def match_spec(self, namespace="/vehicle", peers=None):
        """``resume_when_matched`` for a simulator in ``namespace``: one match per collector
        of this environment on a topic the simulator publishes, plus ``peers``."""
        from ..sim.topics import PUBLISHED_KEYS, topic_name

        published = {topic_name(k, namespace) for k in PUBLISHED_KEYS}
        counts = {}
        for c in self.collectors:
            if c.topic in published:
                counts[c.topic] = counts.get(c.topic, 0) + 1
        for t, n in (peers or {}).items():
            t = topic_name(t, namespace)
            counts[t] = counts.get(t, 0) + int(n)
        return "'" + ",".join(f"{t}:{n}" for t, n in counts.items()) + "'"

    def driver(self, scenario, namespace="/vehicle", name="driver", **params):
        argv = [sys.executable, "-m", "driver_nodes.driver_node", *self._driver_args(scenario, namespace, name,
                                                                                     params)]
        return self.start(name, argv)

    def launch(self, scenario, *args, name="launch", wait_for_collectors=True):
        """``vsim launch SCENARIO [args]`` (simulator + driver [+ recorder]). The
        simulation starts only once this environment's collectors are subscribed
        (``--wait-for TOPIC@NODE`` for each), so that no message is missed."""
        extra = []
        if wait_for_collectors:
            for c in self.collectors:
                extra += ["--wait-for", f"{c.topic}@{self.node_name}"]
        return self.start(name, [sys.executable, "-m", "vehicle_sim.tools.cli", "launch", str(scenario), *args, *extra])

    def check_processes(self):
        """Raise if a started process has exited with an error (shows its output);
        processes this environment signalled or stopped are not checked."""
        for p in self.procs:
            if p.signalled:
                continue
            rc = p.poll()
            if rc not in (None, 0):
                raise AssertionError(f"process '{p.name}' exited with code {rc}; last output:\n{p.tail()}")

    # ---- topics
    def qos(self, reliable=True, depth=1000, transient_local=False):
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

        return QoSProfile(depth=depth,
                          reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL if transient_local else DurabilityPolicy.VOLATILE)

    def subscribe(self, topic, msg_type, raw=False, qos=None):
        """A :class:`Collector` of ``topic`` (type as class or ``pkg/msg/Name``)."""
        c = Collector(self, topic, message_class(msg_type), qos or self.qos(), raw)
        self.collectors.append(c)
        return c

    def publisher(self, topic, msg_type, qos=None):
        return self.node.create_publisher(message_class(msg_type), topic, qos or self.qos(depth=10))

    def spin(self, seconds):
        """Process callbacks for ``seconds`` of wall time."""
        end = time.monotonic() + seconds
        while True:
            left = end - time.monotonic()
            if left <= 0:
                return
            self.executor.spin_once(timeout_sec=min(left, 0.05))

    def wait_for(self, predicate, timeout, what="the condition", check_processes=True):
        """Spin until ``predicate()``; on timeout raise AssertionError naming ``what``
        (and showing the output of any process that died)."""
        end = time.monotonic() + timeout
        while not predicate():
            if check_processes:
                self.check_processes()
            if time.monotonic() > end:
                logs = "".join(f"\n--- {p.name} (exit {p.poll()}):\n{p.tail(15)}" for p in self.procs)
                cols = "".join(f"\n  {c.topic}: {len(c)} messages, {c.publisher_count()} publisher(s)"
                               + (f", last stamp {c.last_stamp():.3f} s" if len(c) and _has_stamp(c.last()) else "")
                               for c in self.collectors)
                raise AssertionError(f"timed out after {timeout:g} s waiting for: {what}"
                                     + (f"\ncollectors:{cols}" if cols else "") + logs)
            self.executor.spin_once(timeout_sec=0.02)

    collect_until = wait_for

    def wait_for_publishers(self, *collectors, count=1, timeout=30.0):
        """Wait until every collector's subscription is matched with ``count`` publishers."""
        for c in collectors:
            self.wait_for(lambda: c.publisher_count() >= count, timeout,
                          f"{count} publisher(s) matched on {c.topic}")

    def wait_for_subscribers(self, publisher, count=1, timeout=30.0):
        self.wait_for(lambda: publisher.get_subscription_count() >= count, timeout,
                      f"{count} subscriber(s) matched on {publisher.topic_name}")

    def wait_for_topic(self, topic, timeout=30.0):
        """Wait until some node publishes ``topic`` (graph discovery)."""
        self.wait_for(lambda: self.node.count_publishers(topic) > 0, timeout, f"a publisher of {topic}")

    def collect(self, seconds, *collectors, by="wall", clock=None):
        """Clear the collectors, then collect for ``seconds`` of wall time (by="wall") or
        of simulation time (by="sim": until ``clock``, a Collector of /clock or of a
        stamped topic, has advanced by ``seconds``)."""
        for c in collectors:
            c.clear()
        if by == "wall":
            self.spin(seconds)
            return
        if clock is None:
            raise ValueError("collect(by='sim') needs clock= (a collector of a stamped topic)")
        start = None

        def done():
            nonlocal start
            if not len(clock):
                return False
            t = clock.last_stamp()
            if start is None:
                start = t
            return t - start >= seconds
        self.wait_for(done, timeout=max(60.0, 10 * seconds), what=f"{seconds:g} s of simulation time")

    # ---- services
    def call(self, service, srv_type="std_srvs/srv/Trigger", request=None, timeout=10.0):
        """Call a service and return its response (raises AssertionError on timeout).

        One client per service, kept: a server that has not yet discovered a new client's
        response reader when it answers drops the response (Fast DDS; on a loaded machine
        the discovery can take longer than the request), so a new client waits for the
        service and then half a second more before its first request. A service that takes
        a repeated request as a no-op (``IDEMPOTENT_SERVICES``) is also called again every
        ``util.CALL_RESEND`` s while no answer comes, and the first answer counts."""
        if isinstance(srv_type, str):
            import importlib

            pkg, _, name = srv_type.split("/")
            srv_type = getattr(importlib.import_module(f"{pkg}.srv"), name)
        key = (service, srv_type)
        new = key not in self._clients
        if new:
            self._clients[key] = self.node.create_client(srv_type, service)
        cli = self._clients[key]
        self.wait_for(cli.service_is_ready, timeout, f"service {service}")
        if new:
            self.spin(SERVICE_SETTLE)
        req = request or srv_type.Request()
        if not service.endswith(IDEMPOTENT_SERVICES):
            fut = cli.call_async(req)
            self.wait_for(fut.done, timeout, f"response of {service}")
            return fut.result()
        pending = PendingCall(cli, lambda: req)
        try:
            self.wait_for(pending.poll, timeout, f"response of {service}")
        except AssertionError as e:
            raise AssertionError(f"{e}\n({pending.sends} requests sent to {service})") from None
        return pending.result()

    def set_parameters(self, node_fqn, **values):
        """Set parameters of another node (``initial__x=5`` sets ``initial.x``)."""
        from rcl_interfaces.msg import Parameter, ParameterValue
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter as P

        req = SetParameters.Request()
        for k, v in values.items():
            pv = P(k.replace("__", "."), value=v).to_parameter_msg()
            req.parameters.append(Parameter(name=pv.name, value=ParameterValue(**{
                f: getattr(pv.value, f) for f in pv.value.get_fields_and_field_types()})))
        res = self.call(f"{node_fqn}/set_parameters", SetParameters, req)
        bad = [r.reason for r in res.results if not r.successful]
        if bad:
            raise AssertionError(f"setting {values} on {node_fqn} failed: {bad}")
        return res


def make_executor(context, kind="events"):
    """rclpy's EventsExecutor (``kind="events"``: its C++ event queue costs a fraction of
    SingleThreadedExecutor's wait-set rebuild per callback), else SingleThreadedExecutor."""
    if kind == "events":
        try:
            from rclpy.experimental import EventsExecutor
        except ImportError:
            raise RuntimeError("executor 'events': rclpy.experimental.EventsExecutor is not available") from None
        # its constructor calls faulthandler.enable(), which needs a real file behind
        # sys.stderr: under pytest's capsys or in a notebook there is none
        try:
            sys.stderr.fileno()
        except (AttributeError, OSError, ValueError):
            err, sys.stderr = sys.stderr, sys.__stderr__
            try:
                return EventsExecutor(context=context)
            finally:
                sys.stderr = err
        return EventsExecutor(context=context)
    from rclpy.executors import SingleThreadedExecutor

    return SingleThreadedExecutor(context=context)


def _ros_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)

"""``vsim launch``, ``vsim sim``, ``vsim driver``: the scenario's nodes as processes in one
ROS domain (see vehicle_sim.tools.cli for the command line).

``vsim launch`` starts the simulator (paused), the scenario's driver, -- when the
scenario lists topics to record -- the recorder, and with ``--view`` the live Rerun view
(``vehicle_sim.tools.view``, which starts a viewer bound to 127.0.0.1), each as its own process in one ROS
domain; once the driver (and recorder) are subscribed it resumes the simulator. It ends
by itself when the simulator reaches the scenario's duration (simulation time), stopping
the other nodes. Ctrl-C and SIGTERM are forwarded to the simulator and the drivers; the
observers (recorder, view) are stopped once those have exited, so that the recording
holds what the simulator sent up to its stop; all are stopped cleanly (SIGINT, then
SIGKILL after ``--stop-timeout``).

Exit status: 0 when the run ended normally (duration reached, or stopped by Ctrl-C /
SIGTERM with every node exiting cleanly); 1 when a node died or failed (the message
names it and its exit code); 2 for usage and scenario errors; 4 with ``--strict-recording``
when the run ended normally but its recording lacks messages the simulator published
(the check at the end: ``check_recording``; without the option it is a warning).

A dead driver (``--on-driver-exit``): ``stop`` (the default) ends the run as any dead
node does (exit 1). ``safe`` keeps the simulator and the recorder going: the watchdog
applies the safe command once ``command_timeout`` of simulation time passes without a
command (recorded: diagnostics ``watchdog_active``), lockstep periods advance without an
answer, and the run ends at its duration; the death is reported, the exit status is 0
when everything else ended normally.

Recorder hook: the launcher runs ``python -m vehicle_sim.ros.recorder --scenario FILE
--namespace NS --topics a,b,... [--output PATH]`` (or the argv returned by
``vehicle_sim.ros.recorder.launch_argv(scenario, namespace, topics, output)``). The
recorder must stop and close its file on SIGINT and SIGTERM, exiting 0.
"""

from __future__ import annotations

import importlib.util
import os
import signal
import sys
import time

from ..config import scenario as S
from .launch_node import SIGNAMES, Node
from .launch_node import describe_exit as _describe_exit


#: nodes that only watch the run: stopped after the others have exited (Launcher.stop_all)
OBSERVERS = ("recorder", "view")
#: s a node has to exit after its second signal (its teardown is bounded by 5 s,
#: ros/util.TEARDOWN_TIMEOUT), before SIGKILL
FORCE_GRACE = 8.0

#: exit status of a run that ended normally with an incomplete recording (--strict-recording)
EXIT_INCOMPLETE_RECORDING = 4

#: lockstep_timeout (wall s) once the driver is gone under --on-driver-exit safe: the
#: periods advance with the command in force (the safe one after command_timeout)
LOCKSTEP_TIMEOUT_WITHOUT_DRIVER = 0.001
#: exit_ack_timeout (wall s) once the driver is gone in lockstep or fast: its readers never
#: acknowledge, so the simulator's exit wait for them (automatic: 10 s) would always run
#: out; the recorder, which the wait is for, is checked after the run (check_recording)
EXIT_ACK_TIMEOUT_WITHOUT_DRIVER = 2.0


class Launcher:
    def __init__(self, args, out=sys.stdout):
        self.args = args
        self.out = out
        self.nodes: list[Node] = []
        self._signal = None
        self.env = dict(os.environ)
        self.env["PYTHONUNBUFFERED"] = "1"
        self._domain = None
        self.on_exit = {}               # node name -> "stop" | "safe" (--on-driver-exit)
        self.gone: list[Node] = []      # nodes that died and the run went on without
        self.mode, self.ns = None, None

    def say(self, msg):
        self.out.write(f"vsim: {msg}\n")
        self.out.flush()

    # ---- environment
    def setup_domain(self):
        a = self.args
        if getattr(a, "isolated", False):
            from ..testing import ISOLATION, allocate_domain_id

            self._domain = allocate_domain_id()
            self.env.update(ISOLATION)
            self.env.pop("ROS_LOCALHOST_ONLY", None)
            self.env["ROS_DOMAIN_ID"] = str(self._domain)
        if getattr(a, "domain_id", None) is not None:
            self.env["ROS_DOMAIN_ID"] = str(a.domain_id)
        os.environ.update({k: v for k, v in self.env.items()
                           if k.startswith(("ROS_", "FASTDDS_", "RMW_"))})

    def start(self, name, argv):
        n = Node(name, argv, self.env, None if self.args.quiet else self.out, self.args.log_dir)
        self.nodes.append(n)
        self.say(f"started {name} (pid {n.popen.pid}): {' '.join(argv[1:])}")
        return n

    # ---- signals
    def _on_signal(self, sig, frame):
        """The first signal is forwarded to every node but the observers: they stop once the
        others have exited (``stop_all``). A second one is forwarded again to the nodes
        still stopping: the simulator then exits without waiting for its readers."""
        if self._signal is not None:
            for n in self.nodes:
                if n.sent and n.poll() is None:
                    n.force()
            return
        self._signal = sig
        for n in self.nodes:
            if n.name not in OBSERVERS:
                n.signal(sig)

    def install_signals(self):
        signal.signal(signal.SIGINT, self._on_signal)
        signal.signal(signal.SIGTERM, self._on_signal)

    # ---- stop
    def stop_all(self, sig=signal.SIGINT):
        """Stop every node with ``sig``: first the simulator and the drivers, then, once they
        have exited, the observers (``OBSERVERS``), so that a recorder takes everything the
        simulator sent up to its stop, its exit wait for its readers included. A node still
        running ``--stop-timeout`` s later gets the signal again (the simulator: exit without
        waiting for its readers), and SIGKILL ``FORCE_GRACE`` s after that. (A node signalled
        already, by ``_on_signal``, is not signalled twice.)"""
        first = [n for n in self.nodes if n.name not in OBSERVERS]
        last = [n for n in self.nodes if n.name in OBSERVERS]
        for wave in (first, last):
            for n in wave:
                n.signal(sig)
            deadline = time.monotonic() + self.args.stop_timeout
            for n in wave:
                if n.wait(max(0.1, deadline - time.monotonic())) is not None:
                    continue
                self.say(f"{n.name} did not stop within {self.args.stop_timeout:g} s: "
                         f"{SIGNAMES.get(sig, sig)} again")
                n.force()
                if n.wait(FORCE_GRACE) is None:
                    self.say(f"{n.name} did not stop {FORCE_GRACE:g} s after that: SIGKILL")
                    n.signal(signal.SIGKILL)
                    n.wait(5.0)
        for n in self.nodes:
            n.finish()

    def _hurry_exit(self, ros):
        """A node died: the simulator's exit wait for its readers (automatic: 10 s in
        lockstep and fast) would wait for the dead one to the end; shorten it first."""
        sim = self._node("sim")
        if sim is None or sim.poll() is not None or ros is None or self.mode == "realtime":
            return
        ros.set_parameters(f"{self.ns}/sim", {"exit_ack_timeout": EXIT_ACK_TIMEOUT_WITHOUT_DRIVER}, 2.0,
                           lambda: self._signal is None)

    def _report_unacknowledged(self, sim):
        """Repeat the simulator's report of topics whose readers did not acknowledge every
        message (ros/sim_loops.py: the exit wait), when there is a recorder (the nodes are
        stopped and their output read: stop_all)."""
        late = set((sim.summary or {}).get("unacknowledged_topics") or ())
        if late and self._recorder() is not None:
            dead = (f"; node{'s' if len(self.gone) > 1 else ''} {', '.join(repr(n.name) for n in self.gone)} died "
                    f"during the run and never acknowledged" if self.gone else "")
            self.say(f"WARNING: the simulator's readers of {', '.join(sorted(late))} did not acknowledge "
                     f"every message in time: the recording may lack messages on "
                     f"{', '.join(sorted(late))} (a stalled or dead subscriber{dead}; see the simulator's log "
                     f"and the recording check below)")

    def check_recording(self, rates=None, topics=()):
        """Say whether the recorder's file holds every message the simulator published on
        each recorded state stream (vehicle_sim.sim.streams), and if not what is missing.
        ``rates``: the scenario's RunRates, for a file without the simulator's parameters
        (a recorder stopped before it had fetched them); ``topics``: the recorded ones (a
        file without any message of a topic has no record of it either). Returns True
        (complete), False (messages missing) or None (nothing to check, or the check
        failed: said)."""
        rec = self._recorder()
        path = rec.recorded if rec is not None else None
        if not path or not os.path.exists(path):
            return None
        from .bag import stream_info

        try:
            d = stream_info(path, fallback=rates, topics=topics)
        except Exception as e:  # noqa: BLE001 - the run is over; report, do not fail on the check
            self.say(f"could not check the recording {path}: {type(e).__name__}: {e}")
            return None
        if d["rates"] is None or not d["streams"]:
            return None
        sim = self._node("sim")
        summary = (sim.summary if sim is not None else None) or {}
        if summary.get("publishes") == 0 and not any(x["recorded"] for x in d["streams"]):
            # stopped (Ctrl-C) before its first state: there was nothing to record
            self.say(f"recording {path}: no messages; the simulator published none before it stopped")
            return True
        # the recorder was subscribed before the simulation started and is stopped after the
        # simulator (stop_all): each stream holds the whole run, to its duration or, stopped
        # by a signal, to the simulator's last instant (its summary's sim_time)
        problems = [x["summary"] for x in d["streams"] if not x["complete"]]
        if self._signal is None:
            end = d["rates"]["duration"]
            short = [x for x in d["streams"] if x["complete"] and not x["whole_run"]]
        else:
            end = summary.get("sim_time")
            r = d["rates"]
            period = round(r["physics_rate"] / r["publish_rate"]) / r["physics_rate"]
            short = [x for x in d["streams"] if end is not None and x["complete"]
                     and (x["first_s"] > 0.0 or x["last_s"] < end - period - 1e-9)]
        if end:
            problems += [f"{x['name']}: {x['first_s']:.3f} to {x['last_s']:.3f} s of a run from 0 to {end:g} s"
                         for x in short]
        if not problems:
            unchecked = (" (its end not checked: the simulator left no summary)"
                         if self._signal is not None and end is None else "")
            self.say(f"recording {path}: every message the simulator published on its {len(d['streams'])} "
                     f"state streams{unchecked}")
            return True
        note = " (the file has no simulator parameters: the scenario's rates were used)" \
            if d["rates_from"] == "fallback" else ""
        self.say(f"WARNING: the recording {path} lacks messages the simulator published{note}: "
                 + "; ".join(problems))
        return False

    def _node(self, name):
        """The node started as ``name`` (living or not), or None."""
        return next((n for n in self.nodes if n.name == name), None)

    def _recorder(self):
        return self._node("recorder")

    def supervise(self, main_node, ros=None, duration=None):
        """Wait until ``main_node`` (the simulator) exits or another node dies or a signal
        arrives; stop everything; return the exit status. With ``ros`` watching /clock,
        print the simulation time every ``--progress`` s of wall time."""
        failed = None
        every = getattr(self.args, "progress", 0.0) or 0.0
        next_report = time.monotonic() + every
        last = None                     # (simulation time, wall time) at the last report
        while True:
            if self._signal is not None:
                break
            rc = main_node.poll()
            if rc is not None:
                if rc != 0:
                    failed = (main_node, rc)
                break
            for n in self.nodes:
                if n is not main_node and n not in self.gone and n.poll() is not None:
                    if self.on_exit.get(n.name) == "safe" and ros is not None and self._go_on_safe(n, ros):
                        continue
                    failed = (n, n.poll())
                    break
            if failed:
                self.say(f"node '{failed[0].name}' died: {_describe_exit(failed[1])}; stopping the other nodes")
                break
            if ros is None:
                time.sleep(0.05)
                continue
            ros.spin(0.05)
            now = time.monotonic()
            if last is None and ros.sim_time is not None:
                last = (ros.sim_time, now)
                next_report = now + every
            elif every > 0.0 and now >= next_report and ros.sim_time is not None:
                if ros.sim_time > last[0]:
                    of = f" of {duration:.1f}" if duration else ""
                    if duration and ros.sim_time >= duration - 1e-6:
                        rate = "the duration is reached"       # it stopped within the interval
                    else:
                        rate = f"{(ros.sim_time - last[0]) / max(now - last[1], 1e-9):.1f} x real time"
                    self.say(f"simulation time {ros.sim_time:.1f}{of} s, {rate}")
                    last = (ros.sim_time, now)
                next_report = now + every
        # (ros stays open while the nodes stop: ros/graph.close_all closes it at the end)
        if self._signal is not None:
            self.say(f"{SIGNAMES.get(self._signal, self._signal)} received: stopping all nodes")
            self.stop_all(self._signal)      # (forwarded by _on_signal to all but the observers)
        else:
            if failed:
                self._hurry_exit(ros)
            self.stop_all(signal.SIGINT)
        codes = {n.name: n.poll() for n in self.nodes}
        self._report_unacknowledged(main_node)
        if failed:
            n, rc = failed
            tail = "".join(n.lines[-10:])
            self.say(f"FAILED: node '{n.name}' {_describe_exit(rc)}" + (f"; its last output:\n{tail}" if tail else ""))
            others = ", ".join(f"{k}: {_describe_exit(v)}" for k, v in codes.items() if k != n.name)
            if others:
                self.say(f"other nodes stopped: {others}")
            return 1
        bad = {k: v for k, v in codes.items() if v not in (0, None, -signal.SIGINT, -signal.SIGTERM)
               and k not in {n.name for n in self.gone}}
        for n in self.gone:
            self.say(f"node '{n.name}' had died ({_describe_exit(n.poll())}); the run went on without it "
                     f"on the safe command (--on-driver-exit safe)")
        if bad:
            self.say("FAILED: " + ", ".join(f"node '{k}' {_describe_exit(v)}" for k, v in bad.items()))
            return 1
        self.say("done: " + ", ".join(f"{k} {_describe_exit(v)}" for k, v in codes.items()))
        return 0

    def _go_on_safe(self, n, ros):
        """``n`` (the driver) died under ``--on-driver-exit safe``: keep the simulator (and
        recorder) running, the watchdog's safe command in force once ``command_timeout``
        passes; in lockstep the periods advance without an answer (lockstep_timeout), in
        realtime/fast a simulator still waiting for its first command starts. False if the
        simulator could not be told (then the run stops as for ``stop``)."""
        self.say(f"node '{n.name}' died: {_describe_exit(n.poll())}; the simulation goes on with the safe "
                 f"command after command_timeout (--on-driver-exit safe)")
        alive = lambda: self._signal is None  # noqa: E731
        values = {"wait_for_command": False}
        if self.mode == "lockstep":
            values["lockstep_timeout"] = LOCKSTEP_TIMEOUT_WITHOUT_DRIVER
        if self.mode != "realtime":
            values["exit_ack_timeout"] = EXIT_ACK_TIMEOUT_WITHOUT_DRIVER
        refused = ros.set_parameters(f"{self.ns}/sim", values, 10.0, alive)
        if refused is None or refused:
            self.say(f"could not set {values} on {self.ns}/sim ({refused or 'no answer'}): stopping")
            return False
        self.gone.append(n)
        return True

    def close(self):
        if self._domain is not None:
            from ..testing import release_domain_id

            release_domain_id(self._domain)


def _sim_argv(sc_path, ns, args, paused):
    argv = [sys.executable, "-m", "vehicle_sim.ros.sim_node", "--ros-args", "-r", f"__ns:={ns}", "-r", "__node:=sim"]
    if sc_path:
        argv += ["-p", f"scenario:={sc_path}"]
    if getattr(args, "vehicle", None):
        argv += ["-p", f"vehicle:={args.vehicle}"]
    if args.mode:
        argv += ["-p", f"mode:={args.mode}"]
    if args.duration is not None:
        argv += ["-p", f"duration:={float(args.duration)}"]
    if paused:
        argv += ["-p", "start_paused:=true"]
    for p in args.param or []:
        argv += ["-p", p]
    if getattr(args, "params_file", None):
        argv += ["--params-file", os.path.abspath(args.params_file)]
    return argv


def _driver_argv(sc_path, ns, args):
    argv = [sys.executable, "-m", "driver_nodes.driver_node", "--ros-args", "-r", f"__ns:={ns}",
            "-r", "__node:=driver", "-p", f"scenario:={sc_path}"]
    for p in getattr(args, "driver_param", None) or []:
        argv += ["-p", p]
    return argv


def _composed_argv(sim_argv, driver_argv, ns):
    """The simulator with the driver as a component of its process (ros/container.py):
    each keeps its own ROS arguments."""
    from ..ros.container import command_line

    return command_line(ns, sim_argv[3:], [("driver_nodes.driver_node:DriverNode", driver_argv[3:])])


def recorder_available():
    try:
        return importlib.util.find_spec("vehicle_sim.ros.recorder") is not None
    except (ImportError, ValueError):
        return False


def _recorder_argv(sc, ns, topics, output):
    import importlib

    mod = importlib.import_module("vehicle_sim.ros.recorder")
    if hasattr(mod, "launch_argv"):
        return list(mod.launch_argv(sc, ns, topics, output))
    argv = [sys.executable, "-m", "vehicle_sim.ros.recorder", "--scenario", sc.path, "--namespace", ns,
            "--topics", ",".join(topics)]
    if output:
        argv += ["--output", output]
    return argv


def _view_argv(sc, ns, args):
    """``vsim view`` for the launcher's --view (it starts the viewer, bound to 127.0.0.1)."""
    argv = [sys.executable, "-m", "vehicle_sim.tools.view", "--namespace", ns, "--scenario", sc.path,
            "--rate", str(args.view_rate)]
    if getattr(args, "view_connect", None):
        return argv + ["--connect", args.view_connect]
    argv += ["--port", str(args.view_port)]
    if getattr(args, "view_save", None):
        argv += ["--save", os.path.abspath(args.view_save)]
    return argv


def _resolve_topic(ns, t):
    return t if t.startswith("/") else f"{ns}/{t}"


def slow_start_notice(L):
    """What the launcher says while the simulator has not come up after 5 s."""
    return lambda: L.say("waiting for the simulator's services (its first run on a machine compiles the "
                         "core: a minute or two)")


def _start_needs(ns, with_driver, wait_for, rec_topics):
    """What must be connected before the simulation starts, as (topic, node name part,
    "sub" | "pub") lists: the driver's, --wait-for's, the recorder's subscriptions (it
    subscribes as publishers appear; /tf_static is transient local, nothing to wait for)."""
    needs = [(f"{ns}/odom", "driver", "sub"), (f"{ns}/command", "driver", "pub")] if with_driver else []
    waits = []
    for w in wait_for or []:
        topic, _, who = w.partition("@")
        waits.append((_resolve_topic(ns, topic), who, "sub"))
    rec = [(_resolve_topic(ns, t), "recorder", "sub") for t in rec_topics if _resolve_topic(ns, t) != "/tf_static"]
    return needs, waits, rec


def _match_counts(ns, items):
    """'topic:n,...': how many peers each endpoint of the simulator must have matched: the
    subscribers of a topic it publishes, the publishers of a topic it subscribes (command)."""
    from ..sim.topics import SUBSCRIBED_KEYS, topic_name

    inputs = {topic_name(k, ns) for k in SUBSCRIBED_KEYS}
    counts = {}
    for topic, who, kind in items:
        if (kind == "pub") == (topic in inputs):
            counts.setdefault(topic, set()).add(who)
    return ",".join(f"{t}:{len(w)}" for t, w in counts.items())


def cmd_launch(args):
    from ..config import fleet

    try:
        if fleet.is_fleet(args.scenario):             # several vehicles: tools.launch_fleet
            from .launch_fleet import cmd_launch_fleet

            return cmd_launch_fleet(args)
    except S.ScenarioError:
        pass                                          # reported by S.load below
    try:
        sc = S.load(args.scenario)
    except S.ScenarioError as e:
        print(f"vsim: {e}", file=sys.stderr)
        return 2
    L = Launcher(args)
    ns = args.namespace or sc.namespace
    mode = args.mode or sc.mode
    with_driver = sc.has_driver and not args.no_driver
    topics = list(sc.record_topics)
    with_recorder = bool(topics) and not args.no_record and recorder_available()
    if topics and not args.no_record and not with_recorder:
        L.say("scenario lists topics to record but vehicle_sim.recorder is not installed: not recording")
    L.mode, L.ns = mode, ns
    compose = getattr(args, "compose", False)
    if compose and not with_driver:
        print(f"vsim launch: --compose: {'--no-driver' if args.no_driver else 'the scenario has no driver'}: "
              f"nothing to run in the simulator's process", file=sys.stderr)
        return 2
    if compose and getattr(args, "on_driver_exit", "stop") == "safe":
        print("vsim launch: --on-driver-exit safe: with --compose the driver runs in the simulator's process "
              "and cannot exit alone", file=sys.stderr)
        return 2
    if with_driver and not compose:
        L.on_exit["driver"] = getattr(args, "on_driver_exit", "stop") or "stop"
    L.setup_domain()
    L.install_signals()
    L.say(f"scenario {sc.name} ({sc.path}): mode {mode}, duration "
          f"{args.duration if args.duration is not None else sc.duration} s, namespace {ns}, "
          f"ROS_DOMAIN_ID={L.env.get('ROS_DOMAIN_ID', '0')}")
    ros = None
    try:
        extra = []
        if with_driver and mode != "lockstep":
            extra = ["wait_for_command:=true"]
        args.param = (args.param or []) + extra
        # a physics failure ends the run (exit code 3, reported) instead of pausing forever
        args.param = ["on_model_error:=exit"] + args.param
        needs, waits, rec_needs = _start_needs(ns, with_driver, args.wait_for, topics if with_recorder else [])
        with_view = getattr(args, "view", False)
        if with_view:                           # the view sees the run from its start
            needs += [(f"{ns}/odom", "vsim_view", "sub")]
        # the resume takes effect once the simulator's own endpoints have matched what is waited
        # for here in the graph (seen in the graph is not yet matched: ros/sim_resume.py)
        gate = _match_counts(ns, needs + waits + rec_needs)
        if gate:
            args.param = [f"resume_when_matched:='{gate}'"] + args.param
        if compose:
            sim = L.start("sim", _composed_argv(_sim_argv(sc.path, ns, args, paused=True),
                                                _driver_argv(sc.path, ns, args), ns))
        else:
            sim = L.start("sim", _sim_argv(sc.path, ns, args, paused=True))
        if with_driver and not compose:
            L.start("driver", _driver_argv(sc.path, ns, args))
        if with_recorder:
            L.start("recorder", _recorder_argv(sc, ns, [_resolve_topic(ns, t) for t in topics],
                                               args.output or sc.record_output))
        if with_view:
            L.start("view", _view_argv(sc, ns, args))
        from ..ros.graph import LaunchGraph

        ros = LaunchGraph()
        alive = lambda: L._signal is None and all(n.poll() is None for n in L.nodes)  # noqa: E731

        def connected(items):
            return lambda: all(ros.has_endpoint(t, who, kind) for t, who, kind in items)
        ok = ros.wait(connected(needs + waits), args.connect_timeout, alive)
        if ok and rec_needs and not ros.wait(connected(rec_needs), args.recorder_timeout, alive):
            missing = [t for t, who, kind in rec_needs if not ros.has_endpoint(t, who, kind)]
            if alive():
                L.say(f"the recorder has not subscribed to {', '.join(missing)} within "
                      f"{args.recorder_timeout:g} s: starting anyway")
        if not ok:
            if alive():
                missing = [f"{t} ({who or 'any node'} {'subscription' if kind == 'sub' else 'publisher'})"
                           for t, who, kind in needs + waits if not ros.has_endpoint(t, who, kind)]
                L.say(f"the nodes did not connect within {args.connect_timeout:g} s; missing: {', '.join(missing)}")
                L.stop_all()
                return 1
        else:
            res = ros.trigger(f"{ns}/sim/resume", getattr(args, "start_timeout", 600.0), alive,
                              on_slow=slow_start_notice(L))
            if res is None and alive():
                L.say(f"could not call {ns}/sim/resume")
                L.stop_all()
                return 1
            if res is not None:
                L.say("all nodes connected: simulation running"
                      + (f" ({res.message})" if "once matched" in res.message else ""))
                if args.progress:
                    ros.watch_clock()
        duration = args.duration if args.duration is not None else sc.duration
        code = L.supervise(sim, ros, duration)
        from ..sim.streams import RunRates

        complete = L.check_recording(RunRates(sc.physics_rate, sc.publish_rate, sc.control_rate, mode == "lockstep",
                                              duration), [_resolve_topic(ns, t) for t in topics] if with_recorder else ())
        if code == 0 and complete is False and getattr(args, "strict_recording", False):
            L.say(f"FAILED: the recording lacks messages (--strict-recording): exit code {EXIT_INCOMPLETE_RECORDING}")
            return EXIT_INCOMPLETE_RECORDING
        return code
    finally:
        L.close()


def cmd_sim(args):
    sc_path = None
    if args.scenario:
        try:
            sc_path = S.load(args.scenario).path
        except S.ScenarioError as e:
            print(f"vsim: {e}", file=sys.stderr)
            return 2
    L = Launcher(args)
    L.setup_domain()
    L.install_signals()
    ns = args.namespace or (S.load(sc_path).namespace if sc_path else "/vehicle")
    argv = _sim_argv(sc_path, ns, args, paused=args.paused)
    if getattr(args, "component", None):          # controllers in its process (ros/container.py)
        from ..ros.container import command_line

        argv = command_line(ns, argv[3:], [(spec, []) for spec in args.component])
    sim = L.start("sim", argv)
    try:
        return L.supervise(sim)
    finally:
        L.close()


def cmd_driver(args):
    try:
        sc = S.load(args.scenario)
    except S.ScenarioError as e:
        print(f"vsim: {e}", file=sys.stderr)
        return 2
    if not sc.has_driver:
        print(f"vsim: {sc.path}: the scenario has no driver", file=sys.stderr)
        return 2
    L = Launcher(args)
    L.setup_domain()
    L.install_signals()
    drv = L.start("driver", _driver_argv(sc.path, args.namespace or sc.namespace, args))
    try:
        return L.supervise(drv)
    finally:
        L.close()

"""The simulator node: a simulation session (``vehicle_sim.sim.session.Session`` around
``vehicle_sim.simulator.Simulator``) on ROS 2.

    python -m vehicle_sim.sim_node --ros-args -r __ns:=/vehicle -p scenario:=scenarios/step_steer.yaml
    python -m vehicle_sim.sim_node --ros-args --params-file sim.yaml -p mode:=lockstep
    vsim sim scenarios/step_steer.yaml --mode lockstep      # the same through the launcher

Parameters (``--ros-args -p name:=value`` and ``--params-file`` override the scenario file,
which overrides the defaults): see ``PARAMETERS`` below and docs/ros_api.md. An override
naming no parameter is a configuration error (ros/param_overrides.py).

Modes
-----
``realtime``  physics steps against the wall clock with absolute deadlines (step k is due
              at ``t0 + k dt / real_time_factor``); a late wake-up runs all due steps at
              once (catch up). Measures the realised real-time factor and late ticks (a
              physics step executed more than one physics period after its deadline).
``fast``      as fast as the CPU allows; commands are taken between publish periods.
``lockstep``  deterministic: at each control period t_k the node publishes the state
              and advances one control period only once a DriverCommand stamped exactly
              t_k has arrived (or ``~/step`` is called). Runs with the same scenario and a
              deterministic controller reproduce bit for bit.

In every mode all stamps are simulation time (t = steps x dt, integer nanoseconds) and
``/clock`` is published at the publish rate (in lockstep at every control period):
consumers set ``use_sim_time:=true``.

One thread: the physics loop owns the process and services ROS callbacks (commands,
services, parameters) between physics steps through a single executor (the C++
EventsExecutor when available, else SingleThreadedExecutor). Each outgoing message is
serialized once (``vehicle_sim.bag.cdr``), published as bytes, and handed to in-process taps.

The session holds the instants, the command rules, the watchdog and the counters; this
node adds ROS (parameters ``sim_params``, publishers ``sim_publish``, diagnostics
``sim_diagnostics``) and the pacing loops (``sim_loops``).
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import sys
import time

from . import util as rosutil
from ..config import scenario as scenario_mod
from ..sim import outputs as O
from .sim_diagnostics import Diagnostics, summary
from .sim_layouts import probe_values, state_layouts  # noqa: F401  (the layouts, for users and tests)
from .sim_loops import PacingLoops
from .sim_params import (KEEP_GEAR, PARAMETERS, ConfigurationError, check_update, configure,  # noqa: F401
                         help_text, initial, safe_command, session_config)
from .sim_publish import Publishers

JOINT_NAMES = O.JOINT_NAMES
NS_PER_S = 1_000_000_000
# The physics (numpy, numba, scipy: about 1 s) is imported in SimNode.__init__, after the
# node has joined the ROS graph, as before: discovery proceeds while it loads.


class _Events:
    """The session's reports (``vehicle_sim.sim.session.SessionEvents``), as the node's
    log lines (and diagnostics after a model error)."""

    def __init__(self, sim):
        self.sim = sim

    def command_rejected(self, s, e):
        self.sim.log.warning(f"rejected command from {self.sim.cmd_topic}: {e} (rejections: "
                             f"{dict(s.counters.rejected_by_field)})", throttle_duration_sec=1.0)

    def zero_stamp(self, s):
        self.sim.log.warning(f"commands on {self.sim.cmd_topic} are stamped 0 (unset): in lockstep a command "
                             f"answers the period t_k only when stamped t_k, the stamp of the odom it answers; "
                             f"these are stale (counted, not applied; once 0 is more than command_max_age behind, "
                             f"rejected). This warning is given once.")

    def watchdog_engaged(self, s, safe, error):
        if error is not None:
            self.sim.log.error(f"safe command invalid: {error}")
        self.sim.log.warning(f"no valid command on {self.sim.cmd_topic} for {s.command_age_ns / NS_PER_S:.3f} s "
                             f"(timeout {s.command_timeout_ns / NS_PER_S:g} s): safe command applied "
                             f"(throttle {safe.throttle:g}, brake {safe.brake:g}, clutch {safe.clutch:g})",
                             throttle_duration_sec=1.0)

    def watchdog_released(self, s):
        self.sim.log.info(f"command received again at t={s.t_ns / NS_PER_S:.3f} s: watchdog released")

    def duration_reached(self, s):
        self.sim.log.info(f"duration {s.duration_ns / NS_PER_S:g} s of simulation time reached")

    def model_error(self, s, e):
        self.sim.log.error(f"physics failed at t={s.t_ns / NS_PER_S:.6f} s: {e}")
        self.sim.diagnostics.publish()
        if s.on_model_error == "pause":
            self.sim.log.error("simulation paused; call ~/reset to start again")


class SimNode(PacingLoops):
    """The simulator node. ``SimNode(context=ctx, args=[...])`` then ``run()``."""

    def __init__(self, context=None, args=None, node_name="sim", namespace=None, *, scenario=None,
                 parameter_overrides=None, executor=None, services=True, check_overrides=True):
        """``scenario``, ``parameter_overrides`` (name -> value), ``executor``,
        ``services=False`` and ``check_overrides=False``: for a vehicle of a fleet
        (``ros.fleet_node``), which shares the executor and has the fleet's services instead
        of its own (and whose process's overrides are partly the fleet node's)."""
        import rclpy

        self.context = context if context is not None else rclpy.get_default_context()
        kw = {"context": self.context, "cli_args": args}
        if namespace is not None:
            kw["namespace"] = namespace
        if parameter_overrides:
            from rclpy.parameter import Parameter

            kw["parameter_overrides"] = [Parameter(k, value=v) for k, v in parameter_overrides.items()]
        self.node = rclpy.create_node(node_name, **kw)
        self.log = self.node.get_logger()
        self.taps = []                 # callables (topic, type_name, data, stamp_ns)
        self._services = services
        self.reset_all = None          # a fleet resets all its vehicles together (one clock)
        self.cfg = cfg = configure(self._declare, self.node.get_namespace(), scenario)
        if check_overrides:
            from . import param_overrides

            param_overrides.check(self.node, ConfigurationError, "python -m vehicle_sim.sim_node --help lists "
                                  "the simulator's parameters", args)
        self.p, self.scenario = cfg.p, cfg.scenario
        self.mode, self.ns = cfg.mode, cfg.ns
        self.real_time_factor = cfg.real_time_factor
        self.node.add_on_set_parameters_callback(self._on_set_parameters)
        self._make_simulator()
        self.frames = O.frames(cfg.frame_prefix)
        noise = None
        if cfg.noise is not None:
            from ..sim.noise import Noise

            noise = Noise(cfg.noise, self.sim.dt)
        self.publishers = Publishers(self.node, cfg.ns, self.frames, cfg.qos_depth, bool(self.p["publish_tf"]),
                                     self.taps, self.log, noise, bool(self.p["publish_clock"]))
        self._make_inputs()
        self._make_resume_gate()
        self.robot_description = None
        if self.p["robot_description_topic"]:
            from .robot_description import RobotDescription

            self.robot_description = RobotDescription(self.node, self.sim.vehicle, cfg.frame_prefix,
                                                      self.p["robot_description_topic"])
        self._make_executor(executor)
        from ..sim.session import Session

        try:
            self.session = Session(self.sim, session_config(cfg), initial(self.p),
                                   publish=lambda full: self.publishers.publish_state(self.session, full),
                                   events=_Events(self))
        except (self.CommandError, self.ModelError) as e:
            raise ConfigurationError(f"initial state: {e}") from None
        self.command_interface = None
        if cfg.interface is not None:           # ackermann | twist: the low-level controller
            from .command_interfaces import CommandInterface

            self.command_interface = CommandInterface(self.node, self.session, cfg.interface, cfg.ns,
                                                      self.cmd_topic, cfg.mode == "lockstep", self.log,
                                                      depth=cfg.qos_depth)
            self.cmd_topic = self.command_interface.topic
        self._setup_odom_fast()
        self.diagnostics = Diagnostics(self)
        self.foxglove = None
        if self.p["foxglove"]:
            from . import foxglove_bridge

            try:
                self.foxglove = foxglove_bridge.start(self)
            except (ValueError, RuntimeError, OSError) as e:
                raise ConfigurationError(f"Foxglove server: {e}") from None
        self.init_pacing()

    # ================================================================== configuration
    def _declare(self, name, default):
        from rcl_interfaces.msg import ParameterDescriptor

        desc = ParameterDescriptor(description=PARAMETERS.get(name, ("", ""))[1], dynamic_typing=True)
        return self.node.declare_parameter(name, default, desc).value

    def _on_set_parameters(self, params):
        from rcl_interfaces.msg import SetParametersResult

        reason = check_update(params)
        if reason is not None:
            return SetParametersResult(successful=False, reason=reason)
        for prm in params:
            self.p[prm.name] = prm.value
            if prm.name == "command_timeout":
                self.session.command_timeout_ns = int(round(float(prm.value) * NS_PER_S))
            elif prm.name == "command_max_age":
                self.session.command_max_age_ns = int(round(float(prm.value) * NS_PER_S))
            elif prm.name == "duration":
                self.session.duration_ns = int(round(float(prm.value) * NS_PER_S))
            elif prm.name == "lockstep_timeout":
                self.cfg.lockstep_timeout = float(prm.value)
            elif prm.name == "real_time_factor":
                self.real_time_factor = float(prm.value)
                self._rebase = True
            elif prm.name.startswith("safe_command."):
                self.session.safe = safe_command(self.p)
        return SetParametersResult(successful=True)

    def _make_simulator(self):
        from ..config import vehicle as C
        from ..sim.simulator import Command, CommandError, Simulator

        self.Command, self.CommandError = Command, CommandError
        vehicle = self.p["vehicle"]
        try:
            path = scenario_mod.resolve_vehicle(vehicle, os.getcwd(), "vehicle")
        except scenario_mod.ScenarioError as e:          # the parameters' error form (sim_params.py)
            raise ConfigurationError(f"parameter 'vehicle' = {vehicle!r}: {getattr(e, 'why', e)}") from None
        dt = int(round(NS_PER_S / self.cfg.physics_rate)) / NS_PER_S
        from ..core.model import ModelError

        self.ModelError = ModelError
        try:
            self.sim = Simulator(path, terrain=self.cfg.terrain, dt=dt, integrator=self.cfg.integrator)
        except C.ConfigError as e:
            raise ConfigurationError(str(e)) from None
        except ModelError as e:
            raise ConfigurationError(f"vehicle {path}: {e}") from None
        self.vehicle_name = self.sim.vehicle.name

    def _setup_odom_fast(self):
        """Odometry from the state vector when only odom and /clock are subscribed (checked
        bit for bit against Simulator.outputs() at start-up; see StateValues)."""
        same = False
        try:
            same = self.session.outputs.enable_odom_fast_path()
        except Exception as e:  # noqa: BLE001 - the fast path is an optimisation only
            self.log.warning(f"odometry fast path disabled: {e}")
        finally:
            self.session.reset()          # back to the initial state
        if not same:
            self.log.warning("odometry fast path differs from Simulator.outputs(): disabled")

    # ================================================================== ROS inputs
    def _make_inputs(self):
        from geometry_msgs.msg import PoseWithCovarianceStamped
        from rclpy.event_handler import SubscriptionEventCallbacks
        from std_srvs.srv import Trigger

        from vehicle_sim_msgs.msg import DriverCommand

        from ..sim.topics import TOPICS, topic_name

        node, ns, qos = self.node, self.cfg.ns, self.publishers.qos
        events = SubscriptionEventCallbacks(incompatible_qos=self._on_incompatible_qos)
        self.cmd_topic = topic_name("command", ns)
        self.cmd_sub = None
        if self.cfg.interface is None:          # pedals; else command_interfaces publishes on it
            # serialized, read without a message object when the reader matches rclpy
            from .serialization import command_reader

            self._read_command = command_reader()
            raw = self._read_command is not None
            self.cmd_sub = node.create_subscription(DriverCommand, self.cmd_topic,
                                                    self._on_command_raw if raw else self._on_command,
                                                    qos[TOPICS["command"].qos], event_callbacks=events, raw=raw)
        node.create_subscription(PoseWithCovarianceStamped, topic_name("initialpose", ns), self._on_initialpose,
                                 qos[TOPICS["initialpose"].qos])
        base = f"{ns}/{node.get_name()}"
        self.service_names = {}
        services = (("reset", self._srv_reset), ("pause", self._srv_pause), ("resume", self._srv_resume),
                    ("step", self._srv_step))
        for name, cb in services if self._services else ():
            node.create_service(Trigger, f"{base}/{name}", cb)
            self.service_names[name] = f"{base}/{name}"

    def _make_resume_gate(self):
        from .sim_resume import ResumeGate, ResumeGateError, parse

        try:
            counts = parse(self.p["resume_when_matched"])
        except ResumeGateError as e:
            raise ConfigurationError(str(e)) from None
        pubs = {name: self.publishers.pub[k] for k, (name, _, _) in self.publishers.topics.items()}
        self.resume_gate = ResumeGate(counts, pubs, {self.cmd_topic: self.cmd_sub}, self.log)

    def _make_executor(self, shared=None):
        self.executor = shared
        if shared is not None:
            shared.add_node(self.node)
            return
        if self.p["executor"] == "events":
            try:
                from rclpy.experimental import EventsExecutor

                self.executor = EventsExecutor(context=self.context)
            except Exception as e:  # noqa: BLE001 - fall back to the portable executor
                self.log.warning(f"EventsExecutor unavailable ({e}); using SingleThreadedExecutor")
        if self.executor is None:
            from rclpy.executors import SingleThreadedExecutor

            self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _on_incompatible_qos(self, event):
        self.log.warning(f"{self.cmd_topic}: a publisher with incompatible QoS was found "
                         f"(policy {event.last_policy_kind}); this node requests RELIABLE, VOLATILE",
                         throttle_duration_sec=5.0)

    def _on_command(self, msg):
        stamp = msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec
        self.session.receive(self.Command(msg.throttle, msg.brake, msg.clutch, msg.gear, msg.steering_wheel_angle),
                             stamp)

    def _on_command_raw(self, data):
        try:
            stamp, thr, brk, clu, gear, swa = self._read_command(data)
        except Exception:  # noqa: BLE001 - not the layout checked at start-up: read it with rclpy
            from rclpy.serialization import deserialize_message
            from vehicle_sim_msgs.msg import DriverCommand

            self._on_command(deserialize_message(data, DriverCommand))
            return
        self.session.receive(self.Command(thr, brk, clu, gear, swa), stamp)

    def _on_initialpose(self, msg):
        from rclpy.parameter import Parameter

        q = msg.pose.pose.orientation
        yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
        self.node.set_parameters([Parameter("initial.x", value=float(msg.pose.pose.position.x)),
                                  Parameter("initial.y", value=float(msg.pose.pose.position.y)),
                                  Parameter("initial.yaw", value=float(yaw))])
        (self.reset_all or self._do_reset)()

    # ================================================================== services
    def _do_reset(self):
        ini = initial(self.p)
        try:
            self.session.reset(ini)
        except (self.CommandError, self.ModelError) as e:
            raise ConfigurationError(f"initial state: {e}") from None
        if self.command_interface is not None:
            self.command_interface.reset(ini)
        self._rebase = True
        self.publishers.refresh_wanted(force=True)
        self.session.publish(full=True)
        self._state_sent_wall = self._period_wall = time.monotonic()
        self.diagnostics.publish()
        return f"reset to x={ini.x:g} y={ini.y:g} yaw={ini.yaw:g} speed={ini.speed:g} gear={ini.gear}"

    def _srv_reset(self, request, response):
        try:
            response.message = self._do_reset()
            response.success = True
        except ConfigurationError as e:
            response.success, response.message = False, str(e)
        self.log.info(f"~/reset: {response.message}")
        return response

    def _srv_resume(self, request, response):
        was = self.session.paused
        response.success = True
        if was and not self.resume_gate.request():
            response.message = (f"resuming at t={self.session.t_ns / NS_PER_S:.6f} s once matched: "
                                + ", ".join(f"{t} ({n} of {k})" for t, n, k in self.resume_gate.unmatched()))
            return response
        self.resume()
        response.message = f"resumed at t={self.session.t_ns / NS_PER_S:.6f} s" if was else "was not paused"
        return response

    def resume(self):
        self.session.paused = False
        self.publishers.refresh_wanted(force=True)
        self._rebase = True

    # ================================================================== running
    @property
    def stats(self):
        """The run's counters by the summary's names (the session's and the pacing loops')."""
        cn = self.session.counters
        return {**self.loop_stats, "commands_received": cn.received, "commands_rejected": cn.rejected,
                "commands_stale": cn.stale, "watchdog_engagements": cn.watchdog_engagements,
                "publishes": cn.publishes, "model_errors": cn.model_errors}

    @property
    def exit_code(self):
        return self.session.exit_code

    def stop(self):
        self.session.stop()

    def run(self, graceful=None):
        """The physics loop; returns the exit code. ``graceful``: the process's
        :class:`~vehicle_sim.ros.util.GracefulStop` (SIGINT/SIGTERM end the run at the next
        period, and the exit below runs in full)."""
        from rclpy.executors import ExternalShutdownException

        graceful = graceful if graceful is not None else rosutil.GracefulStop()
        graceful.attach(self)
        self.init_pacing()
        self.session.clear_counters()
        self.session.paused = bool(self.p["start_paused"])
        self.diagnostics.start(time.monotonic())
        prio = int(self.p["realtime_priority"])
        if prio > 0 and self.mode == "realtime":
            try:
                os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(prio))
                self.log.info(f"SCHED_FIFO priority {prio}")
            except (OSError, AttributeError) as e:
                self.log.warning(f"cannot set SCHED_FIFO priority {prio}: {e}")
        self.publishers.publish_tf_static()
        if self.robot_description is not None:
            self.robot_description.publish()
        self.publishers.refresh_wanted(force=True)
        cfg, fast = self.cfg, self.publishers.fast_cdr
        self.log.info(f"{self.vehicle_name}: mode {self.mode}, physics {cfg.physics_rate:g} Hz, publish "
                      f"{cfg.publish_rate:g} Hz" + (f", control {cfg.control_rate:g} Hz" if self.mode == "lockstep"
                                                    else "")
                      + f", namespace '{self.ns or '/'}', fast serialization "
                      f"{'on' if all(fast.values()) else 'partly off: ' + str(fast)}")
        try:
            self.run_loop()
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        except Exception:
            # a context shut down by someone else's signal handler (an in-process node),
            # possibly in the middle of a publish ("publisher's context is invalid"): a stop
            if self.context.ok():
                raise
        finally:
            self.end_run(graceful, before=self._close_foxglove)
        return self.exit_code

    def _close_foxglove(self):
        if self.foxglove is not None:
            with contextlib.suppress(Exception):
                self.foxglove.close()

    def summary(self):
        """Figures of the run so far (also printed as a JSON line at exit)."""
        return summary(self)


def main(argv=None):
    import rclpy
    from rclpy.utilities import remove_ros_args

    argv = sys.argv if argv is None else argv
    rest = remove_ros_args(argv)[1:]
    if rest and rest[0] in ("-h", "--help"):
        print(help_text(__doc__))
        return 0
    if rest:
        print(f"sim_node: unexpected arguments {rest} (parameters go after --ros-args)", file=sys.stderr)
        return 2
    from rclpy.signals import SignalHandlerOptions

    # SIGINT/SIGTERM stop the run, not the context: its end still publishes the last
    # diagnostics and waits for the readers (flush_acks)
    graceful = rosutil.GracefulStop().install()
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    return rosutil.run_node_main("sim_node", lambda: SimNode(args=None), ConfigurationError,
                                 lambda node: node.run(graceful))


if __name__ == "__main__":
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)
    sys.exit(main())

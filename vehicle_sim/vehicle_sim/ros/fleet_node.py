"""Several vehicles in one simulator process, on one clock (``vehicle_sim.config.fleet``).

    python -m vehicle_sim.ros.fleet_node --ros-args -p scenario:=scenarios/two_cars.yaml [-p mode:=lockstep]
    vsim launch two_cars                # the fleet node and each vehicle's driver

Each vehicle is a :class:`~vehicle_sim.ros.sim_node.SimNode` (node ``sim`` in its own
namespace, its frame prefix, its own topics, command interface, diagnostics and
``robot_description``) without services of its own; they share one executor and one
pacing loop. A :class:`SessionGroup` steps their sessions in the same pieces (to the
next publish or control instant, each vehicle in turn), so they are at the same instant
whenever anything is published; only the first vehicle publishes ``/clock``. In lockstep
the period advances once every vehicle's period is answered: a multi-agent run is as
deterministic as a single one.

The fleet node (``/sim``) has the services: ``/sim/reset``, ``/sim/pause``,
``/sim/resume``, ``/sim/step``, for all vehicles together. Parameters of the fleet node:
``scenario`` (required), ``mode``, ``duration``, ``start_paused``, ``wait_for_command``,
``on_model_error`` (overriding the scenario's for every vehicle).

The vehicles do not collide: there is no contact between them.
"""

from __future__ import annotations

import signal
import sys
import time

from . import util as rosutil
from .sim_loops import PacingLoops
from .sim_params import ConfigurationError

NS_PER_S = 1_000_000_000
FLEET_PARAMETERS = {"scenario": "", "mode": "", "duration": -1.0, "start_paused": False,
                    "wait_for_command": False, "on_model_error": "pause"}


class _GroupCounters:
    """The counts the pacing loops read of a fleet (the commands received by every vehicle;
    each vehicle's own counters stay in its session and its summary)."""

    def __init__(self, sessions):
        self._sessions = sessions

    @property
    def received(self):
        return sum(s.counters.received for s in self._sessions)


class SessionGroup:
    """The sessions of a fleet, stepped together (the interface the pacing loops use)."""

    def __init__(self, sessions):
        self.sessions = list(sessions)
        s0 = self.sessions[0]
        for s in self.sessions[1:]:
            if (s.dt_ns, s.steps_per_pub, s.steps_per_ctl, s.mode) != (s0.dt_ns, s0.steps_per_pub,
                                                                       s0.steps_per_ctl, s0.mode):
                raise ConfigurationError("the vehicles of a fleet must share mode and rates")
        self.dt, self.dt_ns = s0.dt, s0.dt_ns
        self.steps_per_pub, self.steps_per_ctl = s0.steps_per_pub, s0.steps_per_ctl
        self.lockstep = s0.lockstep
        self.counters = _GroupCounters(self.sessions)

    # the instants are the same for every vehicle: read them from the first
    k = property(lambda self: self.sessions[0].k)
    t_ns = property(lambda self: self.sessions[0].t_ns)
    published_k = property(lambda self: self.sessions[0].published_k)
    answered = property(lambda self: all(s.answered for s in self.sessions))
    got_command = property(lambda self: all(s.got_command for s in self.sessions))
    stopped = property(lambda self: any(s.stopped for s in self.sessions))

    @property
    def paused(self):
        return any(s.paused for s in self.sessions)

    @paused.setter
    def paused(self, value):
        for s in self.sessions:
            s.paused = value

    def stop(self):
        for s in self.sessions:
            s.stop()

    def publish(self, full=True):
        for s in self.sessions:
            s.publish(full)

    def advance(self, n):
        """``n`` steps, in pieces that end at every publish (and control) instant, each
        vehicle stepping the piece in turn."""
        ok = True
        while n > 0 and not self.stopped and ok:
            k = self.k
            m = min(n, self.steps_per_pub - k % self.steps_per_pub, self.steps_per_ctl - k % self.steps_per_ctl)
            for s in self.sessions:
                ok = s.advance(m) and ok
            n -= m
        return ok

    def advance_period(self):
        ok = True
        for s in self.sessions:
            ok = s.advance_period() and ok
        return ok


class _GroupDiagnostics:
    def __init__(self, units):
        self.units = units

    @property
    def next_due(self):
        return min(u.diagnostics.next_due for u in self.units)

    def due(self, now):
        for u in self.units:
            u.diagnostics.due(now)

    def start(self, now):
        for u in self.units:
            u.diagnostics.start(now)

    def publish(self):
        for u in self.units:
            u.diagnostics.publish()


class _ResumeAtOnce:
    """The fleet's ~/resume takes effect at once: its launcher (tools/launch_fleet.py) waits
    for the drivers in the graph before resuming, and the fleet has no per-endpoint gate like
    a single simulator's resume_when_matched (ros/sim_resume.py)."""

    pending_since = None

    def ready(self):
        return True


class FleetNode(PacingLoops):
    def __init__(self, context=None, args=None):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from std_srvs.srv import Trigger

        from ..config import fleet as F
        from ..config.scenario import ScenarioError
        from .sim_node import SimNode

        self.context = context if context is not None else rclpy.get_default_context()
        self.node = rclpy.create_node("sim", context=self.context, cli_args=args, namespace="/")
        self.log = self.node.get_logger()
        p = {k: self.node.declare_parameter(k, v).value for k, v in FLEET_PARAMETERS.items()}
        if not p["scenario"]:
            raise ConfigurationError("parameter 'scenario' = '': a fleet scenario (with 'vehicles') is needed")
        try:
            self.fleet = F.load(p["scenario"])
        except ScenarioError as e:
            raise ConfigurationError(str(e)) from None
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.units = []
        for i, m in enumerate(self.fleet.members):
            over = {"namespace": m.namespace, "frame_prefix": m.frame_prefix, "command_interface": m.command_interface,
                    "robot_description_topic": "robot_description", "publish_clock": i == 0,
                    "on_model_error": p["on_model_error"], "wait_for_command": p["wait_for_command"]}
            if p["mode"]:
                over["mode"] = p["mode"]
            if p["duration"] >= 0:
                over["duration"] = float(p["duration"])
            u = SimNode(self.context, None, "sim", m.namespace, scenario=m.scenario, parameter_overrides=over,
                        executor=self.executor, services=False, check_overrides=False)
            u.reset_all = self._reset_all
            self.units.append(u)
        u0 = self.units[0]
        self.cfg, self.p, self.mode = u0.cfg, u0.p, u0.mode
        self.real_time_factor = u0.real_time_factor
        self.session = SessionGroup([u.session for u in self.units])
        self.diagnostics = _GroupDiagnostics(self.units)
        self.resume_gate = _ResumeAtOnce()
        self.start_paused = bool(p["start_paused"])
        for name, cb in (("reset", self._srv_reset), ("pause", self._srv_pause), ("resume", self._srv_resume),
                         ("step", self._srv_step)):
            self.node.create_service(Trigger, f"/sim/{name}", cb)
        self.init_pacing()

    def all_publishers(self):
        return [u.publishers for u in self.units]

    def init_pacing(self):
        super().init_pacing()
        for u in getattr(self, "units", ()):     # the vehicles report the fleet's loop figures
            u.loop_stats, u.run_wall = self.loop_stats, self.run_wall

    # ------------------------------------------------------------------ services
    def _reset_all(self):
        msgs = [u._do_reset() for u in self.units]
        self._rebase = True
        return "; ".join(msgs)

    def _srv_reset(self, request, response):
        try:
            response.message, response.success = self._reset_all(), True
        except ConfigurationError as e:
            response.success, response.message = False, str(e)
        return response

    def _srv_resume(self, request, response):
        was = self.session.paused
        self.session.paused = False
        for u in self.units:
            u.publishers.refresh_wanted(force=True)
        self._rebase = True
        response.success = True
        response.message = f"resumed at t={self.session.t_ns / NS_PER_S:.6f} s" if was else "was not paused"
        return response

    # ------------------------------------------------------------------ running
    @property
    def exit_code(self):
        return max(u.session.exit_code for u in self.units)

    def stop(self):
        """End the run at the next period (every vehicle's)."""
        self.session.stop()

    def run(self, graceful=None):
        """The fleet's loop; returns the exit code (``graceful``: as SimNode.run's)."""
        from rclpy.executors import ExternalShutdownException

        graceful = graceful if graceful is not None else rosutil.GracefulStop()
        graceful.attach(self)
        self.init_pacing()
        for u in self.units:
            u.session.clear_counters()
            u.publishers.publish_tf_static()
            if u.robot_description is not None:
                u.robot_description.publish()
            u.publishers.refresh_wanted(force=True)
        self.session.paused = self.start_paused
        self.diagnostics.start(time.monotonic())
        self.log.info(f"fleet {self.fleet.name}: {len(self.units)} vehicles ("
                      + ", ".join(f"{m.name} {u.vehicle_name} in {m.namespace}, {m.command_interface}"
                                  for m, u in zip(self.fleet.members, self.units))
                      + f"), mode {self.mode}")
        try:
            self.run_loop()
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            self.end_run(graceful)        # the readers have the final states before the node exits
        return self.exit_code

    def summary(self):
        from .sim_diagnostics import summary

        return {"mode": self.mode, "sim_time": self.session.t_ns / NS_PER_S, "wall": self.run_wall(),
                "stopped_by": getattr(self, "stopped_by", None),
                "unacknowledged_topics": sorted(self.unacknowledged_topics),
                "vehicles": {m.name: summary(u) for m, u in zip(self.fleet.members, self.units)}}

def main(argv=None):
    import rclpy

    argv = sys.argv if argv is None else argv
    from rclpy.signals import SignalHandlerOptions

    graceful = rosutil.GracefulStop().install()       # (see sim_node.main)
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)

    def destroy_units(node):
        import contextlib

        for u in node.units:
            with contextlib.suppress(Exception):
                u.node.destroy_node()

    return rosutil.run_node_main("fleet_node", FleetNode, ConfigurationError, lambda node: node.run(graceful),
                                 destroy_units)


if __name__ == "__main__":
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)
    sys.exit(main())

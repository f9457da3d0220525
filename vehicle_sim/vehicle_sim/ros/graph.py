"""The launcher's own small ROS participant (``vsim launch``): watches the graph until the
nodes are connected, resumes the simulator, follows ``/clock``."""

from __future__ import annotations

import contextlib
import time

from .util import PendingCall

#: the LaunchGraphs not yet closed (closed last, by close_all, when the command is done)
OPEN = []

#: s the graph keeps receiving before it is destroyed: the departures of the nodes that
#: just exited are taken in by a living participant (see close_all)
SETTLE = 0.5


def close_all(exit_code=None):
    """Close the launcher's graph participants once the command is done and reported.

    Fast DDS 2.14 can livelock destroying a participant while one of its discovery
    callbacks runs: seen as ``vsim launch`` spinning for minutes in rmw_destroy_node
    (DomainParticipant::set_listener(nullptr)) while a receive thread, taking in the
    removal of an exited node's writer, waited for the participant's mutex; it holds
    the GIL, so nothing else in the process runs. The graph therefore stays open while
    the nodes stop and is closed after a quiet ``SETTLE`` s; with ``exit_code`` (the
    command line's process, which exits next) the process's exit is also bounded
    (ros/util.bound_exit), exiting with that code if the destruction hangs anyway."""
    if not OPEN:
        return
    end = time.monotonic() + SETTLE
    while time.monotonic() < end:
        for g in list(OPEN):
            g.spin(0.05)
    if exit_code is not None:
        from .util import bound_exit

        bound_exit(exit_code)
    for g in list(OPEN):
        g.close()


class LaunchGraph:
    """A tiny ROS participant of the launcher: waits for the nodes to be connected and
    resumes the simulator."""

    def __init__(self):
        import rclpy
        from rclpy.context import Context

        self.context = Context()
        rclpy.init(context=self.context, args=["vsim_launch", "--ros-args", "--disable-rosout-logs"],
                   signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        self.node = rclpy.create_node("vsim_launch", context=self.context, start_parameter_services=False)
        from rclpy.executors import SingleThreadedExecutor

        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.sim_time = None            # s, the last /clock seen (watch_clock)
        OPEN.append(self)

    def watch_clock(self):
        """Follow the simulation time on /clock (best effort, keep last: never slows the
        simulator down)."""
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock

        def on_clock(m):
            self.sim_time = m.clock.sec + 1e-9 * m.clock.nanosec

        self.node.create_subscription(Clock, "/clock", on_clock,
                                      QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))

    def spin(self, seconds):
        try:
            self.executor.spin_once(timeout_sec=seconds)
        except Exception:  # noqa: BLE001 - a context going away must not end the supervision
            time.sleep(seconds)

    def wait(self, predicate, timeout, alive):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if not alive():
                return False
            if predicate():
                return True
            self.executor.spin_once(timeout_sec=0.05)
        return bool(predicate())

    def has_endpoint(self, topic, node_substr, kind="sub"):
        """True when a node whose name contains ``node_substr`` (any node if empty)
        subscribes (kind="sub") or publishes (kind="pub") ``topic``."""
        get = self.node.get_subscriptions_info_by_topic if kind == "sub" else self.node.get_publishers_info_by_topic
        try:
            infos = get(topic)
        except Exception:  # noqa: BLE001 - graph not ready yet
            return False
        return any(node_substr in i.node_name for i in infos)

    def _call(self, cli, make_request, timeout, alive):
        """The first answer to ``make_request()`` sent to the ready client ``cli``, or None
        (no answer within ``timeout`` s, or ``alive()`` turned false). A request without
        an answer is sent again (ros/util.PendingCall: a ready client does not mean its
        answer can be delivered yet), so the services called through it must take a
        repeated call as a no-op (~/resume and set_parameters with the same values do)."""
        end = time.monotonic() + timeout
        call = PendingCall(cli, make_request)
        while not self.wait(call.done, max(0.0, min(call.resend, end - time.monotonic())), alive):
            if not alive() or time.monotonic() >= end:
                return None
            call.send()
        return call.result()

    def trigger(self, service, timeout, alive, on_slow=None):
        """Call the Trigger ``service`` once it is offered (within ``timeout`` s, while
        ``alive()``; a lost answer is asked again: ``_call``); ``on_slow()`` is called
        once if it is not offered within 5 s."""
        from std_srvs.srv import Trigger

        cli = self.node.create_client(Trigger, service)
        try:
            first = min(5.0, timeout)
            if not self.wait(cli.service_is_ready, first, alive):
                if on_slow is not None and alive():
                    on_slow()
                if not self.wait(cli.service_is_ready, timeout - first, alive):
                    return None
            return self._call(cli, Trigger.Request, timeout, alive)
        finally:
            self.node.destroy_client(cli)

    def set_parameters(self, node_fqn, values, timeout, alive):
        """Set parameters ``values`` ({name: value}) of the node ``node_fqn``; returns the
        reasons of those refused ([] when all were set), None when it did not answer (a
        lost answer is asked again: ``_call``)."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter

        cli = self.node.create_client(SetParameters, f"{node_fqn}/set_parameters")
        try:
            if not self.wait(cli.service_is_ready, timeout, alive):
                return None
            res = self._call(cli, lambda: SetParameters.Request(parameters=[
                Parameter(k, value=v).to_parameter_msg() for k, v in values.items()]), timeout, alive)
            if res is None:
                return None
            return [r.reason for r in res.results if not r.successful]
        finally:
            self.node.destroy_client(cli)

    def close(self):
        """Destroy the participant (see close_all: the launcher closes it last)."""
        if self in OPEN:
            OPEN.remove(self)
        with contextlib.suppress(Exception):
            self.executor.shutdown()
            self.node.destroy_node()
        self.context.try_shutdown()

"""The simulator and its controllers in one process (ROS composition), for lockstep speed.

    python -m vehicle_sim.ros.container [--namespace NS] --ros-args -r __ns:=/vehicle \\
        -p scenario:=S.yaml --component driver_nodes.driver_node:DriverNode \\
        --ros-args -r __ns:=/vehicle -p scenario:=S.yaml

The arguments before the first ``--component`` are the simulator's (as for
``vehicle_sim.ros.sim_node``); each ``--component MODULE:CALLABLE`` is followed by that
node's own ``--ros-args``. ``--namespace NS`` is every node's namespace unless its own
arguments say otherwise (a ROS argument of the whole process: also for a component that
takes no arguments). ``vsim launch --compose`` starts the scenario's driver this way,
``vsim sim --component`` the components it is given, in the scenario's namespace.

Every node keeps its name, parameters and topics, and they talk through the same topics as
in separate processes: a recorder, a test or ``ros2 topic echo`` sees the same graph. What
changes is the cost of a lockstep period. Between processes each message wakes another
process's receive thread and its executor (about 0.2 ms per round trip here, as much as the
physics of the period); here the middleware delivers between the nodes in-process (Fast
DDS's intra-process delivery: the nodes share the context's participant) and the
simulator's loop runs the components' callbacks on its own executor, in its one thread.
The physics and the messages are unchanged: a lockstep run is bit for bit the one with the
driver in its own process (tests/ros/test_recording.py).

A component is a callable ``CALLABLE(context=..., args=[...])`` returning an rclpy Node or
an object with one as ``.node`` (``driver_nodes.driver_node.DriverNode``,
``driver_nodes.task_follower.TaskFollower``), or an rclpy Node class whose constructor
takes no arguments (``docs/examples/minimal_controller.py:Controller``: MODULE may be a
``.py`` file); an executor of its own (``.executor``) is left unused. Its callbacks run
inside the simulator's loop: an exception in one ends the run (the simulator's summary,
exit 1), and a callback that blocks holds the simulation.

Signals: as ``sim_node`` (SIGINT/SIGTERM end the run at the next period, a second one
without the wait for the readers). Exit codes: the simulator's; 2 for a configuration
error of any node.
"""

from __future__ import annotations

import importlib
import signal
import sys

from . import util as rosutil

COMPONENT = "--component"
#: wall s the components' last callbacks get once the run has ended (Container._drain)
DRAIN_S = 0.05
#: every node's own writers, not waited for at the end of a run
NOT_WAITED = ("/rosout", "/parameter_events")


def command_line(namespace, sim_args, components=()):
    """The argv of a container process: the simulator's ROS arguments ``sim_args`` and
    each component as (MODULE:CALLABLE, its ROS arguments)."""
    argv = [sys.executable, "-m", "vehicle_sim.ros.container", "--namespace", namespace, *sim_args]
    for spec, args in components:
        argv += [COMPONENT, spec, *args]
    return argv


class ContainerError(ValueError):
    """A component that cannot be loaded (named with its MODULE:CALLABLE)."""


def split_args(argv):
    """(the simulator's arguments, [(MODULE:CALLABLE, its arguments), ...]) of the command
    line after the program name (and ``--namespace NS``); arguments that are not ROS
    arguments are an error naming them."""
    from rclpy.utilities import remove_ros_args

    groups, spec, cur = [], None, []
    for a in argv:
        if a == COMPONENT:
            groups.append((spec, cur))
            spec, cur = "", []
        elif spec == "":
            spec = a
        else:
            cur.append(a)
    groups.append((spec, cur))
    if any(s == "" for s, _ in groups):
        raise ContainerError(f"{COMPONENT} needs MODULE:CALLABLE after it")
    for spec, args in groups:
        rest = remove_ros_args(["x", *args])[1:]
        if rest:
            whose = f"component {spec!r}" if spec else "the simulator"
            raise ContainerError(f"unexpected arguments {rest} for {whose} (ROS arguments go after --ros-args)")
    return groups[0][1], groups[1:]


def load(spec):
    """The callable named by ``MODULE:CALLABLE`` (MODULE: a module name, or the path of a
    ``.py`` file)."""
    module, _, attr = spec.rpartition(":")
    if not module or not attr:
        raise ContainerError(f"component {spec!r}: expected MODULE:CALLABLE, e.g. driver_nodes.driver_node:DriverNode")
    try:
        if module.endswith(".py"):
            obj = _import_file(module)
        else:
            obj = importlib.import_module(module)
    except Exception as e:  # noqa: BLE001 - any error of the module's own code, named
        raise ContainerError(f"component {spec!r}: cannot import {module}: {type(e).__name__}: {e}") from None
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise ContainerError(f"component {spec!r}: {module} has no {attr}")
        obj = getattr(obj, part)
    if not callable(obj):
        raise ContainerError(f"component {spec!r}: {attr} is not callable")
    return obj


def _import_file(path):
    import importlib.util
    import os

    if not os.path.isfile(path):
        raise ImportError(f"no file {path}")
    name = "vehicle_sim_component_" + os.path.splitext(os.path.basename(path))[0]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def build(spec, factory, context, args):
    """``factory(context=..., args=[...])``, or ``factory()`` for one whose parameters name
    neither (an rclpy Node subclass whose ``__init__`` takes no arguments, e.g.
    docs/examples/minimal_controller.py: its node is on the default context, the
    container's, and takes the process's ROS arguments: ``--namespace``)."""
    import inspect

    try:
        params = inspect.signature(factory).parameters
    except (TypeError, ValueError):
        params = {}
    named = {n for n in ("context", "args") if n in params}
    if named == {"context", "args"}:
        kw = {"context": context, "args": args or None}
    elif named:
        missing = ({"context", "args"} - named).pop()
        raise ContainerError(f"component {spec!r} takes {named.pop()!r} but not {missing!r}: a component is "
                             f"called as CALLABLE(context=..., args=[...]) or CALLABLE()")
    elif args:
        raise ContainerError(f"component {spec!r} takes no context and args: its ROS arguments {args} cannot "
                             f"be given to it (--namespace applies to it)")
    else:
        kw = {}
    try:
        return factory(**kw)
    except TypeError as e:
        raise ContainerError(f"component {spec!r}: {e}") from None


def node_of(component):
    """The rclpy Node of a built component."""
    from rclpy.node import Node

    if isinstance(component, Node):
        return component
    node = getattr(component, "node", None)
    if not isinstance(node, Node):
        raise ContainerError(f"component {type(component).__name__}: neither an rclpy Node nor an object "
                             f"with one as .node")
    return node


class Container:
    """The simulator node and its components on the simulator's executor."""

    def __init__(self, sim_args, components, context=None):
        import rclpy

        from .sim_node import SimNode

        self.context = context if context is not None else rclpy.get_default_context()
        self.components = []
        # the components first: their subscriptions exist before the simulator publishes
        for spec, args in components:
            comp = build(spec, load(spec), self.context, args)
            self.components.append((spec, comp, node_of(comp)))
        self.sim = SimNode(context=self.context, args=sim_args or None)
        self.node, self.executor = self.sim.node, self.sim.executor
        for _, comp, node in self.components:
            own = getattr(comp, "executor", None)
            if own is not None and own is not self.executor:
                own.remove_node(node)
            self.executor.add_node(node)
        self.sim.end_hooks = [self._drain]
        # the end of the run waits for the components' readers too (a composed driver's
        # last commands reach a recorder as a separate driver's do)
        self.sim.extra_acked_publishers = [pub for _, _, node in self.components for pub in node.publishers
                                           if pub.topic_name not in NOT_WAITED]
        self.sim.log.info(f"container: the simulator with {', '.join(s for s, _, _ in self.components) or 'no'} "
                          f"component{'s' if len(self.components) != 1 else ''} on its executor")

    def _drain(self, seconds=DRAIN_S):
        """Once the simulator's loop has ended: the components' callbacks still queued (their
        answer to the run's last state) run, as they would in processes of their own. The
        simulator's node leaves the executor first: its run is over, and what arrives now is
        not counted (a simulator in its own process would not have taken it either)."""
        import contextlib
        import time

        with contextlib.suppress(Exception):
            self.executor.remove_node(self.sim.node)
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rosutil.spin_once(self.executor, self.context, 0.005)

    def run(self, graceful=None):
        return self.sim.run(graceful)

    def destroy_components(self):
        for _, comp, node in reversed(self.components):
            own = getattr(comp, "executor", None)
            try:
                self.executor.remove_node(node)
                if own is not None and own is not self.executor:
                    own.shutdown(timeout_sec=1.0)
                node.destroy_node()
            except Exception:  # noqa: BLE001 - shutting down anyway
                pass


def main(argv=None):
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from ..config import driver as ctl
    from .sim_params import ConfigurationError

    argv = sys.argv if argv is None else argv
    if any(a in ("-h", "--help") for a in argv[1:2]):
        print(__doc__)
        return 0
    rest, ns = argv[1:], None
    if rest[:1] == ["--namespace"]:
        if len(rest) < 2:
            print("container: --namespace needs NS", file=sys.stderr)
            return 2
        ns, rest = rest[1], rest[2:]
    try:
        sim_args, components = split_args(rest)
    except ContainerError as e:
        print(f"container: {e}", file=sys.stderr)
        return 2
    graceful = rosutil.GracefulStop().install()        # (see sim_node.main)
    # the process's ROS arguments: the namespace only (each node has its own; rclpy.init's
    # default would be sys.argv)
    process_args = argv[:1] + (["--ros-args", "-r", f"__ns:={ns}"] if ns else [])
    rclpy.init(args=process_args, signal_handler_options=SignalHandlerOptions.NO)
    errors = (ConfigurationError, ContainerError, ctl.DriverConfigError, ValueError)   # (as driver_node)
    return rosutil.run_node_main("container", lambda: Container(sim_args, components), errors,
                                 lambda c: c.run(graceful), Container.destroy_components)


if __name__ == "__main__":
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)
    sys.exit(main())

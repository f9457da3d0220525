"""A node's exit is bounded: a teardown that hangs (seen in the middleware after a
SIGTERM during start-up on a loaded machine) ends with the run's exit code and the
threads' stacks on stderr, instead of a SIGKILL by the launcher. Also when the hang
holds the GIL (the sim of the 12-17 CI run, whose Python guard never ran) or comes
after the interpreter began to finalize."""

import subprocess
import sys
import time

import pytest

from helpers_ros import scenario

HANGING_TEARDOWN = """
import time, rclpy
from vehicle_sim.ros import util
rclpy.try_shutdown = lambda: time.sleep(60)        # a teardown that never ends
util.shutdown_node(None, None, 7, timeout=0.5)
print("not reached")
"""


def test_a_hanging_teardown_exits_with_the_runs_code_and_the_stacks():
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-c", HANGING_TEARDOWN], capture_output=True, text=True, timeout=30)
    assert r.returncode == 7, r.stderr
    assert time.monotonic() - t0 < 25                  # not the 60 s of the hang
    assert "teardown still running after 0.5 s: exiting with code 7" in r.stderr
    assert "most recent call first" in r.stderr         # faulthandler's stacks
    assert "not reached" not in r.stdout


#: a C call that blocks holding the GIL (ctypes.PyDLL does not release it), as a
#: middleware teardown can; no Python thread runs meanwhile
GIL_HOLDING_TEARDOWN = """
import ctypes, rclpy
from vehicle_sim.ros import util
rclpy.try_shutdown = lambda: ctypes.PyDLL(None).sleep(60)
util.shutdown_node(None, None, 7, timeout=0.5)
print("not reached")
"""

#: the teardown returns, then the interpreter's exit hangs in C (an atexit handler
#: here, a middleware destructor in the wild): Python threads no longer run
FINALIZATION_HANG = """
import atexit, ctypes, rclpy
from vehicle_sim.ros import util
rclpy.init()
util.shutdown_node(None, None, 3, timeout=0.5)
atexit.register(lambda: ctypes.PyDLL(None).sleep(60))
print("returned", flush=True)
"""


def test_a_teardown_that_hangs_holding_the_gil_exits_with_the_runs_code_and_the_stacks():
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-c", GIL_HOLDING_TEARDOWN], capture_output=True, text=True, timeout=30)
    assert r.returncode == 7, r.stderr
    assert time.monotonic() - t0 < 25
    assert "Timeout (0:00:00.500000)!" in r.stderr and "in <lambda>" in r.stderr    # the stacks
    assert "teardown still running after 1.1 s, beyond the interpreter's reach: exiting with code 7 in 0.5 s" \
        in r.stderr
    assert "not reached" not in r.stdout


def test_an_exit_that_hangs_after_the_teardown_exits_with_the_runs_code():
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-c", FINALIZATION_HANG], capture_output=True, text=True, timeout=30)
    assert r.returncode == 3, r.stderr
    assert time.monotonic() - t0 < 25
    assert r.stdout.strip() == "returned"
    assert "teardown still running after 1.1 s, beyond the interpreter's reach: exiting with code 3 in 0.5 s" \
        in r.stderr


def test_a_normal_teardown_is_not_cut_short():
    code = "import rclpy\nfrom vehicle_sim.ros import util\nrclpy.init()\nutil.shutdown_node(None, None, 0, timeout=5)\n" \
           "print('done')"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.strip() == "done", r.stderr
    assert "teardown still running" not in r.stderr


#: a SIGTERM (the launcher's stop) that comes while the node is being built: rclpy's
#: handler shuts the context down and the construction's next rclpy call fails
SIGNAL_DURING_CONSTRUCTION = """
import os, signal, sys, time
import {module} as m
built = m.{cls}.__init__
def init(self, *a, **k):
    os.kill(os.getpid(), signal.SIGTERM)
    time.sleep(0.2)
    built(self, *a, **k)
m.{cls}.__init__ = init
sys.argv = ["{name}", "--ros-args", "-p", "scenario:={scenario}"]
sys.exit(m.main())
"""


@pytest.mark.parametrize("module,cls,name", [("driver_nodes.driver_node", "DriverNode", "driver_node"),
                                             ("vehicle_sim.ros.sim_node", "SimNode", "sim_node")])
def test_a_signal_during_start_up_is_a_clean_stop(ros_env, module, cls, name):
    """Seen in a stress run: the launcher's SIGTERM came while the driver declared its
    parameters, and it died with a traceback and exit code 1."""
    code = SIGNAL_DURING_CONSTRUCTION.format(module=module, cls=cls, name=name, scenario=scenario("step_steer"))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=ros_env)
    assert r.returncode == 0, r.stderr
    assert f"{name}: stopped by a signal during start-up" in r.stderr
    assert "Traceback" not in r.stderr


#: the launcher's graph participant whose destruction livelocks (as Fast DDS's did in a
#: stress run: vsim launch spun for minutes in rmw_destroy_node, holding the GIL)
HANGING_GRAPH_CLOSE = """
import ctypes, sys
from vehicle_sim.ros import graph
g = graph.LaunchGraph()
g.close = lambda: ctypes.PyDLL(None).sleep(60)
graph.close_all(4)
print("not reached")
"""


def test_the_launchers_graph_is_closed_last_and_its_exit_is_bounded(ros_env):
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-c", HANGING_GRAPH_CLOSE], capture_output=True, text=True, timeout=60,
                       env=ros_env)
    assert r.returncode == 4, r.stderr
    assert time.monotonic() - t0 < 40
    assert "teardown still running" in r.stderr and "exiting with code 4" in r.stderr
    assert "not reached" not in r.stdout


def test_graceful_stop_stops_the_target_once_and_a_second_signal_interrupts():
    import os
    import signal

    from vehicle_sim.ros.util import GracefulStop

    class Target:
        stops = 0

        def stop(self):
            self.stops += 1

    class Broken:
        def stop(self):
            raise AttributeError("no stop")

    def deliver(sig):
        os.kill(os.getpid(), sig)
        time.sleep(0.5)

    old = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    try:
        g = GracefulStop().install()
        with pytest.raises(KeyboardInterrupt):       # before the node is built: nothing to finish
            deliver(signal.SIGTERM)
        assert g.signal is None
        t = Target()
        g.attach(t)
        deliver(signal.SIGTERM)
        assert (g.name, t.stops, g.forced) == ("SIGTERM", 1, False)
        with pytest.raises(KeyboardInterrupt):
            deliver(signal.SIGINT)
        assert g.forced and t.stops == 1 and g.name == "SIGTERM"
        g.disarm()
        deliver(signal.SIGINT)                        # ignored from now on
        b = GracefulStop().install()
        b.attach(Broken())
        with pytest.raises(KeyboardInterrupt):       # a stop that fails: the hard way
            deliver(signal.SIGINT)
        assert b.forced
    finally:
        signal.signal(signal.SIGINT, old[0])
        signal.signal(signal.SIGTERM, old[1])

"""A node's exit is bounded: a teardown that hangs (seen in the middleware after a
SIGTERM during start-up on a loaded machine) ends with the run's exit code and the
threads' stacks on stderr, instead of a SIGKILL by the launcher."""

import subprocess
import sys
import time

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


def test_a_normal_teardown_is_not_cut_short():
    code = "import rclpy\nfrom vehicle_sim.ros import util\nrclpy.init()\nutil.shutdown_node(None, None, 0, timeout=5)\n" \
           "print('done')"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.strip() == "done", r.stderr
    assert "teardown still running" not in r.stderr

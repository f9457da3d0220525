"""``vsim launch paper_turn_macpherson --view``: the run streams live to a Rerun viewer
that the launcher starts bound to 127.0.0.1.

The viewer is started saving its incoming stream (``--view-save``, no window), so the
test can read what it has received while the run is still going: the car's pose, the
wheel-load arrows and the plots of the replay's layout. No process of the run listens on
anything but loopback."""

import os
import re
import socket
import subprocess
import sys

import pytest

from helpers_ros import listening_tcp, loopback_only
from vehicle_sim.testing import RosTestEnv, stamp_ns

NS = "/vehicle"
ENTITIES = {"/world/car", "/world/car/wheel_fl", "/world/loads", "/plots/speed", "/plots/wheel_load",
            "/plots/suspension_travel", "/plots/engine_speed"}


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _entities(path):
    out = subprocess.run([sys.executable, "-m", "rerun", "rrd", "print", path], capture_output=True, text=True)
    return set(re.findall(r"rows \([^)]*\) - (/\S+) - data columns", out.stdout))


def _tree(pid):
    """pid and its descendants."""
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        for task in os.listdir(f"/proc/{p}/task"):
            try:
                with open(f"/proc/{p}/task/{task}/children") as f:
                    todo += [int(c) for c in f.read().split()]
            except OSError:
                pass
    return out


@pytest.mark.timeout(180)
def test_launch_with_view_streams_the_run_live_to_a_viewer_bound_to_loopback(ros_domain_id, tmp_path):
    rrd = str(tmp_path / "live.rrd")
    port = _free_port()
    with RosTestEnv(ros_domain_id) as env:
        clock = env.subscribe("/clock", "rosgraph_msgs/msg/Clock")
        launch = env.launch("paper_turn_macpherson", "--view", "--view-save", rrd, "--view-port", str(port),
                            "--mode", "realtime", "--duration", "20", "--no-record", "--progress", "0")
        env.wait_for(lambda: len(clock) and stamp_ns(clock.last()) > 2e9, 120, "the run to be going")
        seen = set()

        def received():
            seen.update(_entities(rrd) if os.path.exists(rrd) else set())
            return ENTITIES <= seen
        env.wait_for(received, 60, f"the viewer to receive {sorted(ENTITIES)} (has {sorted(seen)})")
        t_seen = stamp_ns(clock.last()) / 1e9
        assert launch.poll() is None and t_seen < 20.0            # while the run is going
        procs = _tree(launch.pid)
        sockets = [a for p in procs for a in listening_tcp(p)]
        assert ("127.0.0.1", port) in sockets                    # the viewer
        assert loopback_only(sockets), sockets
        assert launch.wait(120) == 0, launch.tail()
    assert ENTITIES <= _entities(rrd)

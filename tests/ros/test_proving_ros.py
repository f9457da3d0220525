"""The proving ground through the ROS graph (vehicle_sim.ros.proving_backend): the
simulator node in lockstep, driven by the procedure's own driver or by a user's
controller node (driver_nodes.task_follower).

Reference: the in-process backend. The node steps the same session and every number
crosses the graph as an IEEE double; the samples are rebuilt from the messages (the
acceleration from the IMU's proper acceleration, the speed from the body-frame twist), so
they may differ from the in-process ones by rounding only: tolerance 1e-9 (relative to
each channel's range) on the channels, and metrics equal to 1e-9 relative.
"""

import math
import sys

import numpy as np
import pytest

from vehicle_sim.proving import braking, iso3888_2, iso4138, iso7401
from vehicle_sim.proving.backend import OpenLoopError

VEHICLE = "paper_macpherson"
TOL = 1e-9


@pytest.fixture(scope="module")
def ros_backend():
    from vehicle_sim.ros.proving_backend import RosLockstep

    with RosLockstep(VEHICLE, timeout=120.0) as bk:
        yield bk


def _numbers(v):
    if isinstance(v, dict):
        return [x for k in sorted(v) for x in _numbers(v[k])]
    if isinstance(v, (list, tuple)):
        return [x for e in v for x in _numbers(e)]
    if isinstance(v, bool) or v is None or isinstance(v, str):
        return [v]
    return [float(v)]


def assert_same_result(a, b):
    assert a.metrics.keys() == b.metrics.keys()
    for k in a.metrics:
        xa, xb = _numbers(a.value(k)), _numbers(b.value(k))
        assert len(xa) == len(xb), k
        for u, w in zip(xa, xb):
            if isinstance(u, float) and math.isfinite(u):
                assert w == pytest.approx(u, rel=TOL, abs=1e-12), k
            else:
                assert u == w or (isinstance(u, float) and math.isnan(u) and math.isnan(w)), k
    assert a.channels.keys() == b.channels.keys()
    for k, (_, x) in a.channels.items():
        y = b.channels[k][1]
        assert x.shape == y.shape, k
        fin = np.isfinite(x)
        assert np.array_equal(fin, np.isfinite(y)), k
        scale = max(float(np.ptp(x[fin])) if fin.any() else 0.0, 1.0)
        assert np.max(np.abs(x[fin] - y[fin]), initial=0.0) <= TOL * scale, k


def test_steady_state_through_the_graph_equals_in_process(ros_backend):
    kw = dict(method="constant_radius", ay_levels=(2.0, 4.0), fit_range=(2.0, 4.0), settle=2.0, average=0.5)
    assert_same_result(iso4138(VEHICLE, **kw), iso4138(VEHICLE, backend=lambda v: ros_backend, **kw))
    # every state message was read by the simulator's own layouts, none by rclpy
    assert {k: r.deserialized for k, r in ros_backend._readers.items()} == dict.fromkeys(ros_backend._readers, 0)


def test_a_message_of_another_layout_is_read_by_rclpy():
    """A simulator with a frame prefix sends longer frame ids: the reader falls back to
    rclpy's deserializer and reads the same fields."""
    from nav_msgs.msg import Odometry
    from rclpy.serialization import serialize_message

    from vehicle_sim.ros.proving_backend import FieldReader
    from vehicle_sim.sim.outputs import frames

    m = Odometry()
    m.header.frame_id, m.child_frame_id = "car7/odom", "car7/base_link"
    m.pose.pose.position.x, m.pose.pose.orientation.w, m.twist.twist.angular.z = 12.5, 1.0, -0.25
    rd = FieldReader("odom", frames())
    f = rd(serialize_message(m))
    assert rd.deserialized == 1
    assert f["pose.pose.position.x"] == 12.5 and f["twist.twist.angular.z"] == -0.25
    m.header.frame_id, m.child_frame_id = "odom", "base_link"
    assert rd(serialize_message(m)) == f and rd.deserialized == 1      # the simulator's layout: unpacked


def test_braking_through_the_graph_equals_in_process_snapshots_included(ros_backend):
    """Braking in a turn branches from a snapshot: through ROS, restore resets and
    replays the commands, and lands on the same state."""
    kw = dict(bisection_steps=1, turn_pedals=(0.2, 0.3), settle=2.0)
    assert_same_result(braking(VEHICLE, **kw), braking(VEHICLE, backend=lambda v: ros_backend, **kw))


def test_gear_shifting_driver_through_the_graph_shifts_in_the_same_periods(ros_backend):
    """The standing start's shift schedule compares times: the samples carry the
    in-process clock (steps x dt) bit for bit, so the shifts land in the same periods."""
    from vehicle_sim.proving import performance

    kw = dict(top_speed_time=9.0)
    a, b = performance(VEHICLE, **kw), performance(VEHICLE, backend=lambda v: ros_backend, **kw)
    assert_same_result(a, b)
    assert np.array_equal(a.channels["gear"][1], b.channels["gear"][1])


CONTROLLER = [sys.executable, "-m", "driver_nodes.task_follower", "--ros-args", "-p", f"vehicle:={VEHICLE}"]


def test_a_users_controller_drives_the_lane_change_deterministically():
    from vehicle_sim.ros.proving_backend import RosLockstep

    kw = dict(speed_min_kmh=60.0, speed_max_kmh=60.0, stop_after_fails=1)
    own = iso3888_2(VEHICLE, **kw)
    with RosLockstep(VEHICLE, controller=CONTROLLER, timeout=120.0) as bk:
        first = iso3888_2(VEHICLE, backend=lambda v: bk, **kw)
        again = iso3888_2(VEHICLE, backend=lambda v: bk, **kw)      # run 1 of the same controller
        with pytest.raises(OpenLoopError, match="prescribed"):
            iso7401(VEHICLE, backend=lambda v: bk, hold=1.0)
    # the same run twice: the same result, bit for bit
    for k, (_, x) in first.channels.items():
        assert np.array_equal(x, again.channels[k][1]), k
    assert first.value("runs") == again.value("runs")
    # the controller, not the procedure's driver, steered (its own path representation and
    # law) -- and it steered the same course: the car's path within 0.1 m of the one the
    # procedure's own driver drives
    sw_own, sw = own.channels["swa"][1], first.channels["swa"][1]
    n = min(len(sw_own), len(sw))
    assert np.max(np.abs(sw[:n] - sw_own[:n])) > 1e-3
    y_own, y = own.channels["y"][1], first.channels["y"][1]
    x_own, x = own.channels["x"][1], first.channels["x"][1]
    assert x[-1] > 61.0                                   # the course (61 m) was completed
    assert np.max(np.abs(np.interp(x_own, x, y) - y_own)) < 0.1
    # the pedals were released from the entry of lane 1 on (the task said so)
    thr, brk = first.channels["throttle"][1], first.channels["brake"][1]
    assert np.all(thr[x >= 0.5] == 0.0) and np.all(brk[x >= 0.5] == 0.0)
    assert np.max(thr[x < -5.0]) > 0.0                      # and held the speed before


def test_a_controller_that_exits_is_reported_with_its_output():
    from vehicle_sim.ros.proving_backend import ProvingGraphError, RosLockstep

    dead = [sys.executable, "-c", "print('controller giving up'); raise SystemExit(3)"]
    with pytest.raises(ProvingGraphError, match=r"(?s)controller process exited \(code 3\).*giving up"):
        with RosLockstep(VEHICLE, controller=dead, timeout=120.0):
            pass


def test_vsim_test_with_a_controller_writes_the_report_and_says_who_drove(tmp_path, capsys):
    import json

    from vehicle_sim.tools import cli

    cmd = " ".join(CONTROLLER)
    rc = cli.main(["test", "iso3888_2", VEHICLE, "--controller", cmd, "-p", "speed_min_kmh=60",
                   "-p", "speed_max_kmh=60", "-p", "stop_after_fails=1", "--out", str(tmp_path), "--json", "--quiet"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    out = cap.out
    res = json.loads(out)
    assert any("user's controller" in n and "task_follower" in n for n in res["notes"])
    assert res["metrics"]["runs"]["value"][0]["completed"] is True
    assert (tmp_path / f"iso3888_2_{VEHICLE}.md").read_text().count("task_follower") >= 1

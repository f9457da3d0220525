"""The standard command interfaces drive both reference cars through the simulator node.

Each run commands a speed profile (8 m/s, then 12 m/s) on a straight and then, at 12 m/s,
a circle of 50 m radius; the low-level controller in the node turns it into pedals, gear
and steering-wheel angle:

* ``ackermann`` in lockstep: the test answers every period with an
  AckermannDriveStamped stamped with the period's /clock time (what a lockstep
  controller must stamp), steering angle atan(L / R); three answers carry bad values,
  which are rejected, counted by field, and still answer their period.
* ``twist`` in realtime mode (at twice real time) as third-party controllers publish it:
  plain geometry_msgs/Twist (no stamp), a depth-1 publisher, at a wall-clock rate
  unrelated to the simulation's; yaw rate v / R.

Asserted on simulation time: the speed within 0.3 m/s of the profile after settling (3 s
after each change at the 3 m/s^2 limit), and the path a circle of the commanded radius
(twist: closed on the yaw rate, 3 %; ackermann: the kinematic radius of the steering
angle, 10 %: at 2.9 m/s^2 the cars' understeer makes it a few per cent larger).
"""

import json
import math

import numpy as np
import pytest

from vehicle_sim.testing import RosTestEnv, stamp_ns

NS = "/vehicle"
CARS = ["paper_macpherson", "paper_double_wishbone"]
R = 50.0
ACCEL = 3.0
PROFILE = [(0.0, 8.0), (8.0, 12.0)]       # (from t, speed)
CIRCLE_FROM, END = 14.0, 26.0
SETTLED = [(5.0, 8.0, 8.0), (11.0, 14.0, 12.0), (19.0, END, 12.0)]
BAD = {3.0: ("speed", math.nan), 4.0: ("steering_angle", 1.2), 5.0: ("acceleration", -1.0)}


def speed_at(t):
    return [v for t0, v in PROFILE if t >= t0 - 1e-9][-1]


def summary(proc):
    line = [ln for ln in proc.output().splitlines() if ln.startswith("vehicle_sim summary: ")][-1]
    return json.loads(line.split(": ", 1)[1])


def odom_arrays(col):
    msgs = col.messages
    t = np.array([stamp_ns(m) / 1e9 for m in msgs])
    x = np.array([m.pose.pose.position.x for m in msgs])
    y = np.array([m.pose.pose.position.y for m in msgs])
    v = np.array([m.twist.twist.linear.x for m in msgs])
    r = np.array([m.twist.twist.angular.z for m in msgs])
    return t, x, y, v, r


def circle_fit(x, y):
    """Least-squares circle (Kasa): centre and radius."""
    A = np.c_[2 * x, 2 * y, np.ones_like(x)]
    (a, b, c), *_ = np.linalg.lstsq(A, x * x + y * y, rcond=None)
    return a, b, math.sqrt(c + a * a + b * b)


def check_run(t, x, y, v, yaw_rate, radius, tol):
    for t0, t1, target in SETTLED:
        w = (t >= t0) & (t < t1)
        assert w.sum() > 100
        err = np.abs(v[w] - target)
        assert err.max() < 0.3, (t0, target, err.max())
    w = (t >= SETTLED[-1][0]) & (t < END)
    cx, cy, r_fit = circle_fit(x[w], y[w])
    assert r_fit == pytest.approx(radius, rel=tol)
    assert np.std(np.hypot(x[w] - cx, y[w] - cy)) < 0.01 * radius        # a circle, not a spiral
    assert np.all(yaw_rate[w] > 0)                                       # to the left


@pytest.mark.timeout(240)
@pytest.mark.parametrize("car", CARS)
def test_ackermann_in_lockstep_follows_the_speed_profile_and_the_circle_and_counts_bad_set_points(
        ros_domain_id, car):
    from ackermann_msgs.msg import AckermannDriveStamped

    from vehicle_sim.config import vehicle as C

    wheelbase = C.reference_vehicle(car).wheelbase
    delta = math.atan(wheelbase / R)
    with RosTestEnv(ros_domain_id) as env:
        clock = env.subscribe("/clock", "rosgraph_msgs/msg/Clock")
        odom = env.subscribe(f"{NS}/odom", "nav_msgs/msg/Odometry", raw=True)
        commands = env.subscribe(f"{NS}/command", "vehicle_sim_msgs/msg/DriverCommand", raw=True)
        pub = env.publisher(f"{NS}/ackermann_cmd", "ackermann_msgs/msg/AckermannDriveStamped")
        sim = env.sim(vehicle=car, mode="lockstep", command_interface="ackermann", duration=END,
                      lockstep_resend=0.05)
        env.wait_for_publishers(clock, odom, timeout=60)
        env.wait_for_subscribers(pub, timeout=60)
        answered = set()

        def answer():
            if not len(clock):
                return
            c = clock.last().clock
            t_ns = c.sec * 1_000_000_000 + c.nanosec
            if t_ns in answered:
                return
            answered.add(t_ns)
            t = t_ns / 1e9
            m = AckermannDriveStamped()
            m.header.stamp = c
            m.drive.speed = speed_at(t)
            m.drive.acceleration = ACCEL
            m.drive.steering_angle = delta if t >= CIRCLE_FROM else 0.0
            bad = BAD.get(round(t, 2))
            if bad is not None:
                setattr(m.drive, bad[0], bad[1])
            pub.publish(m)

        end = END * 1e9
        env.wait_for(lambda: (answer(), sim.poll() is not None)[1] or (len(clock) and stamp_ns(clock.last()) >= end),
                     200, "the run to its end")
        sim.wait(30)
        env.spin(0.5)
        s = summary(sim)
        assert s["setpoints_rejected"] == 3
        assert s["setpoint_rejected_fields"] == {"drive.speed": 1, "drive.steering_angle": 1, "drive.acceleration": 1}
        assert s["watchdog_engagements"] == 0
        # the translated command of every period reached the topic's reader, once (from the
        # first one it got: the node publishes once it has discovered the reader)
        got = sorted(stamp_ns(m) for m in commands.messages)
        assert got and len(got) == len(set(got))
        assert got == sorted(a for a in answered if got[0] <= a < end), (len(got), len(answered))
        t, x, y, v, r = odom_arrays(odom)
        kinematic = wheelbase / math.tan(delta)
        check_run(t, x, y, v, r, kinematic, 0.10)


@pytest.mark.timeout(240)
@pytest.mark.parametrize("car", CARS)
def test_unstamped_twist_at_depth_1_in_realtime_follows_the_speed_profile_and_the_circle(ros_domain_id, car):
    from geometry_msgs.msg import Twist

    with RosTestEnv(ros_domain_id) as env:
        clock = env.subscribe("/clock", "rosgraph_msgs/msg/Clock")
        odom = env.subscribe(f"{NS}/odom", "nav_msgs/msg/Odometry", raw=True)
        pub = env.node.create_publisher(Twist, f"{NS}/cmd_vel", 1)       # as third-party stacks do
        # the watchdog's timeout is 2 s of simulation time (1 s of wall time), not 0.5 s: this
        # test is the controller, in the same process as its collectors, and once went
        # silent for 0.25 s of wall time on a machine with two CPU hogs and a build running
        # (the watchdog itself: test_command_safety.py)
        sim = env.sim(vehicle=car, mode="realtime", command_interface="twist", duration=END, wait_for_command=True,
                      real_time_factor=2.0, command_timeout=2.0)
        env.wait_for_publishers(clock, odom, timeout=60)
        env.wait_for_subscribers(pub, timeout=60)
        sent = {"bad": 0}

        def command():
            t = stamp_ns(clock.last()) / 1e9 if len(clock) else 0.0
            m = Twist()
            m.linear.x = speed_at(t)
            m.angular.z = m.linear.x / R if t >= CIRCLE_FROM else 0.0
            if 3.0 <= t < 3.5 and not sent["bad"]:
                m.angular.z = 5.0                         # beyond twist.max_yaw_rate: rejected
                sent["bad"] += 1
            pub.publish(m)
            env.spin(0.03 if sent["bad"] == 1 and m.angular.z == 5.0 else 0.005)
            return sim.poll() is not None

        env.wait_for(command, 200, "the run to its end")
        s = summary(sim)
        assert s["setpoints_rejected"] == 1 and s["setpoint_rejected_fields"] == {"angular.z": 1}
        assert s["watchdog_engagements"] == 0
        t, x, y, v, r = odom_arrays(odom)
        check_run(t, x, y, v, r, R, 0.03)
        w = (t >= SETTLED[-1][0]) & (t < END)
        assert np.abs(r[w] - 12.0 / R).max() < 0.02                   # the commanded yaw rate

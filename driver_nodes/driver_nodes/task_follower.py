"""A user's own controller for the proving ground, written the way a user would write one:
plain rclpy, no simulator code in the loop.

    vsim test iso3888_2 paper_macpherson \\
        --controller "python -m driver_nodes.task_follower --ros-args -p vehicle:=paper_macpherson"

It reads the proving ground's driving task (``/proving/task``, vehicle_sim_msgs/DrivingTask:
a reference path with a run's first task, a target speed, pedals released or not, a gear)
and the odometry (``/vehicle/odom``), and answers every lockstep period with a
DriverCommand stamped like the state it answers (``/vehicle/command``), once it holds both
the task and the odometry of that stamp (so a run does not depend on arrival order).

* Steering: front-axle path tracking (the Stanley law of Hoffmann et al., 2007): road-wheel
  angle = heading error + atan(k e / v) + L kappa, e the lateral offset of the front-axle
  centre from the path (+ left), kappa the path's curvature there, turned into a
  steering-wheel angle by the overall steering ratio.
* Speed: PI on the speed error with a throttle feed-forward; brake when the PI output is
  negative; pedals at 0 while the task says released.

Parameters: ``vehicle`` (a shipped vehicle name or file: wheelbase, front-axle distance and
steering ratio read from it; else give them): ``wheelbase`` (m), ``front_axle`` (m, CG to
front axle), ``steering_ratio`` (steering-wheel angle per road-wheel angle), ``gain`` (k,
1/s), ``speed_kp`` (1 per m/s), ``speed_ki`` (1 per m), ``feedforward_throttle``,
``namespace`` (/vehicle).
"""

from __future__ import annotations

import math
import sys

import numpy as np

NS_PER_S = 1_000_000_000


def _wrap(a):
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class Polyline:
    """A path given as poses: projection of a point, heading and curvature at it."""

    def __init__(self, msg):
        xy = np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses], float)
        if len(xy) < 2:
            raise ValueError(f"the task's path has {len(xy)} pose(s): at least 2 are needed")
        self.xy = xy
        d = np.diff(xy, axis=0)
        self.seg_len = np.hypot(d[:, 0], d[:, 1])
        self.heading = np.arctan2(d[:, 1], d[:, 0])
        self.s = np.concatenate([[0.0], np.cumsum(self.seg_len)])
        dh = np.array([_wrap(b - a) for a, b in zip(self.heading[:-1], self.heading[1:])])
        ds = 0.5 * (self.seg_len[:-1] + self.seg_len[1:])
        k = np.concatenate([[0.0], dh / np.maximum(ds, 1e-9), [0.0]])    # at the poses
        # a moving mean over 5 poses: the heading steps where an arc begins would otherwise
        # show as a curvature spike one pose long
        self.kappa = np.convolve(np.pad(k, 2, mode="edge"), np.full(5, 0.2), mode="valid")
        self.i = 0

    def project(self, x, y, window=200):
        """(lateral offset + left, heading, curvature) at the point nearest (x, y), searched
        from the last segment on (the car moves forward along the path)."""
        lo, hi = max(0, self.i - 5), min(len(self.seg_len), self.i + window)
        a = self.xy[lo:hi]
        d = np.diff(self.xy[lo:hi + 1], axis=0)
        L2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-12)
        u = np.clip(((x - a[:, 0]) * d[:, 0] + (y - a[:, 1]) * d[:, 1]) / L2, 0.0, 1.0)
        px, py = a[:, 0] + u * d[:, 0], a[:, 1] + u * d[:, 1]
        j = int(np.argmin((px - x) ** 2 + (py - y) ** 2))
        self.i = lo + j
        i, uu = self.i, float(u[j])
        h = self.heading[i]
        e = -math.sin(h) * (x - px[j]) + math.cos(h) * (y - py[j])
        kappa = (1 - uu) * self.kappa[i] + uu * self.kappa[i + 1]
        return e, h, kappa


class TaskFollower:
    def __init__(self, context=None, args=None, node_name="task_follower"):
        import rclpy
        from nav_msgs.msg import Odometry
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from vehicle_sim.ros.sim_params import PACED_DEPTH
        from vehicle_sim_msgs.msg import DriverCommand, DrivingTask

        self.context = context if context is not None else rclpy.get_default_context()
        self.node = node = rclpy.create_node(node_name, context=self.context, cli_args=args)
        p = {k: node.declare_parameter(k, v).value for k, v in (
            ("vehicle", ""), ("wheelbase", 2.6), ("front_axle", 1.1), ("steering_ratio", 16.0), ("gain", 2.0),
            ("speed_kp", 0.5), ("speed_ki", 0.3), ("feedforward_throttle", 0.15), ("namespace", "/vehicle"))}
        if p["vehicle"]:
            p.update(vehicle_geometry(p["vehicle"]))
        self.L, self.a, self.i_s = float(p["wheelbase"]), float(p["front_axle"]), float(p["steering_ratio"])
        self.k, self.kp, self.ki, self.ff = (float(p[n]) for n in ("gain", "speed_kp", "speed_ki",
                                                                   "feedforward_throttle"))
        ns = p["namespace"].rstrip("/")
        reliable = dict(reliability=ReliabilityPolicy.RELIABLE)
        self.DriverCommand = DriverCommand
        # a history as deep as the simulator's in lockstep: a recorder of the commands that
        # falls behind on a loaded machine finds them still there (driver_node does the same)
        self.pub = node.create_publisher(DriverCommand, f"{ns}/command", QoSProfile(depth=PACED_DEPTH, **reliable))
        node.create_subscription(Odometry, f"{ns}/odom", self._on_odom, QoSProfile(depth=100, **reliable))
        node.create_subscription(DrivingTask, "/proving/task", self._on_task,
                                 QoSProfile(depth=1000, durability=DurabilityPolicy.TRANSIENT_LOCAL, **reliable))
        self.odom, self.tasks, self.answered = {}, {}, {}
        self.path, self.run, self.integral = None, None, 0.0
        node.get_logger().info(f"task follower: L={self.L:.3f} m, a={self.a:.3f} m, i_s={self.i_s:.2f}, k={self.k:g}")

    @staticmethod
    def _stamp(m):
        return m.header.stamp.sec * NS_PER_S + m.header.stamp.nanosec

    def _on_odom(self, m):
        t = self._stamp(m)
        if t in self.answered:                  # a re-sent state: the same answer again
            self.pub.publish(self.answered[t])
            return
        self.odom[t] = m
        self._try(t)

    def _on_task(self, m):
        t = self._stamp(m)
        self.tasks[t] = m
        self._try(t)

    def _try(self, t):
        if t not in self.odom or t not in self.tasks:
            return
        task, od = self.tasks.pop(t), self.odom.pop(t)
        if task.run != self.run or task.path.poses:     # a new run (the path comes with its first
            self.run, self.integral, self.answered = task.run, 0.0, {}   # task): state cleared
            self.odom = {}                      # re-sent states of the last run, if any
        if task.path.poses:
            self.path = Polyline(task.path)
        cmd = self.command(task, od)
        cmd.header.stamp = od.header.stamp
        self.pub.publish(cmd)
        self.answered = {t: cmd}

    def command(self, task, od):
        q = od.pose.pose.orientation
        yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
        px, py = od.pose.pose.position.x, od.pose.pose.position.y
        v = od.twist.twist.linear.x                      # base_link: forward speed
        e, h, kappa = self.path.project(px + self.a * math.cos(yaw), py + self.a * math.sin(yaw))
        delta = _wrap(h - yaw) + math.atan(-self.k * e / max(abs(v), 1.0)) + self.L * kappa
        cmd = self.DriverCommand()
        cmd.steering_wheel_angle = max(-4 * math.pi, min(4 * math.pi, self.i_s * delta))
        cmd.gear = int(task.gear) if task.gear > 0 else 1
        if task.pedals_released:
            return cmd
        err = task.target_speed - v
        u = self.ff + self.kp * err + self.ki * self.integral
        if 0.0 < u < 1.0 or (u >= 1.0) != (err > 0):    # integrate unless it winds up further
            self.integral += err * 0.01
        cmd.throttle = max(0.0, min(1.0, u))
        cmd.brake = max(0.0, min(1.0, -u))
        return cmd


def vehicle_geometry(vehicle):
    """Wheelbase, CG-to-front-axle distance and overall steering ratio of a vehicle file or
    shipped name (the one convenience this example takes from vehicle_sim)."""
    from vehicle_sim.core import kinematics as kin
    from vehicle_sim.proving import suspension as K
    from vehicle_sim.proving.backend import resolve_vehicle

    v = resolve_vehicle(vehicle)
    return {"wheelbase": v.wheelbase, "front_axle": float(v.corners[0].hp[kin.HP_WHEEL_CENTER][0]),
            "steering_ratio": K.steering_ratio(v)}


def main(argv=None):
    import rclpy
    from rclpy.executors import ExternalShutdownException

    args = sys.argv if argv is None else argv
    rclpy.init(args=args)
    node = TaskFollower(args=args)
    try:
        rclpy.spin(node.node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())

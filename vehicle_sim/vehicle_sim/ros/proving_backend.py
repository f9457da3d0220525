"""The proving ground through the ROS graph: a procedure's car is the simulator node, in
lockstep, in its own process (``vsim test PROCEDURE VEHICLE --ros`` or ``--controller CMD``).

:class:`RosLockstep` has the members of :class:`vehicle_sim.proving.backend.InProcess`
(``reset``, ``step``, ``sample``, ``snapshot``/``restore``, ``vehicle``, ``period``,
``t``), so every procedure runs on it unchanged:

* **The car.** ``python -m vehicle_sim.ros.sim_node`` in lockstep (physics at 1 / ``dt``,
  state published and one command awaited every ``period``), in an isolated ROS domain of
  its own (``vehicle_sim.testing.RosTestEnv``), started paused and resumed only once its
  endpoints are matched. ``reset`` sets its ``initial.*`` parameters and calls ``~/reset``.
* **The samples.** Built from the messages of each control instant (odometry, IMU, tyre,
  suspension, powertrain and steering states, all stamped t_k), read from their CDR bytes
  by the simulator's own layouts (:class:`FieldReader`; rclpy's deserializer for any other
  layout): :func:`outputs_from_fields` gives the same mapping ``Simulator.outputs()`` does, and the procedure's channels follow
  from it as in process. The simulator steps the same session as an in-process run, and
  every float crosses the graph as an IEEE double: the metrics equal the in-process ones
  (tests/ros/test_proving_ros.py). ``brake_torque`` is not published: NaN.
* **The procedure's own driver** (default): this process publishes its command for each
  period, stamped t_k.
* **A user's controller** (``controller=[argv...]``, started in the same domain, or
  ``controller="external"``, already running in the domain of ``ROS_DOMAIN_ID``): it drives
  the procedures whose driver follows a path (``proving.backend.TASK_PROCEDURES``). For
  each period this process publishes the procedure's task (``/proving/task``,
  vehicle_sim_msgs/msg/DrivingTask: the path with a run's first task, the target speed,
  pedals released or not, the gear) after the state of t_k; the controller answers with a
  DriverCommand stamped t_k on the simulator's command topic (``/vehicle/command``), which
  this process also reads to know the command applied. The reference path is also latched
  on ``/proving/reference_path`` (nav_msgs/Path) for viewers.
  ``driver_nodes/driver_nodes/task_follower.py`` is such a controller, written as a user
  would write one.

A controller or simulator that stops answering is an error after ``timeout`` s of wall
time without progress (naming what was awaited, with the processes' last output), never a
hang; a process that dies is reported with its output.
"""

from __future__ import annotations

import math
import os
import shlex
import time

import numpy as np

from ..drivers import Command
from ..bag.cdr import get_path, read_stamp
from ..core.dynamics import euler_zxy_of_R, quat_to_R
from ..proving.backend import CORNERS, resolve_vehicle, sample_from_outputs
from ..sim.outputs import frames
from ..sim.topics import TOPICS, topic_name

NS_PER_S = 1_000_000_000
#: the state topics a sample is built from
SAMPLE_KEYS = ("odom", "imu", "tire_states", "suspension_state", "powertrain_state", "steering_state")
TASK_TOPIC = "/proving/task"
PATH_TOPIC = "/proving/reference_path"
#: spacing of the poses of a published reference path (m)
PATH_STEP = 0.5


class ProvingGraphError(RuntimeError):
    """The graph did not answer (a process died, or nothing arrived within the timeout)."""


#: the fields a sample reads, per topic (slot paths of the state messages)
_WHEEL_TIRE = ("steer_angle", "slip_angle", "vertical_load", "lateral_force", "longitudinal_force",
               "longitudinal_slip", "camber_angle", "wheel_spin_rate", "sliding")
_WHEEL_SUSPENSION = ("wheel_travel", "beta")
SAMPLE_FIELDS = {
    "odom": tuple(f"pose.pose.position.{a}" for a in "xyz") + tuple(f"pose.pose.orientation.{a}" for a in "xyzw")
    + tuple(f"twist.twist.linear.{a}" for a in "xyz") + tuple(f"twist.twist.angular.{a}" for a in "xyz"),
    "imu": tuple(f"linear_acceleration.{a}" for a in "xyz"),
    "tire_states": tuple(f"corners[{j}].{f}" for j in range(len(CORNERS)) for f in _WHEEL_TIRE),
    "suspension_state": tuple(f"corners[{j}].{f}" for j in range(len(CORNERS)) for f in _WHEEL_SUSPENSION),
    "powertrain_state": ("engine_speed", "gear"),
    "steering_state": ("steering_wheel_torque",),
}


def outputs_from_fields(t, f, gravity):
    """The ``Simulator.outputs()`` keys a proving-ground sample reads, from the fields of
    the state messages of one instant (``f[key][slot path]``, ``SAMPLE_FIELDS``) at time
    ``t`` (s).

    Orientation and velocities from the odometry (twist in base_link); the coordinate
    acceleration from the IMU's proper acceleration (body frame, imu_link = base_link):
    a_I = R_IB a_imu - g e_z; angles by ``core.dynamics.euler_zxy_of_R``, as outputs() (R_IB = Rz Rx Ry)."""
    od, imu = f["odom"], f["imu"]
    q = [od[f"pose.pose.orientation.{a}"] for a in "xyzw"]
    R9 = quat_to_R(*q)                                # the simulator's own (outputs())
    yaw, roll, pitch = euler_zxy_of_R(R9)
    R = np.array(R9).reshape(3, 3)
    v_B = [od[f"twist.twist.linear.{a}"] for a in "xyz"]
    w_B = [od[f"twist.twist.angular.{a}"] for a in "xyz"]
    v_I = R @ np.array(v_B)
    acc_I = R @ np.array([imu[f"linear_acceleration.{a}"] for a in "xyz"]) - np.array([0.0, 0.0, gravity])
    tyre, susp = f["tire_states"], f["suspension_state"]
    wheels = []
    for j in range(len(CORNERS)):
        w = {k: tyre[f"corners[{j}].{k}"] for k in _WHEEL_TIRE}
        w.update({k: susp[f"corners[{j}].{k}"] for k in _WHEEL_SUSPENSION})
        w["sliding"] = float(w["sliding"])
        w["brake_torque"] = math.nan
        wheels.append(w)
    return {"t": t, "position": [od[f"pose.pose.position.{a}"] for a in "xyz"], "orientation_xyzw": q,
            "yaw": yaw, "roll": roll, "pitch": pitch, "velocity_body": v_B, "angular_velocity_body": w_B,
            "acceleration_inertial": acc_I.tolist(), "speed": math.hypot(v_I[0], v_I[1]),
            "wheels": wheels, "engine_speed": f["powertrain_state"]["engine_speed"],
            "gear": int(f["powertrain_state"]["gear"]),
            "steering_wheel_torque": f["steering_state"]["steering_wheel_torque"]}


def outputs_from_messages(t, msgs, gravity):
    """:func:`outputs_from_fields` from message objects (key of ``SAMPLE_KEYS`` -> message)."""
    return outputs_from_fields(t, {k: {p: get_path(m, p) for p in SAMPLE_FIELDS[k]} for k, m in msgs.items()},
                               gravity)


class FieldReader:
    """The fields ``SAMPLE_FIELDS[key]`` of a state message's CDR bytes: unpacked by the
    simulator's own fixed layout of that topic (``ros.sim_layouts``, the layout its packers
    write) when the bytes have its size, else deserialized by rclpy (a simulator with
    another frame prefix, or one that fell back to message objects)."""

    def __init__(self, key, frame_ids):
        from ..bag.cdr import Template
        from .sim_layouts import message_class, state_layouts

        sample, _ = state_layouts(frame_ids)[key]
        self.tpl = Template(sample)
        self.paths = SAMPLE_FIELDS[key]
        self.slots = [self.tpl._slot[p] for p in self.paths]
        self.cls = message_class(TOPICS[key].type)
        self.deserialized = 0           # messages read by rclpy instead (another layout)

    def __call__(self, data):
        if len(data) == self.tpl.size:
            v = self.tpl.struct.unpack(data)
            return dict(zip(self.paths, (v[i] for i in self.slots)))
        from rclpy.serialization import deserialize_message

        self.deserialized += 1
        m = deserialize_message(data, self.cls)
        return {p: get_path(m, p) for p in self.paths}


def path_message(path, length, frame="odom", step=PATH_STEP):
    """nav_msgs/Path of the first ``length`` m of a :class:`vehicle_sim.drivers.Path`."""
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path as PathMsg

    msg = PathMsg()
    msg.header.frame_id = frame
    length = min(float(path.length), float(length))
    n = max(1, int(math.ceil(length / step)))
    for i in range(n + 1):
        x, y, h = path.pose(length * i / n)
        ps = PoseStamped()
        ps.header.frame_id = frame
        ps.pose.position.x, ps.pose.position.y = float(x), float(y)
        ps.pose.orientation.z, ps.pose.orientation.w = math.sin(0.5 * h), math.cos(0.5 * h)
        msg.poses.append(ps)
    return msg


class RosLockstep:
    """A procedure's car simulated by the simulator node, in lockstep, through ROS.

    ``controller``: None (the procedure's own driver, published from here), an argv list or
    a command line (a user's controller node, started in the same isolated domain), or
    ``"external"`` (a controller already running in the domain of ``ROS_DOMAIN_ID``).
    ``timeout``: wall s without progress before :class:`ProvingGraphError`;
    ``start_timeout``: wall s for the simulator (it compiles the core on a first run) and
    the controller to come up. Use as a context manager or call :meth:`close`."""

    def __init__(self, vehicle, *, dt=1e-3, period=0.01, controller=None, namespace="/vehicle",
                 timeout=60.0, start_timeout=600.0):
        from ..core import terrain as terrain_mod
        from ..testing import RosTestEnv

        self.vehicle = resolve_vehicle(vehicle)
        path = getattr(self.vehicle, "path", "")
        if not (path and os.path.isfile(path)):
            raise ValueError(f"vehicle {self.vehicle.name!r}: the ROS backend runs the simulator node on a vehicle "
                             f"file, and this vehicle has none ({path!r}); save it as YAML and pass the file")
        self.n = int(round(period / dt))
        if self.n < 1 or abs(self.n * dt - period) > 1e-9:
            raise ValueError(f"period {period!r} s: must be a whole number of steps of dt = {dt!r} s")
        self.period = self.n * dt
        self.dt, self.dt_ns = float(dt), int(round(dt * NS_PER_S))
        self.period_ns = self.n * self.dt_ns
        self.timeout, self.ns = float(timeout), namespace
        self.road_friction = float(terrain_mod.DEFAULT_FRICTION)
        if isinstance(controller, str) and controller != "external":
            controller = shlex.split(controller)
        self.external_controller = controller is not None
        self.command = Command()
        self.t_ns, self.run = 0, -1
        self._resumed = False
        self._log = []               # (reset kwargs, commands since the reset): snapshot/restore
        self._plan = None
        self._path_pending = False
        self._buf = {k: {} for k in SAMPLE_KEYS}
        self._fresh = set(SAMPLE_KEYS)
        self._commands = {}
        own = controller != "external"
        self.env = RosTestEnv(domain_id=None if own else int(os.environ.get("ROS_DOMAIN_ID", "0")),
                              node_name="proving", executor="events")
        self.env.__enter__()
        try:
            self._start(path, dt, controller, float(start_timeout))
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ set-up
    def _start(self, vehicle_path, dt, controller, start_timeout):
        from nav_msgs.msg import Path as PathMsg
        from vehicle_sim_msgs.msg import DriverCommand, DrivingTask

        from ..testing import message_class

        env, node = self.env, self.env.node
        self.sim_fqn = f"{self.ns.rstrip('/')}/sim"
        self.cmd_topic = topic_name("command", self.ns)
        self._DriverCommand, self._DrivingTask = DriverCommand, DrivingTask
        qos = env.qos(depth=1000)
        frame_ids = frames()
        self._readers = {key: FieldReader(key, frame_ids) for key in SAMPLE_KEYS}
        for key in SAMPLE_KEYS:
            node.create_subscription(message_class(TOPICS[key].type), topic_name(key, self.ns),
                                     lambda d, key=key: self._on_state(key, d), qos, raw=True)
        peers = {topic_name(k, self.ns): 1 for k in SAMPLE_KEYS}
        if self.external_controller:
            node.create_subscription(DriverCommand, self.cmd_topic, self._on_command, qos)
            self.task_pub = node.create_publisher(DrivingTask, TASK_TOPIC, env.qos(depth=1000, transient_local=True))
            self.path_pub = node.create_publisher(PathMsg, PATH_TOPIC, env.qos(depth=1, transient_local=True))
            peers[topic_name("odom", self.ns)] += 1          # the controller reads the odometry
        else:
            self.cmd_pub = node.create_publisher(DriverCommand, self.cmd_topic, env.qos(depth=1000))
        peers[self.cmd_topic] = 1
        self.sim_proc = env.sim(namespace=self.ns, name="sim", vehicle=vehicle_path, mode="lockstep",
                                physics_rate=1.0 / dt, publish_rate=1.0 / self.period,
                                control_rate=1.0 / self.period, start_paused=True, publish_tf=False,
                                lockstep_resend=1.0 if self.external_controller else 3600.0,
                                resume_when_matched="'" + ",".join(f"{t}:{n}" for t, n in peers.items()) + "'")
        self.controller_proc = None
        if isinstance(controller, list):
            self.controller_proc = env.start("controller", controller)
        what = [(self.sim_fqn + "/reset service", lambda: node.count_publishers(topic_name("odom", self.ns)) > 0
                 and self._reset_ready())]
        if self.external_controller:
            what += [("the controller's subscription of " + TASK_TOPIC, lambda: self.task_pub.get_subscription_count() > 0),
                     ("the controller's publisher of " + self.cmd_topic, lambda: node.count_publishers(self.cmd_topic) > 0)]
        for label, pred in what:
            self._wait(pred, start_timeout, label)

    def _reset_ready(self):
        from std_srvs.srv import Trigger

        cli = getattr(self, "_reset_client", None)
        if cli is None:
            cli = self._reset_client = self.env.node.create_client(Trigger, f"{self.sim_fqn}/reset")
        return cli.service_is_ready()

    # ------------------------------------------------------------------ callbacks
    def _on_state(self, key, data):
        t = read_stamp(data)
        if key not in self._fresh:
            if t != 0:               # before the reset's state at t = 0: the previous run's
                return
            self._fresh.add(key)
        self._buf[key].setdefault(t, data)

    def _on_command(self, m):
        st = m.header.stamp
        self._commands.setdefault(st.sec * NS_PER_S + st.nanosec, m)

    # ------------------------------------------------------------------ waiting
    def _wait(self, predicate, timeout, what):
        end = time.monotonic() + timeout
        spin = self.env.executor.spin_once
        while not predicate():
            for name, p in (("simulator", self.sim_proc), ("controller", self.controller_proc)):
                if p is not None and p.poll() is not None:
                    raise ProvingGraphError(f"the {name} process exited (code {p.poll()}) while waiting for {what}; "
                                            f"its last output:\n{p.tail(20)}")
            if time.monotonic() > end:
                logs = "".join(f"\n--- {p.name}:\n{p.tail(15)}" for p in (self.sim_proc, self.controller_proc)
                               if p is not None)
                raise ProvingGraphError(f"nothing for {timeout:g} s (wall) while waiting for {what}" + logs)
            spin(timeout_sec=0.05)

    def _have(self, t_ns):
        if any(t_ns not in self._buf[k] for k in SAMPLE_KEYS):
            return False
        return not self.external_controller or t_ns == 0 or (t_ns - self.period_ns) in self._commands

    def _sample_at(self, t_ns):
        def what():
            missing = [k for k in SAMPLE_KEYS if t_ns not in self._buf[k]]
            if self.external_controller and t_ns and (t_ns - self.period_ns) not in self._commands:
                missing.append(f"the controller's command stamped {(t_ns - self.period_ns) / NS_PER_S:.3f} s")
            return f"the state at t = {t_ns / NS_PER_S:.3f} s (missing: {', '.join(missing)})"

        if not self._have(t_ns):
            self._wait(lambda: self._have(t_ns), self.timeout, what())
        fields = {}
        for k in SAMPLE_KEYS:
            b = self._buf[k]
            fields[k] = self._readers[k](b.pop(t_ns))
            if b:
                for old in [s for s in b if s < t_ns]:
                    del b[old]
        if self.external_controller and t_ns:
            c = self._commands.pop(t_ns - self.period_ns)
            self.command = Command(c.throttle, c.brake, c.clutch, int(c.gear), c.steering_wheel_angle)
            for old in [s for s in self._commands if s < t_ns]:
                del self._commands[old]
        self._last = sample_from_outputs(outputs_from_fields(self._time(t_ns), fields, self.vehicle.gravity),
                                         self.command)
        return self._last

    # ------------------------------------------------------------------ backend members
    def _time(self, t_ns):
        # the in-process backend's clock, steps * dt (not t_ns / 1e9, which can differ in the
        # last bit): a driver that compares times then decides in the same period
        return (t_ns // self.dt_ns) * self.dt

    @property
    def t(self):
        return self._time(self.t_ns)

    def reset(self, speed=0.0, gear=0, x=0.0, y=0.0, yaw=0.0):
        kw = dict(speed=float(speed), gear=int(gear), x=float(x), y=float(y), yaw=float(yaw))
        self.env.set_parameters(self.sim_fqn, initial__x=kw["x"], initial__y=kw["y"], initial__yaw=kw["yaw"],
                                initial__speed=kw["speed"], initial__gear=kw["gear"])
        for b in self._buf.values():
            b.clear()
        self._fresh = set()
        self._commands.clear()
        res = self.env.call(f"{self.sim_fqn}/reset", timeout=self.timeout)
        if not res.success:
            raise ValueError(f"{self.sim_fqn}/reset: {res.message}")
        if not self._resumed:
            self.env.call(f"{self.sim_fqn}/resume", timeout=self.timeout)   # takes effect once matched
            self._resumed = True
        self.t_ns, self.run = 0, self.run + 1
        self.command = Command(gear=int(gear))
        self._log = [kw, []]
        self._path_pending = True
        return self._sample_at(0)

    def step(self, command):
        if self.external_controller:
            raise RuntimeError("step(): a user's controller drives this backend (use step_task)")
        self.command = command
        m = self._DriverCommand()
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(self.t_ns, NS_PER_S)
        m.throttle, m.brake, m.clutch = float(command.throttle), float(command.brake), float(command.clutch)
        m.gear, m.steering_wheel_angle = int(command.gear), float(command.steering_wheel_angle)
        self.cmd_pub.publish(m)
        self._log[1].append(command)
        self.t_ns += self.period_ns
        return self._sample_at(self.t_ns)

    def plan(self, task, duration):
        """A drive of ``duration`` s on ``task`` begins: the path a run's first task carries
        (as much of it as the drive can reach)."""
        reach = 1.5 * task.speed * duration + 100.0
        self._plan = path_message(task.path, reach)
        if self._path_pending:
            self.path_pub.publish(self._plan)

    def step_task(self, task, sample):
        m = self._DrivingTask()
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(self.t_ns, NS_PER_S)
        m.header.frame_id = "odom"
        m.run = self.run
        if self._path_pending:
            m.path = self._plan
            self._path_pending = False
        m.target_speed = float(task.speed)
        m.pedals_released = task.released(sample)
        m.gear = int(task.gear)
        self.task_pub.publish(m)
        self.t_ns += self.period_ns
        return self._sample_at(self.t_ns)

    def sample(self):
        return self._last

    def snapshot(self):
        if self.external_controller:
            raise RuntimeError("snapshot(): not with a user's controller (its state cannot be rewound)")
        kw, cmds = self._log
        return (dict(kw), list(cmds))

    def restore(self, snap):
        """Back to a snapshot: reset to the same initial state and replay the commands (the
        lockstep run is deterministic, so the state is the one snapshotted, bit for bit)."""
        kw, cmds = snap
        smp = self.reset(**kw)
        for c in cmds:
            smp = self.step(c)
        return smp

    def close(self):
        env, self.env = getattr(self, "env", None), None
        if env is not None:
            env.__exit__(None, None, None)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

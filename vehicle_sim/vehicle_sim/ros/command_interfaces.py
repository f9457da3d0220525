"""The standard ROS command interfaces of the simulator node, selected by the parameter
``command_interface``:

=========== ================================================ ==========================
pedals      ``vehicle_sim_msgs/DriverCommand`` on ``command`` throttle, brake, clutch, gear,
            (the node's own interface; nothing of this        steering-wheel angle
            module is used)
ackermann   ``ackermann_msgs/AckermannDriveStamped`` on       steering angle, its rate limit,
            ``ackermann_cmd``                                 speed, acceleration and jerk limits
twist       ``geometry_msgs/Twist`` on ``cmd_vel``            forward speed, yaw rate
            (``TwistStamped`` with ``cmd_vel_stamped:=true``)
=========== ================================================ ==========================

Behind ackermann and twist runs the low-level vehicle controller
(``vehicle_sim.drivers.low_level``: speed control with throttle/brake blending, automatic
gearbox and clutch, the steering map of the car's own linkage, actuator models with
dead time, lag and rate limit; Twist goes through ``TwistToAckermann`` first). It runs at
every control instant (``control_rate``, default the publish rate) on the simulator's
outputs and hands its command to the session as a DriverCommand would be; that command is
also published on ``command`` (stamped, for recorders and replay), and the node does not
subscribe to ``command`` then.

Rules, as for DriverCommand (``vehicle_sim.sim.session``):

* **Validation.** A set-point with a non-finite field, a negative limit, a steering angle
  beyond the lock, a speed beyond ``low_level.max_speed`` / ``max_reverse_speed`` or a
  yaw rate beyond ``twist.max_yaw_rate`` is rejected (logged with the field and the value,
  counted by field); the last valid set-point stays in force.
* **Watchdog.** Without a valid set-point for ``command_timeout`` s (simulation time) the
  controller stops commanding and the session's safe command takes over; the next valid
  set-point releases it.
* **realtime, fast.** A set-point is taken on arrival whatever its stamp (zero stamps of
  unstamped publishers included) and the subscription is best effort, depth 1: it
  matches reliable and best-effort publishers of any depth, and only the newest
  set-point matters.
* **lockstep.** The period starting at t_k is answered by the first set-point stamped
  exactly t_k (the stamp of the state it answers: the odom header or /clock); the
  controller runs at that instant and the period advances. Other stamps are stale
  (counted). Plain Twist has no stamp: lockstep needs ``cmd_vel_stamped:=true``. The
  subscription is reliable (a lost set-point would stall the period until the re-send).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import fields

from ..drivers.actuators import ActuatorModel, ActuatorSet
from ..drivers.low_level import LowLevelConfig
from ..drivers.low_level_setpoints import AckermannSetpoint, SetpointError, TwistSetpoint

NS_PER_S = 1_000_000_000
INTERFACES = ("pedals", "ackermann", "twist")
#: interface -> (topic relative to the namespace, message type)
TOPICS = {"ackermann": ("ackermann_cmd", "ackermann_msgs/msg/AckermannDriveStamped"),
          "twist": ("cmd_vel", "geometry_msgs/msg/Twist"),
          "twist_stamped": ("cmd_vel", "geometry_msgs/msg/TwistStamped")}
ACTUATORS = ("steering", "throttle", "brake")
ACTUATOR_FIELDS = ("dead_time", "time_constant", "rate_limit")
TWIST_DEFAULTS = {"min_speed": (1.0, "m/s, below it the kinematic angle is taken at this speed"),
                  "acceleration": (0.0, "m/s^2, limit on the speed change (0: the controller's own)"),
                  "jerk": (0.0, "m/s^3 (0: none)"),
                  "steering_angle_velocity": (0.0, "rad/s (0: at once)"),
                  "yaw_rate_gain": (0.5, "rad per rad/s of yaw-rate error, per s (0: kinematic only)"),
                  "max_correction": (0.1, "rad, bound of the yaw-rate integral"),
                  "max_yaw_rate": (2.0, "rad/s, larger set-points are rejected")}

#: the node parameters of the interfaces: name -> (default, description)
PARAMETERS = {
    "command_interface": ("pedals", "pedals (DriverCommand on command) | ackermann (AckermannDriveStamped on "
                                    "ackermann_cmd) | twist (Twist on cmd_vel)"),
    "cmd_vel_stamped": (False, "twist: geometry_msgs/TwistStamped on cmd_vel (required in lockstep)"),
    **{f"low_level.{f.name}": (f.default, "low-level controller (drivers.low_level.LowLevelConfig)")
       for f in fields(LowLevelConfig)},
    **{f"actuators.{a}.{f}": (0.0, f"{a} actuator: {'s' if f != 'rate_limit' else 'unit/s'}; 0 = none")
       for a in ACTUATORS for f in ACTUATOR_FIELDS},
    **{f"twist.{k}": v for k, v in TWIST_DEFAULTS.items()},
}


class InterfaceConfigError(ValueError):
    pass


def _number(p, name):
    v = p[name]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InterfaceConfigError(f"parameter '{name}' = {v!r}: expected a finite number")
    return float(v)


def configure(p, mode):
    """The interface's configuration from the node parameters ``p`` (validated; errors
    name the parameter and the value): a dict, or None for pedals."""
    kind = p["command_interface"]
    if kind not in INTERFACES:
        raise InterfaceConfigError(f"parameter 'command_interface' = {kind!r}: expected one of "
                                   f"{', '.join(INTERFACES)}")
    if kind == "pedals":
        return None
    stamped = p["cmd_vel_stamped"]
    if not isinstance(stamped, bool):
        raise InterfaceConfigError(f"parameter 'cmd_vel_stamped' = {stamped!r}: expected true or false")
    if kind == "twist" and mode == "lockstep" and not stamped:
        raise InterfaceConfigError("parameter 'cmd_vel_stamped' = False: lockstep needs stamped set-points "
                                   "(geometry_msgs/Twist has no header); set cmd_vel_stamped:=true")
    try:
        low = LowLevelConfig(**{f.name: _number(p, f"low_level.{f.name}") for f in fields(LowLevelConfig)})
    except ValueError as e:
        raise InterfaceConfigError(str(e).replace("low-level controller field '", "parameter 'low_level.")) from None
    models = {}
    for a in ACTUATORS:
        kw = {f: _number(p, f"actuators.{a}.{f}") for f in ACTUATOR_FIELDS}
        if a != "steering":
            kw.update(lower=0.0, upper=1.0)
        try:
            models[a] = ActuatorModel(**kw)
        except ValueError as e:
            raise InterfaceConfigError(str(e).replace("actuator field '", f"parameter 'actuators.{a}.")) from None
    twist = {k: _number(p, f"twist.{k}") for k in TWIST_DEFAULTS}
    for k, v in twist.items():
        if v < 0.0 or (k in ("min_speed", "max_yaw_rate") and v == 0.0):
            raise InterfaceConfigError(f"parameter 'twist.{k}' = {v!r}: expected a number "
                                       f"{'> 0' if k in ('min_speed', 'max_yaw_rate') else '>= 0'}")
    topic_key = "twist_stamped" if kind == "twist" and stamped else kind
    return {"kind": kind, "topic": TOPICS[topic_key][0], "type": TOPICS[topic_key][1], "stamped": topic_key != "twist",
            "low_level": low, "actuators": ActuatorSet(**models), "twist": twist}


class CommandInterface:
    """The set-point subscription and the low-level controller of one simulated car."""

    def __init__(self, node, session, config, ns, command_topic, lockstep, log, depth=10):
        from ..drivers.low_level import LowLevelController
        from ..drivers.low_level_setpoints import TwistToAckermann
        from ..sim.vehicle_data import controller_parameters
        from ..sim.topics import topic_name
        from .sim_layouts import message_class
        from vehicle_sim_msgs.msg import DriverCommand

        self.node, self.session, self.config, self.log = node, session, config, log
        self.kind, self.lockstep = config["kind"], lockstep
        self.vehicle = controller_parameters(session.sim.vehicle)
        self.controller = LowLevelController(self.vehicle, config["low_level"], config["actuators"])
        tw = config["twist"]
        self.max_yaw_rate = tw["max_yaw_rate"]
        self.to_ackermann = None
        if self.kind == "twist":
            self.to_ackermann = TwistToAckermann(self.vehicle.wheelbase, self.vehicle.max_road_wheel_angle,
                                                 **{k: v for k, v in tw.items() if k != "max_yaw_rate"})
        self.topic = topic_name(config["topic"], ns)
        self.sub = node.create_subscription(message_class(config["type"]), self.topic, self._on_message,
                                            self._qos())
        self._DriverCommand = DriverCommand
        # the translated commands, as deep a history as the state topics' (``qos_depth``): in
        # lockstep and fast a recorder of the topic that falls behind finds them still there
        self.cmd_pub = node.create_publisher(DriverCommand, command_topic, depth)
        self.counters = {"received": 0, "rejected": 0, "stale": 0}
        self.rejected_by_field = Counter()
        self.last_rejection = ""
        self.reset(session.initial)
        if not lockstep:
            session.on_control_instant = self._on_control_instant

    def _qos(self):
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

        if self.lockstep:
            return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
                              durability=DurabilityPolicy.VOLATILE)
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.BEST_EFFORT,
                          durability=DurabilityPolicy.VOLATILE)

    def reset(self, initial):
        """Back to the start (with the session's reset): no set-point yet (hold: speed 0)."""
        gear = initial.gear if initial.gear != 0 else 1
        self.controller.reset(initial.speed, 0.0, gear)
        if self.to_ackermann is not None:
            self.to_ackermann.reset()
        self.setpoint = AckermannSetpoint()
        self.twist = TwistSetpoint()
        self.sp_ns = None               # session time of the last valid set-point

    # ------------------------------------------------------------------ set-points
    def _setpoint_of(self, msg):
        """(set-point, stamp ns or None) of a message; the field names are the message's."""
        if self.kind == "ackermann":
            d = msg.drive
            sp = AckermannSetpoint(d.steering_angle, d.steering_angle_velocity, d.speed, d.acceleration, d.jerk)
            return sp, msg.header.stamp
        tw = msg.twist if self.config["stamped"] else msg
        return TwistSetpoint(tw.linear.x, tw.angular.z), (msg.header.stamp if self.config["stamped"] else None)

    def _validate(self, sp):
        if self.kind == "ackermann":
            try:
                self.controller.validate(sp)
            except SetpointError as e:
                raise SetpointError(f"drive.{e.field}", e.value, str(e).split(": ", 1)[-1]) from None
        else:
            c = self.config["low_level"]
            try:
                sp.validate(c.max_speed, c.max_reverse_speed, self.max_yaw_rate)
            except SetpointError as e:
                name = {"linear_x": "linear.x", "angular_z": "angular.z"}[e.field]
                raise SetpointError(f"twist.{name}" if self.config["stamped"] else name, e.value,
                                    str(e).split(": ", 1)[-1]) from None
        return sp

    def _on_message(self, msg):
        s, cn = self.session, self.counters
        cn["received"] += 1
        sp, stamp = self._setpoint_of(msg)
        stamp_ns = None if stamp is None else stamp.sec * NS_PER_S + stamp.nanosec
        if self.lockstep and (stamp_ns != s.t_ns or s.answered):
            cn["stale"] += 1
            return
        try:
            self._validate(sp)
        except SetpointError as e:
            cn["rejected"] += 1
            self.rejected_by_field[e.field] += 1
            self.last_rejection = str(e)
            self.log.warning(f"rejected set-point on {self.topic}: {e} (rejections: "
                             f"{dict(self.rejected_by_field)})", throttle_duration_sec=1.0)
            if self.lockstep:            # answered (badly): the period runs with the last set-point
                self._control(s)
            return
        if self.kind == "ackermann":
            self.setpoint = sp
        else:
            self.twist = sp
        self.sp_ns = s.t_ns
        if self.lockstep or not s.got_command:
            # lockstep: the answer of this period; realtime/fast: the first set-point
            # starts the car now (wait_for_command) instead of at the next control instant
            self._control(s)

    # ------------------------------------------------------------------ control
    def _on_control_instant(self, s):
        if self.sp_ns is not None and s.t_ns - self.sp_ns <= s.command_timeout_ns:
            self._control(s)

    def _control(self, s):
        """The controller's command at the session's current instant, handed to the session."""
        from ..drivers.base import observation
        from ..sim.simulator import Command

        o = s.sim.outputs()
        obs = observation(s.t_ns / NS_PER_S, o["position"], o["orientation_xyzw"], o["velocity_body"],
                          o["angular_velocity_body"], o["engine_speed"], o["gear"])
        sp = self.setpoint
        if self.to_ackermann is not None:
            sp = self.to_ackermann(self.twist, obs.t, obs.speed, obs.yaw_rate)
        rwa = None
        if self.config["low_level"].steer_trim_gain > 0.0:
            from ..sim.vehicle_data import virtual_angle

            rwa = virtual_angle(o["wheels"][0]["steer_angle"], o["wheels"][1]["steer_angle"])
        cmd = self.controller.update(obs, sp, rwa)
        s.receive(Command(cmd.throttle, cmd.brake, cmd.clutch, cmd.gear, cmd.steering_wheel_angle), s.t_ns)
        if self.sp_ns is not None:
            s.last_cmd_ns = self.sp_ns      # the watchdog counts from the last valid set-point
        if self.cmd_pub.get_subscription_count() > 0:
            m = self._DriverCommand(throttle=cmd.throttle, brake=cmd.brake, clutch=cmd.clutch, gear=cmd.gear,
                                    steering_wheel_angle=cmd.steering_wheel_angle)
            m.header.stamp.sec, m.header.stamp.nanosec = divmod(s.t_ns, NS_PER_S)
            self.cmd_pub.publish(m)

    # ------------------------------------------------------------------ reporting
    def stats(self):
        cn = self.counters
        return {"command_interface": self.kind, "setpoints_received": cn["received"],
                "setpoints_rejected": cn["rejected"], "setpoints_stale": cn["stale"],
                "setpoint_rejected_fields": dict(self.rejected_by_field)}

    def diagnostic_status(self, DiagnosticStatus, KeyValue, name, hardware_id):
        cn = self.counters
        d = DiagnosticStatus(name=f"{name}: {self.kind} set-points", hardware_id=hardware_id)
        if cn["rejected"]:
            d.level, d.message = DiagnosticStatus.WARN, f"rejected set-points: {self.last_rejection}"
        else:
            d.level = DiagnosticStatus.OK
            d.message = "ok" if self.sp_ns is not None else f"no set-point on {self.topic} yet"
        last = self.controller.last
        d.values = [KeyValue(key=k, value=str(v)) for k, v in (
            ("topic", self.topic), ("setpoints_received", cn["received"]), ("setpoints_rejected", cn["rejected"]),
            ("setpoints_stale", cn["stale"]), ("last_rejection", self.last_rejection),
            ("gear", self.controller.gearbox.gear), ("mode", last.get("mode", "")),
            ("speed_reference", f"{last.get('v_ref', 0.0):g}"))]
        for k in sorted(self.rejected_by_field):
            d.values.append(KeyValue(key=f"rejected.{k}", value=str(self.rejected_by_field[k])))
        return d

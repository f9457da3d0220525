"""Simulator outputs -> the fields of the state messages: the one mapping used by the
simulator node's CDR packers, by resim's expected values and by the example maker.

A state message has a fixed layout (its frame ids, joint names and sequence lengths
never change): :func:`layouts` describes it ROS-free -- the constant string fields, the
sequence lengths and the *slot paths* (``corners[2].vertical_load``) of the numbers
filled at each publish. :meth:`StateValues.values` yields, per topic, the tuple of those
numbers in slot order: the node packs it with ``vehicle_sim.bag.cdr.Template.packer``,
resim zips it with the paths (:func:`as_fields`).

The numbers are read from ``Simulator.readout()`` (core/readout.py: one compiled call,
its per-corner block laid out as the TireState then the SuspensionState fields), the
same numbers ``Simulator.outputs()`` returns, with its units and signs (SI, REP 103 /
REP 105), see docs/ros_api.md: odometry twist in base_link, the IMU's proper
acceleration, wheel spin angles integrated by the trapezoid rule between full publishes
and wrapped to +-pi, steer rates by finite difference between full publishes.
"""

from __future__ import annotations

import math

from ..core import kinematics as kin
from ..core import readout as RO
from .topics import STATE_KEYS, TOPICS

CORNERS = ("fl", "fr", "rl", "rr")
JOINT_NAMES = [f"wheel_{c}_spin" for c in CORNERS] + [f"wheel_{c}_steer" for c in CORNERS]
#: the order in which one publish instant emits its topics: /clock first (consumers' time
#: advances before the state arrives), then what a lockstep controller needs, then the rest
PUBLISH_ORDER = ("clock", "powertrain_state", "odom", "steering_state", "pose", "imu", "tire_states",
                 "suspension_state", "joint_states", "tf")
#: topics that need Simulator.outputs() (odom and /clock come straight from the state vector)
NEEDS_OUTPUTS = tuple(k for k in PUBLISH_ORDER if k not in ("clock", "odom"))

_H = ["header.stamp.sec", "header.stamp.nanosec"]
TIRE_FIELDS = ("vertical_load", "longitudinal_force", "lateral_force", "slip_angle", "longitudinal_slip",
               "sliding", "friction_utilisation", "contact_point.x", "contact_point.y", "contact_point.z",
               "wheel_spin_rate", "camber_angle", "steer_angle", "in_contact", "aligning_moment",
               "overturning_moment")
SUSPENSION_FIELDS = ("beta", "beta_rate", "wheel_travel", "spring_force", "damper_force", "bump_stop_force",
                     "anti_roll_bar_force", "actuator_length", "compliance_steer", "compliance_camber")
#: SteeringState's fields, each the Simulator.outputs() key of the same name but the column torque
STEERING_FIELDS = ("steering_wheel_angle", "steering_wheel_rate", "steering_wheel_torque", "column_torque",
                   "rack_travel", "rack_rate", "rack_force", "assist_force")


def _xyz(p):
    return [f"{p}.x", f"{p}.y", f"{p}.z"]


def _xyzw(p):
    return _xyz(p) + [f"{p}.w"]


#: key -> slot paths, in the order of the values StateValues.values() yields
FIELDS = {
    "odom": _H + _xyz("pose.pose.position") + _xyzw("pose.pose.orientation") + _xyz("twist.twist.linear")
    + _xyz("twist.twist.angular"),
    "pose": _H + _xyz("pose.position") + _xyzw("pose.orientation"),
    "tire_states": _H + [f"corners[{j}].{f}" for j in range(4) for f in TIRE_FIELDS],
    "suspension_state": _H + [f"corners[{j}].{f}" for j in range(4) for f in SUSPENSION_FIELDS],
    "powertrain_state": _H + ["engine_speed", "engine_torque", "gear", "clutch_engagement", "clutch_slip_speed",
                              "clutch_locked"] + [f"half_shaft_torque[{j}]" for j in range(4)] + ["throttle"],
    "steering_state": _H + list(STEERING_FIELDS),
    "imu": _H + _xyzw("orientation") + _xyz("angular_velocity") + _xyz("linear_acceleration"),
    "joint_states": _H + [f"position[{i}]" for i in range(8)] + [f"velocity[{i}]" for i in range(8)],
    "tf": [f"transforms[{i}].{f}" for i in range(1 + 2 * len(CORNERS))
           for f in _H + _xyz("transform.translation") + _xyzw("transform.rotation")],
    "clock": ["clock.sec", "clock.nanosec"],
}
#: fixed sequence lengths of the layouts (the other sequences are empty)
SEQUENCES = {"joint_states": {"name": 8, "position": 8, "velocity": 8}, "tf": {"transforms": 1 + 2 * len(CORNERS)}}


def frames(prefix=""):
    """The frame ids (REP 105), each with ``prefix`` in front (e.g. 'car1/'). The wheel
    frames are the links of the robot model (``sim.robot_model``): ``wheel_c_steer_link``
    (steered, not spun) and ``wheel_c`` below it (spun)."""
    return {"odom": prefix + "odom", "base_link": prefix + "base_link", "imu": prefix + "imu_link",
            "wheels": [prefix + f"wheel_{c}" for c in CORNERS],
            "steer_links": [prefix + f"wheel_{c}_steer_link" for c in CORNERS]}


def constants(frame_ids):
    """key -> {path: string}: the constant string fields of each layout (frame ids, joint names)."""
    f = frame_ids
    out = {k: ({"header.frame_id": f[TOPICS[k].frame]} if TOPICS[k].frame else {}) for k in STATE_KEYS}
    out["odom"]["child_frame_id"] = f["base_link"]
    out["joint_states"].update({f"name[{i}]": n for i, n in enumerate(JOINT_NAMES)})
    out["tf"] = {"transforms[0].header.frame_id": f["odom"], "transforms[0].child_frame_id": f["base_link"]}
    # the robot model's tree: base_link -> wheel_c_steer_link (travel, steer) -> wheel_c (spin);
    # the composition is the wheel's pose Rz(steer) Ry(spin) at the wheel centre
    for j in range(4):
        out["tf"][f"transforms[{1 + j}].header.frame_id"] = f["base_link"]
        out["tf"][f"transforms[{1 + j}].child_frame_id"] = f["steer_links"][j]
        out["tf"][f"transforms[{5 + j}].header.frame_id"] = f["steer_links"][j]
        out["tf"][f"transforms[{5 + j}].child_frame_id"] = f["wheels"][j]
    return out


def static_transform(frame_ids):
    """/tf_static: {path: value} of its one transform, base_link -> imu_link (identity)."""
    return {"transforms[0].header.frame_id": frame_ids["base_link"],
            "transforms[0].child_frame_id": frame_ids["imu"], "transforms[0].transform.rotation.w": 1.0}


def as_fields(key, values):
    """{slot path: value} of one topic's value tuple."""
    return dict(zip(FIELDS[key], values))


def quat_z(angle):
    """Quaternion (x, y, z, w) of Rz(angle)."""
    return (0.0, 0.0, math.sin(0.5 * angle), math.cos(0.5 * angle))


def quat_y(angle):
    """Quaternion (x, y, z, w) of Ry(angle)."""
    return (0.0, math.sin(0.5 * angle), 0.0, math.cos(0.5 * angle))


def quat_zy(steer, spin):
    """Quaternion (x, y, z, w) of Rz(steer) Ry(spin): a wheel frame, steered then spun."""
    sz, cz = math.sin(0.5 * steer), math.cos(0.5 * steer)
    sy, cy = math.sin(0.5 * spin), math.cos(0.5 * spin)
    return (-sz * sy, cz * sy, sz * cy, cz * cy)


class StateValues:
    """The values of the state messages at the simulator's current step.

    Holds what the messages integrate between full publishes (wheel spin angles, the
    last steer angles): ``reset()`` with the simulator. ``values(k, t_ns, want, full)``
    must be called at every full publish (wanted or not) for the spin angles to be
    integrated over the right interval."""

    def __init__(self, sim, dt):
        from ..core import state as S

        self.sim = sim
        self.dt = dt
        self.wheel_xyz = [tuple(float(v) for v in c.hp[kin.HP_WHEEL_CENTER]) for c in sim.vehicle.corners]
        self._spin = slice(S.I_SPIN, S.I_SPIN + 4)
        self.odom_fast = None         # set by enable_odom_fast_path()
        self.reset()

    def reset(self):
        self.spin_angle = [0.0] * 4
        self._last_steer = [0.0] * 4
        self._last_spin_rate = [0.0] * 4
        self.last_full_k = None       # step of the last full publish

    # ------------------------------------------------------------------ values
    def values(self, k, t_ns, want=None, full=True):
        """{key: value tuple in FIELDS order} at step ``k`` (time ``t_ns``) for the wanted
        keys (``want``: a collection or mapping key -> bool; None: every key); ``full``
        False: only the partial keys (lockstep control instants, re-sends)."""
        if want is None:
            want = STATE_KEYS
        elif isinstance(want, dict):
            want = [key for key, w in want.items() if w]
        sec, nsec = t_ns // 1_000_000_000, t_ns % 1_000_000_000
        out = {}
        if self.odom_fast is not None and not any(key in want for key in NEEDS_OUTPUTS):
            # only odom and /clock are wanted (a lockstep controller): skip Simulator.outputs()
            if "clock" in want:
                out["clock"] = (sec, nsec)
            if "odom" in want:
                out["odom"] = (sec, nsec) + self.odom_fast(self.sim.x)
            if full:
                self._integrate_spin(k)
            return out
        v = self.sim.readout()
        pos, q = v[RO.O_POSITION:RO.O_POSITION + 3], v[RO.O_ORIENTATION:RO.O_ORIENTATION + 4]
        if "clock" in want:
            out["clock"] = (sec, nsec)
        if "powertrain_state" in want:
            out["powertrain_state"] = (sec, nsec, v[RO.O_ENGINE_SPEED], v[RO.O_ENGINE_TORQUE],
                                       int(self.sim.command.gear), v[RO.O_CLUTCH_ENGAGEMENT],
                                       v[RO.O_CLUTCH_SLIP_SPEED], v[RO.O_CLUTCH_LOCKED] > 0.5,
                                       *v[RO.O_HALF_SHAFT_TORQUE:RO.O_HALF_SHAFT_TORQUE + 4],
                                       v[RO.O_THROTTLE_APPLIED])
        if "odom" in want:
            out["odom"] = (sec, nsec, *v[RO.O_POSITION:RO.O_ANGULAR_VELOCITY_BODY + 3])   # p, q, v_B, w_B
        if not full:
            return out
        if "steering_state" in want:
            out["steering_state"] = (sec, nsec, *v[RO.O_STEERING:RO.O_STEERING + 8])
        if "pose" in want:
            out["pose"] = (sec, nsec, *pos, *q)
        if "imu" in want:
            w = v[RO.O_ANGULAR_VELOCITY_BODY:RO.O_ANGULAR_VELOCITY_BODY + 3]
            out["imu"] = (sec, nsec, *q, *w, *v[RO.O_IMU_ACCELERATION:RO.O_IMU_ACCELERATION + 3])
        corners = RO.CORNER_BLOCKS
        if "tire_states" in want:
            tv = [sec, nsec]
            for o in corners:
                seg = v[o:o + RO.N_TIRE]
                seg[RO.W_SLIDING] = seg[RO.W_SLIDING] > 0.5
                seg[RO.W_IN_CONTACT] = seg[RO.W_IN_CONTACT] > 0.5
                tv += seg
            out["tire_states"] = tuple(tv)
        if "suspension_state" in want:
            sv = [sec, nsec]
            for o in corners:
                sv += v[o + RO.W_BETA:o + RO.W_BETA + RO.N_SUSPENSION]
            out["suspension_state"] = tuple(sv)
        # joint states: the spin angle integrated between full publishes, the steer angles
        # and their rates; integrated at every full publish, wanted or not
        steer = [v[o + RO.W_STEER] for o in corners]
        h = (k - self.last_full_k) * self.dt if self.last_full_k is not None else 0.0
        spin_rate = self._integrate_spin(k)
        steer_rate = [(steer[j] - self._last_steer[j]) / h for j in range(4)] if h > 0 else [0.0] * 4
        self._last_steer = steer
        if "joint_states" in want:
            out["joint_states"] = (sec, nsec, *self.spin_angle, *steer, *spin_rate, *steer_rate)
        if "tf" in want:
            tfv = [sec, nsec, pos[0], pos[1], pos[2], q[0], q[1], q[2], q[3]]
            for j in range(4):          # base_link -> wheel_c_steer_link: travel, steer
                wx, wy, wz = self.wheel_xyz[j]
                tfv += (sec, nsec, wx, wy, wz + v[corners[j] + RO.W_WHEEL_TRAVEL])
                tfv += quat_z(steer[j])
            for j in range(4):          # wheel_c_steer_link -> wheel_c: spin
                tfv += (sec, nsec, 0.0, 0.0, 0.0)
                tfv += quat_y(self.spin_angle[j])
            out["tf"] = tuple(tfv)
        return out

    def _integrate_spin(self, k):
        """Advance the wheel spin angles to step k (trapezoid rule since the last full publish)."""
        spin_rate = self.sim.x[self._spin].tolist()
        if self.last_full_k is not None and k > self.last_full_k:
            h = (k - self.last_full_k) * self.dt
            for j in range(4):
                ang = self.spin_angle[j] + 0.5 * h * (spin_rate[j] + self._last_spin_rate[j])
                self.spin_angle[j] = math.remainder(ang, 2.0 * math.pi)
        self.last_full_k, self._last_spin_rate = k, spin_rate
        return spin_rate

    # ------------------------------------------------------------ odometry fast path
    def enable_odom_fast_path(self):
        """Odometry straight from the state vector (what Simulator.outputs() computes for
        position, orientation_xyzw, velocity_body and angular_velocity_body), for
        publishes that want nothing but odom and /clock. Checked against outputs() on a
        moving state; enabled only if they agree in every bit. MOVES THE SIMULATOR: reset
        it afterwards. Returns True when enabled."""
        from ..core.dynamics import odometry
        from .simulator import Command

        sim = self.sim
        self.odom_fast = None
        sim.reset(1.0, -2.0, 0.3, 15.0, max(1, min(3, sim.n_gears)))
        sim.set_command(Command(0.3, 0.0, 0.0, sim.command.gear, 0.5))
        sim.step(200)
        o = sim.outputs()
        ref = o["position"] + o["orientation_xyzw"] + o["velocity_body"] + o["angular_velocity_body"]
        got = odometry(sim.x)
        if len(got) == len(ref) and all(float(a).hex() == float(b).hex() for a, b in zip(ref, got)):
            self.odom_fast = odometry
        return self.odom_fast is not None


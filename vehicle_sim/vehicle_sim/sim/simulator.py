"""The ROS-free simulator: a vehicle model, its state, the driver's command and time.

The simulation node (vehicle_sim.sim_node) is a thin adapter around this
class; tests, benchmarks and scripts use it directly. It owns the state
vector, the discrete modes (clutch lock, wheel stick, tyre sliding), the
simulation time and the command in force; ``step(n)`` advances n physics
steps of ``dt`` with the command held; ``outputs()`` returns what the
node publishes, in SI units and REP 103 / REP 105 frames.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..config import vehicle as C
from ..core import kinematics as kin
from ..core import powertrain as pw
from ..core import state as S
from ..core import terrain
from ..core.linalg3 import Z
from ..core.dynamics import odometry, quat_to_R
from ..core.equilibrium import static_equilibrium
from ..core.integrators import all_finite
from ..core.model import ModelError, VehicleModel, euler_zxy

CORNERS = C.CORNER_NAMES


class CommandError(ValueError):
    """A driver command with a field out of range; names the field and value."""

    def __init__(self, field, value, why):
        super().__init__(f"command field '{field}' = {value!r}: {why}")
        self.field = field
        self.value = value


@dataclass
class Command:
    throttle: float = 0.0               # [0, 1]
    brake: float = 0.0                  # [0, 1]
    clutch: float = 0.0                 # [0, 1], 0 = released = engaged
    gear: int = 0                       # -1 reverse, 0 neutral, 1..n
    steering_wheel_angle: float = 0.0   # rad, + turns left
    steering_wheel_torque: float = 0.0  # N m, + turns left; read instead of the angle when the
                                        # simulator's steering input is "torque"

    def validate(self, n_gears, max_steer=4 * math.pi):
        """This command, or CommandError naming the first bad field and its value (any
        value: a non-number, a bool, NaN or an out-of-range number is an error, never a
        traceback; comparisons are written so that NaN fails them)."""
        t, b, c, a, q, g = (self.throttle, self.brake, self.clutch, self.steering_wheel_angle,
                            self.steering_wheel_torque, self.gear)
        if (type(t) is float and type(b) is float and type(c) is float and type(a) is float  # noqa: E721
                and type(q) is float and type(g) is int and 0.0 <= t <= 1.0 and 0.0 <= b <= 1.0  # noqa: E721
                and 0.0 <= c <= 1.0 and abs(a) <= max_steer and math.isfinite(a) and math.isfinite(q)
                and -1 <= g <= n_gears):
            return self           # the common case, checked at once; anything else: field by field
        for name in ("throttle", "brake", "clutch", "steering_wheel_angle", "steering_wheel_torque"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
                raise CommandError(name, v, "not a finite number")
        for name in ("throttle", "brake", "clutch"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise CommandError(name, v, "outside [0, 1]")
        if not abs(self.steering_wheel_angle) <= max_steer:
            raise CommandError("steering_wheel_angle", self.steering_wheel_angle,
                               f"beyond the steering lock of +-{max_steer:.3f} rad")
        g = self.gear
        whole = isinstance(g, numbers.Integral) or (isinstance(g, numbers.Real) and math.isfinite(g) and g == int(g))
        if isinstance(g, bool) or not whole or not -1 <= g <= n_gears:
            raise CommandError("gear", g, f"expected an integer from -1 to {n_gears}")
        return self


def _component_names():
    """Name of every state component, by the slices of core/state.py: 'pos[z]', 'beta[FL]', 'engine'."""
    names = [f"x[{i}]" for i in range(S.N_X)]
    for key in dir(S):
        v, i0 = getattr(S, key), getattr(S, "I_" + key, None)
        if isinstance(v, slice) and i0 == v.start:
            n = v.stop - v.start
            sub = CORNERS if n == 4 and key != "QUAT" else ("x", "y", "z", "w")[:n]
            for k in range(n):
                names[v.start + k] = f"{key.lower()}[{sub[k]}]"
        elif isinstance(v, int) and not isinstance(v, bool) and i0 == v and 0 <= v < S.N_X:
            names[v] = key.lower()
    return names


STATE_NAMES = _component_names()


def first_non_finite(x):
    """None when every component of the state ``x`` is finite, else a text naming the
    first one that is not and its value (e.g. "beta[FL] = nan")."""
    ok = np.isfinite(x)
    if ok.all():
        return None
    i = int(np.flatnonzero(~ok)[0])
    return f"{STATE_NAMES[i] if i < len(STATE_NAMES) else f'x[{i}]'} = {float(x[i])!r}"


class Simulator:
    def __init__(self, vehicle, *, terrain=None, dt=1e-3, integrator="rk4", aero=True,
                 velocity_terms=True, steering_input="angle"):
        """``steering_input``: "angle" (the command's steering-wheel angle is imposed) or
        "torque" (driver in the loop: the command's steering-wheel torque is applied and the
        wheel's angle is a state; needs a compliant steering column)."""
        if isinstance(vehicle, str):
            vehicle = C.load_vehicle(vehicle)
        self.vehicle = vehicle
        self.model = VehicleModel(vehicle, terrain=terrain, aero=aero, velocity_terms=velocity_terms,
                                  steering_input=steering_input)
        self.dt = float(dt)
        self.integrator = integrator
        self.n_gears = int(self.model.packed.pt[pw.P_N_GEARS])
        #: rad each way; a command beyond it is rejected (the linkage assembles up to it: config/linkage.py)
        self.max_steer = float(vehicle.steering_wheel_lock)
        self.command = Command()
        self.t = 0.0
        self.steps = 0
        self.u = self.model.zero_input()
        self.x = None
        self.reset()

    # ------------------------------------------------------------------ set-up
    def reset(self, x=0.0, y=0.0, yaw=0.0, speed=0.0, gear=0):
        """Settled at rest on level ground (static equilibrium), then moving at
        ``speed`` along its heading in ``gear`` (clutch locked when in gear)."""
        self.model.reset_modes()
        flat = VehicleModel(self.vehicle, terrain=None, aero=False)
        xe = static_equilibrium(flat, x=x, y=y, yaw=yaw)
        h0 = self.model.terrain[terrain.T_H0]
        xe[S.I_POS + 2] += h0
        self.x = self.model.rolling(xe, speed, gear) if (speed or gear) else xe
        if not (speed or gear):
            self.x[S.ENGINE] = self.model.packed.pt[pw.P_IDLE_SPEED]
        if self.model.steering_input == "torque":     # the wheel where the column is untwisted
            self.x[S.I_SWA] = self.x[S.I_RACK] / self.vehicle.rack_per_steering_rad
        self.command = Command(gear=int(gear))
        self._apply_command()
        self.t = 0.0
        self.steps = 0
        bad = first_non_finite(self.x)
        if bad is not None:
            raise ModelError(f"the initial state (static equilibrium at x={x!r}, y={y!r}, yaw={yaw!r}, "
                             f"speed={speed!r}, gear={gear!r}) is not finite: {bad}")
        return self

    def set_state(self, x, t=None, disc=None):
        self.x = np.array(x, float)
        if t is not None:
            self.t = float(t)
        if disc is not None:
            self.model.disc[:] = disc

    # ---------------------------------------------------------------- commands
    def set_command(self, cmd: Command):
        """Validate and apply; raises CommandError (the previous command stays in force)."""
        cmd.validate(self.n_gears, self.max_steer)
        self.command = Command(float(cmd.throttle), float(cmd.brake), float(cmd.clutch), int(cmd.gear),
                               float(cmd.steering_wheel_angle), float(cmd.steering_wheel_torque))
        self._apply_command()

    def _apply_command(self):
        c = self.command
        self.u[S.U_STEER] = c.steering_wheel_angle
        self.u[S.U_STEER_TORQUE] = c.steering_wheel_torque
        self.u[S.U_THROTTLE] = c.throttle
        self.u[S.U_BRAKE_PEDAL] = c.brake
        self.u[S.U_CLUTCH] = c.clutch
        self.u[S.U_GEAR] = c.gear

    # ----------------------------------------------------------------- stepping
    def step(self, n=1):
        """n physics steps with the command held. A non-finite state is a model error:
        ModelError names its first non-finite component, and the state and modes stay
        at the last finite ones (those before this call)."""
        n = int(n)
        x0, disc0 = self.x.copy(), self.model.disc.copy()
        try:
            self.model.step(self.x, self.u, self.dt, n, self.integrator)
        except ModelError:
            if first_non_finite(self.x) is not None:
                self.x[:], self.model.disc[:] = x0, disc0
            raise
        if not all_finite(self.x):          # compiled: the common case costs next to nothing
            bad = first_non_finite(self.x)
            self.x[:], self.model.disc[:] = x0, disc0
            raise ModelError(f"the state became non-finite within {n} step(s) from t={self.t:.6f} s: {bad}")
        self.steps += n
        self.t = self.steps * self.dt
        return self

    # ------------------------------------------------------------------ outputs
    def aux(self):
        """Auxiliary outputs at the current state, accelerations included."""
        buf = np.zeros(S.N_AUX)
        self.model.derivative(self.x, self.u, aux=buf)
        return buf

    def outputs(self, aux=None):
        """Everything a user reads, as plain floats and lists (SI, REP 103/105)."""
        x = self.x
        aux = self.aux() if aux is None else aux
        R_IB = np.array(quat_to_R(*x[S.QUAT])).reshape(3, 3)
        yaw, roll, pitch = euler_zxy(x)
        od = odometry(x)
        v_B, w_B = list(od[7:10]), list(od[10:13])
        acc_S = aux[S.A_ACC_S:S.A_ACC_S + 3]
        c, s = math.cos(yaw), math.sin(yaw)
        acc_I = np.array([c * acc_S[0] - s * acc_S[1], s * acc_S[0] + c * acc_S[1], acc_S[2]])
        # proper acceleration (what an IMU at the chassis CG reads), body frame
        g = self.vehicle.gravity
        imu_acc = R_IB.T @ (acc_I + np.array([0.0, 0.0, g]))
        wheels = []
        for j in range(4):
            b = j * S.A_STRIDE
            wheels.append({
                "name": CORNERS[j],
                "vertical_load": aux[b + S.A_FZ], "longitudinal_force": aux[b + S.A_FX],
                "lateral_force": aux[b + S.A_FY], "slip_angle": aux[b + S.A_ALPHA],
                "longitudinal_slip": aux[b + S.A_KAPPA], "sliding": bool(aux[b + S.A_SLIDING] > 0.5),
                "friction_utilisation": aux[b + S.A_UTIL],
                "contact_point": aux[b + S.A_CONTACT:b + S.A_CONTACT + 3].tolist(),
                "wheel_spin_rate": x[S.I_SPIN + j],
                # camber to the ground, + top of the wheel leaning outward (SAE, both sides)
                "camber_angle": self.vehicle.corners[j].info[kin.INFO_SIDE] * aux[b + S.A_GAMMA],
                "steer_angle": aux[b + S.A_STEER], "in_contact": bool(aux[b + S.A_IN_CONTACT] > 0.5),
                # suspension
                "beta": x[S.I_BETA + j], "beta_rate": x[S.I_BETAD + j],
                "wheel_travel": aux[b + S.A_WHEEL_Z] - self.vehicle.corners[j].hp[kin.HP_WHEEL_CENTER, Z],
                "spring_force": aux[b + S.A_SPRING], "damper_force": aux[b + S.A_DAMPER],
                "bump_stop_force": aux[b + S.A_STOP], "anti_roll_bar_force": aux[b + S.A_ARB],
                "actuator_length": aux[b + S.A_ACT_LEN],
                "drive_torque": aux[b + S.A_TDRIVE], "brake_torque": aux[b + S.A_TBRAKE],
                # tyre moments about the contact point (N m): aligning + turns the wheel left,
                # overturning + tilts its top to the right
                "aligning_moment": aux[b + S.A_MZ], "overturning_moment": aux[b + S.A_MX],
                # compliance (rad): steer + left, camber + top outward (SAE)
                "compliance_steer": aux[b + S.A_COMP_STEER], "compliance_camber": aux[b + S.A_COMP_CAMBER],
            })
        st = aux[S.A_STEERING:S.A_STEERING + S.N_STO]
        drv = aux[S.A_DRIVELINE:S.A_DRIVELINE + pw.N_DRV]
        i_tot, _ = pw.gear_ratio(self.model.packed.pt, self.command.gear)
        w_in = i_tot * float(self.model.packed.pt[pw.P_SHARE:pw.P_SHARE + 4] @ x[S.SPIN])
        return {
            "t": self.t,
            "position": x[S.POS].tolist(), "orientation_xyzw": x[S.QUAT].tolist(),
            "yaw": yaw, "roll": roll, "pitch": pitch,
            "velocity_body": v_B, "angular_velocity_body": w_B,
            "acceleration_inertial": acc_I.tolist(), "imu_acceleration_body": imu_acc.tolist(),
            "speed": float(np.linalg.norm(x[S.VEL][:2])),
            "lateral_acceleration": float((R_IB.T @ acc_I)[1]),
            "wheels": wheels,
            "engine_speed": x[S.I_ENGINE], "engine_torque": drv[pw.DRV_ENGINE_TORQUE],
            "gear": self.command.gear,
            "clutch_engagement": drv[pw.DRV_CLUTCH_ENGAGEMENT], "clutch_slip_speed": x[S.I_ENGINE] - w_in,
            "clutch_locked": bool(self.model.disc[pw.D_CLUTCH_LOCKED]),
            "engine_stalled": bool(self.model.disc[pw.D_STALLED]),
            "throttle_applied": drv[pw.DRV_THROTTLE],
            "half_shaft_torque": [drv[pw.DRV_DRIVE_TORQUE + j] for j in range(4)],
            "sliding_wheels": int(sum(w["sliding"] for w in wheels)),
            # the steering system (msgs/msg/SteeringState.msg): angles and torques + left, rack
            # travel and forces + towards the left (body y)
            "steering_wheel_angle": st[S.STO_WHEEL_ANGLE], "steering_wheel_rate": st[S.STO_WHEEL_RATE],
            "steering_wheel_torque": st[S.STO_WHEEL_TORQUE], "steering_column_torque": st[S.STO_COLUMN_TORQUE],
            "rack_travel": st[S.STO_RACK], "rack_rate": st[S.STO_RACK_RATE],
            "rack_force": st[S.STO_RACK_FORCE], "assist_force": st[S.STO_ASSIST],
        }

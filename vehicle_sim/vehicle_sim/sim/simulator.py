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
from operator import itemgetter

import numpy as np

from ..config import vehicle as C
from ..core import kinematics as kin
from ..core import powertrain as pw
from ..core import readout as RO
from ..core import state as S
from ..core import terrain
from ..core.linalg3 import Z
from ..core.equilibrium import static_equilibrium
from ..core.integrators import all_finite
from ..core.model import ModelError, VehicleModel

CORNERS = C.CORNER_NAMES
#: outputs()' per-wheel keys (after "name") and their places in a readout block
_WHEEL_ORDER = (("vertical_load", RO.W_VERTICAL_LOAD), ("longitudinal_force", RO.W_LONGITUDINAL_FORCE),
                ("lateral_force", RO.W_LATERAL_FORCE), ("slip_angle", RO.W_SLIP_ANGLE),
                ("longitudinal_slip", RO.W_LONGITUDINAL_SLIP), ("sliding", RO.W_SLIDING),
                ("friction_utilisation", RO.W_FRICTION_UTILISATION), ("contact_point", RO.W_CONTACT_POINT),
                ("wheel_spin_rate", RO.W_SPIN_RATE), ("camber_angle", RO.W_CAMBER), ("steer_angle", RO.W_STEER),
                ("in_contact", RO.W_IN_CONTACT), ("beta", RO.W_BETA), ("beta_rate", RO.W_BETA_RATE),
                ("wheel_travel", RO.W_WHEEL_TRAVEL), ("spring_force", RO.W_SPRING), ("damper_force", RO.W_DAMPER),
                ("bump_stop_force", RO.W_BUMP_STOP), ("anti_roll_bar_force", RO.W_ARB),
                ("actuator_length", RO.W_ACTUATOR_LENGTH), ("drive_torque", RO.W_DRIVE_TORQUE),
                ("brake_torque", RO.W_BRAKE_TORQUE), ("aligning_moment", RO.W_ALIGNING_MOMENT),
                ("overturning_moment", RO.W_OVERTURNING_MOMENT), ("compliance_steer", RO.W_COMPLIANCE_STEER),
                ("compliance_camber", RO.W_COMPLIANCE_CAMBER))
_WHEEL_KEYS = tuple(k for k, _ in _WHEEL_ORDER)
_WHEEL_GET = tuple(itemgetter(*(o + i for _, i in _WHEEL_ORDER)) for o in RO.CORNER_BLOCKS)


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
        # readout(): camber to SAE (+1 left, -1 right) and the wheel centres' design heights
        self._sides = np.array([c.info[kin.INFO_SIDE] for c in vehicle.corners], float)
        self._wheel_z0 = np.array([c.hp[kin.HP_WHEEL_CENTER, Z] for c in vehicle.corners], float)
        self._out = np.zeros(RO.N_OUT)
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

    def readout(self, aux=None):
        """Everything outputs() holds, as one list of floats in the layout of
        core/readout.py (what the state messages are packed from): at the current state
        one compiled call evaluates the model and reads out; with ``aux`` (an evaluation's
        outputs at this state) only the reading out."""
        if aux is None:
            self.model.readout(self.x, self.u, self.command.gear, self.vehicle.gravity, self._sides,
                               self._wheel_z0, self._out)
        else:
            RO.readout(self.x, aux, self.model.disc, self.model.packed.pt, self.command.gear, self.vehicle.gravity,
                       self._sides, self._wheel_z0, self._out)
        return self._out.tolist()

    def outputs(self, aux=None):
        """Everything a user reads, as plain floats and lists (SI, REP 103/105; each value's
        unit and sign: core/readout.py)."""
        v = self.readout(aux)
        wheels = []
        for name, o, get in zip(CORNERS, RO.CORNER_BLOCKS, _WHEEL_GET):
            w = {"name": name}
            w.update(zip(_WHEEL_KEYS, get(v)))
            w["sliding"] = w["sliding"] > 0.5
            w["in_contact"] = w["in_contact"] > 0.5
            w["contact_point"] = v[o + RO.W_CONTACT_POINT:o + RO.W_CONTACT_POINT + 3]
            wheels.append(w)
        st = v[RO.O_STEERING:RO.O_STEERING + 8]
        return {
            "t": self.t,
            "position": v[RO.O_POSITION:RO.O_POSITION + 3],
            "orientation_xyzw": v[RO.O_ORIENTATION:RO.O_ORIENTATION + 4],
            "yaw": v[RO.O_YAW], "roll": v[RO.O_ROLL], "pitch": v[RO.O_PITCH],
            "velocity_body": v[RO.O_VELOCITY_BODY:RO.O_VELOCITY_BODY + 3],
            "angular_velocity_body": v[RO.O_ANGULAR_VELOCITY_BODY:RO.O_ANGULAR_VELOCITY_BODY + 3],
            "acceleration_inertial": v[RO.O_ACCELERATION_INERTIAL:RO.O_ACCELERATION_INERTIAL + 3],
            "imu_acceleration_body": v[RO.O_IMU_ACCELERATION:RO.O_IMU_ACCELERATION + 3],
            "speed": v[RO.O_SPEED], "lateral_acceleration": v[RO.O_LATERAL_ACCELERATION],
            "wheels": wheels,
            "engine_speed": v[RO.O_ENGINE_SPEED], "engine_torque": v[RO.O_ENGINE_TORQUE],
            "gear": self.command.gear,
            "clutch_engagement": v[RO.O_CLUTCH_ENGAGEMENT], "clutch_slip_speed": v[RO.O_CLUTCH_SLIP_SPEED],
            "clutch_locked": v[RO.O_CLUTCH_LOCKED] > 0.5, "engine_stalled": v[RO.O_ENGINE_STALLED] > 0.5,
            "throttle_applied": v[RO.O_THROTTLE_APPLIED],
            "half_shaft_torque": v[RO.O_HALF_SHAFT_TORQUE:RO.O_HALF_SHAFT_TORQUE + 4],
            "sliding_wheels": sum(w["sliding"] for w in wheels),
            # the steering system (msgs/msg/SteeringState.msg): angles and torques + left, rack
            # travel and forces + towards the left (body y)
            "steering_wheel_angle": st[0], "steering_wheel_rate": st[1],
            "steering_wheel_torque": st[2], "steering_column_torque": st[3],
            "rack_travel": st[4], "rack_rate": st[5], "rack_force": st[6], "assist_force": st[7],
        }

"""What a user reads at one state, as one flat vector filled by one compiled call.

``readout`` turns the state, the auxiliary outputs of an evaluation (state.py A_*) and
the discrete modes into the numbers ``Simulator.outputs()`` returns (SI, REP 103 /
REP 105): the layout below, global values first, then one block of ``W_STRIDE`` per
corner. Building them in Python cost about 50 us per call, as much as two physics steps;
``Simulator.outputs()`` and the state messages' values (sim/outputs.py) are read from
this vector instead.

The per-corner block is laid out as the TireState fields, then the SuspensionState
fields (msgs/msg/), then the corner's drive and brake torques, so that a message's
numbers are slices of it. Flags (sliding, in contact, clutch locked, stalled) are 1.0 or
0.0.
"""

from __future__ import annotations

import math

from numba import njit

from . import dynamics
from . import powertrain as pw
from . import state as S
from .borrow import borrowed
from .dynamics import euler_zxy_of_R, odometry, quat_to_R

_JIT = dict(cache=True, nogil=True, error_model="numpy")

# global values
O_POSITION = 0            # 3: chassis CG in odom (m)
O_ORIENTATION = 3         # 4: q_IB (x, y, z, w)
O_VELOCITY_BODY = 7       # 3: CG velocity in base_link (m/s)
O_ANGULAR_VELOCITY_BODY = 10  # 3: w_IB in base_link (rad/s); 0-12: dynamics.odometry's 13 values
O_YAW = 13                # rad, R_IB = Rz(yaw) Rx(roll) Ry(pitch)
O_ROLL = 14               # rad
O_PITCH = 15              # rad
O_ACCELERATION_INERTIAL = 16  # 3: CG acceleration in odom (m/s^2)
O_IMU_ACCELERATION = 19   # 3: proper acceleration (an IMU at the CG), base_link (m/s^2)
O_SPEED = 22              # m/s, horizontal speed of the CG
O_LATERAL_ACCELERATION = 23  # m/s^2, base_link y of the CG acceleration
O_ENGINE_SPEED = 24       # rad/s
O_ENGINE_TORQUE = 25      # N m
O_CLUTCH_ENGAGEMENT = 26  # clutch capacity fraction [0, 1]
O_CLUTCH_SLIP_SPEED = 27  # rad/s, engine speed minus the gearbox input's
O_CLUTCH_LOCKED = 28      # 1.0 or 0.0
O_ENGINE_STALLED = 29     # 1.0 or 0.0
O_THROTTLE_APPLIED = 30   # [0, 1], idle controller and rev limiter included
O_HALF_SHAFT_TORQUE = 31  # 4: N m, + forward
O_STEERING = 35           # 8: the steering system, in STEERING_FIELDS order (sim/outputs.py)
O_CORNERS = 43            # 4 blocks of W_STRIDE

# per corner, from O_CORNERS + j * W_STRIDE: the TireState fields ...
W_VERTICAL_LOAD = 0       # N
W_LONGITUDINAL_FORCE = 1  # N, + forward along the heading
W_LATERAL_FORCE = 2       # N, + to the wheel's left
W_SLIP_ANGLE = 3          # rad
W_LONGITUDINAL_SLIP = 4   # + driving
W_SLIDING = 5             # 1.0 or 0.0
W_FRICTION_UTILISATION = 6
W_CONTACT_POINT = 7       # 3: in odom (m)
W_SPIN_RATE = 10          # rad/s
W_CAMBER = 11             # rad, to the ground, + top leaning outward (SAE, both sides)
W_STEER = 12              # rad, + left
W_IN_CONTACT = 13         # 1.0 or 0.0
W_ALIGNING_MOMENT = 14    # N m, + turns the wheel left
W_OVERTURNING_MOMENT = 15  # N m, + tilts its top to the right
N_TIRE = 16
# ... the SuspensionState fields ...
W_BETA = 16               # rad, the suspension coordinate
W_BETA_RATE = 17          # rad/s
W_WHEEL_TRAVEL = 18       # m, wheel-centre z in base_link from its design position (+ up)
W_SPRING = 19             # N, + pushes apart
W_DAMPER = 20             # N, + pushes apart
W_BUMP_STOP = 21          # N, bump (+) and rebound (-)
W_ARB = 22                # N, + pushes the wheel down
W_ACTUATOR_LENGTH = 23    # m
W_COMPLIANCE_STEER = 24   # rad, + left
W_COMPLIANCE_CAMBER = 25  # rad, + top outward (SAE)
N_SUSPENSION = 10
# ... and the corner's torques
W_DRIVE_TORQUE = 26       # N m, on the spin axis
W_BRAKE_TORQUE = 27       # N m, signed, on the spin axis
W_STRIDE = 28
N_OUT = O_CORNERS + 4 * W_STRIDE
#: where each corner's block starts
CORNER_BLOCKS = tuple(O_CORNERS + j * W_STRIDE for j in range(4))

#: aux offsets (state.py A_*) copied into the corner block, in the block's order
#: (-1: computed here)
_FROM_AUX = (S.A_FZ, S.A_FX, S.A_FY, S.A_ALPHA, S.A_KAPPA, S.A_SLIDING, S.A_UTIL, S.A_CONTACT,
             S.A_CONTACT + 1, S.A_CONTACT + 2, -1, -1, S.A_STEER, S.A_IN_CONTACT, S.A_MZ, S.A_MX,
             -1, -1, -1, S.A_SPRING, S.A_DAMPER, S.A_STOP, S.A_ARB, S.A_ACT_LEN, S.A_COMP_STEER,
             S.A_COMP_CAMBER, S.A_TDRIVE, S.A_TBRAKE)
#: the steering outputs (state.py STO_*) in STEERING_FIELDS order
_STEERING = (S.STO_WHEEL_ANGLE, S.STO_WHEEL_RATE, S.STO_WHEEL_TORQUE, S.STO_COLUMN_TORQUE, S.STO_RACK,
             S.STO_RACK_RATE, S.STO_RACK_FORCE, S.STO_ASSIST)


@njit(**_JIT)
def readout(x, aux, disc, pt, gear, gravity, side, wheel_z0, out):
    """Fill ``out`` (N_OUT) at state ``x`` from ``aux`` (an evaluation's outputs at x,
    accelerations included), the modes ``disc``, the driveline parameters ``pt``, the
    gear in force, g (m/s^2), each corner's side (+1 left, -1 right: camber to SAE) and
    its wheel-centre design height in base_link (m)."""
    q = S.I_QUAT
    R = quat_to_R(x[q], x[q + 1], x[q + 2], x[q + 3])
    od = odometry(x)
    for i in range(13):
        out[i] = od[i]                        # position, orientation, v_B, w_B
    yaw, out[O_ROLL], out[O_PITCH] = euler_zxy_of_R(R)
    out[O_YAW] = yaw
    a = S.A_ACC_S
    c, s = math.cos(yaw), math.sin(yaw)
    ax = c * aux[a] - s * aux[a + 1]
    ay = s * aux[a] + c * aux[a + 1]
    az = aux[a + 2]
    out[O_ACCELERATION_INERTIAL] = ax
    out[O_ACCELERATION_INERTIAL + 1] = ay
    out[O_ACCELERATION_INERTIAL + 2] = az
    fz = az + gravity                         # proper acceleration = a - g, g pointing down
    for i in range(3):                        # R_IB^T (a + g e_z)
        out[O_IMU_ACCELERATION + i] = R[i] * ax + R[3 + i] * ay + R[6 + i] * fz
    v = S.I_VEL
    out[O_SPEED] = math.sqrt(x[v] * x[v] + x[v + 1] * x[v + 1])
    out[O_LATERAL_ACCELERATION] = R[1] * ax + R[4] * ay + R[7] * az
    d = S.A_DRIVELINE
    out[O_ENGINE_SPEED] = x[S.I_ENGINE]
    out[O_ENGINE_TORQUE] = aux[d + pw.DRV_ENGINE_TORQUE]
    out[O_CLUTCH_ENGAGEMENT] = aux[d + pw.DRV_CLUTCH_ENGAGEMENT]
    i_tot, _ = pw.gear_ratio(pt, gear)
    w_in = 0.0
    for k in range(4):
        w_in += pt[pw.P_SHARE + k] * x[S.I_SPIN + k]
    out[O_CLUTCH_SLIP_SPEED] = x[S.I_ENGINE] - i_tot * w_in
    out[O_CLUTCH_LOCKED] = 1.0 if disc[pw.D_CLUTCH_LOCKED] != 0 else 0.0
    out[O_ENGINE_STALLED] = 1.0 if disc[pw.D_STALLED] != 0 else 0.0
    out[O_THROTTLE_APPLIED] = aux[d + pw.DRV_THROTTLE]
    for k in range(4):
        out[O_HALF_SHAFT_TORQUE + k] = aux[d + pw.DRV_DRIVE_TORQUE + k]
    for k in range(8):
        out[O_STEERING + k] = aux[S.A_STEERING + _STEERING[k]]
    for j in range(4):
        b = j * S.A_STRIDE
        o = O_CORNERS + j * W_STRIDE
        for k in range(W_STRIDE):
            if _FROM_AUX[k] >= 0:
                out[o + k] = aux[b + _FROM_AUX[k]]
        out[o + W_SPIN_RATE] = x[S.I_SPIN + j]
        out[o + W_CAMBER] = side[j] * aux[b + S.A_GAMMA]
        out[o + W_BETA] = x[S.I_BETA + j]
        out[o + W_BETA_RATE] = x[S.I_BETAD + j]
        out[o + W_WHEEL_TRAVEL] = aux[b + S.A_WHEEL_Z] - wheel_z0[j]


@njit(**_JIT)
def evaluate(x, u, P, disc, Q_extra, xdot, aux, work, gear, gravity, side, wheel_z0, out):
    """The evaluation at (x, u) (dynamics.derivative: xdot, aux) and ``readout`` from it,
    in one compiled call (one argument unboxing instead of two: model.VehicleModel.readout);
    False, with ``out`` untouched, if the model cannot be evaluated there."""
    x, u, P, disc, Q_extra, xdot, aux, work, side, wheel_z0, out = borrowed(
        (x, u, P, disc, Q_extra, xdot, aux, work, side, wheel_z0, out))
    if not dynamics.derivative(x, u, P, disc, Q_extra, xdot, aux, work):
        return False
    readout(x, aux, disc, P[dynamics.PAR_PT], gear, gravity, side, wheel_z0, out)
    return True

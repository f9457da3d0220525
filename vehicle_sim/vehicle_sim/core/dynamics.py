"""The equations of motion: M(q) u_dot = Q(q, u, t) - h(q, u)   (eq. 1).

At every evaluation (``assemble_stage``):

1. the four linkages are solved from their beta (kinematics.py);
2. the mass matrix is assembled by unit accelerations and virtual work
   (eqs. 5, 7-13) and
3. the velocity-dependent inertial terms h (MODEL.md §5) follow from the
   same partial velocities (mass_matrix.py). With option O_VELOCITY_TERMS =
   0, h = 0 but for the spinning wheels' gyroscopic moment: the paper's
   M q_dd = F;
4. the loads add Q (loads.py; the contact and the tyre law in contact.py,
   the driveline in powertrain.py; weight is -g times column 3 of M);
5. M is factored (Cholesky; it must be positive definite) and solved
   (``derivative``).

Everything is assembled with vector components in the body frame B (the
parts' kinematics are solved there) and rotated to the step frame S once at
the end (``to_step_frame``): the generalized speeds are the same physical
quantities, only the components of rows and columns 0-5 differ by R_SB.
Frames and names: core/__init__.py.

The steering (steering.py): with a compliant column the rack travel r is the
eleventh generalized coordinate (row and column state.GEN_RACK), held by the
column against the generalized force of every front-corner load on it, and
all eleven rows are solved; with a rigid column r = G delta_H is prescribed,
the first ten rows are solved exactly as without it and the rack row yields
the force the steering gear supplies (``steering.rigid_reaction``). The loop
with the tyre forces is closed through states: the tyre forces and moments at
an evaluation follow from the deflection states and the pose (the rack travel
among its coordinates), the rack's acceleration from them; nothing is iterated.
Compliance steer and camber (compliance.py) turn the wheels' spin axes right
after the linkage solve, from their filter states.

The paper mode of the powertrain (``powertrain.P_PAPER_MODE``) switches the
driveline to the paper's (engine locked to the free-rolling wheels, no spin
dynamics; ``_driveline``) and the wheel loads to its torque-to-contact-force
law (``_wheel_loads``); everything else is shared.

Cost: the pieces called once per evaluation (``mass_matrix.add_corners``,
``loads.add_actuators``, ``contact.add_contacts``, ``_driveline``,
``_wheel_loads``...) are inlined into ``assemble_stage`` (``inline='always'``) and
loop over the corners themselves; what they do per corner or per part is
either inlined arithmetic on tuples or an ordinary call taking tuples
(loads.py). The compiled entry points (integrators.integrate, integrators._f)
borrow every array they are given (core/borrow.py): numba would otherwise count
the references to every array an inlined function receives and to every view,
some 540 calls per evaluation, which cost 13 % of it (borrow.py).

Per RK4 step (integrators.py) the first stage is a full evaluation (its aux are the
step's outputs) and the three others are lean ones (``derivative_stage`` without
``outputs``): they leave out what only aux shows (the contact geometry in I, the
camber and slip angles the Magic Formula does not need, the rigid column's reaction)
and, with a rigid column, the rack's row and column of M, Q and h (the rack rate is 0,
and that row only yields the reaction): the same xdot, less work. The solve
(``arrow_solve``) eliminates the four beta rows first: they couple to each other only
on the diagonal.
"""
import math

import numpy as np
from numba import njit

from . import compliance
from . import contact as ct
from . import kinematics as kin
from . import linalg3 as la
from . import loads
from . import mass_matrix as mm
from . import powertrain as pw
from . import state as S
from . import steering as st
from . import vehicle as vp
from .borrow import unliteral
from .tires import models as tm

_JIT = dict(cache=True, nogil=True, error_model="numpy")
_INLINE = dict(_JIT, inline="always")

# the parameter tuple P (model.VehicleModel.P, ``make_params``)
(PAR_OPTS, PAR_TERRAIN, PAR_HP, PAR_INFO, PAR_AXIS0, PAR_PART_MASS, PAR_PART_INERTIA, PAR_ACT,
 PAR_ACT_TABLE, PAR_TIRE, PAR_ARB, PAR_AERO, PAR_CHASSIS, PAR_TH, PAR_MF, PAR_PT, PAR_STEER,
 PAR_COMP) = range(18)
N_PAR = 18

# rows of the driveline work array ``dwk`` (N_DWK, 4): powertrain.driveline's
# work rows, then the wheels' inputs to it
DWK_TYRE_TORQUE = pw.N_WK           # torque of the tyre on each wheel's spin (N m)
DWK_SPIN_INERTIA = pw.N_WK + 1      # kg m^2
DWK_SPIN = pw.N_WK + 2              # the wheels' spin (free rolling in paper mode), rad/s
N_DWK = pw.N_WK + 3

N_CW = ct.N_CW
PAPER_FOLLOW_TIME = 0.01    # s: in paper mode the spin and engine states follow the free-rolling
                            # values with this time constant (they carry no dynamics there)

_V = S.GEN_V
_W = S.GEN_W
_BETA = S.GEN_BETA


def make_params(opts, terrain, p):
    """The parameter tuple P of the compiled core from the options, the packed
    terrain and a vehicle.Packed (PAR_* index it)."""
    return (opts, terrain, p.hp, p.info, p.axis0, p.part_mass, p.part_inertia_dyn, p.act,
            p.act_table, p.tire, p.arb, p.aero, p.chassis, p.th, p.mf, p.pt, p.steer, p.comp)


@njit(**_JIT)
def quat_to_R(qx, qy, qz, qw):
    """R_IB (9-tuple, row major) of the unit quaternion q_IB = (x, y, z, w)."""
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    qx /= n
    qy /= n
    qz /= n
    qw /= n
    return (1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw),
            2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw),
            2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy))


@njit(**_JIT)
def euler_zxy_of_R(R):
    """(yaw, roll, pitch) of R_IB = Rz(yaw) Rx(roll) Ry(pitch) (9-tuple, row major)."""
    return math.atan2(-R[1], R[4]), math.asin(max(-1.0, min(1.0, R[7]))), math.atan2(-R[6], R[8])


@njit(**_JIT)
def odometry(x):
    """(position, orientation (x, y, z, w), v_B, w_B) of the chassis: its CG position and
    velocity and its angular velocity, the two velocities in the body frame (R_IB^T v_I,
    R_IB^T w_I), as one 13-tuple of floats -- what odometry publishes, in one compiled call
    (Simulator.outputs() takes its body velocities from here too)."""
    q = S.I_QUAT
    R = quat_to_R(x[q], x[q + 1], x[q + 2], x[q + 3])
    v, w = S.I_VEL, S.I_OMEGA
    return (x[0], x[1], x[2], x[q], x[q + 1], x[q + 2], x[q + 3],
            R[0] * x[v] + R[3] * x[v + 1] + R[6] * x[v + 2],
            R[1] * x[v] + R[4] * x[v + 1] + R[7] * x[v + 2],
            R[2] * x[v] + R[5] * x[v + 1] + R[8] * x[v + 2],
            R[0] * x[w] + R[3] * x[w + 1] + R[6] * x[w + 2],
            R[1] * x[w] + R[4] * x[w + 1] + R[7] * x[w + 2],
            R[2] * x[w] + R[5] * x[w + 1] + R[8] * x[w + 2])


@njit(**_JIT)
def step_frame(R_IB):
    """Yaw of the step frame, R_IS and R_SB (MODEL.md §1: body y in the Y-Z half-plane)."""
    yaw = math.atan2(-R_IB[1], R_IB[4])       # -R_IB[0, 1], R_IB[1, 1]: body y seen from above
    c = math.cos(yaw)
    s = math.sin(yaw)
    R_IS = (c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    R_SI = (c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
    return yaw, R_IS, la.matmul(R_SI, R_IB)


@njit(**_INLINE)
def assemble_stage(x, u, P, disc, Q_extra, M, Q, h, aux, scratch, K, ext, cw, dwk, KR, outputs):
    """Kinematics, mass matrix, bias terms and generalized forces at (x, u).

    ``P`` is the parameter tuple (``make_params``), ``disc`` the discrete
    modes (powertrain.D_*). Fills M (N_GEN, N_GEN), Q (N_GEN), h (N_GEN), aux
    (N_AUX), the per-corner kinematics K (4, N_K) and their rack partials KR
    (4, steering.N_KR), and ``ext`` (N_X - N_MECH): the time derivatives of the
    wheel-spin, engine, tyre-deflection, steering and compliance states (the
    rack's acceleration is set by ``derivative``). ``cw`` (4, N_CW) and ``dwk``
    (N_DWK, 4) are work arrays. Returns (ok, R_IS): ok False if a linkage cannot
    be assembled; R_IS the step frame's rotation, for ``derivative``.

    Without ``outputs`` the pure outputs of the contacts (their points, velocities and
    frames in I, steer and camber angles: ``contact.add_contacts``) are not written to
    aux: the RK4 stages after the first need none of them (the integrator keeps the
    first stage's aux), and nothing computed from them enters the derivative.
    """
    (opts, terr, hp, info, axis0, pmass, pinertia, act, act_tab, tire, arb, aero, chassis,
     th, p_mf, pt, steer, comp) = P
    R_IB_q = quat_to_R(x[S.I_QUAT], x[S.I_QUAT + 1], x[S.I_QUAT + 2], x[S.I_QUAT + 3])
    yaw, R_IS, R_SB = step_frame(R_IB_q)
    v_IB_S = la.matTvec(R_IS, (x[S.I_VEL], x[S.I_VEL + 1], x[S.I_VEL + 2]))
    w_IB_S = la.matTvec(R_IS, (x[S.I_OMEGA], x[S.I_OMEGA + 1], x[S.I_OMEGA + 2]))
    v_IB_B = la.matTvec(R_SB, v_IB_S)
    w_IB_B = la.matTvec(R_SB, w_IB_S)
    torque_mode = opts[S.O_STEER_TORQUE] != 0
    compliant, rack, rack_rate, swa, swa_rate = st.steering_inputs(steer, x, u, torque_mode)
    # the rack's row and column: a coordinate with a compliant column; with a rigid one
    # only for its reaction (an output). Without them, KR keeps the values of the last
    # evaluation that had them (finite): every load multiplies them by the rigid rack's
    # rate 0 or adds to the rack's row, which the 10-row solve does not read.
    rack_terms = compliant or outputs
    vel_terms = opts[S.O_VELOCITY_TERMS] != 0
    for i in range(S.N_GEN):
        Q[i] = 0.0
        h[i] = 0.0
        for k in range(S.N_GEN):
            M[i, k] = 0.0

    # 1. the linkages, the compliance turn of the wheels, the rack partials
    for j in range(4):
        if not kin.corner_kinematics(hp[j], info[j], axis0[j], x[S.I_BETA + j], rack,
                                     kin.FD_STEP, scratch, K[j]):
            return False, R_IS
        # a rigid column's rack rate is 0: no second-order rack partials (steering.py),
        # and no rack partials at all where its reaction is not wanted (rack_terms)
        if rack_terms:
            st.rack_partials_opt(hp, info, K, KR, j, rack, compliant)
    compliance.apply(K, x, comp)
    # 2.-3. mass matrix and velocity terms (B components, upper triangle)
    mm.add_chassis(M, h, chassis, w_IB_B, vel_terms)
    mm.add_corners(M, h, K, KR, info, x, pmass, pinertia, w_IB_B, rack_rate, vel_terms, rack_terms)
    if compliant:
        M[S.GEN_RACK, S.GEN_RACK] += steer[vp.ST_RACK_MASS]

    # the contact geometry uses R_IB through the step frame (R_IS R_SB: the same
    # rotation as R_IB_q, rounded differently)
    R_IB = la.matmul(R_IS, R_SB)
    p_IB = (x[S.I_POS], x[S.I_POS + 1], x[S.I_POS + 2])
    tires_on = opts[S.O_TIRES] != 0
    paper_mode = pt[pw.P_PAPER_MODE] != 0.0

    # 4. the loads (numbered as in MODEL.md §4), first pass: actuators (7), normal and
    # interface forces (1-4), the tyre law
    loads.add_actuators(Q, aux, hp, info, act, act_tab, K, KR, x, u, rack_rate)
    ct.add_contacts(Q, aux, cw, ext, x, u, disc, terr, tire, th, p_mf, info, K, KR, comp, R_IB, p_IB,
                    v_IB_B, w_IB_B, rack_rate, tires_on, paper_mode, outputs)
    # the steering gear on the rack (a compliant column), or the outputs of the rigid one
    if compliant:
        st.gear_load(Q, aux, ext, steer, x, u, rack, rack_rate, swa, swa_rate, torque_mode)
    else:
        for i in range(S.I_RACK - S.N_MECH, S.I_SWAD - S.N_MECH + 1):
            ext[i] = 0.0
        st.rigid_outputs(aux, steer, swa)       # the reaction follows the solve (derivative)

    # the driveline: wheel-spin and engine accelerations, drive and brake torques
    drv = aux[S.A_DRIVELINE:S.A_DRIVELINE + pw.N_DRV]
    if tires_on:
        _driveline(x, u, disc, pt, th, cw, dwk, drv, ext, paper_mode)
    else:
        for i in range(pw.N_DRV):
            drv[i] = 0.0
        for j in range(4):
            ext[S.I_SPIN - S.N_MECH + j] = 0.0
        ext[S.I_ENGINE - S.N_MECH] = 0.0

    # second pass: tyre forces and shaft/brake torques (1-3; eqs. 14, 15), anti-roll bars (7)
    if tires_on:
        _wheel_loads(Q, h, aux, K, KR, cw, drv, th, hp, x, w_IB_B, rack_rate, paper_mode)
    loads.add_anti_roll_bars(Q, aux, K, hp, arb)

    to_step_frame(M, Q, h, R_SB)

    # weight (5): -g times column 3 of M (exact for every mass of the system); user loads
    grav = chassis[vp.CH_GRAVITY]
    for i in range(S.N_GEN):
        Q[i] += Q_extra[i] - grav * M[i, _V + la.Z]

    # aerodynamics (6)
    if opts[S.O_AERO] != 0:
        fa = loads.aero_load(Q, aero, R_SB, v_IB_S)
        for i in range(3):
            aux[S.A_AERO + i] = fa[i]
    aux[S.A_YAW] = yaw
    return True, R_IS


@njit(**_INLINE)
def _driveline(x, u, disc, pt, th, cw, dwk, drv, ext, paper_mode):
    """The driveline from the tyres' torques on the wheels (pass 1): fills
    ``drv`` (powertrain.DRV_*) and the spin and engine rates in ``ext``."""
    tq = dwk[DWK_TYRE_TORQUE]
    Iw = dwk[DWK_SPIN_INERTIA]
    ws = dwk[DWK_SPIN]
    for j in range(4):
        tq[j] = cw[j, ct.CW_SPIN_TORQUE]
        Iw[j] = th[j, tm.TH_SPIN_INERTIA]
        ws[j] = cw[j, ct.CW_FREE_SPIN] if paper_mode else cw[j, ct.CW_SPIN]
    gear = int(round(u[S.U_GEAR]))
    w_e = x[S.I_ENGINE]
    if paper_mode:
        w_e = pw.paper_driveline(pt, ws, u[S.U_THROTTLE], u[S.U_BRAKE_PEDAL], gear, drv)
        # the spin and engine states just follow the free-rolling values
        for j in range(4):
            ext[S.I_SPIN - S.N_MECH + j] = (cw[j, ct.CW_FREE_SPIN] - cw[j, ct.CW_SPIN]) / PAPER_FOLLOW_TIME
        ext[S.I_ENGINE - S.N_MECH] = (w_e - x[S.I_ENGINE]) / PAPER_FOLLOW_TIME
    else:
        pw.driveline(pt, disc, w_e, ws, u[S.U_THROTTLE], u[S.U_BRAKE_PEDAL], u[S.U_CLUTCH], gear,
                     tq, Iw, drv, dwk)
        for j in range(4):
            ext[S.I_SPIN - S.N_MECH + j] = drv[pw.DRV_WHEEL_ACC + j]
        ext[S.I_ENGINE - S.N_MECH] = drv[pw.DRV_ENGINE_ACC]


@njit(**_INLINE)
def _wheel_loads(Q, h, aux, K, KR, cw, drv, th, hp, x, w_IB_B, rack_rate, paper_mode):
    """Every corner's tyre force and shaft and brake torques (pass 2; eqs. 14,
    15): the paper's law (torques straight to the contact) or the spinning wheel."""
    for j in range(4):
        base = j * S.A_STRIDE
        p_BP = (cw[j, ct.CW_CONTACT], cw[j, ct.CW_CONTACT + 1], cw[j, ct.CW_CONTACT + 2])
        heading_B = (cw[j, ct.CW_HEADING], cw[j, ct.CW_HEADING + 1], cw[j, ct.CW_HEADING + 2])
        lateral_B = (cw[j, ct.CW_LATERAL], cw[j, ct.CW_LATERAL + 1], cw[j, ct.CW_LATERAL + 2])
        T_d = drv[pw.DRV_DRIVE_TORQUE + j]
        T_b = drv[pw.DRV_BRAKE_TORQUE + j]
        fx = cw[j, ct.CW_FX]
        if paper_mode:
            fx = ct.paper_longitudinal_force(T_d, T_b, cw[j, ct.CW_LOADED_RADIUS], cw[j, ct.CW_RR_FORCE],
                                             aux[base + S.A_FZ], aux[base + S.A_MU], th[j, tm.TH_MU_S])
            aux[base + S.A_FX] = fx
        f_T = la.add(la.scale(fx, heading_B), la.scale(cw[j, ct.CW_FY], lateral_B))
        wheel = st.wheel(K, KR, j)
        if paper_mode:
            loads.add_wheel_loads_paper(Q, j, wheel, f_T, fx, p_BP, heading_B, T_d, T_b)
        else:
            p_BSi = (hp[j, kin.HP_SHAFT_INNER, la.X], hp[j, kin.HP_SHAFT_INNER, la.Y],
                     hp[j, kin.HP_SHAFT_INNER, la.Z])
            loads.add_wheel_loads_spinning(Q, j, wheel, p_BSi, f_T, p_BP, T_d, T_b)
            mm.add_wheel_gyroscopic(h, j, wheel, th[j, tm.TH_SPIN_INERTIA], x[S.I_SPIN + j],
                                    x[S.I_BETAD + j], rack_rate, w_IB_B)
        aux[base + S.A_TDRIVE] = T_d
        aux[base + S.A_TBRAKE] = T_b


@njit(**_JIT)
def to_step_frame(M, Q, h, R):
    """Turn the B-component assembly into S components (R = R_SB) and symmetrize.

    With T = blockdiag(R, R, I_4): M_S = T M_B T^T, Q_S = T Q_B, h_S = T h_B.
    Only the upper triangle of M_B is filled on entry.
    """
    for a in range(S.N_GEN):
        for b in range(a + 1, S.N_GEN):
            M[b, a] = M[a, b]
    for blk in range(2):
        o = _V + 3 * blk            # the translation rows, then the rotation rows (_W)
        # rows o..o+2, all columns: left-multiply by R
        for col in range(S.N_GEN):
            v = (M[o, col], M[o + 1, col], M[o + 2, col])
            w = la.matvec(R, v)
            M[o, col] = w[0]
            M[o + 1, col] = w[1]
            M[o + 2, col] = w[2]
        for vecarr in (Q, h):
            w = la.matvec(R, (vecarr[o], vecarr[o + 1], vecarr[o + 2]))
            vecarr[o] = w[0]
            vecarr[o + 1] = w[1]
            vecarr[o + 2] = w[2]
    for blk in range(2):
        o = _V + 3 * blk
        # columns o..o+2, all rows: right-multiply by R^T
        for row in range(S.N_GEN):
            v = (M[row, o], M[row, o + 1], M[row, o + 2])
            w = la.matvec(R, v)
            M[row, o] = w[0]
            M[row, o + 1] = w[1]
            M[row, o + 2] = w[2]


@njit(**_INLINE)
def _cholesky(A, L, n):
    """Lower Cholesky factor of A's first n rows and columns (lower triangle read) into
    L, which may be A itself (each element is read before it is written); False at a
    pivot <= 0 (a NaN passes)."""
    for i in range(n):
        for k in range(i + 1):
            s = A[i, k]
            for p in range(k):
                s -= L[i, p] * L[k, p]
            if i == k:
                if s <= 0.0:
                    return False
                L[i, i] = math.sqrt(s)
            else:
                L[i, k] = s / L[k, k]
    return True


@njit(**_JIT)
def cholesky_solve(M, b, out, L, n):
    """Solve M out = b over the first n rows and columns, M symmetric positive
    definite there; False if it is not."""
    if not _cholesky(M, L, n):
        return False
    for i in range(n):
        s = b[i]
        for p in range(i):
            s -= L[i, p] * out[p]
        out[i] = s / L[i, i]
    for i in range(n - 1, -1, -1):
        s = out[i]
        for p in range(i + 1, n):
            s -= L[p, i] * out[p]
        out[i] = s / L[i, i]
    return True


@njit(**_JIT)
def arrow_solve(M, b, out, L, n):
    """Solve M out = b over the first n rows and columns (n = N_GEN_RIGID or N_GEN) by
    the known zeros of M: the four beta rows couple to each other only on the diagonal
    (mass_matrix.py), so they are eliminated first (their Schur complement) and only the
    chassis rows and the rack's, 6 or 7, are factored (Cholesky). The same solution as
    ``cholesky_solve`` up to rounding; False if M is not positive definite there
    (a pivot of either step <= 0; a NaN passes, as there, and shows as a non-finite
    state). ``L`` (N_GEN, N_GEN) is work: rows 0-6 the
    factor, row 8 the reduced right-hand side, row 9 the beta pivots' reciprocals."""
    nr = n - 4                                  # chassis rows, then the rack's if n = 11
    for k in range(4):
        d = M[_BETA + k, _BETA + k]
        if d <= 0.0:            # as cholesky_solve: a NaN passes, and the state turns non-finite
            return False
        L[9, k] = 1.0 / d
    # Schur complement of the beta block, lower triangle, into L[:nr, :nr]
    for a in range(nr):
        ia = a if a < 6 else S.GEN_RACK
        for c in range(a + 1):
            ic = c if c < 6 else S.GEN_RACK
            s = M[ia, ic]
            for k in range(4):
                s -= M[ia, _BETA + k] * M[ic, _BETA + k] * L[9, k]
            L[a, c] = s
        r = b[ia]
        for k in range(4):
            r -= M[ia, _BETA + k] * b[_BETA + k] * L[9, k]
        L[8, a] = r
    if not _cholesky(L, L, nr):                 # in place
        return False
    # forward and back substitution for the chassis (and rack) rows
    for i in range(nr):
        s = L[8, i]
        for p in range(i):
            s -= L[i, p] * L[8, p]
        L[8, i] = s / L[i, i]
    for i in range(nr - 1, -1, -1):
        s = L[8, i]
        for p in range(i + 1, nr):
            s -= L[p, i] * L[8, p]
        L[8, i] = s / L[i, i]
        out[i if i < 6 else S.GEN_RACK] = L[8, i]
    # the beta rows from them
    for k in range(4):
        s = b[_BETA + k]
        for a in range(nr):
            ia = a if a < 6 else S.GEN_RACK
            s -= M[_BETA + k, ia] * out[ia]
        out[_BETA + k] = s * L[9, k]
    return True


@njit(**_JIT)
def derivative(x, u, P, disc, Q_extra, xdot, aux, work):
    """dx/dt of the state (state.py layout). Returns False on failure
    (linkage out of range or M not positive definite); xdot is then NaN."""
    return derivative_stage(x, u, P, disc, Q_extra, xdot, aux, work, unliteral(True))


@njit(**_JIT)
def derivative_stage(x, u, P, disc, Q_extra, xdot, aux, work, outputs):
    """``derivative``; without ``outputs`` the evaluation leaves out what only aux
    shows (``assemble_stage``, and the rigid column's reaction): xdot is the same.

    An empty ``xdot`` asks for the assembly alone (model.VehicleModel.evaluate): M, Q, h
    and aux in ``work`` as ``assemble_stage`` leaves them, nothing solved. The same
    compiled function serves it, so the first compile types the evaluation once for
    both (about 45 s of numba's time on an empty cache when ``evaluate`` had its own)."""
    M, Q, h, L, udot, scratch, K, ext, cw, dwk, KR = work
    ok, R_IS = assemble_stage(x, u, P, disc, Q_extra, M, Q, h, aux, scratch, K, ext, cw, dwk, KR,
                              outputs)
    if xdot.shape[0] == 0:
        return ok
    steer = P[PAR_STEER]
    compliant = steer[vp.ST_COMPLIANT] != 0.0
    if ok:
        for i in range(S.N_GEN):
            Q[i] -= h[i]
        if compliant:
            ok = arrow_solve(M, Q, udot, L, S.N_GEN)
        else:
            ok = arrow_solve(M, Q, udot, L, S.N_GEN_RIGID)
            udot[S.GEN_RACK] = 0.0
            if ok and outputs:
                st.rigid_reaction(aux, steer, M, Q, udot, u[S.U_STEER])
    if not ok:
        for i in range(xdot.shape[0]):
            xdot[i] = math.nan
        return False
    # u_dot is in S: the chassis accelerations back to I for the state
    a_IB_I = la.matvec(R_IS, (udot[_V], udot[_V + 1], udot[_V + 2]))
    alpha_IB_I = la.matvec(R_IS, (udot[_W], udot[_W + 1], udot[_W + 2]))
    for i in range(3):
        xdot[S.I_POS + i] = x[S.I_VEL + i]
        xdot[S.I_VEL + i] = a_IB_I[i]
        xdot[S.I_OMEGA + i] = alpha_IB_I[i]
        aux[S.A_ACC_S + i] = udot[_V + i]
        aux[S.A_ALPHA_S + i] = udot[_W + i]
    # q_dot = 1/2 [w_IB_I, 0] (x) q   (quaternion (x, y, z, w))
    qx, qy, qz, qw = x[S.I_QUAT], x[S.I_QUAT + 1], x[S.I_QUAT + 2], x[S.I_QUAT + 3]
    wx, wy, wz = x[S.I_OMEGA], x[S.I_OMEGA + 1], x[S.I_OMEGA + 2]
    xdot[S.I_QUAT] = 0.5 * (wx * qw + wy * qz - wz * qy)
    xdot[S.I_QUAT + 1] = 0.5 * (wy * qw + wz * qx - wx * qz)
    xdot[S.I_QUAT + 2] = 0.5 * (wz * qw + wx * qy - wy * qx)
    xdot[S.I_QUAT + 3] = 0.5 * (-wx * qx - wy * qy - wz * qz)
    for j in range(4):
        xdot[S.I_BETA + j] = x[S.I_BETAD + j]
        xdot[S.I_BETAD + j] = udot[_BETA + j]
    for i in range(S.N_X - S.N_MECH):
        xdot[S.N_MECH + i] = ext[i]
    xdot[S.I_RACKD] = udot[S.GEN_RACK]
    return True


def make_work():
    """Work arrays of ``derivative`` (no allocation on the hot path)."""
    return (np.zeros((S.N_GEN, S.N_GEN)), np.zeros(S.N_GEN), np.zeros(S.N_GEN),
            np.zeros((S.N_GEN, S.N_GEN)), np.zeros(S.N_GEN), np.zeros((3, kin.N_POSE)),
            np.zeros((4, kin.N_K)), np.zeros(S.N_X - S.N_MECH), np.zeros((4, N_CW)),
            np.zeros((N_DWK, 4)), np.zeros((4, st.N_KR)))

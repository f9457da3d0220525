"""Generalized-force contributions ("the seven loads", MODEL.md §4).

Each built-in load is a compiled function that adds its contribution to the
generalized force vector Q (rows state.GEN_*) by virtual work. They all go
through the same two rules, with every vector in one frame (B while the
assembly runs, S for the aerodynamics):

* a force f applied at a point C of a suspension part of corner j:
  Q[V] += f, Q[W] += p_BC x f, Q[BETA + j] += f . Jv_BC  (eqs. 14, 15),
  Q[RACK] += f . Jr_BC;
* a moment t on that part A: Q[W] += t, Q[BETA + j] += t . Jw_BA (eq. 14),
  Q[RACK] += t . Jr_BA.

(V, W, BETA, RACK: the rows state.GEN_V, GEN_W, GEN_BETA, GEN_RACK.) The rack row
is the steering rack's travel (steering.py): Jr_BC and Jr_BA are the partial
velocity of C and the partial angular velocity of A with respect to it, zero on
corners that are not steered, so the force on the rack is the virtual work of
every load of the front corners (the tyres' forces and moments through the
kingpin geometry, the springs, gravity through M).

Loads acting between the body and one corner's linkage (springs, dampers,
stops, anti-roll bars) cancel in rows 0..5 and enter only their own rows
as F dl/dbeta (eq. 16). Weight is -g times column 3 of M (MODEL.md §4.5)
and is applied in dynamics.py once M is built.

A user load written in Python (an active suspension law, another tyre) is
added through ``vehicle_sim.core.model.LoadModel`` without touching these.

Points of a corner (core/__init__.py notation, B components, from the
chassis CG): Wo the wheel centre, P the contact point, U the upright (it
carries the wheel), ``a_B`` the spin axis. ``wheel`` tuples are
(p_BWo, Jv_BWo, a_B, Jw_BU, Jr_BWo, Jr_BU) (steering.wheel): the beta partials
of kin_layout.wheel followed by the rack partials of Wo and U.
"""
import math

from numba import njit

from . import kin_layout as kl
from . import kinematics as kin
from . import linalg3 as la
from . import state as S
from . import steering as st
from . import vehicle as vp
from .powertrain import interp as _interp   # one table interpolation for every load

_JIT = dict(cache=True, nogil=True, error_model="numpy")
_INLINE = dict(_JIT, inline="always")

_V = S.GEN_V
_W = S.GEN_W
_BETA = S.GEN_BETA
_RACK = S.GEN_RACK
_ZERO = (0.0, 0.0, 0.0)


@njit(**_JIT)
def apply_point_force(Q, j, f, p_BC, Jv_BC, Jr_BC):
    """Force f at point C (p_BC from the chassis CG) of a part of corner j,
    moving with d p_BC / d beta_j = Jv_BC and d p_BC / d r = Jr_BC (j < 0: a
    chassis point); all in one frame."""
    for a in range(3):
        Q[_V + a] += f[a]
    m = la.cross(p_BC, f)
    for a in range(3):
        Q[_W + a] += m[a]
    if j >= 0:
        Q[_BETA + j] += la.dot(f, Jv_BC)
        Q[_RACK] += la.dot(f, Jr_BC)


@njit(**_JIT)
def apply_moment(Q, j, t, Jw_BA, Jr_BA):
    """A moment t on a part A of corner j (j < 0: on the chassis)."""
    for a in range(3):
        Q[_W + a] += t[a]
    if j >= 0:
        Q[_BETA + j] += la.dot(t, Jw_BA)
        Q[_RACK] += la.dot(t, Jr_BA)


@njit(**_JIT)
def apply_bearing_force(Q, j, f, p_BP, wheel, spinning):
    """A contact force f at P transferred to the wheel bearing (eq. 14): the
    corner's row sees the force at the bearing and its moment about the wheel
    centre Wo less the spin-axis part, which the half-shaft carries (paper) or
    which turns the wheel's own spin state (``spinning``). Rows 0-5: the force
    at the contact with its full moment (paper: the shaft's reaction closes on
    the body), or without the spin-axis part when the wheel spins as a state
    of its own (that part is in the spin equation, not on the body).
    ``wheel``: steering.wheel."""
    p_BWo, Jv_BWo, a_B, Jw_BU, Jr_BWo, Jr_BU = wheel
    m = la.cross(la.sub(p_BP, p_BWo), f)
    m_bearing = la.axpy(-la.dot(m, a_B), a_B, m)
    apply_point_force(Q, -1, f, p_BWo, _ZERO, _ZERO)
    m_row = m_bearing if spinning else m
    for a in range(3):
        Q[_W + a] += m_row[a]
    Q[_BETA + j] += la.dot(f, Jv_BWo) + la.dot(m_bearing, Jw_BU)
    Q[_RACK] += la.dot(f, Jr_BWo) + la.dot(m_bearing, Jr_BU)


@njit(**_JIT)
def apply_tyre_couple(Q, j, t, wheel, spinning):
    """The tyre's contact moments (Mx, Mz; tires/models.py) as a couple t on the
    wheel, treated as the tyre force's moment is in ``apply_bearing_force``: the
    part off the spin axis loads the upright, so Mz reaches the steering (the
    rack row) and Mx the suspension; the part about the spin axis ((n . a) Mz,
    n . a ~ the sine of the camber) cannot load the upright through the
    bearing: carried by the half-shaft to the body on the paper's wheel, and
    left out of a spinning wheel's equation, whose tyre torque is Fx r_l and
    the rolling resistance (as the lateral force's spin-axis moment at a
    cambered wheel is)."""
    _, _, a_B, Jw_BU, _, Jr_BU = wheel
    t_U = la.axpy(-la.dot(t, a_B), a_B, t)
    t_row = t_U if spinning else t
    for a in range(3):
        Q[_W + a] += t_row[a]
    Q[_BETA + j] += la.dot(t_U, Jw_BU)
    Q[_RACK] += la.dot(t_U, Jr_BU)


@njit(**_INLINE)
def actuator_force(act, act_tab, j, k, length, rate, active):
    """Spring, damper and stop forces of actuator k of corner j (N, + pushes its
    ends apart); ``act``, ``act_tab``: the packed parameters of all actuators
    (vehicle.A_*, vehicle.AT_*), read in place (no array views: see dynamics.py).

    Spring: linear ``preload + k (l_design - l)`` or a force-vs-length table.
    Damper: ``-c dl/dt`` or a force-vs-extension-velocity table.
    Stops: bump ``k_b (l_b - l)^n`` below l_b (plus optional damping on
    closing), rebound ``-k_r (l - l_r)^n`` above l_r.
    """
    fs = 0.0
    kind = act[j, k, vp.A_SPRING_KIND]
    if kind == vp.LAW_LINEAR:
        fs = act[j, k, vp.A_PRELOAD] + act[j, k, vp.A_STIFFNESS] * (act[j, k, vp.A_DESIGN_LENGTH] - length)
    elif kind == vp.LAW_TABLE:
        fs = _interp(length, act_tab[j, k, vp.AT_SPRING_LENGTH], act_tab[j, k, vp.AT_SPRING_FORCE],
                     int(act[j, k, vp.A_SPRING_TABLE_N]))
    fd = 0.0
    kind = act[j, k, vp.A_DAMPER_KIND]
    if kind == vp.LAW_LINEAR:
        fd = -act[j, k, vp.A_DAMPING] * rate
    elif kind == vp.LAW_TABLE:
        fd = _interp(rate, act_tab[j, k, vp.AT_DAMPER_SPEED], act_tab[j, k, vp.AT_DAMPER_FORCE],
                     int(act[j, k, vp.A_DAMPER_TABLE_N]))
    fstop = 0.0
    lb = act[j, k, vp.A_BUMP_LENGTH]
    if length < lb:
        fstop = act[j, k, vp.A_BUMP_STIFFNESS] * (lb - length) ** act[j, k, vp.A_BUMP_EXPONENT]
        if rate < 0.0:
            fstop -= act[j, k, vp.A_BUMP_DAMPING] * rate
    lr = act[j, k, vp.A_REBOUND_LENGTH]
    if length > lr:
        fstop -= act[j, k, vp.A_REBOUND_STIFFNESS] * (length - lr) ** act[j, k, vp.A_REBOUND_EXPONENT]
    return fs + active, fd, fstop


@njit(**_JIT)
def actuator_potential(par, tab, length):
    """Potential energy (J) of the conservative part of one actuator."""
    V = 0.0
    kind = par[vp.A_SPRING_KIND]
    if kind == vp.LAW_LINEAR:
        e = length - par[vp.A_DESIGN_LENGTH]
        V = -par[vp.A_PRELOAD] * e + 0.5 * par[vp.A_STIFFNESS] * e * e
    elif kind == vp.LAW_TABLE:
        # -integral of the piecewise-linear (end-clamped) table from the design length
        n = int(par[vp.A_SPRING_TABLE_N])
        a = par[vp.A_DESIGN_LENGTH]
        b = length
        sgn = 1.0
        if b < a:
            a, b = b, a
            sgn = -1.0
        steps = 400
        acc = 0.0
        hstep = (b - a) / steps
        for i in range(steps):
            x0 = a + i * hstep
            acc += 0.5 * hstep * (_interp(x0, tab[vp.AT_SPRING_LENGTH], tab[vp.AT_SPRING_FORCE], n)
                                  + _interp(x0 + hstep, tab[vp.AT_SPRING_LENGTH], tab[vp.AT_SPRING_FORCE], n))
        V = -sgn * acc
    lb = par[vp.A_BUMP_LENGTH]
    if length < lb:
        ex = par[vp.A_BUMP_EXPONENT]
        V += par[vp.A_BUMP_STIFFNESS] * (lb - length) ** (ex + 1.0) / (ex + 1.0)
    lr = par[vp.A_REBOUND_LENGTH]
    if length > lr:
        ex = par[vp.A_REBOUND_EXPONENT]
        V += par[vp.A_REBOUND_STIFFNESS] * (length - lr) ** (ex + 1.0) / (ex + 1.0)
    return V


@njit(**_JIT)
def aero_load(Q, aero, R_SB, v_IB_S):
    """Drag, front/rear lift, side force and pitching moment (rows GEN_V and
    GEN_W, S components; this load is added after the frame change).

    Still air; v_IB_S is the chassis CG velocity. Forces are written in the body
    frame B and rotated to S. Drag opposes the air-relative velocity and acts
    at the reference height above the chassis CG; lift acts at the axles.
    Returns the total aerodynamic force in S.
    """
    v_IB_B = la.matTvec(R_SB, v_IB_S)
    V2 = la.dot(v_IB_B, v_IB_B)
    if V2 < 1e-12:
        return (0.0, 0.0, 0.0)
    V = math.sqrt(V2)
    q = 0.5 * aero[vp.AE_RHO]
    drag_B = la.scale(-q * aero[vp.AE_CDA] * V, v_IB_B)
    sideslip = math.atan2(v_IB_B[la.Y], abs(v_IB_B[la.X]) + 1e-9)
    side_B = (0.0, q * aero[vp.AE_CYA] * V2 * sideslip, 0.0)
    # points of application from the chassis CG: the reference point above it, the axles
    f_S = la.matvec(R_SB, la.add(drag_B, side_B))
    apply_point_force(Q, -1, f_S, la.matvec(R_SB, (0.0, 0.0, aero[vp.AE_Z_REF])), _ZERO, _ZERO)
    lift_front_S = la.matvec(R_SB, (0.0, 0.0, q * aero[vp.AE_CLA_FRONT] * V2))
    lift_rear_S = la.matvec(R_SB, (0.0, 0.0, q * aero[vp.AE_CLA_REAR] * V2))
    apply_point_force(Q, -1, lift_front_S, la.matvec(R_SB, (aero[vp.AE_X_FRONT], 0.0, aero[vp.AE_Z_REF])),
                      _ZERO, _ZERO)
    apply_point_force(Q, -1, lift_rear_S, la.matvec(R_SB, (aero[vp.AE_X_REAR], 0.0, aero[vp.AE_Z_REF])),
                      _ZERO, _ZERO)
    L = aero[vp.AE_X_FRONT] - aero[vp.AE_X_REAR]
    pitch_S = la.matvec(R_SB, (0.0, q * aero[vp.AE_CMA] * L * V2, 0.0))
    for a in range(3):
        Q[_W + a] += pitch_S[a]
    return la.add(f_S, la.add(lift_front_S, lift_rear_S))


# ---------------------------------------------------------------------------
# The loads of one corner, in B components (dynamics.assemble_stage calls them).

@njit(**_INLINE)
def add_actuators(Q, aux, hp, info, act, act_tab, K, KR, x, u, rack_rate):
    """7. Springs, dampers and stops of every corner's actuators (eq. 16), each
    between its body end Eb (fixed in B) and its part end Ep: Q[BETA + j] +=
    F dl/dbeta, and Q[RACK] += F dl/dr where the part end rides on a steered
    upright. Actuator 0 also carries the active force of the input vector.
    Writes the corners' actuator outputs (state.A_SPRING...)."""
    for j in range(4):
        base = j * S.A_STRIDE
        beta_dot = x[S.I_BETAD + j]
        fs_sum = 0.0
        fd_sum = 0.0
        fstop_sum = 0.0
        for k in range(info[j, kin.INFO_N_ACT]):
            row = kin.HP_ACT0 + 2 * k
            p_BEb = (hp[j, row, la.X], hp[j, row, la.Y], hp[j, row, la.Z])
            p_BEp = kl.point(K, j, kl.actuator_block(k))
            Jv_BEp = kl.point_Jv(K, j, kl.actuator_block(k))
            d = la.sub(p_BEp, p_BEb)
            length = la.norm(d)
            dl = la.dot(d, Jv_BEp) / length             # d length / d beta
            o = st.KR_ACT + 3 * k
            dl_r = (d[0] * KR[j, o] + d[1] * KR[j, o + 1] + d[2] * KR[j, o + 2]) / length   # d length / d r
            active = u[S.U_CORNER + S.U_CORNER_STRIDE * j + S.U_ACTIVE] if k == 0 else 0.0
            fs, fd, fstop = actuator_force(act, act_tab, j, k, length, dl * beta_dot + dl_r * rack_rate, active)
            Q[_BETA + j] += (fs + fd + fstop) * dl
            Q[_RACK] += (fs + fd + fstop) * dl_r
            fs_sum += fs
            fd_sum += fd
            fstop_sum += fstop
            if k == 0:
                aux[base + S.A_ACT_LEN] = length
        aux[base + S.A_SPRING] = fs_sum
        aux[base + S.A_DAMPER] = fd_sum
        aux[base + S.A_STOP] = fstop_sum


# The per-corner loads below are ordinary compiled calls, not inlined: an
# inlined function's array arguments become new references that numba counts
# (atomically) and, inside the corner loop, cannot always prune; as calls they
# cost nothing of the kind. They take the wheel geometry as a tuple
# (kin_layout.wheel) rather than the kinematics array for the same reason.

@njit(**_JIT)
def add_interface_forces(Q, j, f_drive, f_brake, f_lat, wheel, heading_B, lateral_B, p_BP, Jv_BP, Jr_BP):
    """1-3. The external contact forces of the input vector (eqs. 14, 15): brake
    and lateral forces at the contact point P, the drive force through the
    wheel bearing (its spin-axis moment carried by the half-shaft)."""
    if f_brake != 0.0 or f_lat != 0.0:
        apply_point_force(Q, j, la.add(la.scale(f_brake, heading_B), la.scale(f_lat, lateral_B)),
                          p_BP, Jv_BP, Jr_BP)
    if f_drive != 0.0:
        apply_bearing_force(Q, j, la.scale(f_drive, heading_B), p_BP, wheel, False)


@njit(**_JIT)
def add_wheel_loads_paper(Q, j, wheel, f_T, fx, p_BP, heading_B, T_d, T_b):
    """The paper's wheel (no spin state): the tyre force f_T (B) at P reaches
    the upright through the bearing without its spin-axis moment, carried by
    the half-shaft (eq. 14) - except the brake's share ``fx T_b / (T_d + T_b)``
    of the longitudinal force, whose caliper reacts on the upright and so
    keeps its spin moment (anti-dive / anti-lift, eq. 14)."""
    p_BWo, _, a_B, Jw_BU, _, Jr_BU = wheel
    apply_bearing_force(Q, j, f_T, p_BP, wheel, False)
    if T_d + T_b != 0.0:
        f_b = fx * T_b / (T_d + T_b)
        m_b = la.cross(la.sub(p_BP, p_BWo), la.scale(f_b, heading_B))
        Q[_BETA + j] += la.dot(m_b, a_B) * la.dot(a_B, Jw_BU)
        Q[_RACK] += la.dot(m_b, a_B) * la.dot(a_B, Jr_BU)


@njit(**_JIT)
def add_wheel_loads_spinning(Q, j, wheel, p_BSi, f_T, p_BP, T_d, T_b):
    """A wheel with its own spin state: the tyre force f_T (B) at P reaches the
    upright through the bearing without its moment about the spin axis, which
    acts on the wheel's spin (eq. 14); the brake torque T_b reacts on the
    upright (anti-dive / anti-lift from the geometry); the drive torque T_d
    comes through the half-shaft from its inner joint Si (fixed in B), whose
    part off the spin axis loads the upright (CV-joint secondary moment) and
    whose reaction loads the body."""
    p_BWo, _, a_B, Jw_BU, _, Jr_BU = wheel
    apply_bearing_force(Q, j, f_T, p_BP, wheel, True)
    apply_moment(Q, j, la.scale(-T_b, a_B), Jw_BU, Jr_BU)
    if T_d != 0.0:
        s_B = la.unit(la.sub(p_BWo, p_BSi))
        sa = la.dot(s_B, a_B)
        if abs(sa) > 0.1:
            T_s = T_d / sa                          # shaft torque along the shaft
            secondary = la.scale(T_s, la.axpy(-sa, a_B, s_B))
            apply_moment(Q, j, secondary, Jw_BU, Jr_BU)
            apply_moment(Q, -1, la.scale(-T_s, s_B), Jw_BU, Jr_BU)


@njit(**_INLINE)
def add_anti_roll_bars(Q, aux, K, hp, arb):
    """7. Anti-roll bars: V = 1/2 k (theta_L - theta_R)^2, theta = drop-link
    travel / lever, on the beta rows of the axle's two corners (eq. 16)."""
    for ax in range(2):
        kb = arb[ax, vp.B_STIFFNESS]
        if kb == 0.0:
            continue
        jl = 2 * ax
        jr = 2 * ax + 1
        lever = arb[ax, vp.B_LEVER]
        z_link = kin.K_ARB + kl.KQ_P + la.Z
        dz_link = kin.K_ARB + kl.KQ_JV + la.Z
        th_l = (K[jl, z_link] - hp[jl, kin.HP_ARB_LINK, la.Z]) / lever
        th_r = (K[jr, z_link] - hp[jr, kin.HP_ARB_LINK, la.Z]) / lever
        T = kb * (th_l - th_r)
        Q[_BETA + jl] -= T * K[jl, dz_link] / lever
        Q[_BETA + jr] += T * K[jr, dz_link] / lever
        aux[jl * S.A_STRIDE + S.A_ARB] = T / lever
        aux[jr * S.A_STRIDE + S.A_ARB] = -T / lever

"""The steering system: steering wheel, column, rack and the rack travel as a coordinate.

Chain (MODEL.md §5, "what makes a real car understeer"): the steering wheel (angle
delta_H, + left) turns the pinion through a column of torsional stiffness k_c; the
pinion moves the rack by r = G theta_p (G = ``ST_GAIN``, m per rad, the rack gain of
the vehicle file, signed); the rack moves the tie rods' inner points along body y,
and the linkage (kinematics.py) turns the uprights. The column's torsion torque
T_c = k_c (delta_H - r / G) acts on the rack as T_c / G, a power assist adds A times
that (the assist is proportional to the torsion bar's torque, as in hydraulic and
electric systems with a linear boost curve), and the rack has a mass, viscous
damping, a smoothed Coulomb friction and end stops. With a rigid column
(``ST_COMPLIANT`` 0) the rack is prescribed, r = G delta_H, as the paper has it.

The rack as a coordinate. At a fixed beta the linkage's only freedom left to the
rack is the upright's turn about the kingpin line (the line through the lower ball
joint and the upper ball joint, double wishbone, or the strut's top mount,
MacPherson: neither depends on the rack), so the partial derivatives with respect to
the rack travel follow in closed form from the tie-rod constraint
|p_to - p_ti|^2 = l^2 with the inner point moving along e_y:

    psi_r = d(psi)/dr = (d . e_y) / (d . (k x s)),   d = p_to - p_ti, s = p_to - p_lo,

k the unit kingpin direction, psi the upright's angle about it; the upright's
partial angular velocity is Jr_w = psi_r k and a point Q of it moves with
Jr_v = Jr_w x (p_Q - p_lo). Their derivatives (psi_rr, psi_rbeta, and those of
the partial velocities, for the velocity terms h) follow by differentiating the same
expressions with the beta partials the kinematics provide. The tie rod (ends moving
with e_y and with the upright), the half-shaft and the damper rod (both fixed at
one end to the body, following the upright at the other) are two-point links whose
orientation is the smallest rotation taking their design direction onto the
current one: for a unit direction b with rate b_dot that rotation turns with

    w = b x b_dot - ((a . (b x b_dot)) / (1 + a . b)) b      (a the design direction).

Second-order terms of the links (for h): a CG on the link's axis moves with the
axis's direction (a tie rod's as the same blend of its ends), exact; the angular
ones and an off-axis CG's offset with the turn of the axis u x du only, without
the smallest rotation's twist about the axis (slender links of a kilogram or so:
the twist's share of h is below 1e-4 of the upright's). Tests (tests/core/test_steering.py)
check the partials against finite differences of the linkage solve and the
energy of an undamped run.

The loads then reach the rack row of Q by virtual work like every other row (a force
f at a point with rack partial Jr_v adds f . Jr_v, a moment t on the upright
t . Jr_w; loads.py), so the rack force is the generalized force of all front-corner
loads on the rack travel, not a lever-arm formula; the mass matrix gets the rack
column of the same partial velocities (mass_matrix.py) plus the rack's own mass.

Arrays: ``KR`` (4, N_KR) holds the rack partials of each corner (zero for corners
that are not steered), laid out by the KR_* constants below, filled once per
evaluation by ``rack_partials`` after ``kinematics.corner_kinematics``.

The steering wheel in the torque-input mode (state.O_STEER_TORQUE): delta_H is a
state, I_H delta_H'' = T_driver - T_c - c_c (delta_H' - theta_p'), with the wheel's
inertia I_H about the column and the column damping c_c; the coupling of the wheel's
inertia with the chassis rotation (a rotation about the column axis) is neglected.
The rack's mass moves with the chassis as a part of it (it is in the chassis mass);
its motion relative to the body adds 1/2 m_r r_dot^2 (its momentum coupling with the
chassis, m_r a_y ~ 0.5 % of the rack forces in a turn, is neglected).
"""
import math

from numba import njit

from . import kin_layout as kl
from . import kinematics as kin
from . import linalg3 as la
from . import state as S
from . import vehicle as vp

_JIT = dict(cache=True, nogil=True, error_model="numpy")
_INLINE = dict(_JIT, inline="always")

# per-part block of a corner's rack partials (parts kinematics.PART_*)
KRP_JV = 0          # 3: Jr_v, d p_BAcm / d r
KRP_JW = 3          # 3: Jr_w, the part's partial angular velocity w.r.t. r
KRP_PBR = 6         # 3: d2 p_BAcm / d beta d r
KRP_PRR = 9         # 3: d2 p_BAcm / d r2
KRP_WBR = 12        # 3: coefficient of beta_dot r_dot in the part's angular bias acceleration
KRP_WRR = 15        # 3: d Jr_w / d r, the coefficient of r_dot^2 there
KRP_STRIDE = 18
KR_WHEEL = kin.N_PART * KRP_STRIDE      # 3: Jr of the wheel centre Wo
KR_ACT = KR_WHEEL + 3                   # 3 per actuator: Jr of its part end
N_KR = KR_ACT + 3 * kin.MAX_ACTUATORS

_EY = (0.0, 1.0, 0.0)
_ZERO = (0.0, 0.0, 0.0)


@njit(**_INLINE)
def kr_vec(KR, j, o):
    return (KR[j, o], KR[j, o + 1], KR[j, o + 2])


@njit(**_INLINE)
def part_block(part):
    return KRP_STRIDE * part


@njit(**_INLINE)
def wheel_rack(KR, j):
    """(Jr_BWo, Jr_w_BU): the rack partials of corner j's wheel centre and upright."""
    return kr_vec(KR, j, KR_WHEEL), kr_vec(KR, j, part_block(kin.PART_UPRIGHT) + KRP_JW)


@njit(**_INLINE)
def wheel(K, KR, j):
    """Corner j's wheel for the loads (loads.py): kin_layout.wheel's (p_BWo, Jv_BWo, a_B,
    Jw_BU) followed by the rack partials (Jr_BWo, Jr_BU)."""
    p_BWo, Jv_BWo, a_B, Jw_BU = kl.wheel(K, j)
    Jr_BWo, Jr_BU = wheel_rack(KR, j)
    return (p_BWo, Jv_BWo, a_B, Jw_BU, Jr_BWo, Jr_BU)


@njit(**_JIT)
def _put3(KR, j, o, v):
    KR[j, o] = v[0]
    KR[j, o + 1] = v[1]
    KR[j, o + 2] = v[2]


@njit(**_JIT)
def _swing_rate(a, b, b_dot):
    """Angular velocity of the smallest rotation taking unit a onto unit b, b moving
    with b_dot (module docstring)."""
    w = la.cross(b, b_dot)
    return la.axpy(-la.dot(a, w) / (1.0 + la.dot(a, b)), b, w)


@njit(**_JIT)
def _unit_d1(bu, inv_n, b_i):
    """d(b / |b|) along a coordinate, b moving with b_i (bu = b / |b|, inv_n = 1 / |b|)."""
    return la.scale(inv_n, la.axpy(-la.dot(bu, b_i), bu, b_i))


@njit(**_JIT)
def _unit_d2(bu, inv_n, b_i, b_j, b_ij, bu_i, bu_j):
    """The mixed second derivative of b / |b| (bu_i, bu_j: its first derivatives)."""
    v = la.sub(b_ij, la.add(la.scale(la.dot(bu, b_i), bu_j),
                            la.scale(la.dot(bu_j, b_i) + la.dot(bu, b_ij), bu)))
    return la.axpy(-la.dot(bu, b_j) * inv_n, bu_i, la.scale(inv_n, v))


@njit(**_JIT)
def _link(KR, j, part, a0, p_A, p_B, Jv_B, Jr_B, B_rr, B_br, p_cg, Jw_b, second_order):
    """Rack partials of a link fixed to the body at A and following point B (beta and rack
    partials Jv_B, Jr_B, second partials B_rr, B_br): the half-shaft, the damper rod
    (``Jw_b`` its beta partial angular velocity). The second-order terms are those of the
    turn of its axis, without the twist about it (module docstring)."""
    b = la.sub(p_B, p_A)
    inv_n = 1.0 / la.norm(b)
    bu = la.scale(inv_n, b)
    bu_r = _unit_d1(bu, inv_n, Jr_B)
    w = _swing_rate(a0, bu, bu_r)
    o = part_block(part)
    c = la.sub(p_cg, p_A)
    _put3(KR, j, o + KRP_JW, w)
    _put3(KR, j, o + KRP_JV, la.cross(w, c))
    if not second_order:
        return
    bu_b = _unit_d1(bu, inv_n, Jv_B)
    c_par = la.dot(c, bu)
    c_perp = la.axpy(-c_par, bu, c)
    bu_rr = _unit_d2(bu, inv_n, Jr_B, Jr_B, B_rr, bu_r, bu_r)
    bu_br = _unit_d2(bu, inv_n, Jv_B, Jr_B, B_br, bu_b, bu_r)
    w_rr = la.cross(bu, bu_rr)
    w_br = la.add(la.cross(bu_b, bu_r), la.cross(bu, bu_br))      # d w / d beta
    _put3(KR, j, o + KRP_PRR, la.axpy(c_par, bu_rr, la.add(la.cross(w_rr, c_perp),
                                                         la.cross(w, la.cross(w, c_perp)))))
    _put3(KR, j, o + KRP_PBR, la.axpy(c_par, bu_br, la.add(la.cross(w_br, c_perp),
                                                         la.cross(w, la.cross(Jw_b, c_perp)))))
    _put3(KR, j, o + KRP_WRR, w_rr)
    _put3(KR, j, o + KRP_WBR, la.scale(2.0, la.cross(bu, bu_br)))


@njit(**_JIT)
def _upright_point(q, Q_b, lo_b, Jr_w, Jr_w_r, Jr_w_b):
    """(Jr, d2/dr2, d2/dbeta dr) of a point of the upright at q = p_Q - p_lo, whose beta
    partial is Q_b (that of the lower ball joint lo_b)."""
    return (la.cross(Jr_w, q), la.add(la.cross(Jr_w_r, q), la.cross(Jr_w, la.cross(Jr_w, q))),
            la.add(la.cross(Jr_w_b, q), la.cross(Jr_w, la.sub(Q_b, lo_b))))


@njit(**_JIT)
def rack_partials(hp, info, K, KR, j, rack):
    """Fill KR[j] with corner j's partial derivatives with respect to the rack travel
    (module docstring) at the solved kinematics K[j] and rack travel ``rack``.
    Corners that are not steered are left alone (their rows stay zero)."""
    rack_partials_opt(hp, info, K, KR, j, rack, True)


@njit(**_JIT)
def rack_partials_opt(hp, info, K, KR, j, rack, second_order):
    """``rack_partials``; without ``second_order`` only the first partials (Jr_v, Jr_w,
    the wheel's and the actuators' Jr) are written and the second-order blocks (KRP_PBR,
    KRP_PRR, KRP_WBR, KRP_WRR) are left as they are: with a rigid column the rack's rate
    is 0 and they enter h only multiplied by it (mass_matrix.py), so a rigid column never
    needs them (dynamics.assemble_stage)."""
    if info[j, kin.INFO_STEERED] == 0:
        return
    lf = (hp[j, kin.HP_LOWER_FRONT, 0], hp[j, kin.HP_LOWER_FRONT, 1], hp[j, kin.HP_LOWER_FRONT, 2])
    lo0 = (hp[j, kin.HP_LOWER_OUTER, 0], hp[j, kin.HP_LOWER_OUTER, 1], hp[j, kin.HP_LOWER_OUTER, 2])
    to0 = (hp[j, kin.HP_TIE_OUTER, 0], hp[j, kin.HP_TIE_OUTER, 1], hp[j, kin.HP_TIE_OUTER, 2])
    ti = (hp[j, kin.HP_TIE_INNER, 0], hp[j, kin.HP_TIE_INNER, 1] + rack, hp[j, kin.HP_TIE_INNER, 2])
    R_BL = kl.part_R(K, j, kin.PART_LOWER_ARM)
    R_BU = kl.part_R(K, j, kin.PART_UPRIGHT)
    Jw_U = kl.part_Jw(K, j, kin.PART_UPRIGHT)          # the upright's beta partial at fixed r
    p_lo = la.add(lf, la.matvec(R_BL, la.sub(lo0, lf)))
    lo_b = la.cross(kl.part_Jw(K, j, kin.PART_LOWER_ARM), la.sub(p_lo, lf))
    s = la.matvec(R_BU, la.sub(to0, lo0))               # p_to - p_lo
    p_to = la.add(p_lo, s)
    s_b = la.cross(Jw_U, s)
    to_b = la.add(lo_b, s_b)
    if info[j, kin.INFO_KIND] == kin.KIND_DOUBLE_WISHBONE:
        uo0 = (hp[j, kin.HP_UPPER_OUTER, 0], hp[j, kin.HP_UPPER_OUTER, 1], hp[j, kin.HP_UPPER_OUTER, 2])
        k = la.unit(la.matvec(R_BU, la.sub(uo0, lo0)))  # both ball joints are on the upright
        k_b = la.cross(Jw_U, k)
    else:
        top = (hp[j, kin.HP_STRUT_TOP, 0], hp[j, kin.HP_STRUT_TOP, 1], hp[j, kin.HP_STRUT_TOP, 2])
        w = la.sub(top, p_lo)
        inv_rho = 1.0 / la.norm(w)
        k = la.scale(inv_rho, w)
        k_b = la.scale(-inv_rho, la.axpy(-la.dot(lo_b, k), k, lo_b))
    d = la.sub(p_to, ti)
    ks = la.cross(k, s)
    num = d[1]
    den = la.dot(d, ks)
    inv_den = 1.0 / den
    psi_r = num * inv_den
    to_r = la.scale(psi_r, ks)
    Jr_w = la.scale(psi_r, k)
    if not second_order:
        _first_partials(hp, info, K, KR, j, p_lo, p_to, ti, d, to_r, Jr_w)
        return
    # second derivatives of psi: of N / D along r (ti moves with e_y) and along beta
    num_r = to_r[1] - 1.0
    den_r = la.dot(la.sub(to_r, _EY), ks) + la.dot(d, la.cross(k, to_r))
    psi_rr = (num_r - psi_r * den_r) * inv_den
    num_b = to_b[1]
    den_b = la.dot(to_b, ks) + la.dot(d, la.add(la.cross(k_b, s), la.cross(k, s_b)))
    psi_rb = (num_b - psi_r * den_b) * inv_den
    Jr_w_b = la.axpy(psi_rb, k, la.scale(psi_r, k_b))  # d Jr_w / d beta
    Jr_w_r = la.scale(psi_rr, k)                         # d Jr_w / d r

    # the upright: its CG, and the points the loads use
    o = part_block(kin.PART_UPRIGHT)
    Jr_cg, cg_rr, cg_br = _upright_point(la.sub(kl.part_cg(K, j, kin.PART_UPRIGHT), p_lo),
                                         kl.part_Jv(K, j, kin.PART_UPRIGHT), lo_b, Jr_w, Jr_w_r, Jr_w_b)
    _put3(KR, j, o + KRP_JW, Jr_w)
    _put3(KR, j, o + KRP_JV, Jr_cg)
    _put3(KR, j, o + KRP_PRR, cg_rr)
    _put3(KR, j, o + KRP_PBR, cg_br)
    # d/dbeta Jr_w + d/dr Jw_U = 2 d/dbeta Jr_w + Jr_w x Jw_U (the rotations' structure equation)
    _put3(KR, j, o + KRP_WBR, la.add(la.scale(2.0, Jr_w_b), la.cross(Jr_w, Jw_U)))
    _put3(KR, j, o + KRP_WRR, Jr_w_r)
    p_Wo = kl.point(K, j, kin.K_WHEEL)
    Jv_Wo = kl.point_Jv(K, j, kin.K_WHEEL)
    Jr_Wo, Wo_rr, Wo_br = _upright_point(la.sub(p_Wo, p_lo), Jv_Wo, lo_b, Jr_w, Jr_w_r, Jr_w_b)
    _put3(KR, j, KR_WHEEL, Jr_Wo)

    # the tie rod: inner end moving with e_y, outer end with the upright, fixed length
    inv_l = hp[j, kin.HP_TIE_LEN, 1]
    du = la.scale(inv_l, d)
    du_r = la.scale(inv_l, la.sub(to_r, _EY))
    a0 = (hp[j, kin.HP_TIE_DIR0, 0], hp[j, kin.HP_TIE_DIR0, 1], hp[j, kin.HP_TIE_DIR0, 2])
    w_t = _swing_rate(a0, du, du_r)
    o = part_block(kin.PART_TIE_ROD)
    p_cg = kl.part_cg(K, j, kin.PART_TIE_ROD)
    _put3(KR, j, o + KRP_JW, w_t)
    _put3(KR, j, o + KRP_JV, la.add(_EY, la.cross(w_t, la.sub(p_cg, ti))))
    lam = la.dot(la.sub(p_cg, ti), du) * inv_l          # the CG's place along the rod
    to_rr = la.add(la.cross(Jr_w_r, s), la.cross(Jr_w, la.cross(Jr_w, s)))
    to_br = la.add(la.cross(Jr_w_b, s), la.cross(Jr_w, s_b))
    _put3(KR, j, o + KRP_PRR, la.scale(lam, to_rr))
    _put3(KR, j, o + KRP_PBR, la.scale(lam, to_br))
    # its axis turns with d(du)/dt = (to_dot - ti_dot) / l: 2nd-order terms of du x d(du)
    _put3(KR, j, o + KRP_WRR, la.scale(inv_l, la.cross(du, to_rr)))
    _put3(KR, j, o + KRP_WBR, la.scale(2.0 * inv_l, la.cross(du, to_br)))

    # the half-shaft (from its inner joint to the wheel centre) and the damper rod
    si = (hp[j, kin.HP_SHAFT_INNER, 0], hp[j, kin.HP_SHAFT_INNER, 1], hp[j, kin.HP_SHAFT_INNER, 2])
    a0 = (hp[j, kin.HP_SHAFT_DIR0, 0], hp[j, kin.HP_SHAFT_DIR0, 1], hp[j, kin.HP_SHAFT_DIR0, 2])
    _link(KR, j, kin.PART_HALF_SHAFT, a0, si, p_Wo, Jv_Wo, Jr_Wo, Wo_rr, Wo_br,
          kl.part_cg(K, j, kin.PART_HALF_SHAFT), kl.part_Jw(K, j, kin.PART_HALF_SHAFT), True)
    for m in range(info[j, kin.INFO_N_ACT]):
        if info[j, kin.INFO_ACT_PART0 + m] == kin.PART_UPRIGHT:
            blk = kl.actuator_block(m)
            p_E = kl.point(K, j, blk)
            Jv_E = kl.point_Jv(K, j, blk)
            Jr_E, E_rr, E_br = _upright_point(la.sub(p_E, p_lo), Jv_E, lo_b, Jr_w, Jr_w_r, Jr_w_b)
            _put3(KR, j, KR_ACT + 3 * m, Jr_E)
            if m == 0:
                eb = (hp[j, kin.HP_ACT0, 0], hp[j, kin.HP_ACT0, 1], hp[j, kin.HP_ACT0, 2])
                a0 = (hp[j, kin.HP_DAMPER_DIR0, 0], hp[j, kin.HP_DAMPER_DIR0, 1],
                      hp[j, kin.HP_DAMPER_DIR0, 2])
                _link(KR, j, kin.PART_DAMPER_ROD, a0, eb, p_E, Jv_E, Jr_E, E_rr, E_br,
                      kl.part_cg(K, j, kin.PART_DAMPER_ROD), kl.part_Jw(K, j, kin.PART_DAMPER_ROD), True)


@njit(**_JIT)
def _first_partials(hp, info, K, KR, j, p_lo, p_to, ti, d, to_r, Jr_w):
    """The first partials of ``rack_partials_opt`` after the upright's Jr_w: the same
    expressions as there, without any second-order term."""
    o = part_block(kin.PART_UPRIGHT)
    _put3(KR, j, o + KRP_JW, Jr_w)
    _put3(KR, j, o + KRP_JV, la.cross(Jr_w, la.sub(kl.part_cg(K, j, kin.PART_UPRIGHT), p_lo)))
    p_Wo = kl.point(K, j, kin.K_WHEEL)
    Jr_Wo = la.cross(Jr_w, la.sub(p_Wo, p_lo))
    _put3(KR, j, KR_WHEEL, Jr_Wo)
    inv_l = hp[j, kin.HP_TIE_LEN, 1]
    du = la.scale(inv_l, d)
    du_r = la.scale(inv_l, la.sub(to_r, _EY))
    a0 = (hp[j, kin.HP_TIE_DIR0, 0], hp[j, kin.HP_TIE_DIR0, 1], hp[j, kin.HP_TIE_DIR0, 2])
    w_t = _swing_rate(a0, du, du_r)
    o = part_block(kin.PART_TIE_ROD)
    _put3(KR, j, o + KRP_JW, w_t)
    _put3(KR, j, o + KRP_JV, la.add(_EY, la.cross(w_t, la.sub(kl.part_cg(K, j, kin.PART_TIE_ROD), ti))))
    si = (hp[j, kin.HP_SHAFT_INNER, 0], hp[j, kin.HP_SHAFT_INNER, 1], hp[j, kin.HP_SHAFT_INNER, 2])
    a0 = (hp[j, kin.HP_SHAFT_DIR0, 0], hp[j, kin.HP_SHAFT_DIR0, 1], hp[j, kin.HP_SHAFT_DIR0, 2])
    _link(KR, j, kin.PART_HALF_SHAFT, a0, si, p_Wo, _ZERO, Jr_Wo, _ZERO, _ZERO,
          kl.part_cg(K, j, kin.PART_HALF_SHAFT), _ZERO, False)
    for m in range(info[j, kin.INFO_N_ACT]):
        if info[j, kin.INFO_ACT_PART0 + m] == kin.PART_UPRIGHT:
            p_E = kl.point(K, j, kl.actuator_block(m))
            Jr_E = la.cross(Jr_w, la.sub(p_E, p_lo))
            _put3(KR, j, KR_ACT + 3 * m, Jr_E)
            if m == 0:
                eb = (hp[j, kin.HP_ACT0, 0], hp[j, kin.HP_ACT0, 1], hp[j, kin.HP_ACT0, 2])
                a0 = (hp[j, kin.HP_DAMPER_DIR0, 0], hp[j, kin.HP_DAMPER_DIR0, 1],
                      hp[j, kin.HP_DAMPER_DIR0, 2])
                _link(KR, j, kin.PART_DAMPER_ROD, a0, eb, p_E, _ZERO, Jr_E, _ZERO, _ZERO,
                      kl.part_cg(K, j, kin.PART_DAMPER_ROD), _ZERO, False)


# ---------------------------------------------------------------------------
# The steering gear's own forces on the rack, and the steering wheel.

@njit(**_INLINE)
def steering_inputs(st, x, u, torque_mode):
    """(compliant, rack, rack_rate, delta_H, delta_H_rate): where the rack is, and the
    steering-wheel angle: the input (angle control) or the state (torque input)."""
    compliant = st[vp.ST_COMPLIANT] != 0.0
    if torque_mode:
        swa = x[S.I_SWA]
        swa_rate = x[S.I_SWAD]
    else:
        swa = u[S.U_STEER]
        swa_rate = 0.0
    if compliant:
        return True, x[S.I_RACK], x[S.I_RACKD], swa, swa_rate
    return False, st[vp.ST_GAIN] * swa, 0.0, swa, swa_rate


@njit(**_JIT)
def gear_load(Q, aux, ext, st, x, u, rack, rack_rate, swa, swa_rate, torque_mode):
    """A compliant column's loads (eq. 16 style: between the body and the rack, so only
    the rack row): the pinion's force (1 + A) T_c / G, viscous damping, friction and end
    stops; the torque mode's steering-wheel acceleration into ``ext``; the steering
    outputs but for the rigid system's reaction (``rigid_reaction``)."""
    G = st[vp.ST_GAIN]
    k_c = st[vp.ST_COLUMN_K]
    theta_p = rack / G
    c_c = st[vp.ST_COLUMN_C]
    T_c = k_c * (swa - theta_p) + c_c * (swa_rate - rack_rate / G)
    F_manual = T_c / G
    F_assist = st[vp.ST_ASSIST] * F_manual
    F = F_manual + F_assist
    F -= st[vp.ST_RACK_DAMPING] * rack_rate
    F -= st[vp.ST_FRICTION] * math.tanh(rack_rate / st[vp.ST_FRICTION_SPEED])
    lim = st[vp.ST_TRAVEL_LIMIT]
    if rack > lim:
        F -= st[vp.ST_STOP_K] * (rack - lim) + st[vp.ST_STOP_C] * rack_rate
    elif rack < -lim:
        F -= st[vp.ST_STOP_K] * (rack + lim) + st[vp.ST_STOP_C] * rack_rate
    Q[S.GEN_RACK] += F
    e_swa = S.I_SWA - S.N_MECH
    if torque_mode:
        T_d = u[S.U_STEER_TORQUE]
        ext[e_swa] = swa_rate
        ext[e_swa + 1] = (T_d - T_c) / st[vp.ST_WHEEL_INERTIA]
    else:
        T_d = T_c
        ext[e_swa] = 0.0
        ext[e_swa + 1] = 0.0
    ext[S.I_RACK - S.N_MECH] = rack_rate
    _outputs(aux, swa, T_d, rack, F_manual + F_assist, F_assist, T_c, rack_rate, swa_rate)


@njit(**_JIT)
def rigid_reaction(aux, st, M, Q, udot, swa):
    """The rigid column's reaction: the force the steering gear must exert on the rack to
    hold it at r = G delta_H, F = M[rack, :] u_dot + h_rack - Q_rack (``Q`` already
    holds Q - h); the driver's share G F / (1 + A) of it is the steering-wheel torque."""
    F = -Q[S.GEN_RACK]
    for k in range(S.N_GEN_RIGID):
        F += M[S.GEN_RACK, k] * udot[k]
    G = st[vp.ST_GAIN]
    A = st[vp.ST_ASSIST]
    T = G * F / (1.0 + A)
    _outputs(aux, swa, T, G * swa, F, F * A / (1.0 + A), T, 0.0, 0.0)


@njit(**_JIT)
def rigid_outputs(aux, st, swa):
    """The rigid system's outputs known before the solve (its forces: ``rigid_reaction``)."""
    _outputs(aux, swa, 0.0, st[vp.ST_GAIN] * swa, 0.0, 0.0, 0.0, 0.0, 0.0)


@njit(**_JIT)
def _outputs(aux, swa, T_d, rack, F_gear, F_assist, T_c, rack_rate, swa_rate):
    b = S.A_STEERING
    aux[b + S.STO_WHEEL_ANGLE] = swa
    aux[b + S.STO_WHEEL_TORQUE] = T_d
    aux[b + S.STO_RACK] = rack
    aux[b + S.STO_RACK_FORCE] = F_gear
    aux[b + S.STO_ASSIST] = F_assist
    aux[b + S.STO_COLUMN_TORQUE] = T_c
    aux[b + S.STO_RACK_RATE] = rack_rate
    aux[b + S.STO_WHEEL_RATE] = swa_rate


def column_potential(st, rack, swa, torque_mode):
    """Potential energy (J) of the column's torsion and the end stops (Python; energy
    checks). In angle control the assist makes the rack see the stiffness (1 + A) k_c /
    G^2 about r = G delta_H; in the torque mode the assist is an external power source
    and only k_c's own energy counts."""
    G = st[vp.ST_GAIN]
    tw = swa - rack / G
    k = st[vp.ST_COLUMN_K] * (1.0 if torque_mode else 1.0 + st[vp.ST_ASSIST])
    V = 0.5 * k * tw * tw
    lim = st[vp.ST_TRAVEL_LIMIT]
    if abs(rack) > lim:
        V += 0.5 * st[vp.ST_STOP_K] * (abs(rack) - lim) ** 2
    return V

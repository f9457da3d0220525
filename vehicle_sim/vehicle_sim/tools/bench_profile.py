"""Where one model evaluation's time goes: the benchmark's breakdown.

Method: the state is taken from the benchmark's own manoeuvre (``state_after``:
the car at 20 m/s, yawing and steering, after a given simulated time), one full
evaluation there fills every intermediate array (the corners' kinematics K,
the contact rows cw, the driveline's inputs, M and Q - h), and then each piece
of the evaluation is timed *in isolation, inside compiled code*, repeating it
``reps`` times on those representative inputs (one Python call per piece and
per repetition block, so the call overhead is spread over thousands of
repetitions). Each figure is the CPU time of this thread (``time.thread_time``:
time the thread spends descheduled on a shared machine is not counted), best
of ``blocks`` blocks (the least disturbed). Every loop borrows its arrays as the
integrator does (core/borrow.py), so the pieces run the code the core runs. ``us_per_eval`` is a full
evaluation (``dynamics.derivative``, the first stage of an RK4 step),
``us_per_lean_eval`` one as the second to fourth stages run it
(``dynamics.derivative_stage`` without outputs). Pieces, per evaluation:

* ``kinematics``: the four corners' linkage solves with their d/dbeta and
  d2/dbeta2 (``kinematics.corner_kinematics``);
* ``steering``: the rack partials of the steered corners
  (``steering.rack_partials``) and the steering gear: a compliant column's
  load on the rack (``steering.gear_load``), or the rigid column's outputs
  and reaction (``steering.rigid_outputs``, ``steering.rigid_reaction``);
* ``mass_matrix``: the chassis and the parts' entries of M, the rack column
  included (mass_matrix.py, velocity terms off);
* ``bias_terms``: the velocity terms h (the same call with them on, less the
  mass matrix alone);
* ``tyres``: the four tyre laws (``contact.tyre_forces``: slips, Magic
  Formula, deflection rates, rolling resistance);
* ``driveline``: engine, clutch, gearbox, differentials, brakes
  (``dynamics._driveline``);
* ``solve``: the solve of M u_dot = Q - h (``dynamics.arrow_solve``: the beta
  rows eliminated first, a Cholesky factorisation of the rest);
* ``rest``: the full evaluation (``dynamics.derivative``) less the sum of the
  above, itemised in ``rest_detail`` the same way: ``contact`` (the contact
  geometry, normal loads and the outputs of ``contact.add_contacts``, its
  tyre law off, hence without the tyre moments' couple), ``compliance``
  (``compliance.apply`` and ``compliance.rate``: next to nothing on a car
  without compliance coefficients), ``suspension_loads`` (springs, dampers, stops, anti-roll
  bars), ``wheel_loads`` (tyre forces and shaft and brake torques to Q, the
  spinning wheels' gyroscopic terms), ``frame_change``
  (``dynamics.to_step_frame``) and ``other``, the remainder (set-up, weight,
  aero, the state derivative's assembly).

The pieces are timed apart, on the same inputs over and over: with their
data in cache and their branches learnt, each runs a little faster than
inside a full evaluation, where the pieces evict each other's data and a
changing state keeps the branch predictors guessing. ``rest`` and its
``other`` are remainders by difference, not measurements of their own, and
hold that difference too (about 1 us of an 8 us evaluation here: assemble
timed whole costs that much more than its pieces timed apart).
"""
from __future__ import annotations

import math
import time

import numpy as np
from numba import njit

from ..core import compliance
from ..core.borrow import borrowed, unliteral
from ..core import dynamics
from ..core import integrators
from ..core import contact as ct
from ..core import kinematics as kin
from ..core import loads
from ..core import mass_matrix as mm
from ..core import powertrain as pw
from ..core import state as S
from ..core import steering as st
from ..core import vehicle as vp
from ..core.equilibrium import static_equilibrium

_JIT = dict(cache=True, nogil=True, error_model="numpy")

PIECES = ("kinematics", "steering", "mass_matrix", "bias_terms", "tyres", "driveline", "solve",
          "rest")
REST_PIECES = ("contact", "compliance", "suspension_loads", "wheel_loads", "frame_change", "other")


def bench_state(model):
    """The benchmark manoeuvre's initial state (tools/bench.py)."""
    x0 = static_equilibrium(model)
    x0[S.VEL] = [20.0, 0.0, 0.0]
    x0[S.OMEGA] = [0.2, 0.0, 0.1]
    return x0


def state_after(model, seconds, dt=1e-3, chunk=10):
    """State and input of the benchmark manoeuvre after ``seconds`` (its steering sine)."""
    x = bench_state(model)
    u = model.zero_input()
    n_chunks = int(round(seconds / (dt * chunk)))
    for k in range(n_chunks):
        u[S.U_STEER] = 1.0 * math.sin(2.0 * math.pi * 0.5 * k * dt * chunk)
        model.step(x, u, dt, chunk)
    return x, u


# ---- compiled repetition loops, one per piece -------------------------------------------

@njit(**_JIT)
def _rep_derivative(reps, x, u, P, disc, Q_extra, xdot, aux, work):
    x, u, P, disc, Q_extra, xdot, aux, work = borrowed((x, u, P, disc, Q_extra, xdot, aux, work))
    ok = True
    for _ in range(reps):
        ok = dynamics.derivative(x, u, P, disc, Q_extra, xdot, aux, work) and ok
    return ok


@njit(**_JIT)
def _rep_stage(reps, x, u, P, disc, Q_extra, xdot, aux, work):
    x, u, P, disc, Q_extra, xdot, aux, work = borrowed((x, u, P, disc, Q_extra, xdot, aux, work))
    ok = True
    lean = unliteral(False)
    for _ in range(reps):
        ok = dynamics.derivative_stage(x, u, P, disc, Q_extra, xdot, aux, work, lean) and ok
    return ok


@njit(**_JIT)
def _rep_kinematics(reps, x, u, P, scratch, K):
    x, u, P, scratch, K = borrowed((x, u, P, scratch, K))
    hp = P[dynamics.PAR_HP]
    info = P[dynamics.PAR_INFO]
    axis0 = P[dynamics.PAR_AXIS0]
    torque_mode = P[dynamics.PAR_OPTS][S.O_STEER_TORQUE] != 0
    _, rack, _, _, _ = st.steering_inputs(P[dynamics.PAR_STEER], x, u, torque_mode)
    ok = True
    for _ in range(reps):
        for j in range(4):
            ok = kin.corner_kinematics(hp[j], info[j], axis0[j], x[S.I_BETA + j], rack,
                                       kin.FD_STEP, scratch, K[j]) and ok
    return ok


@njit(**_JIT)
def _rep_steering(reps, x, u, P, K, KR, M, Q, udot, aux, ext):
    """The rack partials of the four corners and the steering gear: a compliant
    column's load on the rack, or the rigid column's outputs and reaction."""
    x, u, P, K, KR, M, Q, udot, aux, ext = borrowed((x, u, P, K, KR, M, Q, udot, aux, ext))
    hp = P[dynamics.PAR_HP]
    info = P[dynamics.PAR_INFO]
    steer = P[dynamics.PAR_STEER]
    torque_mode = P[dynamics.PAR_OPTS][S.O_STEER_TORQUE] != 0
    for _ in range(reps):
        compliant, rack, rack_rate, swa, swa_rate = st.steering_inputs(steer, x, u, torque_mode)
        for j in range(4):
            st.rack_partials_opt(hp, info, K, KR, j, rack, compliant)
        if compliant:
            st.gear_load(Q, aux, ext, steer, x, u, rack, rack_rate, swa, swa_rate, torque_mode)
        else:
            st.rigid_outputs(aux, steer, swa)
            st.rigid_reaction(aux, steer, M, Q, udot, u[S.U_STEER])
    return KR[0, 0]


@njit(**_JIT)
def _rep_compliance(reps, x, P, K, cw, aux):
    """Compliance steer and camber: the turn of the spin axes and the filter rates."""
    x, P, K, cw, aux = borrowed((x, P, K, cw, aux))
    comp = P[dynamics.PAR_COMP]
    n = 0
    for _ in range(reps):
        n += compliance.apply(K, x, comp)
        for j in range(4):
            d, f = compliance.rate(comp, x, j, cw[j, ct.CW_FX], cw[j, ct.CW_FY], aux[j * S.A_STRIDE + S.A_MZ])
            aux[j * S.A_STRIDE + S.A_COMP_STEER] = d
            aux[j * S.A_STRIDE + S.A_COMP_CAMBER] = f
    return n


@njit(**_JIT)
def _rep_mass(reps, x, u, P, K, KR, M, h, w_IB_B, vel_terms):
    x, u, P, K, KR, M, h = borrowed((x, u, P, K, KR, M, h))
    chassis = P[dynamics.PAR_CHASSIS]
    info = P[dynamics.PAR_INFO]
    pmass = P[dynamics.PAR_PART_MASS]
    pinertia = P[dynamics.PAR_PART_INERTIA]
    steer = P[dynamics.PAR_STEER]
    torque_mode = P[dynamics.PAR_OPTS][S.O_STEER_TORQUE] != 0
    compliant, _, rack_rate, _, _ = st.steering_inputs(steer, x, u, torque_mode)
    for _ in range(reps):
        for i in range(S.N_GEN):
            h[i] = 0.0
            for k in range(S.N_GEN):
                M[i, k] = 0.0
        mm.add_chassis(M, h, chassis, w_IB_B, vel_terms)
        mm.add_corners(M, h, K, KR, info, x, pmass, pinertia, w_IB_B, rack_rate, vel_terms, True)
        if compliant:
            M[S.GEN_RACK, S.GEN_RACK] += steer[vp.ST_RACK_MASS]
    return M[0, 0]


@njit(**_JIT)
def _rep_tyres(reps, P, disc, tin, tout):
    """``tin`` (4, 12): per corner fz, spin, ux, uy, v_x, v_y, r_e, r_l, gamma, sin gamma, mu,
    paper."""
    P, disc, tin, tout = borrowed((P, disc, tin, tout))
    th = P[dynamics.PAR_TH]
    p_mf = P[dynamics.PAR_MF]
    for _ in range(reps):
        for j in range(4):
            r = ct.tyre_forces(th[j], p_mf[j], disc[pw.D_SLIDING + j] != 0, tin[j, 0], tin[j, 1],
                               tin[j, 2], tin[j, 3], tin[j, 4], tin[j, 5], tin[j, 6], tin[j, 7],
                               tin[j, 8], tin[j, 9], tin[j, 10], tin[j, 11] != 0.0, True)
            tout[j, 0] = r[0]
            tout[j, 1] = r[1]
            tout[j, 2] = r[11]
    return tout[0, 0]


@njit(**_JIT)
def _rep_driveline(reps, x, u, P, disc, cw, dwk, drv, ext):
    x, u, P, disc, cw, dwk, drv, ext = borrowed((x, u, P, disc, cw, dwk, drv, ext))
    th = P[dynamics.PAR_TH]
    pt = P[dynamics.PAR_PT]
    paper_mode = pt[pw.P_PAPER_MODE] != 0.0
    for _ in range(reps):
        dynamics._driveline(x, u, disc, pt, th, cw, dwk, drv, ext, paper_mode)
    return drv[0]


@njit(**_JIT)
def _rep_solve(reps, M, b, out, L, n):
    M, b, out, L = borrowed((M, b, out, L))
    ok = True
    for _ in range(reps):
        ok = dynamics.arrow_solve(M, b, out, L, n) and ok
    return ok


@njit(**_JIT)
def _rep_contact(reps, x, u, P, disc, K, KR, cw, ext, aux, Q, R_IB, p_IB, v_IB_B, w_IB_B, rack_rate):
    x, u, P, disc, K, KR, cw, ext, aux, Q = borrowed((x, u, P, disc, K, KR, cw, ext, aux, Q))
    pt = P[dynamics.PAR_PT]
    paper_mode = pt[pw.P_PAPER_MODE] != 0.0
    for _ in range(reps):
        ct.add_contacts(Q, aux, cw, ext, x, u, disc, P[dynamics.PAR_TERRAIN], P[dynamics.PAR_TIRE],
                        P[dynamics.PAR_TH], P[dynamics.PAR_MF], P[dynamics.PAR_INFO], K, KR,
                        P[dynamics.PAR_COMP], R_IB, p_IB, v_IB_B, w_IB_B, rack_rate, False, paper_mode,
                        True)
    return Q[0]


@njit(**_JIT)
def _rep_suspension(reps, x, u, P, K, KR, aux, Q, rack_rate):
    x, u, P, K, KR, aux, Q = borrowed((x, u, P, K, KR, aux, Q))
    for _ in range(reps):
        loads.add_actuators(Q, aux, P[dynamics.PAR_HP], P[dynamics.PAR_INFO], P[dynamics.PAR_ACT],
                            P[dynamics.PAR_ACT_TABLE], K, KR, x, u, rack_rate)
        loads.add_anti_roll_bars(Q, aux, K, P[dynamics.PAR_HP], P[dynamics.PAR_ARB])
    return Q[0]


@njit(**_JIT)
def _rep_wheel_loads(reps, x, P, K, KR, cw, drv, aux, Q, h, w_IB_B, rack_rate):
    x, P, K, KR, cw, drv, aux, Q, h = borrowed((x, P, K, KR, cw, drv, aux, Q, h))
    paper_mode = P[dynamics.PAR_PT][pw.P_PAPER_MODE] != 0.0
    for _ in range(reps):
        dynamics._wheel_loads(Q, h, aux, K, KR, cw, drv, P[dynamics.PAR_TH], P[dynamics.PAR_HP], x,
                              w_IB_B, rack_rate, paper_mode)
    return Q[0]


@njit(**_JIT)
def _rep_frame(reps, M, Q, h, R_SB):
    M, Q, h = borrowed((M, Q, h))
    for _ in range(reps):
        dynamics.to_step_frame(M, Q, h, R_SB)
    return M[0, 0]


def _best_us(fn, args, reps, blocks):
    """Best thread CPU time of ``blocks`` calls of fn(reps, *args), per repetition, in
    microseconds."""
    fn(1, *args)                                   # compile or load the cache
    best = math.inf
    for _ in range(blocks):
        t0 = time.thread_time()
        fn(reps, *args)
        best = min(best, time.thread_time() - t0)
    return best / reps * 1e6


def profile(model, x, u, reps=2000, blocks=7):
    """Breakdown of one evaluation of ``model`` at (x, u) in microseconds:
    {"us_per_eval": total, "breakdown": {piece: us}, "rest_detail": {piece: us}}
    (PIECES, REST_PIECES; module docstring)."""
    x = np.ascontiguousarray(x, float)
    u = np.ascontiguousarray(u, float)
    P, disc, extra = model.P, model.disc.copy(), model._zero_extra
    for k in range(4):       # as the integrator sets them at the start of a step
        w = x[S.I_SPIN + k]
        disc[pw.D_SPIN_SIGN + k] = 1 if w > 0.0 else (-1 if w < 0.0 else 0)
    work = dynamics.make_work()
    xdot = np.zeros(S.N_X)
    aux = np.zeros(S.N_AUX)
    total = _best_us(_rep_derivative, (x, u, P, disc, extra, xdot, aux, work), reps, blocks)

    # the intermediate arrays of one evaluation (``derivative`` fills work and aux), through
    # the borrowing entry point: called with plain arrays, numba would type the whole
    # evaluation once more for them (about a minute on an empty cache)
    integrators._f(x, u, P, disc, extra, xdot, aux, work)
    M_w, Q_w, h_w, L_w, udot_w, scratch, K_w, ext_w, cw_w, dwk_w, KR_w = work
    K, KR, cw, ext, udot = K_w.copy(), KR_w.copy(), cw_w.copy(), ext_w.copy(), udot_w.copy()
    ev = model.evaluate(x, u)
    M_full = np.zeros((S.N_GEN, S.N_GEN))
    n = model.n_gen
    M_full[:n, :n] = ev["M"]
    b = np.zeros(S.N_GEN)
    b[:n] = ev["Q"] - ev["h"]
    R_IB = np.array(dynamics.quat_to_R(*x[S.QUAT])).reshape(3, 3)
    w_IB_B = tuple(float(v) for v in R_IB.T @ x[S.OMEGA])
    res = {"kinematics": _best_us(_rep_kinematics, (x, u, P, scratch.copy(), np.zeros_like(K)),
                                  reps, blocks)}
    res["steering"] = _best_us(_rep_steering, (x, u, P, K.copy(), KR.copy(), M_full, b.copy(), udot,
                                               np.zeros(S.N_AUX), ext.copy()), reps, blocks)
    M = np.zeros((S.N_GEN, S.N_GEN))
    h = np.zeros(S.N_GEN)
    mass = _best_us(_rep_mass, (x, u, P, K, KR, M, h, w_IB_B, False), reps, blocks)
    both = _best_us(_rep_mass, (x, u, P, K, KR, M, h, w_IB_B, True), reps, blocks)
    res["mass_matrix"] = mass
    res["bias_terms"] = both - mass
    paper = float(model.packed.pt[pw.P_PAPER_MODE] != 0.0)
    tin = np.zeros((4, 12))
    for j in range(4):
        o = j * S.A_STRIDE
        tin[j] = (aux[o + S.A_FZ], x[S.I_SPIN + j], x[S.I_DEFLX + j], x[S.I_DEFLY + j],
                  aux[o + S.A_VX], aux[o + S.A_VY], aux[o + S.A_LOADED_RADIUS],
                  aux[o + S.A_LOADED_RADIUS], aux[o + S.A_GAMMA], math.sin(aux[o + S.A_GAMMA]),
                  aux[o + S.A_MU], paper)
    res["tyres"] = _best_us(_rep_tyres, (P, disc, tin, np.zeros((4, 3))), reps, blocks)
    # the driveline's inputs: the contact rows of that evaluation
    drv = np.zeros(pw.N_DRV)
    _rep_driveline(1, x, u, P, disc, cw, dwk_w, drv, ext.copy())      # drv for the wheel loads
    res["driveline"] = _best_us(_rep_driveline, (x, u, P, disc, cw.copy(), dwk_w, drv.copy(),
                                                 ext.copy()), reps, blocks)
    res["solve"] = _best_us(_rep_solve, (M_full.copy(), b, np.zeros(S.N_GEN),
                                         np.zeros((S.N_GEN, S.N_GEN)), n), reps, blocks)
    # the whole once more: a burst of load elsewhere during the first blocks must not
    # end up in ``rest``
    total = min(total, _best_us(_rep_derivative, (x, u, P, disc, extra, xdot, aux.copy(), work),
                                reps, blocks))
    res["rest"] = total - sum(res.values())
    lean = _best_us(_rep_stage, (x, u, P, disc, extra, xdot, aux.copy(), work), reps, blocks)
    rest = _rest_detail(model, x, u, P, disc, K, KR, cw, ext, drv, aux, reps, blocks)
    rest["other"] = res["rest"] - sum(rest.values())
    return {"us_per_eval": total, "us_per_lean_eval": lean,
            "breakdown": {k: res[k] for k in PIECES},
            "rest_detail": {k: rest[k] for k in REST_PIECES}}


def _rest_detail(model, x, u, P, disc, K, KR, cw, ext, drv, aux_ev, reps, blocks):
    """The timed parts of ``rest`` (module docstring); copies of the arrays they write."""
    R_IB = dynamics.quat_to_R(*x[S.QUAT])
    yaw, R_IS, R_SB = dynamics.step_frame(R_IB)
    R_IBm = np.array(R_IS).reshape(3, 3) @ np.array(R_SB).reshape(3, 3)
    R_IB = tuple(float(v) for v in R_IBm.reshape(9))
    v_IB_B = tuple(float(v) for v in R_IBm.T @ x[S.VEL])
    w_IB_B = tuple(float(v) for v in R_IBm.T @ x[S.OMEGA])
    p_IB = tuple(float(v) for v in x[S.POS])
    torque_mode = model.opts[S.O_STEER_TORQUE] != 0
    _, _, rack_rate, _, _ = st.steering_inputs(P[dynamics.PAR_STEER], x, u, torque_mode)
    aux = np.zeros(S.N_AUX)
    Q = np.zeros(S.N_GEN)
    h = np.zeros(S.N_GEN)
    M = np.eye(S.N_GEN)
    out = {"contact": _best_us(_rep_contact, (x, u, P, disc, K, KR, cw.copy(), ext.copy(), aux, Q,
                                              R_IB, p_IB, v_IB_B, w_IB_B, rack_rate), reps, blocks),
           "compliance": _best_us(_rep_compliance, (x, P, K.copy(), cw, aux_ev.copy()), reps, blocks),
           "suspension_loads": _best_us(_rep_suspension, (x, u, P, K, KR, aux, Q, rack_rate),
                                        reps, blocks),
           "wheel_loads": _best_us(_rep_wheel_loads, (x, P, K, KR, cw, drv, aux, Q, h, w_IB_B,
                                                      rack_rate), reps, blocks),
           "frame_change": _best_us(_rep_frame, (M, Q, h, tuple(float(v) for v in R_SB)), reps,
                                    blocks)}
    return out


def format_breakdown(name, prof):
    """One line per piece: microseconds and share of the evaluation."""
    tot = prof["us_per_eval"]
    lines = [f"{name}: {tot:.1f} us per evaluation (compiled; the first of an RK4 step's 4; the "
             f"other 3 skip the outputs: {prof['us_per_lean_eval']:.1f} us)"]
    for k in PIECES:
        v = prof["breakdown"][k]
        lines.append(f"  {k:<24} {v:7.2f} us  {100.0 * v / tot:5.1f} %")
    for k in REST_PIECES:
        v = prof["rest_detail"][k]
        lines.append(f"    rest: {k:<16} {v:7.2f} us  {100.0 * v / tot:5.1f} %")
    return "\n".join(lines)

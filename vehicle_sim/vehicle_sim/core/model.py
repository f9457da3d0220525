"""The vehicle model as a pure function plus a small stateful stepper.

``VehicleModel`` wraps a validated ``Vehicle`` (core/vehicle.py; built from YAML by vehicle_sim.config.vehicle) into the arrays
the compiled core consumes and offers:

* ``derivative(x, u)``: dx/dt, the CommonRoad-style pure function;
* ``step(x, u, dt, n)``: n fixed steps (RK4 by default) in compiled code;
* ``evaluate(x, u)``: M, Q, h and the auxiliary outputs at one state;
* ``energy(x)``: kinetic plus potential energy (gravity, springs, stops,
  anti-roll bars, tyres), for conservation checks;
* ``solve_ivp(x0, u, t_end)``: SciPy's adaptive integration as reference.

User load models: subclass ``LoadModel`` and pass instances in ``loads``.
Their ``generalized_force(model, x, u)`` returns an N_GEN-vector (step frame S)
added to Q at every evaluation. With user loads present, RK4 stages are
driven from Python (slower, same physics); without them the whole run stays
compiled.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp as _solve_ivp

from . import vehicle as vp
from . import dynamics
from . import integrators
from . import kin_layout as kl
from . import kinematics as kin
from . import linalg3 as la
from . import loads
from . import powertrain as pw
from . import readout
from . import state as S
from . import steering
from . import terrain as terrain_mod
from .tires import models as tm


class ModelError(RuntimeError):
    """The model cannot be evaluated at this state (linkage out of range, M not PD)."""


class LoadModel:
    """Interface of a user-supplied load (an active suspension, a tyre law...).

    ``generalized_force`` receives the model, the state and the input and
    returns an array of generalized forces in the step frame S (rows
    state.GEN_*): GEN_V forces (N), GEN_W moments about the chassis CG (N m),
    GEN_BETA + j the suspension rows (N m per rad of beta) and, with a
    compliant steering column, GEN_RACK (N along the rack travel): length
    ``model.n_gen`` (10, or 11 with the rack; a 10-vector leaves the rack row
    alone). ``model.point_jacobian`` gives the partial velocities needed to
    map a force at a point by virtual work.
    """

    def generalized_force(self, model, x, u):  # pragma: no cover - interface
        raise NotImplementedError


class VehicleModel:
    def __init__(self, vehicle, *, velocity_terms=True, aero=True, tires=True, terrain=None,
                 loads=(), steering_input="angle"):
        """``terrain``: a packed terrain array (terrain.py; default flat, friction
        terrain.DEFAULT_FRICTION = 1, the tyre data's test surface).
        ``tires=False`` switches the tyre model and driveline off (only the
        interface forces of the input vector act horizontally).
        ``steering_input``: "angle" (the input U_STEER is the steering-wheel angle)
        or "torque" (the input U_STEER_TORQUE is the driver's torque on the wheel,
        whose angle becomes a state; needs a compliant column, steering.py)."""
        self.vehicle = vehicle
        p = vp.pack(vehicle)
        self.packed = p
        if steering_input not in ("angle", "torque"):
            raise ValueError(f"steering_input: {steering_input!r}: expected 'angle' or 'torque'")
        if steering_input == "torque" and p.steer[vp.ST_COMPLIANT] == 0.0:
            raise ValueError(f"steering_input 'torque' needs a compliant steering column "
                             f"(steering.column_stiffness in {vehicle.name!r}'s file)")
        self.steering_input = steering_input
        #: rows of M, Q and h: the 10 coordinates, and the rack travel with a compliant column
        self.n_gen = S.N_GEN if p.steer[vp.ST_COMPLIANT] != 0.0 else S.N_GEN_RIGID
        self.opts = np.zeros(S.N_OPT, dtype=np.int64)
        self.opts[S.O_VELOCITY_TERMS] = 1 if velocity_terms else 0
        self.opts[S.O_AERO] = 1 if aero else 0
        self.opts[S.O_TIRES] = 1 if tires else 0
        self.opts[S.O_STEER_TORQUE] = 1 if steering_input == "torque" else 0
        self.terrain = terrain_mod.plane() if terrain is None else np.ascontiguousarray(terrain, float)
        self.loads = list(loads)
        self.P = dynamics.make_params(self.opts, self.terrain, p)
        self.disc = np.zeros(pw.N_DISC, dtype=np.int64)
        self._work = dynamics.make_work()
        self._aux = np.zeros(S.N_AUX)
        self._ro_work = (np.zeros(S.N_X), np.zeros(S.N_AUX))     # readout()'s xdot and aux
        self._aux0 = np.zeros(S.N_AUX)
        self._tmp = np.zeros((6, S.N_X))
        self._zero_extra = np.zeros(S.N_GEN)

    # ------------------------------------------------------------------ state
    @staticmethod
    def make_state(position=(0.0, 0.0, 0.0), yaw=0.0, roll=0.0, pitch=0.0, beta=(0, 0, 0, 0),
                   velocity_body=(0.0, 0.0, 0.0), omega_body=(0.0, 0.0, 0.0), beta_rate=(0, 0, 0, 0),
                   wheel_spin=(0, 0, 0, 0), engine_speed=0.0):
        """A state from pose (R_IB = Rz(yaw) Rx(roll) Ry(pitch)) and body-frame rates."""
        x = np.zeros(S.N_X)
        x[S.POS] = position
        R_IB = rotation_zxy(yaw, roll, pitch)
        x[S.QUAT] = quat_from_R(R_IB)
        x[S.BETA] = beta
        x[S.VEL] = R_IB @ np.asarray(velocity_body, float)
        x[S.OMEGA] = R_IB @ np.asarray(omega_body, float)
        x[S.BETAD] = beta_rate
        x[S.SPIN] = wheel_spin
        x[S.ENGINE] = engine_speed
        return x

    def rolling(self, x, speed, gear=0):
        """x moving straight ahead at ``speed`` (m/s, along the body heading) with the
        wheels rolling freely and, in gear, the engine turning with them (clutch locked)."""
        x = np.array(x, float)
        R_IB = np.array(dynamics.quat_to_R(*x[S.QUAT])).reshape(3, 3)
        heading_I = R_IB[:, la.X] - R_IB[la.Z, la.X] * np.array([0, 0, 1.0])    # body x, horizontal
        heading_I /= np.linalg.norm(heading_I)
        x[S.VEL] = speed * heading_I
        aux = self.aux(x)
        r_e = np.array([aux[j * S.A_STRIDE + S.A_LOADED_RADIUS] for j in range(4)])
        x[S.SPIN] = speed / r_e
        x[S.DEFLX] = 0.0
        x[S.DEFLY] = 0.0
        i_tot, _ = pw.gear_ratio(self.packed.pt, int(gear))
        w_in = i_tot * float(self.packed.pt[pw.P_SHARE:pw.P_SHARE + 4] @ x[S.SPIN])
        pt = self.packed.pt
        if i_tot != 0.0:
            x[S.ENGINE] = w_in
            self.disc[pw.D_CLUTCH_LOCKED] = 1
        else:
            x[S.ENGINE] = pt[pw.P_IDLE_SPEED]
            self.disc[pw.D_CLUTCH_LOCKED] = 0
        return x

    def reset_modes(self):
        self.disc[:] = 0

    @staticmethod
    def zero_input():
        return np.zeros(S.N_U)

    # ------------------------------------------------------------- evaluation
    def _extra(self, x, u):
        if not self.loads:
            return self._zero_extra
        q = np.zeros(S.N_GEN)
        for ld in self.loads:
            f = np.asarray(ld.generalized_force(self, x, u), dtype=float)
            if f.shape not in ((S.N_GEN_RIGID,), (self.n_gen,)):
                raise ValueError(f"{type(ld).__name__}.generalized_force returned shape {f.shape}: expected "
                                 f"({S.N_GEN_RIGID},) or ({self.n_gen},) (model.n_gen)")
            q[:f.shape[0]] += f
        return q

    def derivative(self, x, u, aux=None):
        x = np.ascontiguousarray(x, dtype=float)
        u = np.ascontiguousarray(u, dtype=float)
        xdot = np.zeros_like(x)
        aux = self._aux if aux is None else aux
        ok = integrators._f(x, u, self.P, self.disc, self._extra(x, u), xdot, aux, self._work)
        if not ok:
            raise ModelError(self._why(x, u))
        return xdot

    def readout(self, x, u, gear, gravity, side, wheel_z0, out):
        """``derivative`` at (x, u) and core/readout.py's vector from it into ``out``, in
        one compiled call (``Simulator.readout``); raises ModelError as ``derivative``."""
        x = np.ascontiguousarray(x, dtype=float)
        u = np.ascontiguousarray(u, dtype=float)
        xdot, aux = self._ro_work
        if not readout.evaluate(x, u, self.P, self.disc, self._extra(x, u), xdot, aux, self._work, int(gear),
                                float(gravity), side, wheel_z0, out):
            raise ModelError(self._why(x, u))
        return out

    def evaluate(self, x, u=None):
        """M, Q (loads incl. weight), h (velocity terms) and aux at (x, u): ``n_gen``
        rows (the rack's only with a compliant column); "K" and "KR" the corners'
        kinematics and rack partials. The rigid column's reaction (the steering
        outputs of aux) needs the accelerations: ``derivative`` fills it."""
        u = self.zero_input() if u is None else np.ascontiguousarray(u, dtype=float)
        x = np.ascontiguousarray(x, dtype=float)
        aux = np.zeros(S.N_AUX)
        work = dynamics.make_work()
        # the compiled derivative with an empty xdot: the assembly alone (dynamics.derivative_stage)
        ok = integrators._f(x, u, self.P, self.disc, self._extra(x, u), np.zeros(0), aux, work)
        if not ok:
            raise ModelError(self._why(x, u))
        n = self.n_gen
        M, Q, h, _, _, _, K, _, _, _, KR = work           # (dynamics.derivative_stage's layout)
        return {"M": M[:n, :n], "Q": Q[:n], "h": h[:n], "aux": aux, "K": K, "KR": KR}

    def mass_matrix(self, x):
        return self.evaluate(x)["M"]

    def _why(self, x, u):
        beta = np.asarray(x)[S.BETA]
        if not np.all(np.isfinite(x)):
            return f"state has non-finite values: {np.asarray(x)!r}"
        return (f"model cannot be evaluated: linkage out of range or mass matrix not positive "
                f"definite at beta={beta.tolist()} rad, steering={float(u[S.U_STEER])!r} rad")

    # --------------------------------------------------------------- stepping
    def step(self, x, u, dt=1e-3, n=1, method="rk4"):
        """Advance x (in place) by n steps of dt; returns x."""
        m = integrators.METHODS[method]
        u = np.ascontiguousarray(u, dtype=float)
        if not self.loads:
            done = integrators.integrate(x, u, self.P, self.disc, self._zero_extra, dt, n, m,
                                         self._aux, self._aux0, self._work, self._tmp)
            if done != n:
                raise ModelError(self._why(x, u))
            return x
        for _ in range(n):   # user loads: stages driven from Python
            for k in range(4):
                self.disc[pw.D_SPIN_SIGN + k] = int(np.sign(x[S.I_SPIN + k]))
            if m == integrators.RK4:
                k1 = self.derivative(x, u)
                k2 = self.derivative(x + 0.5 * dt * k1, u)
                k3 = self.derivative(x + 0.5 * dt * k2, u)
                k4 = self.derivative(x + dt * k3, u)
                x += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            else:
                x += dt * self.derivative(x, u)
            x[S.QUAT] /= np.linalg.norm(x[S.QUAT])
            self.derivative(x, u, aux=self._aux0)
            integrators.update_modes(x, u, self.P, self.disc, self._aux0)
        return x

    def aux(self, x, u=None):
        """Auxiliary outputs (state.py A_*) at (x, u)."""
        return self.evaluate(x, u)["aux"]

    def solve_ivp(self, x0, u, t_end, rtol=1e-10, atol=1e-12, method="DOP853", t_eval=None):
        """Adaptive reference solution (SciPy)."""
        def f(t, x):
            return self.derivative(x, u)
        return _solve_ivp(f, (0.0, t_end), np.array(x0, float), method=method, rtol=rtol,
                          atol=atol, t_eval=t_eval)

    # ----------------------------------------------------------------- energy
    def energy(self, x, u=None):
        """Kinetic and potential energy (J) in the inertial frame.

        Potential: gravity of every mass, springs and stops, anti-roll bars,
        tyre radial springs and, with a compliant steering column, its torsion
        and the rack's end stops (steering.column_potential). Dampers, friction
        and aero dissipate or feed energy and are not included.
        """
        u = self.zero_input() if u is None else np.asarray(u, float)
        ev = self.evaluate(x, u)
        M, K, aux = ev["M"], ev["K"], ev["aux"]
        R_IB = np.array(dynamics.quat_to_R(*x[S.QUAT])).reshape(3, 3)
        yaw, R_IS, R_SB = dynamics.step_frame(tuple(R_IB.reshape(9)))
        R_IS = np.array(R_IS).reshape(3, 3)
        R_SB = np.array(R_SB).reshape(3, 3)
        # the generalized speeds [v_IB_S, w_IB_S, beta_dot, r_dot]
        us = np.concatenate([R_IS.T @ x[S.VEL], R_IS.T @ x[S.OMEGA], x[S.BETAD], [x[S.I_RACKD]]])
        us = us[:self.n_gen]
        T = 0.5 * us @ M @ us
        # wheel spins (absolute rates about their axes) and the engine
        T += 0.5 * float(self.packed.th[:, tm.TH_SPIN_INERTIA] @ x[S.SPIN] ** 2)
        T += 0.5 * self.packed.pt[pw.P_ENGINE_INERTIA] * x[S.ENGINE] ** 2
        p = self.packed
        g = p.chassis[vp.CH_GRAVITY]
        z_cg = x[S.I_POS + la.Z]
        V = p.chassis[vp.CH_MASS] * g * z_cg
        for j in range(4):
            for part in range(kin.N_PART):
                o = kl.part_block(part) + kl.KP_P
                p_BAcm_S = R_SB @ K[j, o:o + 3]
                V += p.part_mass[j, part] * g * (z_cg + p_BAcm_S[la.Z])
            for k in range(int(p.info[j, kin.INFO_N_ACT])):
                p_BEb = p.hp[j, kin.HP_ACT0 + 2 * k]          # body end
                o = kl.actuator_block(k) + kl.KQ_P             # part end
                p_BEp = K[j, o:o + 3]
                V += loads.actuator_potential(p.act[j, k], p.act_table[j, k],
                                              float(np.linalg.norm(p_BEp - p_BEb)))
            pen = aux[j * S.A_STRIDE + S.A_PEN]
            if pen > 0:
                V += 0.5 * p.tire[j, vp.T_STIFFNESS] * pen * pen
        if p.steer[vp.ST_COMPLIANT] != 0.0:        # the column's torsion, the rack's end stops
            torque_mode = self.opts[S.O_STEER_TORQUE] != 0
            swa = x[S.I_SWA] if torque_mode else u[S.U_STEER]
            V += steering.column_potential(p.steer, x[S.I_RACK], swa, torque_mode)
            if torque_mode:
                T += 0.5 * p.steer[vp.ST_WHEEL_INERTIA] * x[S.I_SWAD] ** 2
        for ax in range(2):
            kb = p.arb[ax, vp.B_STIFFNESS]
            if kb:
                jl, jr = 2 * ax, 2 * ax + 1
                z = kin.K_ARB + kl.KQ_P + la.Z                  # drop link height in B
                th_l = (K[jl, z] - p.hp[jl, kin.HP_ARB_LINK, la.Z]) / p.arb[ax, vp.B_LEVER]
                th_r = (K[jr, z] - p.hp[jr, kin.HP_ARB_LINK, la.Z]) / p.arb[ax, vp.B_LEVER]
                V += 0.5 * kb * (th_l - th_r) ** 2
        return T, V

    # ------------------------------------------------------------ kinematics
    def point_jacobian(self, x, corner, p_BQ, part=kin.PART_UPRIGHT, u=None):
        """Partial velocities (3 x n_gen, step frame) of a point Q fixed on a part A.

        ``corner`` None means a chassis point. ``p_BQ`` is the point's position
        from the chassis CG in the body frame at the current pose. Row block
        GEN_V: identity; GEN_W: -[p_BQ_S]x; GEN_BETA + corner: Jv_BQ_S =
        R_SB (Jv_BAcm + Jw_BA x (p_BQ - p_BAcm)); GEN_RACK (compliant column)
        alike with the rack partials (steering.py).
        """
        ev = self.evaluate(x, u)
        R_IB = np.array(dynamics.quat_to_R(*x[S.QUAT])).reshape(3, 3)
        _, _, R_SB = dynamics.step_frame(tuple(R_IB.reshape(9)))
        R_SB = np.array(R_SB).reshape(3, 3)
        p_BQ_S = R_SB @ np.asarray(p_BQ, float)
        J = np.zeros((3, self.n_gen))
        J[:, S.GEN_V:S.GEN_V + 3] = np.eye(3)
        J[:, S.GEN_W:S.GEN_W + 3] = -skew(p_BQ_S)
        if corner is not None:
            o = kl.part_block(part)
            K = ev["K"][corner]
            Jv_BAcm = K[o + kl.KP_JV:o + kl.KP_JV + 3]
            Jw_BA = K[o + kl.KP_JW:o + kl.KP_JW + 3]
            p_BAcm = K[o + kl.KP_P:o + kl.KP_P + 3]
            Jv_BQ = Jv_BAcm + np.cross(Jw_BA, np.asarray(p_BQ, float) - p_BAcm)
            J[:, S.GEN_BETA + corner] = R_SB @ Jv_BQ
            if self.n_gen > S.GEN_RACK:
                o = steering.part_block(part)
                KR = ev["KR"][corner]
                Jr_BQ = (KR[o + steering.KRP_JV:o + steering.KRP_JV + 3]
                         + np.cross(KR[o + steering.KRP_JW:o + steering.KRP_JW + 3], np.asarray(p_BQ, float) - p_BAcm))
                J[:, S.GEN_RACK] = R_SB @ Jr_BQ
        return J


# ----------------------------------------------------------------- helpers

def skew(r):
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def rotation_zxy(yaw, roll, pitch):
    cz, sz = math.cos(yaw), math.sin(yaw)
    cx, sx = math.cos(roll), math.sin(roll)
    cy, sy = math.cos(pitch), math.sin(pitch)
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1.0]])
    Rx = np.array([[1.0, 0, 0], [0, cx, -sx], [0, sx, cx]])
    Ry = np.array([[cy, 0, sy], [0, 1.0, 0], [-sy, 0, cy]])
    return Rz @ Rx @ Ry


def euler_zxy(x):
    """(yaw, roll, pitch) of the state's orientation, R_IB = Rz Rx Ry."""
    return dynamics.euler_zxy_of_R(dynamics.quat_to_R(*x[S.QUAT]))


def quat_from_R(R):
    """Unit quaternion (x, y, z, w) of a rotation matrix."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w = 0.25 * s
        x = (R[2, 1] - R[1, 2]) / s
        y = (R[0, 2] - R[2, 0]) / s
        z = (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2]) * 2
        w = (R[2, 1] - R[1, 2]) / s
        x = 0.25 * s
        y = (R[0, 1] + R[1, 0]) / s
        z = (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] > R[2, 2]:
        s = math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2]) * 2
        w = (R[0, 2] - R[2, 0]) / s
        x = (R[0, 1] + R[1, 0]) / s
        y = 0.25 * s
        z = (R[1, 2] + R[2, 1]) / s
    else:
        s = math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1]) * 2
        w = (R[1, 0] - R[0, 1]) / s
        x = (R[0, 2] + R[2, 0]) / s
        y = (R[1, 2] + R[2, 1]) / s
        z = 0.25 * s
    q = np.array([x, y, z, w])
    return q / np.linalg.norm(q)

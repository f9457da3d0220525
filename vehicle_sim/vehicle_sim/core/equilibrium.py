"""Static equilibrium on flat ground: the settled ride height and beta of each corner.

Unknowns: chassis CG height Z, roll, pitch and beta_1..4 (7). Equations:
the matching rows of Q(q, 0) = 0 (vertical force, roll and pitch moments,
the four suspension rows) at zero velocity, where the velocity terms vanish.
Horizontal rows are zero by construction on a frictionless flat plane.
Scenarios start from this state.

:func:`straight_line_speed` solves the power balance of steady straight-line
driving in a fixed gear and throttle (the paper's initial condition).
"""
import math

import numpy as np
from scipy.optimize import brentq, root

from . import config as C
from . import powertrain as pw
from . import state as S
from . import terrain
from .model import ModelError, VehicleModel
from .tires import models as tm

_ROWS = [2, 3, 4, 6, 7, 8, 9]


def static_equilibrium(model: VehicleModel, x=0.0, y=0.0, yaw=0.0, steering=0.0, tol=1e-10):
    """State at rest in static equilibrium; raises ModelError if it does not converge."""
    veh = model.vehicle
    R0 = float(np.mean([c.tire[0] for c in veh.corners]))
    zc = -float(np.mean([c.hp[10, 2] for c in veh.corners]))
    u = model.zero_input()
    u[S.U_STEER] = steering
    if model.terrain[terrain.T_KIND] != 0.0 or model.terrain[terrain.T_GX] or model.terrain[terrain.T_GY]:
        raise ModelError("static_equilibrium needs flat ground (a level plane)")
    h0 = model.terrain[terrain.T_H0]

    def state(p):
        return VehicleModel.make_state(position=(x, y, h0 + p[0]), yaw=yaw, roll=p[1], pitch=p[2],
                                       beta=p[3:7])

    def resid(p):
        Q = model.evaluate(state(p), u)["Q"]
        return Q[_ROWS] / (veh.total_mass * veh.gravity)

    p0 = np.array([zc + R0 - 0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    sol = root(resid, p0, method="hybr", tol=1e-14)
    if np.abs(sol.fun).max() > tol:
        raise ModelError(f"static equilibrium did not converge: {sol.message} "
                         f"(residual {np.abs(sol.fun).max():.3e})")
    return state(sol.x)


def straight_line_speed(model: VehicleModel, gear, throttle):
    """Steady straight-line speed on flat ground in ``gear`` at constant
    ``throttle``, clutch locked: the speed where the power the engine delivers
    to the driven wheels meets the power driving requires,

        eta T_e(w, throttle) w = (D(v) + Crr N(v)) v (1 + kappa),

    with the drag D = 1/2 rho CdA v^2, the normal load N = m g - aero lift,
    rolling resistance Crr on every wheel, and kappa the longitudinal slip at
    which each driven tyre (Magic Formula or the vehicle's tyre law, at its
    load and camber) carries its share of D + Crr N_undriven; the engine
    speed is w = i v (1 + kappa) / r. Loads: the static ones (settled car,
    :func:`static_equilibrium`) less the axle's lift, plus the pitch transfer
    of the drag acting at the aero reference height. Drive torque is shared
    by the driven wheels as the vehicle's powertrain shares it.

    The engine's full-load curve and its rev limiter (torque cut over the
    last ``powertrain.REV_BAND`` rad/s) are both part of T_e, so if the car
    could pull past the limit in this gear the balance lies in the limiter's
    band. Returns a dict: ``speed`` (m/s), ``engine_speed`` (rad/s),
    ``slip`` (kappa of the driven wheels), ``power`` (W at the wheels),
    ``drive_force`` (N), ``limit_speed`` (m/s, the speed at the rev limit
    without slip) and ``rev_limited`` (True when the balance is in the
    limiter's band). Raises ValueError (naming the value) if there is no
    balance: neutral, a throttle out of [0, 1], or too little power.
    """
    veh = model.vehicle
    p = model.packed
    gear = int(gear)
    if not 0.0 <= throttle <= 1.0 or not math.isfinite(throttle):
        raise ValueError(f"straight_line_speed: throttle {throttle!r} is not in [0, 1]")
    i_tot, eta = pw.gear_ratio(p.pt, gear)
    if i_tot <= 0.0:
        raise ValueError(f"straight_line_speed: gear {gear!r} is not a forward gear of {veh.name}")
    x0 = static_equilibrium(model)
    aux = model.aux(x0)
    fz0 = np.array([aux[j * S.A_STRIDE + S.A_FZ] for j in range(4)])
    r0 = np.array([aux[j * S.A_STRIDE + S.A_LOADED_RADIUS] for j in range(4)])
    gam = np.array([aux[j * S.A_STRIDE + S.A_GAMMA] for j in range(4)])
    kt = np.array([c.tire[C.T_STIFFNESS] for c in veh.corners])
    share = np.asarray(p.pt[pw.P_SHARE:pw.P_SHARE + 4], float)
    driven = share > 0.0
    front = np.array([True, True, False, False])         # corners FL, FR, RL, RR
    ae = p.aero
    h = float(x0[2] - model.terrain[terrain.T_H0]) + ae[C.AE_Z_REF]      # drag height above ground
    wb = float(ae[C.AE_X_FRONT] - ae[C.AE_X_REAR])
    crr = p.th[:, tm.TH_RR]
    mu = terrain.friction(model.terrain, float(x0[0]), float(x0[1]))

    def loads(v):
        q = 0.5 * ae[C.AE_RHO] * v * v
        drag = q * ae[C.AE_CDA]
        fz = fz0.copy()
        fz[front] -= 0.5 * (q * ae[C.AE_CLA_FRONT] + drag * h / wb)
        fz[~front] -= 0.5 * (q * ae[C.AE_CLA_REAR] - drag * h / wb)
        return drag, fz

    def operating_point(v):
        drag, fz = loads(v)
        # undriven wheels roll free: their tyres push back by Crr Fz
        fx_total = drag + float(np.sum(crr[~driven] * fz[~driven]))
        kappa = np.zeros(4)
        for j in np.flatnonzero(driven):
            target = fx_total * share[j] / share[driven].sum()

            def fx(k, j=j, target=target):
                return tm.tire_forces(p.th[j], p.mf[j], fz[j], k, 0.0, gam[j], mu, False,
                                      0.0, 0.0, 0.0)[0] - target
            if fx(0.5) < 0.0:
                raise ValueError(f"straight_line_speed: the driven tyres cannot carry {target:.0f} N "
                                 f"each at {v:.2f} m/s")
            kappa[j] = brentq(fx, -0.01, 0.5, xtol=1e-12)
        r = r0 - (fz - fz0) / kt
        spin = v * (1.0 + kappa) / r
        w = i_tot * float(share @ spin) / share.sum()
        te, _ = pw.engine_torque(p.pt, w, throttle, False)
        required = (fx_total + float(np.sum(crr[driven] * fz[driven]))) * v * \
            float(np.mean(1.0 + kappa[driven]))
        return eta * te * w - required, w, float(np.mean(kappa[driven])), required, fx_total

    r_driven = float(np.mean(r0[driven]))
    v_limit = p.pt[pw.P_REV_LIMIT] * r_driven / i_tot
    if operating_point(0.5 * v_limit)[0] <= 0.0:
        raise ValueError(f"straight_line_speed: at throttle {throttle} the engine cannot hold "
                         f"{0.5 * v_limit:.1f} m/s in gear {gear}")
    v = brentq(lambda s: operating_point(s)[0], 0.5 * v_limit, v_limit, xtol=1e-9)
    _, w, kappa, power, force = operating_point(v)
    return {"speed": v, "engine_speed": w, "slip": kappa, "power": power, "drive_force": force,
            "limit_speed": v_limit, "rev_limited": bool(w > p.pt[pw.P_REV_LIMIT] - pw.REV_BAND)}

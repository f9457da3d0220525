"""ISO 4138 steady-state circular driving: constant-radius and constant-speed methods.

Each steady-state point is one run: the car enters a circle of radius R from a straight
at speed v, a path-following driver (nose-point steering with curvature feed-forward,
PI speed control, fixed gear) holds it there for ``settle`` s, and the channels are
averaged over the next ``average`` s. Constant radius: R fixed, v = sqrt(a_y R) for
each target a_y; constant speed: v fixed, R = v^2 / a_y. A point counts as held when
the driven radius (v / yaw rate) is within 5 % of R and the speed within 3 % of v; the
first point not held ends a method (the limit).

Understeer gradient (ISO 4138, SAE J266): K = d(delta_H / i_s - L rho) / d a_y with the
steering-wheel angle delta_H, the overall steering ratio i_s at straight ahead, the
wheelbase L and the driven path curvature rho = r / v; fitted over
``fit_range`` of a_y. Per cause (bicycle-model identity delta_f - delta_r = L rho +
alpha_f - alpha_r, axle means of the road-wheel steer and slip angles):

* tyres: d(alpha_f - alpha_r) / d a_y (slip angles, + making a + lateral force); of
  which tyre load transfer: the same with alpha - alpha_equal, alpha_equal being the slip
  angle at which the axle's two tyres would give its lateral force at equal loads (the
  axle's mean load, each wheel's own camber; the tyre law evaluated again)
* steering kinematics: d(delta_H / i_s - delta_f,kin + delta_r,kin) / d a_y, the steer
  the linkage gives at the measured wheel travels and rack position (roll steer, the
  steering ratio's change with angle)
* compliance: d(delta_f,kin - delta_f - delta_r,kin + delta_r) / d a_y, the steer the
  simulated wheels have beyond the kinematic one (not modelled while they agree)
* remainder: total minus those (the identity's small-angle and Ackermann terms)
"""
from __future__ import annotations

import math

import numpy as np

from ..core import kinematics as kin
from ..core import powertrain as pw
from ..drivers import Command, NoseSteering, Path, SpeedController
from . import suspension as K
from .analysis import G, fit_line
from .backend import CORNERS, Progress, Recorder, Task, default_backend, drive, resolve_vehicle
from .result import Figure, Panel, Result, Series

DEG = 180.0 / math.pi
MEAN_KEYS = ("ay", "ax", "swa", "yaw_rate", "speed", "sideslip", "roll", "steering_torque") + tuple(
    f"{q}_{c}" for q in ("steer", "slip_angle", "fz", "fy", "kappa", "camber", "beta") for c in CORNERS)


def gear_for_speed(vehicle, speed, share=0.35):
    """The highest gear in which the engine turns at least ``share`` of its rev limit at
    ``speed`` (else first gear): near its torque peak, with torque in hand to hold speed."""
    pt = vehicle.pt
    r = float(vehicle.corners[2].tire[0]) * 0.97
    n = int(pt[pw.P_N_GEARS])
    for g in range(n, 0, -1):
        i, _ = pw.gear_ratio(pt, g)
        if speed / r * i >= share * pt[pw.P_REV_LIMIT]:
            return g
    return 1


def preview_steering(vehicle, path, speed, preview_time=0.8, zeta=0.9, feedforward=True):
    """Nose-point steering tuned for a damping ratio ``zeta`` of the path-following loop.

    For a kinematic car, steering-wheel angle -G e_nose with the nose point p ahead gives
    e'' + (k p / v) e' + k e = 0 with k = v^2 G / (i_s L): p = v T_p and
    G = i_s L (2 zeta / p)^2 make zeta and omega_n = 2 zeta / T_p the same at every speed.
    The feed-forward i_s L per unit path curvature is the Ackermann steer."""
    i_s_L = K.steering_ratio(vehicle) * vehicle.wheelbase
    p = max(3.0, preview_time * speed)
    return NoseSteering(path, i_s_L * (2.0 * zeta / p) ** 2, p, feedforward=i_s_L if feedforward else 0.0)


class CircleDriver:
    """Holds a circle (entered from a straight) at a target speed: preview steering
    (``preview_steering``), PI speed control, a fixed gear."""

    def __init__(self, vehicle, radius, speed, direction=1.0, gear=None, entry=30.0):
        laps = 20.0
        self.path = Path.entry_arc_exit(radius, direction * laps * 2 * math.pi, entry=entry, exit=50.0)
        self.steering = preview_steering(vehicle, self.path, speed)
        self.speed_ctl = SpeedController(kp=0.5, ki=0.3, feedforward_throttle=0.15)
        self.speed, self.gear = float(speed), int(gear or gear_for_speed(vehicle, speed))
        #: what a user's controller is asked to do in its place
        self.task = Task(self.path, self.speed, self.gear)

    def __call__(self, smp):
        thr, brk = self.speed_ctl(self.speed, smp.obs.speed, smp.obs.t)
        return Command(thr, brk, 0.0, self.gear, self.steering(smp.obs))


def steady_point(backend, radius, speed, *, direction=1.0, settle=5.0, average=1.0, record=None,
                 driver=None):
    """One steady-state point: means of MEAN_KEYS over the averaging window, whether
    the circle was held, and the driven radius."""
    v = backend.vehicle
    drv = driver or CircleDriver(v, radius, speed, direction)
    backend.reset(speed=speed, gear=drv.gear)
    rec = Recorder()
    lead = drv.path.segment_bounds()[0][1] / max(speed, 1.0)

    def rec_all(s):
        rec(s)
        if record is not None:
            record(s)

    drive(backend, drv, lead + settle + average, record=rec_all)
    t = rec.array("t")
    m = t >= t[-1] - average + 1e-9
    mean = {k: float(np.mean(rec.array(k)[m])) for k in MEAN_KEYS}
    mean["radius"] = mean["speed"] / abs(mean["yaw_rate"]) if mean["yaw_rate"] else math.inf
    r = rec.array("yaw_rate")[m]
    mean["held"] = bool(abs(mean["radius"] / radius - 1.0) < 0.05 and abs(mean["speed"] / speed - 1.0) < 0.03
                        and np.ptp(r) < 0.05 * abs(mean["yaw_rate"]) + 1e-3)
    mean["target_radius"], mean["target_speed"] = radius, speed
    last = rec.rows[-1]
    mean["compliance_steer"] = max(abs(a - b) for a, b in zip(
        _wheel_steer(last), _kinematic_steer(v, last, per_wheel=True)))   # rad, at one instant
    return mean


def _wheel_steer(pt):
    return [pt[f"steer_{c}"] for c in CORNERS]


def _kinematic_steer(vehicle, pt, per_wheel=False):
    """Axle-mean road-wheel steer the linkage gives at the point's wheel travels and rack."""
    rack = vehicle.rack_per_steering_rad * pt["swa"]
    st = [kin.wheel_angles(c, pt[f"beta_{CORNERS[j]}"], rack)["steer"] for j, c in enumerate(vehicle.corners)]
    return st if per_wheel else (0.5 * (st[0] + st[1]), 0.5 * (st[2] + st[3]))


def _equal_load_slip(vehicle, pt, pair, mu):
    """Slip angle at which the axle's tyres give its lateral force at the axle's mean load
    (tyre law of ``core.tires.models``, each wheel's camber and longitudinal slip)."""
    from scipy.optimize import brentq
    from ..core.tires import models as tm
    fz = 0.5 * sum(pt[f"fz_{CORNERS[j]}"] for j in pair)
    target = sum(pt[f"fy_{CORNERS[j]}"] for j in pair)

    def fy(alpha):
        tot = 0.0
        for j in pair:
            c = CORNERS[j]
            gamma = float(vehicle.corners[j].info[kin.INFO_SIDE]) * pt[f"camber_{c}"]
            tot += tm.tire_forces(vehicle.th[j], vehicle.mf[j], fz, pt[f"kappa_{c}"], alpha, gamma, mu, False,
                                  0.0, 0.0, 0.0)[1]
        return tot - target

    a0 = 0.5 * sum(pt[f"slip_angle_{CORNERS[j]}"] for j in pair)
    lo, hi = a0 - 0.05, a0 + 0.05
    if fy(lo) * fy(hi) > 0:
        return math.nan                     # beyond the equal-load axle's grip
    return brentq(fy, lo, hi, xtol=1e-12)


def run_points(backend, cases, progress, label, **kw):
    """Steady points for (radius, speed) cases, stopping after the first one not held."""
    pts = []
    for radius, speed in cases:
        p = steady_point(backend, radius, speed, **kw)
        pts.append(p)
        progress(f"{label}: R {radius:.0f} m, {speed * 3.6:.1f} km/h, a_y {p['ay']:.2f} m/s^2"
                 f"{'' if p['held'] else ' (not held: limit)'}", 1.0)
        if not p["held"]:
            break
    return pts


def _columns(vehicle, pts, i_s, mu):
    held = [p for p in pts if p["held"]]
    col = {k: np.array([p[k] for p in held]) for k in MEAN_KEYS + ("radius",)}
    rho = col["yaw_rate"] / col["speed"]
    kin_f, kin_r = zip(*[_kinematic_steer(vehicle, p) for p in held]) if held else ((), ())
    d_f = 0.5 * (col["steer_fl"] + col["steer_fr"])
    d_r = 0.5 * (col["steer_rl"] + col["steer_rr"])
    a_f = 0.5 * (col["slip_angle_fl"] + col["slip_angle_fr"])
    a_r = 0.5 * (col["slip_angle_rl"] + col["slip_angle_rr"])
    eq_f = np.array([_equal_load_slip(vehicle, p, (0, 1), mu) for p in held])
    eq_r = np.array([_equal_load_slip(vehicle, p, (2, 3), mu) for p in held])
    col.update(total=col["swa"] / i_s - vehicle.wheelbase * rho, tyres=a_f - a_r,
               load_transfer=(a_f - eq_f) - (a_r - eq_r),
               kinematics=col["swa"] / i_s - np.array(kin_f) + np.array(kin_r),
               compliance=np.array(kin_f) - d_f - np.array(kin_r) + d_r, rho=rho,
               compliance_steer=np.array([p["compliance_steer"] for p in held]))
    return col


def _gradients(res, vehicle, col, fit_range, suffix, method):
    lo, hi = fit_range
    ay = col["ay"]
    per_g = DEG * G
    rng = f"a_y {lo:g}..{hi:g} m/s^2, {method}"
    K_tot, _, n = fit_line(ay, col["total"], lo, hi)
    if n < 2:
        res.add(f"understeer_gradient_deg_per_g{suffix}", None, "deg/g", "understeer gradient",
                f"fewer than 2 held points in {rng}")
        return math.nan
    res.add(f"understeer_gradient_deg_per_g{suffix}", K_tot * per_g, "deg/g",
            f"understeer gradient d(delta_H/i_s - L r/v)/d a_y ({rng})", summary=True)
    L = vehicle.wheelbase
    if K_tot > 0:
        res.add(f"characteristic_speed_kmh{suffix}", math.sqrt(L / K_tot) * 3.6, "km/h",
                "characteristic speed sqrt(L / K) (understeer)", summary=True)
    else:
        res.add(f"characteristic_speed_kmh{suffix}", None, "km/h", "characteristic speed",
                "the car oversteers: see critical_speed_kmh")
        res.add(f"critical_speed_kmh{suffix}", math.sqrt(-L / K_tot) * 3.6, "km/h",
                "critical speed sqrt(-L / K) (oversteer)", summary=True)
    res.add(f"steering_wheel_angle_gradient_deg_per_g{suffix}", fit_line(ay, col["swa"], lo, hi)[0] * per_g,
            "deg/g", f"d delta_H / d a_y ({rng})")
    res.add(f"sideslip_gradient_deg_per_g{suffix}", fit_line(ay, col["sideslip"], lo, hi)[0] * per_g, "deg/g",
            f"CG sideslip angle gradient ({rng})")
    res.add(f"roll_gradient_deg_per_g{suffix}", fit_line(ay, col["roll"], lo, hi)[0] * per_g, "deg/g",
            f"roll angle gradient, + left side up ({rng})", summary=not suffix)
    if np.all(np.isfinite(col["steering_torque"])) and col["steering_torque"].size:
        res.add(f"steering_torque_gradient_Nm_per_g{suffix}", fit_line(ay, col["steering_torque"], lo, hi)[0] * G,
                "N m/g", f"steering-wheel torque gradient ({rng})")
    else:
        res.not_modelled(f"steering_torque_gradient_Nm_per_g{suffix}", "N m/g", "steering-wheel torque gradient",
                         "Simulator.outputs() has no steering-wheel torque (no steering system model)")
    parts = {}
    for part in ("tyres", "kinematics", "compliance"):
        parts[part] = fit_line(ay, col[part], lo, hi)[0] * per_g
    # at one instant, the simulated wheels steer as the linkage does: rigid bushings, no
    # compliance steer to split off (the means over the averaging window differ slightly:
    # the linkage is not linear)
    if np.max(col["compliance_steer"], initial=0.0) < 1e-9:
        res.not_modelled(f"understeer_gradient_compliance_deg_per_g{suffix}", "deg/g",
                         "understeer from compliance steer",
                         "the simulated road-wheel angles equal the kinematic ones (the car's bushings are rigid)")
        parts["compliance"] = 0.0
    else:
        res.add(f"understeer_gradient_compliance_deg_per_g{suffix}", parts["compliance"], "deg/g",
                "understeer from compliance steer (simulated minus kinematic road-wheel angles)")
    res.add(f"understeer_gradient_tyres_deg_per_g{suffix}", parts["tyres"], "deg/g",
            "understeer from the tyres: d(alpha_f - alpha_r)/d a_y (load transfer, camber, saturation included)",
            summary=not suffix)
    res.add(f"understeer_gradient_load_transfer_deg_per_g{suffix}", fit_line(ay, col["load_transfer"], lo, hi)[0]
            * per_g, "deg/g", "of the tyres' part, the tyre load transfer: slip angles beyond those the axle's "
            "tyres would need at equal loads")
    res.add(f"understeer_gradient_kinematics_deg_per_g{suffix}", parts["kinematics"], "deg/g",
            "understeer from the linkage: roll steer and the steering ratio's change with angle")
    res.add(f"understeer_gradient_remainder_deg_per_g{suffix}", K_tot * per_g - sum(parts.values()), "deg/g",
            "total minus the parts (small-angle and Ackermann terms of the bicycle identity)")
    return K_tot


#: ISO 4138:2021 8.3: data at lateral-acceleration increments of at most 0.5 m/s^2
AY_LEVELS = tuple(0.5 * k for k in range(1, 21))        # 0.5 .. 10 m/s^2


def iso4138(vehicle, *, radius=100.0, speed_kmh=100.0, ay_levels=AY_LEVELS, fit_range=(0.5, 4.0), method="both",
            settle=5.0, average=1.0, direction="left", backend=None, progress=None) -> Result:
    """ISO 4138 steady-state circular driving, by default at every 0.5 m/s^2 of lateral
    acceleration (``AY_LEVELS``; the standard's largest increment) up to the limit.

    ``method``: "constant_radius" (R = ``radius``, speed from each a_y level),
    "constant_speed" (``speed_kmh``, radius from each level) or "both"; metrics of the
    constant-speed method carry the suffix ``_constant_speed``. ``direction``: "left",
    "right" or "both" (ISO 4138 8.3: turns to both sides; twice the runs): the metrics of
    the first direction carry no suffix, those of right turns with "both" the suffix
    ``_right``, and ``understeer_gradient_mean_deg_per_g`` and
    ``understeer_gradient_asymmetry_deg_per_g`` (left minus right) compare the two."""
    if method not in ("constant_radius", "constant_speed", "both"):
        raise ValueError(f"method: {method!r}: expected constant_radius | constant_speed | both")
    if direction not in ("left", "right", "both"):
        raise ValueError(f"direction: {direction!r}: expected left | right | both")
    v = resolve_vehicle(vehicle)
    params = dict(radius=radius, speed_kmh=speed_kmh, ay_levels=list(ay_levels), fit_range=list(fit_range),
                  method=method, settle=settle, average=average, direction=direction)
    res = Result("iso4138", v.name, params)
    bk = default_backend(v, backend)
    methods = ["constant_radius", "constant_speed"] if method == "both" else [method]
    sides = ["left", "right"] if direction == "both" else [direction]
    prog = Progress(progress, len(ay_levels) * len(methods) * len(sides))
    i_s = K.steering_ratio(v)
    rec = Recorder()
    all_cols, runs, K_of = {}, [], {}
    for side in sides:
        sign = 1.0 if side == "left" else -1.0
        side_suffix = "_right" if direction == "both" and side == "right" else ""
        for mth in methods:
            if mth == "constant_radius":
                cases = [(radius, math.sqrt(a * radius)) for a in ay_levels]
            else:
                vs = speed_kmh / 3.6
                cases = [(vs * vs / a, vs) for a in ay_levels]
            run = len(runs)
            label = mth.replace("_", " ") + (f", {side}" if direction == "both" else "")
            runs.append(f"{run} {label}")
            pts = run_points(bk, cases, prog, label, direction=sign, settle=settle, average=average,
                             record=lambda s, run=run: rec(s, run=run))
            col = _columns(v, [_signed(p, sign) for p in pts], i_s, bk.road_friction)
            suffix = ("" if mth == "constant_radius" else "_constant_speed") + side_suffix
            K_of[(mth, side)] = _gradients(res, v, col, fit_range, suffix, label)
            held = [p for p in pts if p["held"]]
            res.add(f"max_lateral_acceleration{suffix}", max((abs(p["ay"]) for p in held), default=None), "m/s^2",
                    f"highest steady lateral acceleration held ({label})", summary=not suffix)
            res.tables[f"Steady-state points ({label})"] = _table(pts, sign)
            all_cols[(mth, label)] = col
    if direction == "both":
        _compare_sides(res, methods, K_of)
    res.add("steering_ratio", i_s, "1", "overall steering ratio at straight ahead (used for delta_H / i_s)")
    res.set_channels(rec.channels(["run", "t", "x", "y", "speed", "yaw_rate", "ay", "swa", "sideslip", "roll",
                                   "throttle", "steer_fl", "steer_fr", "slip_angle_fl", "slip_angle_rl"],
                                  {"run": "; ".join(runs)}))
    _figures(res, all_cols, fit_range)
    return res


def _compare_sides(res, methods, K_of):
    """Left against right turns (direction "both"): the mean and the difference of K."""
    per_g = DEG * G
    for mth in methods:
        suffix = "" if mth == "constant_radius" else "_constant_speed"
        kl, kr = K_of[(mth, "left")], K_of[(mth, "right")]
        if not (math.isfinite(kl) and math.isfinite(kr)):
            res.add(f"understeer_gradient_mean_deg_per_g{suffix}", None, "deg/g", "understeer gradient, mean of "
                    "left and right turns", "the gradient of one side is missing")
            continue
        what = mth.replace("_", " ")
        res.add(f"understeer_gradient_mean_deg_per_g{suffix}", 0.5 * (kl + kr) * per_g, "deg/g",
                f"understeer gradient, mean of left and right turns ({what})", summary=not suffix)
        res.add(f"understeer_gradient_asymmetry_deg_per_g{suffix}", (kl - kr) * per_g, "deg/g",
                f"understeer gradient of left turns minus right turns ({what}; 0 for a symmetric car)")


def _signed(p, sign):
    """A right-hand point mirrored to the left-hand convention (a_y, angles > 0)."""
    if sign > 0:
        return p
    q = dict(p)
    for k in MEAN_KEYS:
        if k.startswith(("ay", "swa", "yaw_rate", "sideslip", "roll", "steering_torque", "steer_", "slip_angle_",
                         "fy_")):
            q[k] = -p[k]
    for a, b in (("fl", "fr"), ("rl", "rr")):
        for k in ("steer", "slip_angle", "fz", "fy", "kappa", "camber", "beta"):
            q[f"{k}_{a}"], q[f"{k}_{b}"] = q[f"{k}_{b}"], q[f"{k}_{a}"]
    return q


def _table(pts, sign):
    rows = [[f"{p['target_radius']:.1f}", f"{p['speed'] * 3.6:.1f}", f"{sign * p['ay']:.3f}",
             f"{sign * p['swa'] * DEG:.2f}", f"{p['radius']:.1f}", f"{sign * p['sideslip'] * DEG:.3f}",
             f"{sign * p['roll'] * DEG:.3f}", "yes" if p["held"] else "no"] for p in pts]
    return (["R target (m)", "v (km/h)", "a_y (m/s^2)", "delta_H (deg)", "R driven (m)", "sideslip (deg)",
             "roll (deg)", "held"], rows)


def _figures(res, cols, fit_range):
    s1, s2, s3 = [], [], []
    for (mth, lab), c in cols.items():
        s1.append(Series(c["ay"], c["swa"] * DEG, lab, "o-"))
        s2.append(Series(c["ay"], c["total"] * DEG, f"total, {lab}", "o-"))
        s3.append(Series(c["ay"], c["sideslip"] * DEG, f"sideslip, {lab}", "o-"))
        s3.append(Series(c["ay"], c["roll"] * DEG, f"roll, {lab}", "s--"))
        if lab == "constant radius" or lab == "constant radius, left":     # (the parts of one run)
            for part, st in (("tyres", "^:"), ("load_transfer", "d:"), ("kinematics", "v:"), ("compliance", "x:")):
                if part != "compliance" or np.max(c["compliance_steer"], initial=0.0) >= 1e-9:
                    s2.append(Series(c["ay"], c[part] * DEG, part.replace("_", " "), st))
    res.figures.append(Figure("steady_state", "ISO 4138 steady-state circular driving", [
        Panel("lateral acceleration (m/s^2)", "steering-wheel angle (deg)", s1),
        Panel("lateral acceleration (m/s^2)", "delta_H/i_s - L r/v and parts (deg)", s2),
        Panel("lateral acceleration (m/s^2)", "angle (deg)", s3)],
        caption=f"Understeer gradient fitted over a_y {fit_range[0]:g}..{fit_range[1]:g} m/s^2."))

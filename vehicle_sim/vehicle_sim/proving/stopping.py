"""Braking: straight-line stopping from 100 km/h and braking in a turn (ISO 7975 style).

Straight line: the car runs straight at ``speed_kmh`` (PI speed control), then the brake
pedal steps to a constant value with the clutch pressed; the steering tracks the
straight (``AxleTracker``). "With wheel lock": full pedal. "Without wheel lock": the
highest constant pedal at which no wheel locks (its speed, spin times 0.97 of the tyre's
unloaded radius, below half the car's speed above 2 m/s), found by bisection (threshold
braking; an ideal driver without ABS).
Stopping distance from the pedal step; mean fully developed deceleration (UN R13-H)
between 0.8 and 0.1 of the initial speed. The verdict of UN R13-H's Type-0 test with
the engine disconnected (Annex 3, 2.1.1, category M1: from 100 km/h, stopping distance
at most 0.1 v + 0.0060 v^2 m with v in km/h, MFDD at least 6.43 m/s^2) is that of the
run without wheel lock, the car's best stop without ABS; the regulation's limit on the
pedal force (65-500 N) is not checked: the pedal here is a fraction of its travel.

In a turn (ISO 7975): steady on a ``radius`` circle at ``turn_ay`` (the ISO 4138 driver),
then the throttle is released, the clutch pressed and the brake pedal stepped to each
level, the steering wheel held where it was. At t0 + 1 s: yaw-rate ratio
r(t0 + 1) / r(t0) and the yaw-moment change dMz = I_z (mean yaw acceleration
- rho0 mean a_x) over [t0, t0 + 1 s]: the yaw moment beyond what keeping the initial
path curvature rho0 while slowing down needs (+ turning in).
"""
from __future__ import annotations

import math

import numpy as np

from ..core.equilibrium import static_equilibrium
from ..core.model import VehicleModel
from ..drivers import Command, Path, SpeedController
from .analysis import mean_fully_developed_deceleration, stopping_distance
from .backend import CORNERS, Progress, Recorder, default_backend, drive, resolve_vehicle
from .lanechange import AxleTracker
from .result import Figure, Panel, Result, Series
from .steady import CircleDriver, gear_for_speed


#: UN R13-H Annex 3, 2.1.1 (Type-0 test, engine disconnected, M1): the prescribed speed,
#: the least initial speed (Annex 3, 1.1.2: 98 % of it) and the least MFDD
R13H_SPEED_KMH = 100.0
R13H_MIN_INITIAL_SHARE = 0.98
R13H_MIN_MFDD = 6.43        # m/s^2


def r13h_stopping_limit(v_kmh):
    """UN R13-H Type-0 stopping-distance limit (m) at the prescribed speed ``v_kmh``."""
    return 0.1 * v_kmh + 0.0060 * v_kmh * v_kmh


def rolling_radii(vehicle):
    """Each wheel's rolling radius (m), estimated as 0.97 of its tyre's unloaded radius (as
    ``steady.gear_for_speed``), in CORNERS order."""
    return tuple(float(vehicle.corners[k].tire[0]) * 0.97 for k in range(len(CORNERS)))


def _locked(s, radii):
    """Whether a wheel turns at less than half the car's speed (above 2 m/s): locked."""
    if s["speed"] < 2.0:
        return False
    return any(abs(s[f"spin_{c}"]) * r < 0.5 * s["speed"] for c, r in zip(CORNERS, radii))


def stop_run(backend, speed, pedal, *, lead=1.0, record=None):
    v = backend.vehicle
    gear = gear_for_speed(v, speed)
    ctl = SpeedController(kp=0.5, ki=0.3, feedforward_throttle=0.15)
    steer = AxleTracker(v, Path.straight(2000.0, start=(-10.0, 0.0, 0.0)))
    backend.reset(speed=speed, gear=gear)
    rec = Recorder()
    radii = rolling_radii(v)
    first = backend.sample()
    state = {"s": 0.0, "locked": False, "v": first["speed"]}

    def controller(smp):
        if smp["t"] + 1e-9 < lead:
            thr, brk = ctl(speed, smp.obs.speed, smp.obs.t)
            return Command(thr, brk, 0.0, gear, steer(smp.obs))
        return Command(0.0, pedal, 1.0, gear, steer(smp.obs))

    def both(smp):                      # distance travelled: the trapezoid rule on the speeds
        state["s"] += 0.5 * (state["v"] + smp["speed"]) * backend.period
        state["v"] = smp["speed"]
        state["locked"] |= smp["t"] > lead and _locked(smp, radii)
        rec(smp, distance=state["s"])
        if record is not None:
            record(smp, distance=state["s"])

    rec(first, distance=0.0)
    drive(backend, controller, lead + 4.0 * speed / 9.81 + 2.0, record=both, stop=lambda s: s["speed"] < 0.05)
    return rec, state["locked"]


def _initial_speed(rec, lead):
    """The speed when the pedal steps (m/s): R13-H's initial speed v0."""
    return float(np.interp(lead, rec.array("t"), rec.array("speed")))


def _stop_metrics(rec, lead):
    """Stopping distance and time from the pedal step, and the MFDD between 0.8 and 0.1
    of the initial speed (the measured one, as R13-H Annex 3, 1.1.2 defines it)."""
    t, d, v = rec.array("t"), rec.array("distance"), rec.array("speed")
    dist, time = stopping_distance(t, d, v, lead, v_stop=0.05)
    return dist, time, mean_fully_developed_deceleration(t, d, v, _initial_speed(rec, lead))


def _r13h(res, speed_kmh, v0, dist, mfdd):
    """The Type-0 verdict (UN R13-H, see the module's docstring) of one stop from the
    commanded ``speed_kmh`` with initial speed ``v0`` (m/s)."""
    limit = r13h_stopping_limit(R13H_SPEED_KMH)
    what = (f"UN R13-H Type-0 (engine disconnected, M1): stop from {R13H_SPEED_KMH:g} km/h within "
            f"{limit:g} m and MFDD at least {R13H_MIN_MFDD:g} m/s^2, without wheel lock (pedal force not checked)")
    res.add("r13h_stopping_distance_limit_m", limit, "m", f"UN R13-H Type-0 limit 0.1 v + 0.0060 v^2 at "
            f"v = {R13H_SPEED_KMH:g} km/h")
    res.add("initial_speed_kmh", v0 * 3.6, "km/h", "speed when the brake pedal steps (threshold run)")
    if speed_kmh != R13H_SPEED_KMH:
        res.add("r13h_type0_pass", None, "", what, f"the test ran from {speed_kmh:g} km/h; R13-H prescribes "
                f"{R13H_SPEED_KMH:g} km/h", summary=True)
    elif not (math.isfinite(dist) and math.isfinite(mfdd)):
        res.add("r13h_type0_pass", None, "", what, f"the stop without wheel lock has no stopping distance or "
                f"MFDD ({dist:g} m, {mfdd:g} m/s^2)", summary=True)
    elif v0 * 3.6 < R13H_MIN_INITIAL_SHARE * R13H_SPEED_KMH:
        res.add("r13h_type0_pass", None, "", what, f"initial speed {v0 * 3.6:.2f} km/h below "
                f"{R13H_MIN_INITIAL_SHARE:.0%} of the prescribed speed", summary=True)
    else:
        res.add("r13h_type0_pass", bool(dist <= limit and mfdd >= R13H_MIN_MFDD), "", what,
                f"stopping distance {dist:.2f} m (limit {limit:g}), MFDD {mfdd:.2f} m/s^2 (at least "
                f"{R13H_MIN_MFDD:g})", summary=True)


def _yaw_inertia(vehicle):
    m = VehicleModel(vehicle, aero=False)
    return float(m.mass_matrix(static_equilibrium(m))[5, 5])


def braking(vehicle, *, speed_kmh=100.0, bisection_steps=6, radius=100.0, turn_ay=5.0,
            turn_pedals=(0.1, 0.2, 0.3), settle=5.0, backend=None, progress=None) -> Result:
    """Straight-line stopping with and without wheel lock, then braking in a turn."""
    v = resolve_vehicle(vehicle)
    params = dict(speed_kmh=speed_kmh, bisection_steps=bisection_steps, radius=radius, turn_ay=turn_ay,
                  turn_pedals=list(turn_pedals), settle=settle)
    res = Result("braking", v.name, params)
    bk = default_backend(v, backend)
    prog = Progress(progress, 2 + bisection_steps + len(turn_pedals))
    speed, lead = speed_kmh / 3.6, 1.0
    out = Recorder()
    rec, locked = stop_run(bk, speed, 1.0, lead=lead)
    d_lock, t_lock, mfdd_lock = _stop_metrics(rec, lead)
    prog(f"full pedal: {d_lock:.1f} m{' (wheels locked)' if locked else ''}", 1.0)
    lo, hi = 0.0, 1.0
    if not locked:
        lo = 1.0
    for _ in range(bisection_steps if locked else 0):
        mid = 0.5 * (lo + hi)
        _, lk = stop_run(bk, speed, mid, lead=lead)
        lo, hi = (lo, mid) if lk else (mid, hi)
        prog(f"threshold pedal in [{lo:.3f}, {hi:.3f}]", 1.0)
    rec_t, _ = stop_run(bk, speed, lo, lead=lead, record=lambda s, **kw: out(s, run=0, **kw))
    d_thr, t_thr, mfdd_thr = _stop_metrics(rec_t, lead)
    stop_run(bk, speed, 1.0, lead=lead, record=lambda s, **kw: out(s, run=1, **kw))
    prog(f"threshold braking: {d_thr:.1f} m", 1.0)
    res.add("stopping_distance_m", d_thr, "m", f"from {speed_kmh:g} km/h without wheel lock (threshold pedal)",
            summary=True)
    res.add("mfdd_m_per_s2", mfdd_thr, "m/s^2", "mean fully developed deceleration without wheel lock", summary=True)
    res.add("threshold_pedal", lo, "1", "highest constant brake pedal without a wheel locking")
    res.add("stopping_time_s", t_thr, "s", "time from the pedal step to standstill, without wheel lock")
    res.add("stopping_distance_locked_m", d_lock, "m", f"from {speed_kmh:g} km/h at full pedal "
            f"({'wheels locked' if locked else 'no wheel locked'})", summary=True)
    res.add("mfdd_locked_m_per_s2", mfdd_lock, "m/s^2", "mean fully developed deceleration at full pedal")
    _r13h(res, speed_kmh, _initial_speed(rec_t, lead), d_thr, mfdd_thr)
    _in_turn(res, bk, v, radius, turn_ay, turn_pedals, settle, prog, out)
    res.set_channels(out.channels(["run", "t", "distance", "speed", "ax", "ay", "yaw_rate", "brake", "swa"]
                                  + [f"spin_{c}" for c in CORNERS],
                                  {"run": "0 threshold, 1 full pedal, 2.. in a turn", "distance": "m"}))
    _figures(res, out)
    return res


def _in_turn(res, bk, v, radius, turn_ay, pedals, settle, prog, out):
    speed = math.sqrt(turn_ay * radius)
    drv = CircleDriver(v, radius, speed)
    bk.reset(speed=speed, gear=drv.gear)
    lead = drv.path.segment_bounds()[0][1] / speed
    s0 = drive(bk, drv, lead + settle)
    snap = bk.snapshot()
    Iz = _yaw_inertia(v)
    rows = []
    for k, p in enumerate(pedals):
        bk.restore(snap)
        rec = Recorder()
        rec(s0)
        cmd = Command(0.0, p, 1.0, drv.gear, s0["swa"])
        drive(bk, lambda s: cmd, 1.0, record=lambda s, k=k: (rec(s), out(s, run=2 + k)))
        t, r, ax = rec.array("t"), rec.array("yaw_rate"), rec.array("ax")
        rho0 = s0["yaw_rate"] / s0["speed"]
        rdot = (r[-1] - r[0]) / (t[-1] - t[0])
        dMz = Iz * (rdot - rho0 * float(np.mean(ax[1:])))
        rows.append({"pedal": p, "deceleration": -float(np.mean(ax[1:])), "yaw_rate_ratio": r[-1] / r[0],
                     "yaw_moment_change_Nm": dMz})
        prog(f"in a turn, pedal {p:g}: deceleration {-np.mean(ax[1:]):.2f} m/s^2, yaw-rate ratio {r[-1] / r[0]:.3f}",
             1.0)
    res.add("turn_braking", rows, "", f"per brake level from a_y {turn_ay:g} m/s^2 on R {radius:g} m: pedal, "
            "mean deceleration (m/s^2), yaw-rate ratio at t0 + 1 s, yaw-moment change (N m)")
    res.add("turn_braking_max_yaw_moment_change_Nm", max((r["yaw_moment_change_Nm"] for r in rows), key=abs),
            "N m", "yaw-moment change of largest magnitude over the brake levels (+ turning in)", summary=True)
    res.add("yaw_inertia_kgm2", Iz, "kg m^2", "yaw inertia used for the yaw moment (mass matrix at rest)")
    res.tables["Braking in a turn"] = (["pedal", "deceleration (m/s^2)", "yaw-rate ratio", "dMz (N m)"],
                                       [[f"{r['pedal']:g}", f"{r['deceleration']:.2f}", f"{r['yaw_rate_ratio']:.3f}",
                                         f"{r['yaw_moment_change_Nm']:.0f}"] for r in rows])


def _figures(res, out):
    run = out.array("run")
    ser = []
    for k, lab in ((0, "threshold pedal"), (1, "full pedal")):
        m = run == k
        ser.append(Series(out.array("distance")[m], out.array("speed")[m] * 3.6, lab))
    tr = []
    for k in sorted(set(run[run >= 2].tolist())):
        m = run == k
        t = out.array("t")[m]
        tr.append(Series(t - t[0], out.array("yaw_rate")[m], f"level {int(k) - 1}"))
    res.figures.append(Figure("braking", "Braking", [Panel("distance (m)", "speed (km/h)", ser),
                                                     Panel("time after brake (s)", "yaw rate (rad/s)", tr)]))

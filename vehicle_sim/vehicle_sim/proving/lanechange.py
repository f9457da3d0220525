"""ISO 3888-2 severe lane change (obstacle avoidance, "moose test").

Course (ISO 3888-2:2011, 4.1, Table 1; the same figures as Project Chrono's
``ISO3888_Helper`` in its vehicle double-lane-change demos): five sections of 12, 13.5,
11, 12.5 and 12 m (61 m). Lane 1 (section 1) is 1.1 W + 0.25 m wide, centred on the
approach line; lane 3 (section 3) is W + 1 m wide with its right limit 1 m to the left
of lane 1's left limit; lane 5 (section 5) is 3 m wide with its right limit in line with
lane 1's. W is the vehicle width. Cones stand outside each lane limit, their base
circles (radius ``cone_radius``) tangent to it (ISO 3888-2 4.2), at the start, middle
and end of each lane on both sides (18 cones, as Chrono places them; the standard's
Figure 3 spacing was not available here).

Run: straight approach at the entry speed (PI speed control, fixed gear), throttle
released at the entry of lane 1, then coasting in gear. The stated driver: the line of
``reference_line`` (lane centres joined by diagonals through the gaps between the
lanes' corner cones, ``margin`` m of clearance each side) tracked by ``AxleTracker``
(front-axle path tracking, gain ``gain``). A cone is hit when it overlaps the vehicle
outline (a W-wide rectangle from the rear overhang to the front overhang). The entry
speed rises in ``speed_step_kmh`` from ``speed_min_kmh`` until ``stop_after_fails``
consecutive runs hit cones; the result is the highest entry speed of a run without a
hit, commanded and measured (where the CG crosses x = 0, the entry of lane 1). An expert driver who yaws the car through the gaps goes faster: the figure is the
stated driver's, the same for every car.
"""
from __future__ import annotations

import math

import numpy as np

from ..core import kinematics as kin
from ..drivers import Command, Path, SpeedController
from . import suspension as K
from .backend import Progress, Recorder, Task, default_backend, drive, resolve_vehicle
from .result import Figure, Panel, Result, Series
from .steady import gear_for_speed

SECTIONS = (12.0, 13.5, 11.0, 12.5, 12.0)   # m, ISO 3888-2:2011 Table 1


def iso3888_2_layout(width, cone_radius=0.15):
    """Lane limits and cone centres for a vehicle of ``width`` (m), left lane change.

    Returns {"lanes": [(x0, x1, y_right, y_left) for lanes 1, 3, 5], "centres": [y1, y3, y5],
    "cones": (N, 2) array, "sections": cumulative section ends (m)}; x from the entry of
    lane 1 along the approach line, y + left."""
    ends = np.cumsum(SECTIONS)
    w1 = 1.1 * width + 0.25
    w3 = width + 1.0
    w5 = 3.0
    lanes = [(0.0, ends[0], -w1 / 2, w1 / 2),
             (ends[1], ends[2], w1 / 2 + 1.0, w1 / 2 + 1.0 + w3),
             (ends[3], ends[4], -w1 / 2, -w1 / 2 + w5)]
    cones = []
    for x0, x1, yr, yl in lanes:
        for x in (x0, 0.5 * (x0 + x1), x1):
            cones += [(x, yr - cone_radius), (x, yl + cone_radius)]
    return {"lanes": lanes, "centres": [0.5 * (yr + yl) for _, _, yr, yl in lanes],
            "cones": np.array(cones), "sections": ends, "widths": (w1, w3, w5)}


def _channel_slope(dx, dy, clearance):
    """Slope k of a line whose parallels through two points (dx, dy apart) lie ``clearance``
    apart: |dy - k dx| / sqrt(1 + k^2) = clearance, the root steeper than dy / dx."""
    from scipy.optimize import brentq
    sgn = 1.0 if dy >= 0 else -1.0
    f = lambda k: sgn * (k * dx - dy) / math.sqrt(1 + k * k) - clearance   # noqa: E731
    return brentq(f, dy / dx, sgn * 5.0)


def reference_line(layout, width, speed, margin=0.15, a_turn=6.0, approach=40.0, exit_length=60.0):
    """The driver's line: along each lane's centre; between lanes a straight diagonal
    through the gap between the last cone of one lane and the first of the next, at the
    slope that leaves the car ``margin`` on both sides (the car crosses the gap yawed
    along the diagonal); corners rounded by arcs of radius v^2 / ``a_turn``."""
    (x10, x11, r1, l1), (x30, x31, r3, l3), (x50, x51, r5, l5) = layout["lanes"]
    y1, y3, y5 = layout["centres"]
    clear = width + 2 * margin
    k1 = _channel_slope(x30 - x11, r3 - l1, clear)
    k2 = _channel_slope(x50 - x31, l5 - r3, clear)
    m1 = (0.5 * (x11 + x30), 0.5 * (l1 + r3))
    m2 = (0.5 * (x31 + x50), 0.5 * (r3 + l5))
    # corner points: where each lane's line meets the diagonals
    xs = [m1[0] + (y1 - m1[1]) / k1, m1[0] + (y3 - m1[1]) / k1, m2[0] + (y3 - m2[1]) / k2,
          m2[0] + (y5 - m2[1]) / k2]
    ys = [y1, y3, y3, y5]
    angles = [math.atan(k1), -math.atan(k1), math.atan(k2), -math.atan(k2)]
    R = max(speed * speed / a_turn, 5.0)
    segs, x_prev, y_prev, t_prev = [], -approach, y1, 0.0
    for i, (xc, yc, th) in enumerate(zip(xs, ys, angles)):
        T = R * math.tan(abs(th) / 2)
        run = math.hypot(xc - x_prev, yc - y_prev) - t_prev - T
        segs.append(("straight", max(run, 1e-3)))
        segs.append(("arc", R, th))
        x_prev, y_prev, t_prev = xc, yc, T
    segs.append(("straight", max(x51 + exit_length - x_prev - t_prev, 1.0)))
    return Path(segs, start=(-approach, y1, 0.0))


def cone_hits(x, y, yaw, cones, front, rear, half_width, cone_radius):
    """Indices of the cones the outline (front / rear m from the CG, half_width) overlaps
    at any sample."""
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    dx = cones[None, :, 0] - np.asarray(x)[:, None]
    dy = cones[None, :, 1] - np.asarray(y)[:, None]
    bx, by = c * dx + s * dy, -s * dx + c * dy          # cone centres in the body frame
    mid, hx = 0.5 * (front - rear), 0.5 * (front + rear)
    ex = np.maximum(np.abs(bx - mid) - hx, 0.0)
    ey = np.maximum(np.abs(by) - half_width, 0.0)
    return sorted(set(np.nonzero(np.any(ex * ex + ey * ey < cone_radius ** 2, axis=0))[0].tolist()))


def vehicle_width(vehicle):
    """Track plus tyre width: the outer tyre faces (the vehicle file has no body width)."""
    radius = K.loaded_radii(vehicle)
    return max(2 * abs(K.corner_geometry(c, 0.0, 0.0, radius[j])["contact"][1]) + float(c.tire[3])
               for j, c in enumerate(vehicle.corners))


class AxleTracker:
    """Path tracking of the front axle (after Hoffmann et al.'s Stanley controller): road-wheel
    angle = heading error + atan(k e_f / v) + the Ackermann steer L kappa of the path, as a
    steering-wheel angle through the overall ratio i_s. e_f is the lateral error of the
    front-axle centre; it cuts no corners the way a nose-point preview does."""

    def __init__(self, vehicle, path, gain=2.0):
        from ..drivers import wrap_angle
        self._wrap = wrap_angle
        self.path, self.gain = path, float(gain)
        self.i_s = K.steering_ratio(vehicle)
        self.L = vehicle.wheelbase
        self.a = float(vehicle.corners[0].hp[kin.HP_WHEEL_CENTER][0])
        self._s = None

    def __call__(self, obs):
        fx, fy = obs.x + self.a * math.cos(obs.yaw), obs.y + self.a * math.sin(obs.yaw)
        p = self.path.project(fx, fy, self._s)
        self._s = p.s
        delta = (self._wrap(p.heading - obs.yaw) + math.atan(-self.gain * p.lateral_error / max(obs.speed, 1.0))
                 + self.L * p.curvature)
        return max(-4 * math.pi, min(4 * math.pi, self.i_s * delta))


def lane_change_run(backend, layout, width, speed, *, gain=2.0, margin=0.45, approach=40.0, record=None):
    v = backend.vehicle
    path = reference_line(layout, width, speed, margin, approach=approach)
    steer = AxleTracker(v, path, gain)
    gear = gear_for_speed(v, speed)
    ctl = SpeedController(kp=0.5, ki=0.3, feedforward_throttle=0.15)
    backend.reset(speed=speed, gear=gear, x=-approach, y=path.start[1])
    rec = Recorder()
    end = layout["sections"][-1] + 10.0

    def coasting(s):                    # throttle released at the entry of lane 1
        return s["x"] >= 0.0

    def controller(s):
        thr, brk = (0.0, 0.0) if coasting(s) else ctl(speed, s.obs.speed, s.obs.t)
        return Command(thr, brk, 0.0, gear, steer(s.obs))

    controller.task = Task(path, speed, gear, coasting)     # for a user's controller in its place

    def both(s):
        rec(s)
        if record is not None:
            record(s)

    drive(backend, controller, (approach + end) / max(speed, 1.0) * 1.5 + 2.0, record=both,
          stop=lambda s: s["x"] > end or abs(s["yaw"]) > 1.5, record_first=True)
    return rec


def _entry_speed(rec):
    """The speed (m/s) where the car's CG crosses x = 0, the entry of lane 1."""
    x, v = rec.array("x"), rec.array("speed")
    k = int(np.argmax(x >= 0.0))
    if x[k] < 0.0:
        return math.nan
    if k == 0:
        return float(v[0])
    return float(v[k - 1] + (v[k] - v[k - 1]) * (0.0 - x[k - 1]) / (x[k] - x[k - 1]))


def iso3888_2(vehicle, *, width=None, front_overhang=0.8, rear_overhang=0.8, cone_radius=0.15,
              speed_min_kmh=40.0, speed_max_kmh=120.0, speed_step_kmh=2.0, stop_after_fails=2,
              gain=2.0, margin=0.45, backend=None, progress=None) -> Result:
    """ISO 3888-2 lane change: highest entry speed without a cone hit for the stated driver."""
    v = resolve_vehicle(vehicle)
    W = vehicle_width(v) if width is None else float(width)
    params = dict(width=W, front_overhang=front_overhang, rear_overhang=rear_overhang, cone_radius=cone_radius,
                  speed_min_kmh=speed_min_kmh, speed_max_kmh=speed_max_kmh, speed_step_kmh=speed_step_kmh,
                  stop_after_fails=stop_after_fails, gain=gain, margin=margin)
    res = Result("iso3888_2", v.name, params)
    bk = default_backend(v, backend)
    lay = iso3888_2_layout(W, cone_radius)
    x_f = float(v.corners[0].hp[kin.HP_WHEEL_CENTER][0]) + front_overhang
    x_r = -float(v.corners[2].hp[kin.HP_WHEEL_CENTER][0]) + rear_overhang
    speeds = np.arange(speed_min_kmh, speed_max_kmh + 1e-9, speed_step_kmh)
    prog = Progress(progress, len(speeds))
    out, runs, fails, best, best_measured = Recorder(), [], 0, None, None
    for k, kmh in enumerate(speeds):
        rec = lane_change_run(bk, lay, W, kmh / 3.6, gain=gain, margin=margin,
                              record=lambda s, k=k: out(s, run=k))
        hits = cone_hits(rec.array("x"), rec.array("y"), rec.array("yaw"), lay["cones"], x_f, x_r, W / 2,
                         cone_radius)
        completed = rec.array("x")[-1] > lay["sections"][-1]
        ok = completed and not hits
        runs.append({"entry_speed_kmh": float(kmh), "measured_entry_speed_kmh": _entry_speed(rec) * 3.6,
                     "cones_hit": len(hits), "completed": bool(completed), "pass": bool(ok),
                     "max_abs_ay": float(np.max(np.abs(rec.array("ay"))))})
        prog(f"entry {kmh:.0f} km/h: {len(hits)} cones hit{'' if completed else ', course not completed'}", 1.0)
        if ok:
            best, best_measured, fails = float(kmh), runs[-1]["measured_entry_speed_kmh"], 0
        else:
            fails += 1
            if fails >= stop_after_fails:
                break
    res.add("max_entry_speed_kmh", best, "km/h", "highest entry speed without a cone hit",
            "" if best is not None else f"no run passed from {speed_min_kmh:g} km/h", summary=True)
    res.add("max_entry_speed_measured_kmh", best_measured, "km/h", "that run's speed measured at the entry of "
            "lane 1 (x = 0, where the throttle is released)",
            "" if best is not None else f"no run passed from {speed_min_kmh:g} km/h")
    res.add("runs", runs, "", "per run: entry speed commanded and measured at x = 0 (km/h), cones hit, course "
            "completed, pass, max |a_y| (m/s^2)")
    res.add("cones_hit_per_run", [r["cones_hit"] for r in runs], "1", "cones hit in each run, in speed order",
            summary=True)
    res.add("vehicle_width_m", W, "m", "vehicle width W setting the lane widths")
    res.add("lane_widths_m", list(lay["widths"]), "m", "lanes 1, 3, 5: 1.1 W + 0.25, W + 1, 3")
    res.tables["Runs"] = (["entry speed (km/h)", "measured at x = 0 (km/h)", "cones hit", "completed", "pass",
                           "max |a_y| (m/s^2)"],
                          [[f"{r['entry_speed_kmh']:.0f}", f"{r['measured_entry_speed_kmh']:.1f}", r["cones_hit"],
                            "yes" if r["completed"] else "no",
                            "yes" if r["pass"] else "no", f"{r['max_abs_ay']:.2f}"] for r in runs])
    res.set_channels(out.channels(["run", "t", "x", "y", "yaw", "speed", "swa", "throttle", "brake", "yaw_rate", "ay",
                                   "sideslip"],
                                  {"run": "index into runs"}))
    _figures(res, out, runs, lay)
    return res


def _figures(res, out, runs, lay):
    run = out.array("run")
    ser = [Series(lay["cones"][:, 0], lay["cones"][:, 1], "cones", "r^")]
    for x0, x1, yr, yl in lay["lanes"]:
        ser += [Series([x0, x1], [yr, yr], "", "k-"), Series([x0, x1], [yl, yl], "", "k-")]
    swa = []
    picks = [k for k, r in enumerate(runs) if r["pass"]][-1:] + [k for k, r in enumerate(runs) if not r["pass"]][:1]
    for k in picks:
        m = run == k
        lab = f"{runs[k]['entry_speed_kmh']:.0f} km/h ({'pass' if runs[k]['pass'] else 'cone hit'})"
        ser.append(Series(out.array("x")[m], out.array("y")[m], lab))
        swa.append(Series(out.array("x")[m], np.degrees(out.array("swa")[m]), lab))
    res.figures.append(Figure("course", "ISO 3888-2 lane change", [
        Panel("x (m)", "y (m)", ser), Panel("x (m)", "steering-wheel angle (deg)", swa)]))

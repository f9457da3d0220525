"""The paper's result from two recordings: figures 2-4 and a short report.

``python -m vehicle_sim.tools.paper --out DIR A.mcap B.mcap`` (``make demo`` runs
it on the recordings of the paper's turn for both reference cars) writes

* ``fig2_steering.png``: steering-wheel deflection vs time (the paper's Fig. 2);
* ``fig3_sliding_utilisation.png``: number of sliding wheels and the outer
  front tyre's friction utilisation vs time (Fig. 3);
* ``fig4_lateral_acceleration.png``: lateral acceleration vs time, with v^2/R
  (Fig. 4);
* ``report.md``: radius, speed, gear, tyre and vehicle data, the initial speed
  from the power balance, and the comparison of the two cars (steady lateral
  acceleration against v^2/R, their difference, their steering histories,
  the settling of the driver, the exit).

The phases come from the reference path of the scenarios: each odometry
sample is projected on the path; the car is *in the turn* while that point is
on the arc, and the *steady part* runs from 40 % of the arc until the
driver's nose point is 10 m from the arc's end (after that the driver
already sees the exit straight).

Lateral acceleration is the centripetal acceleration of the chassis CG,
v * yaw rate, from the odometry (horizontal, free of the roll-induced
gravity component an accelerometer would add).
"""
from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

import numpy as np

from ..core.powertrain import REV_BAND
from ..core.terrain import DEFAULT_FRICTION
from ..config.scenario import load as load_scenario

CORNERS = ("FL", "FR", "RL", "RR")
SETTLE_BAND = 0.02          # settled: steering within 2 % of its steady value

# columns of the series ``read`` returns
CMD_T, CMD_STEER, CMD_THROTTLE, CMD_GEAR = 0, 1, 2, 3
ODOM_T, ODOM_X, ODOM_Y, ODOM_SPEED, ODOM_YAW_RATE = 0, 1, 2, 3, 4
TIRES_T, TIRES_SLIDING, TIRES_UTIL, TIRES_SLIDES = 0, 1, 2, 6   # corner k: TIRES_UTIL + k, TIRES_SLIDES + k


def read(path):
    """Time series of one recording (rosbags reader, types from the file):
    ``cmd`` (t, steering-wheel angle, throttle, gear), ``odom`` (t, x, y, speed,
    yaw rate), ``tires`` (t, sliding wheels, utilisation FL FR RL RR, sliding FL FR RL
    RR as 0/1) and, when recorded (else empty), ``steering`` (t, steering-wheel torque)
    and ``powertrain`` (t, throttle applied after the rev limiter)."""
    from rosbags.highlevel import AnyReader
    cols = {"cmd": [], "odom": [], "tires": [], "steering": [], "powertrain": []}
    with AnyReader([Path(path)]) as r:
        for con, _, raw in r.messages():
            topic = con.topic.rsplit("/", 1)[-1]
            if topic not in ("command", "odom", "tire_states", "steering_state", "powertrain_state"):
                continue
            m = r.deserialize(raw, con.msgtype)
            ts = m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
            if topic == "command":
                cols["cmd"].append((ts, m.steering_wheel_angle, m.throttle, m.gear))
            elif topic == "odom":
                tw = m.twist.twist
                cols["odom"].append((ts, m.pose.pose.position.x, m.pose.pose.position.y,
                                     math.hypot(tw.linear.x, tw.linear.y), tw.angular.z))
            elif topic == "steering_state":
                cols["steering"].append((ts, m.steering_wheel_torque))
            elif topic == "powertrain_state":
                cols["powertrain"].append((ts, m.throttle))
            else:
                cols["tires"].append((ts, sum(1 for c in m.corners if c.sliding),
                                      *[c.friction_utilisation for c in m.corners],
                                      *[float(c.sliding) for c in m.corners]))
    out = {k: np.array(v) for k, v in cols.items()}
    for k in ("cmd", "odom", "tires"):
        v = out[k]
        if len(v) == 0:
            raise ValueError(f"{path}: no '{k}' messages (topics command, odom, tire_states are needed)")
    _check_streams(path)
    return out


def _check_streams(path):
    """A recording whose odometry or tyre states have a hole would give wrong phases and
    peaks: a ValueError naming what is missing (vehicle_sim.sim.streams; a recording that
    ends early is the report's own business: it does not claim an exit)."""
    from ..bag import BagReader
    from ..sim import streams

    r = BagReader(path)
    rates = streams.run_rates(r)
    if rates is None:
        return
    for topic in sorted(r.topics):
        if streams.stream_key(topic) in ("odom", "tire_states"):
            rep = streams.stream_report(r, topic, rates)
            if rep is not None and not rep.complete:
                raise ValueError(f"{path}: {rep.describe()}: the report would be wrong "
                                 f"(`vsim bag info` checks every stream)")


def steady_speed(scenario):
    """The power balance of steady straight-line driving for a scenario
    (vehicle_sim.core.equilibrium.straight_line_speed): the one its initial
    speed was solved from (``given`` None), or, when the file gives the speed
    as a number (``given``: that number), the balance in the driver's gear at
    the driver's throttle for comparison; None when there is no such balance
    (no forward gear or throttle known, or no balance)."""
    sc = scenario if not isinstance(scenario, str) else load_scenario(scenario)
    if sc.initial.speed_from is not None:
        return dict(sc.initial.speed_from, given=None)
    from ..config.scenario import power_balance
    drv = sc.driver or {}
    gear = sc.initial.gear if sc.initial.gear > 0 else drv.get("gear")
    throttle = drv.get("throttle")
    if not isinstance(gear, int) or gear < 1 or not isinstance(throttle, (int, float)):
        return None
    try:
        r = power_balance(sc, gear, float(throttle))
    except ValueError:
        return None
    return dict(r, throttle=float(throttle), gear=gear, given=sc.initial.speed)


def phases(sc, odom):
    """Path arc length of every odometry sample and the times of the phases."""
    drv = sc.make_driver()
    path = drv.path
    preview = float(sc.driver.get("preview", 0.0))
    arcs = [(a, b, k) for a, b, k in path.segment_bounds() if k != 0.0]
    if len(arcs) != 1:
        raise ValueError(f"{sc.path}: the paper's turn has one arc, this path has {len(arcs)}")
    s0, s1, k = arcs[0]
    s, hint = [], None
    for x, y in odom[:, [ODOM_X, ODOM_Y]]:
        p = path.project(x, y, hint)
        hint = p.s
        s.append(p.s)
    s = np.array(s)
    t = odom[:, ODOM_T]

    def first(cond):
        idx = np.flatnonzero(cond)
        return float(t[idx[0]]) if len(idx) else math.nan

    steady = (s >= s0 + 0.4 * (s1 - s0)) & (s <= s1 - preview - 10.0)
    return {"s": s, "radius": 1.0 / abs(k), "left": k > 0, "arc_angle": math.degrees((s1 - s0) * abs(k)),
            "entry": s0, "t_in": first(s >= s0), "t_out": first(s >= s1),
            "t_steady": (first(steady), float(t[np.flatnonzero(steady)[-1]]) if steady.any() else math.nan)}


def _between(series_t, a, b):
    return (series_t >= a) & (series_t <= b)


def car_figures(s, ph, ackermann):
    """The comparison figures of one car from its recording and phases. Steering,
    understeer and lateral acceleration are counted positive towards the turn's
    centre (a right-hand turn reads like a left-hand one). The exit figures are
    None when the recording ends less than 2 s after the arc's end."""
    o, c, ty = s["odom"], s["cmd"], s["tires"]
    a, b = ph["t_steady"]
    R = ph["radius"]
    sign = 1.0 if ph["left"] else -1.0
    outer = CORNERS.index("FR" if ph["left"] else "FL")     # the outer front tyre
    t_o, t_c, t_ty = o[:, ODOM_T], c[:, CMD_T], ty[:, TIRES_T]
    speed = o[:, ODOM_SPEED]
    so, sc_, st = _between(t_o, a, b), _between(t_c, a, b), _between(t_ty, a, b)
    ay = sign * speed * o[:, ODOM_YAW_RATE]
    swa = sign * np.degrees(c[:, CMD_STEER])
    steer = float(swa[sc_].mean())
    mid = 0.5 * (a + b)
    # the steady steering drifts as the car slows in the turn (the throttle is fixed):
    # oscillation and settling are measured about the steady part's linear trend
    trend = np.polyval(np.polyfit(t_c[sc_], swa[sc_], 1), t_c)
    p2p = float(np.ptp((swa - trend)[_between(t_c, mid, b)]))
    # settling time after the arc entry: the last time, up to the end of the steady
    # part, that the steering was outside the band around its steady trend
    after = t_c >= ph["t_in"]
    outside = after & (t_c <= b) & (np.abs(swa - trend) > SETTLE_BAND * abs(steer))
    t_settle = float(t_c[np.flatnonzero(outside)[-1]]) - ph["t_in"] if outside.any() else 0.0
    exited = math.isfinite(ph["t_out"]) and t_o[-1] >= ph["t_out"] + 2.0
    last = t_c >= t_c[-1] - 1.0
    util = ty[:, TIRES_UTIL + outer]
    sliding = ty[:, TIRES_SLIDING]
    return {"speed": float(speed[so].mean()), "ay": float(ay[so].mean()),
            "v2r": float(np.mean(speed[so] ** 2)) / R, "steer": steer,
            "understeer": steer - ackermann, "p2p": p2p, "settle": t_settle,
            "util_steady": float(util[st].mean()), "util_max": float(util.max()),
            "sliding_max": int(sliding.max()),
            "sliding_time": float(np.sum(sliding > 0) * np.median(np.diff(t_ty))),
            "exit_speed": float(speed[-1]) if exited else None,
            "exit_steer": float(np.abs(swa[last]).max()) if exited else None,
            "outer": CORNERS[outer], **_extras(s, a, b, sign, np.median(np.diff(t_ty)))}


def _extras(s, a, b, sign, dt):
    """Steady steering-wheel torque (N m, + towards the turn's centre), the applied
    throttle's range over the run, and each wheel's sliding time (s)."""
    st, pt, ty = s["steering"], s["powertrain"], s["tires"]
    torque = float(sign * st[_between(st[:, 0], a, b), 1].mean()) if len(st) else None
    on = pt[:, 0] > s["cmd"][0, CMD_T] if len(pt) else None     # once the first command is applied
    thr = (float(pt[on, 1].min()), float(pt[on, 1].max())) if len(pt) and on.any() else None
    slides = {c: float(ty[:, TIRES_SLIDES + k].sum() * dt) for k, c in enumerate(CORNERS)} \
        if ty.shape[1] > TIRES_SLIDES else {}
    return {"steer_torque": torque, "throttle_applied": thr, "sliding_by_wheel": slides}


def _save(plt, fig, out, name):
    path = os.path.join(out, name)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _phase_marks(ax, ph, label=True):
    for t, name in ((ph["t_in"], "arc entry"), (ph["t_out"], "arc exit")):
        ax.axvline(t, color="0.4", ls=":", lw=1)
        if label:
            ax.annotate(name, (t, 1.0), xycoords=("data", "axes fraction"), xytext=(3, -12),
                        textcoords="offset points", fontsize=8, color="0.3")
    ax.axvspan(*ph["t_steady"], color="0.85", alpha=0.5, lw=0, label="steady part" if label else None)


def steering_difference(series):
    """Time (s) of the first car's commands and its steering-wheel angle minus the
    second car's (deg), interpolated on that time base."""
    c0, c1 = series[0]["cmd"], series[1]["cmd"]
    t = c0[:, CMD_T]
    return t, np.degrees(c0[:, CMD_STEER] - np.interp(t, c1[:, CMD_T], c1[:, CMD_STEER]))


def _plots(series, labels, phs, out, ackermann, steer_diff, prefix=""):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ph = phs[0]
    R = ph["radius"]
    outer = "FR" if ph["left"] else "FL"
    paths = []

    fig, (ax, ad) = plt.subplots(2, 1, figsize=(8, 5.6), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    _phase_marks(ax, ph)
    _phase_marks(ad, ph, label=False)
    for s, lab in zip(series, labels):
        ax.plot(s["cmd"][:, CMD_T], np.degrees(s["cmd"][:, CMD_STEER]), label=lab)
    sign = 1.0 if ph["left"] else -1.0
    ax.axhline(sign * ackermann, color="k", ls="--", lw=0.8,
               label=f"kinematic (Ackermann) i_s L / R = {sign * ackermann:.1f} deg")
    ax.set_ylabel("steering-wheel angle (deg, + left)")
    ax.set_title(f"Fig. 2: steering-wheel deflection, R = {R:g} m")
    ax.legend(fontsize=8, loc="center right")
    ad.plot(*steer_diff, color="k", lw=1)
    ad.set_ylabel("difference (deg)", fontsize=9)
    ad.set_title(f"{labels[0]} minus {labels[1]}", fontsize=9)
    ad.set_xlabel("time (s)")
    for a in (ax, ad):
        a.grid(True, alpha=0.3)
    paths.append(_save(plt, fig, out, prefix + "fig2_steering.png"))

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for a in (a1, a2):
        _phase_marks(a, ph, label=a is a1)
    for s, lab in zip(series, labels):
        ty = s["tires"]
        a1.step(ty[:, TIRES_T], ty[:, TIRES_SLIDING], where="post", label=lab)
        a2.plot(ty[:, TIRES_T], 100.0 * ty[:, TIRES_UTIL + CORNERS.index(outer)], label=lab)
    a1.set_ylabel("sliding wheels (count)")
    a1.set_ylim(-0.2, 4.2)
    a1.set_yticks(range(5))
    a1.set_title("Fig. 3: sliding wheels and the outer front tyre's utilisation")
    a2.set_ylabel(f"{outer} utilisation |F| / (mu Fz) (%)")
    a2.set_ylim(0.0, 105.0)
    a2.axhline(100.0, color="k", ls="--", lw=0.8)
    a2.set_xlabel("time (s)")
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8, loc="upper right")
    paths.append(_save(plt, fig, out, prefix + "fig3_sliding_utilisation.png"))

    fig, ax = plt.subplots(figsize=(8, 4.2))
    _phase_marks(ax, ph)
    for s, lab, p in zip(series, labels, phs):
        o = s["odom"]
        t_o, speed = o[:, ODOM_T], o[:, ODOM_SPEED]
        line, = ax.plot(t_o, speed * o[:, ODOM_YAW_RATE], label=f"{lab}: v r")
        on = _between(t_o, p["t_in"], p["t_out"])
        ax.plot(t_o[on], (1.0 if p["left"] else -1.0) * speed[on] ** 2 / R, "--", lw=1, color=line.get_color(),
                label=f"{lab}: v^2 / R")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("lateral acceleration (m/s^2, + left)")
    ax.set_title(f"Fig. 4: lateral acceleration, R = {R:g} m")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="center right")
    paths.append(_save(plt, fig, out, prefix + "fig4_lateral_acceleration.png"))
    return paths


def _peak_power(vehicle):
    """Full-throttle peak engine power (W) from the engine map, below the rev limiter."""
    from ..core import powertrain as pw
    w = np.linspace(1.0, vehicle.pt[pw.P_REV_LIMIT] - REV_BAND, 2000)
    return float(max(pw.engine_torque(vehicle.pt, x, 1.0, False)[0] * x for x in w))


def _vehicle_rows(scs):
    from ..config import vehicle as C
    from . import design
    rows = []
    for sc in scs:
        v = C.load_vehicle(sc.vehicle)
        fr = v.raw["front"]
        tire = fr["tire"]
        fronts = [v.corners[CORNERS.index(name)] for name in ("FL", "FR")]
        per_rack = np.mean([design.corner_ratios(c)["steer_per_rack"] for c in fronts])
        ratio = 1.0 / (v.rack_per_steering_rad * per_rack)
        camber = math.degrees(design.corner_ratios(v.corners[CORNERS.index("FL")])["camber_gain"]) * 0.025
        pt = v.raw["powertrain"]
        rows.append({"name": v.name, "front": fr["suspension"]["type"], "rear": v.raw["rear"]["suspension"]["type"],
                     "mass": v.total_mass, "wheelbase": v.wheelbase, "ratio": ratio, "camber": camber,
                     "tire": f"{tire.get('model', 'magic_formula')}, R0 {tire['unloaded_radius']:g} m",
                     "tire_data": tire, "tir": os.path.basename(tire.get("tir_file", "pacejka_205_60R15.tir")),
                     "power": _peak_power(v), "diff": pt.get("differential", {}).get("type", "open").replace("_", " "),
                     "gears": pt["gearbox"]["ratios"], "final": pt["final_drive"]["ratio"],
                     "layout": pt.get("layout", "")})
    return rows


def _source(bag):
    """Who made a recording: the note of the example maker (``vehicle_sim.tools.examples``), else the ROS graph."""
    from ..bag import BagReader
    meta = BagReader(bag, topics=()).metadata()
    if meta.get("source"):
        return meta["source"].split(":")[-1].strip()
    return "simulator, driver and recorder nodes through the ROS graph"


def _tire_line(v, road_mu):
    t = v["tire_data"]
    model = t.get("model", "magic_formula")
    coeffs = ""
    if model == "magic_formula":
        coeffs = f" (coefficients {v['tir']}" + (": Pacejka, Tyre and Vehicle Dynamics, 2nd ed., Table A3.1, "
                                                  "a 205/60R15" if v["tir"] == "pacejka_205_60R15.tir" else "") + ")"
    return (f"Tyres: {model.replace('_', ' ')}{coeffs}, width {t.get('width', 0.0):g} m, "
            f"unloaded radius {t['unloaded_radius']:g} m, vertical stiffness {t['vertical_stiffness'] / 1e3:g} kN/m, "
            f"relaxation lengths {t.get('relaxation_length_longitudinal')} m / {t.get('relaxation_length_lateral')} m "
            f"(longitudinal / lateral), rolling resistance {t.get('rolling_resistance', 0.012)}; road friction "
            f"{road_mu} relative to the tyre data's test surface (it scales the tyre's friction "
            f"peaks, not its slip stiffnesses).")


def analyse(bags, scenarios, out):
    """Figures and report from the two recordings; returns (written paths,
    per-car figures, comparison)."""
    paths, rows, cmp, lines = turn(bags, scenarios, out)
    rep = os.path.join(out, "report.md")
    with open(rep, "w") as f:
        f.write("\n".join(lines) + "\n")
    return paths + [rep], rows, cmp


def turn(bags, scenarios, out, prefix="", heading="# The paper's turn: double wishbone and MacPherson cars compared",
         intro=True):
    """One turn driven by both cars: its figures (named ``prefix`` + fig*.png) and its
    report sections; returns (figure paths, per-car figures, comparison, report lines)."""
    os.makedirs(out, exist_ok=True)
    series = [read(b) for b in bags]
    scs = [load_scenario(s) for s in scenarios]
    labels = [os.path.splitext(os.path.basename(sc.vehicle))[0] for sc in scs]
    phs = [phases(sc, s["odom"]) for sc, s in zip(scs, series)]
    for sc, ph in zip(scs, phs):
        if not all(math.isfinite(x) for x in (ph["t_in"], *ph["t_steady"])):
            raise ValueError(f"{sc.path}: the recording does not reach the steady part of the turn")
    vrows = _vehicle_rows(scs)
    R = phs[0]["radius"]
    ackermann = math.degrees(vrows[0]["ratio"] * vrows[0]["wheelbase"] / R)
    t, d = steering_difference(series)          # the two steering histories, on car A's time base
    paths = _plots(series, labels, phs, out, ackermann, (t, d), prefix)
    rows = [car_figures(s, ph, ackermann) for s, ph in zip(series, phs)]
    steady = _between(t, *phs[0]["t_steady"])
    cmp = {"ay_diff": abs(rows[0]["ay"] - rows[1]["ay"]) / max(abs(rows[0]["ay"]), 1e-9),
           "steer_diff": rows[0]["steer"] - rows[1]["steer"],
           "steer_diff_rel": (rows[0]["steer"] - rows[1]["steer"]) / max(abs(rows[0]["steer"]), 1e-9),
           "rms": float(np.sqrt(np.mean(d ** 2))), "max": float(np.abs(d).max()),
           "rms_steady": float(np.sqrt(np.mean(d[steady] ** 2)))}
    bals = [steady_speed(sc) for sc in scs]
    bal = bals[0]
    drv = scs[0].driver
    ph = phs[0]
    same = all(sc.driver == scs[0].driver for sc in scs)
    entry = drv["path"]["segments"][0].get("straight", 0.0)
    sources = [_source(bg) for bg in bags]
    road = scs[0].road
    road_kind = "flat" if road.get("terrain", "plane") == "plane" and not any(road.get("slope", [0, 0])) \
        else road.get("terrain", "plane")
    lines = [
        heading, ""] + ([
        "Falcinelli and Inaudi (MODEL.md §6) drive two cars, one with double wishbones and one with "
        "MacPherson struts, through the same constant-radius turn with the same proportional driver "
        "and find that they respond almost identically. This is that experiment.", ""] if intro else []) + [
        "## Manoeuvre", "",
        f"- Path: {entry:g} m straight, a **{R:g} m-radius** {'left' if ph['left'] else 'right'} arc of "
        f"{ph['arc_angle']:.0f} deg, then straight again (enter, hold and leave the turn).",
        f"- Gear **{scs[0].initial.gear or drv.get('gear')}** fixed, throttle **{drv['throttle']:g}** held, clutch idle.",
        f"- Driver: the paper's proportional controller, steering-wheel angle = gain x lateral error of "
        f"the nose point; gain {drv.get('gain')} rad/m, nose point {drv.get('preview')} m ahead of the CG"
        f"{', the same for both cars' if same else ' (NOT the same for both cars)'}.",
        f"- Road: {road_kind}, friction {road.get('friction', DEFAULT_FRICTION)}. Runs of "
        f"{min(sr['odom'][-1, ODOM_T] for sr in series):.1f} s of simulation time, recorded to "
        + ("; ".join(f"{os.path.basename(bg)} ({src})" for bg, src in zip(bags, sources)) if len(set(sources)) > 1
           else f"{', '.join(os.path.basename(bg) for bg in bags)} ({sources[0]})") + ".", "",
        "## Initial condition: the power balance", ""]
    if bal is None:
        lines += [f"The scenarios give the initial speed as a number, {scs[0].initial.speed:.3f} m/s; "
                  "there is no power balance to compare it with (no forward gear and throttle known, or "
                  "no balance in that gear).", ""]
    else:
        text = ("The car starts on the straight at the speed where" if bal["given"] is None else
                f"The scenarios give the initial speed as a number, {bal['given']:.3f} m/s. For comparison, "
                "the speed where")
        lines += [
            f"{text} the power the engine delivers to the driven wheels meets the power driving requires, "
            f"eta T_e(w) w = (1/2 rho CdA v^2 + Crr N) v (1 + kappa), with the engine speed "
            f"w = i v (1 + kappa) / r and the driven tyres' slip kappa from the tyre model "
            f"(vehicle_sim.core.equilibrium.straight_line_speed). In gear {bal['gear']} at throttle "
            f"{bal['throttle']:g}: **v = {bal['speed']:.3f} m/s** ({3.6 * bal['speed']:.1f} km/h) for "
            f"{labels[0]}, {bals[1]['speed']:.3f} m/s for {labels[1]}; engine {bal['engine_speed']:.1f} rad/s "
            f"({bal['engine_speed'] * 30 / math.pi:.0f} rpm), slip {100 * bal['slip']:.2f} %, "
            f"{bal['power'] / 1e3:.1f} kW at the wheels."
            + (f" The balance lies in the rev limiter's band (the last {REV_BAND:g} rad/s below the limit, "
               f"where the fuel is cut progressively): without slip the limit is reached at "
               f"{bal['limit_speed']:.2f} m/s, so in this gear the engine could pull faster but for the "
               "limiter." if bal["rev_limited"] else ""), ""]
    lines += ["## Vehicles", "",
              "| car | front | rear | mass (kg) | wheelbase (m) | peak power (kW) | drive, differential | "
              "steering ratio | front camber gain (deg / 25 mm bump) | gears, final drive |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for v in vrows:
        lines.append(f"| {v['name']} | {v['front']} | {v['rear']} | {v['mass']:.0f} | {v['wheelbase']:.3f} | "
                     f"{v['power'] / 1e3:.0f} | {v['layout'].replace('_', ' ')}, {v['diff']} | "
                     f"{v['ratio']:.2f}:1 | {v['camber']:+.3f} | "
                     f"{', '.join(f'{g:g}' for g in v['gears'])}; {v['final']:g} |")
    lines += ["", "The cars share mass, CG, rear axle, tyres, wheel rates, damping ratios, roll stiffness "
              "split and steering ratio; only the front linkage differs "
              "(vehicle_sim/vehicle_sim/vehicles/*.yaml).", "",
              _tire_line(vrows[0], road.get("friction", DEFAULT_FRICTION)), "",
              "## Results", "",
              f"Steady part: from 40 % of the arc until the nose point is 10 m from its end "
              f"(t = {ph['t_steady'][0]:.1f} to {ph['t_steady'][1]:.1f} s). Arc entry at t = {ph['t_in']:.1f} s, "
              + (f"exit at t = {ph['t_out']:.1f} s. " if math.isfinite(ph["t_out"]) else
                 "the recording ends before the arc's end. ")
              + f"Kinematic (Ackermann) steering-wheel angle i_s L / R = {ackermann:.2f} deg. Steering, "
              "understeer and lateral acceleration are counted positive towards the turn's centre.", "",
              "| car | speed (m/s) | a_y = v r (m/s^2) | v^2/R (m/s^2) | a_y vs v^2/R | steering (deg) | of which understeer (deg) "
              "| settles in (s) | steering p-p about its trend, 2nd half of steady part (deg) | outer front utilisation steady / max | max sliding wheels (time) | exit speed (m/s) |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for lab, r in zip(labels, rows):
        exit_speed = f"{r['exit_speed']:.3f}" if r["exit_speed"] is not None else "(not reached)"
        lines.append(f"| {lab} | {r['speed']:.2f} | {r['ay']:.3f} | {r['v2r']:.3f} | {100 * (r['ay'] / r['v2r'] - 1):+.2f} % | "
                     f"{r['steer']:.2f} | {r['understeer']:.2f} | {r['settle']:.1f} | {r['p2p']:.4f} | "
                     f"{r['util_steady']:.3f} / {r['util_max']:.3f} | {r['sliding_max']} ({r['sliding_time']:.2f} s) | "
                     f"{exit_speed} |")
    lines += ["", "Comparison of the two cars:", "",
              f"- steady lateral accelerations differ by **{100 * cmp['ay_diff']:.2f} %**;",
              f"- steady steering differs by **{cmp['steer_diff']:+.2f} deg ({100 * cmp['steer_diff_rel']:+.1f} %)**, "
              f"{cmp['rms_steady']:.2f} deg RMS over the steady part;",
              f"- the steering histories differ by {cmp['rms']:.2f} deg RMS over the whole run, {cmp['max']:.2f} deg at most;"]
    if all(r["exit_speed"] is not None for r in rows) and all(x is not None for x in bals):
        lines.append(f"- at the end, after the exit, the speeds are {rows[0]['exit_speed']:.3f} and "
                     f"{rows[1]['exit_speed']:.3f} m/s against {bals[0]['speed']:.3f} and {bals[1]['speed']:.3f} m/s "
                     "from the power balance.")
    else:
        lines.append("- the exit is not compared: the recordings end less than 2 s after the arc's end.")
    lines += _extra_lines(labels, rows)
    lines += ["", "Figures: " + ", ".join(os.path.basename(p) for p in paths) + "."]
    return paths, rows, cmp, lines


def _extra_lines(labels, rows):
    """The applied throttle, the steady steering-wheel torque and the sliding wheels."""
    out = []
    for lab, r in zip(labels, rows):
        thr = r["throttle_applied"]
        bits = []
        if thr is not None:
            bits.append(f"throttle applied {thr[0]:.3f} to {thr[1]:.3f} over the run"
                        + (" (the command's 0.9 throughout, never cut by the rev limiter)"
                           if abs(thr[0] - 0.9) < 1e-9 and abs(thr[1] - 0.9) < 1e-9 else
                           " (below the command where the rev limiter cut the fuel)"))
        if r["steer_torque"] is not None:
            bits.append(f"steady steering-wheel torque {r['steer_torque']:.2f} N m")
        slid = {c: t for c, t in r["sliding_by_wheel"].items() if t > 0.0}
        bits.append("sliding: " + (", ".join(f"{c} {t:.2f} s" for c, t in slid.items()) if slid else "no wheel"))
        out.append(f"- {lab}: " + "; ".join(bits) + ".")
    return [""] + out


def handling(vehicles):
    """Per car: understeer gradient K (deg/g), characteristic speed (km/h) and steering-wheel
    torque gradient (N m/g) from the ISO 4138 constant-radius method (vehicle_sim.proving,
    100 m radius, a_y 1 to 4 m/s^2, fitted over 0.5 to 4 m/s^2)."""
    from ..proving import iso4138
    rows = []
    for v in vehicles:
        r = iso4138(v, ay_levels=(1.0, 2.0, 3.0, 4.0), fit_range=(0.5, 4.0), method="constant_radius")
        rows.append({"name": r.vehicle, "K": r.value("understeer_gradient_deg_per_g"),
                     "v_char": r.value("characteristic_speed_kmh"),
                     "torque_gradient": r.value("steering_torque_gradient_Nm_per_g")})
    return rows


def _handling_lines(rows):
    lines = ["## Handling of the two cars (ISO 4138)", "",
             "Steady-state circular driving on a 100 m radius (`vsim test iso4138 CAR`, constant-radius method; "
             "a_y 1 to 4 m/s^2, gradients fitted over 0.5 to 4 m/s^2), magic formula tyres:", "",
             "| car | understeer gradient K (deg/g) | characteristic speed (km/h) | steering-wheel torque gradient "
             "(N m/g) |", "| --- | --- | --- | --- |"]
    for h in rows:
        lines.append(f"| {h['name']} | {h['K']:.2f} | {h['v_char']:.1f} | {h['torque_gradient']:.1f} |")
    if len(rows) == 2:
        d = [abs(rows[0][k] / rows[1][k] - 1.0) * 100 for k in ("K", "v_char", "torque_gradient")]
        lines += ["", f"The cars differ by {d[0]:.1f} % in K, {d[1]:.1f} % in characteristic speed and {d[2]:.1f} % "
                  "in torque gradient (production cars of this size: K 1.8-4.2 deg/g, 65-100 km/h)."]
    return lines + [""]


def analyse_turns(turns, out, handling_rows=None):
    """The combined report of several turns, each ``(title, prefix, bags, scenarios)``,
    and the cars' handling figures (``handling`` rows, or None to leave them out);
    returns (written paths, {prefix: (rows, cmp)})."""
    paths, results = [], {}
    lines = ["# The paper's turn: double wishbone and MacPherson cars compared", "",
             "Falcinelli and Inaudi (MODEL.md §6) drive two cars, one with double wishbones and one with MacPherson "
             "struts, through the same constant-radius turn with the same proportional driver and find that they "
             "respond almost identically. This report runs that experiment twice: a brisk sub-limit turn on the "
             "magic formula tyres, and a near-limit turn on the paper's adhered/sliding tyre law, where wheels "
             "slide (the paper's Fig. 3).", ""]
    if handling_rows:
        lines += _handling_lines(handling_rows)
    for title, prefix, bags, scenarios in turns:
        p, rows, cmp, sect = turn(bags, scenarios, out, prefix, heading=f"# {title}", intro=False)
        paths += p
        results[prefix] = (rows, cmp)
        lines += ["#" + x if x.startswith("#") else x for x in sect] + [""]
    rep = os.path.join(out, "report.md")
    with open(rep, "w") as f:
        f.write("\n".join(lines) + "\n")
    return paths + [rep], results


def main(argv=None):
    ap = argparse.ArgumentParser(description="Figures 2-4 and a report from the paper's-turn recordings.")
    ap.add_argument("bags", nargs=2, help="the two recordings (double wishbone, MacPherson)")
    ap.add_argument("--scenarios", nargs=2, default=["paper_turn_double_wishbone", "paper_turn_macpherson"])
    ap.add_argument("--limit", nargs=2, metavar="BAG", help="the two recordings of the near-limit turn")
    ap.add_argument("--limit-scenarios", nargs=2,
                    default=["paper_turn_limit_double_wishbone", "paper_turn_limit_macpherson"])
    ap.add_argument("--no-handling", action="store_true", help="leave out the ISO 4138 figures (K, v_char)")
    ap.add_argument("--out", default="out/demo")
    a = ap.parse_args(argv)
    if a.limit:
        scs = [load_scenario(x) for x in a.scenarios]
        rows = None if a.no_handling else handling([sc.vehicle for sc in scs])
        written, _ = analyse_turns([("Turn 1: brisk, sub-limit (magic formula tyres)", "", a.bags, a.scenarios),
                                    ("Turn 2: near the limit (the paper's adhered/sliding tyre law)", "limit_",
                                     a.limit, a.limit_scenarios)], a.out, rows)
    else:
        written, _, _ = analyse(a.bags, a.scenarios, a.out)
    for p in written:
        print(f"  {p}")


if __name__ == "__main__":
    main()

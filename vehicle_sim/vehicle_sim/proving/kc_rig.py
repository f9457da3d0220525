"""The K&C rig procedure: sweeps in bump, roll and rack travel; gradients at design;
compliance steer and camber per corner.

The geometry of each pose comes from ``proving.suspension`` (on top of ``core.kinematics``);
this module runs the sweeps, differentiates them at the design position and lays out
the report. See ``proving.suspension`` for the sign conventions. The compliance part
loads each contact in turn with a lateral force, a longitudinal force and an aligning
moment and reads the wheel's toe and camber as the simulated car turns it
(``_compliance``): what a rig measures with the body clamped and the steering held, here
the bushings' share (the steering column's twist is the steering system's, held by the
rack).
"""
from __future__ import annotations

import math

import numpy as np

from ..core import kinematics as kin
from . import suspension as K
from .backend import Progress, resolve_vehicle
from .result import Figure, Panel, Result, Series

DEG = 180.0 / math.pi
# compliance: per corner, the toe and camber changes under each load alone, applied at
# the contact (LOAD N or N m), K&C signs (toe + in, camber + top outward, lateral force
# inboard, longitudinal force forward, aligning moment in its toe-in sense): metrics
# compliance_{steer,camber}_{load}_{corner}; load -> (unit, what a unit of it is)
COMPLIANCE_LOADS = {"lateral": ("deg/kN", "kN of inboard lateral force at the contact"),
                    "longitudinal": ("deg/kN", "kN of forward longitudinal force"),
                    "aligning": ("deg/(kN m)", "kN m of aligning moment (toe-in sense)")}
LOAD = 1000.0
QUANTITIES = ("camber", "toe", "steer", "caster", "kingpin", "scrub_radius", "caster_trail")


def _bump_sweep(corner, travels, radius):
    rows = []
    for z, b in zip(travels, K._travels_to_betas(corner, travels)):
        g = K.corner_geometry(corner, b, 0.0, radius)
        r = K.corner_ratios(corner, b)
        rows.append({**{q: g[q] for q in QUANTITIES}, "travel": z, "beta": b,
                     "wheel_x": g["wheel_center"][0], "contact_y": abs(g["contact"][1]),
                     "wheel_rate": K.wheel_rate(corner, b),
                     "motion_ratio": abs(r["actuator_dl_dz"][0]) if r["actuator_dl_dz"] else math.nan,
                     "arb_ratio": abs(r["arb_dz_link_dz"])})
    return rows


def _axle_pose(vehicle, pair, travels, radius, rack=0.0):
    """Geometry of both corners of an axle at their travels, and the axle's roll centre."""
    out = []
    for j, z in zip(pair, travels):
        c = vehicle.corners[j]
        b = 0.0 if z == 0.0 else kin.beta_for_wheel_travel(c, float(z))
        out.append((K.corner_geometry(c, b, rack, radius[j]), K.contact_velocity(c, b, rack, radius[j])))
    (gl, vl), (gr, vr) = out
    y, z = K.roll_centre(gl["contact"], vl, gr["contact"], vr)
    ground = 0.5 * (gl["contact"][2] + gr["contact"][2])
    return gl, gr, (y, z - ground)


def _roll_sweep(vehicle, pair, angles, radius):
    rows = []
    y_c = [abs(K.corner_geometry(vehicle.corners[j], 0.0, 0.0, radius[j])["contact"][1]) for j in pair]
    sides = [float(vehicle.corners[j].info[kin.INFO_SIDE]) for j in pair]
    for phi in angles:
        travels = [-s * y * math.tan(phi) for s, y in zip(sides, y_c)]
        gl, gr, rc = _axle_pose(vehicle, pair, travels, radius)
        rows.append({"roll": phi, "camber_ground": [g["camber"] - s * phi for g, s in zip((gl, gr), sides)],
                     "steer": [gl["steer"], gr["steer"]], "rc_y": rc[0], "rc_height": rc[1]})
    return rows


def _rack_sweep(vehicle, pair, swas, radius):
    rows = []
    for swa in swas:
        rack = vehicle.rack_per_steering_rad * swa
        g = [K.corner_geometry(vehicle.corners[j], 0.0, rack, radius[j]) for j in pair]
        rows.append({"swa": swa, "rack": rack, "steer": [x["steer"] for x in g], "camber": [x["camber"] for x in g],
                     "caster": [x["caster"] for x in g], "scrub_radius": [x["scrub_radius"] for x in g]})
    return rows


def _ackermann_percent(row, track, wheelbase):
    """Share of the ideal (Ackermann) inner-outer angle difference at that steering angle."""
    d = row["steer"]
    outer, inner = abs(min(d, key=abs)), abs(max(d, key=abs))
    if outer < 1e-6:
        return math.nan
    ideal = math.atan(1.0 / (1.0 / math.tan(outer) - track / wheelbase))
    return 100.0 * (inner - outer) / (ideal - outer)


def kc(vehicle, *, travel=0.08, travel_step=0.005, roll_deg=3.0, roll_step_deg=0.5, swa_max_deg=180.0,
       swa_step_deg=10.0, progress=None) -> Result:
    """K&C rig. ``travel`` (m) and ``roll_deg`` bound the bump and roll sweeps,
    ``swa_max_deg`` the steering sweep (steering-wheel angle)."""
    params = {"travel": travel, "travel_step": travel_step, "roll_deg": roll_deg, "roll_step_deg": roll_step_deg,
              "swa_max_deg": swa_max_deg, "swa_step_deg": swa_step_deg}
    for name, value in params.items():
        if not value > 0.0:
            raise ValueError(f"{name} = {value!r}: must be > 0")
    for span, step in (("travel", "travel_step"), ("roll_deg", "roll_step_deg"), ("swa_max_deg", "swa_step_deg")):
        if params[step] > params[span]:
            raise ValueError(f"{step} = {params[step]!r}: must not exceed {span} = {params[span]!r}")
    v = resolve_vehicle(vehicle)
    res = Result("kc", v.name, params)
    prog = Progress(progress, 8.0)
    model, x0, aux0 = K.static_state(v)
    radius = K.loaded_radii(v, aux0)
    n = int(round(travel / travel_step))
    travels = np.arange(-n, n + 1) * travel_step
    bump = {}
    for j, c in enumerate(v.corners):
        bump[j] = _bump_sweep(c, travels, radius[j])
        prog(f"bump sweep {c.name}", 1.0)
    nr = int(round(roll_deg / roll_step_deg))
    rolls = np.radians(np.arange(-nr, nr + 1) * roll_step_deg)
    axles = {"front": (0, 1), "rear": (2, 3)}
    roll = {a: _roll_sweep(v, p, rolls, radius) for a, p in axles.items()}
    heave = {a: [_axle_pose(v, p, (z, z), radius)[2] for z in travels] for a, p in axles.items()}
    prog("roll and heave sweeps", 2.0)
    ns = int(round(swa_max_deg / swa_step_deg))
    swas = np.radians(np.arange(-ns, ns + 1) * swa_step_deg)
    steered = [j for j, c in enumerate(v.corners) if c.info[kin.INFO_STEERED]]
    rack = _rack_sweep(v, steered[:2], swas, radius) if len(steered) >= 2 else []
    prog("rack sweep", 1.0)
    compliance = _compliance(v, model, x0, aux0)
    prog("compliance", 1.0)
    _metrics(res, v, travels, bump, rolls, roll, heave, rack, radius, compliance)
    _channels(res, v, travels, bump, rolls, roll, heave, rack)
    _figures(res, v, travels, bump, rolls, roll, rack)
    return res


def _metrics(res, v, travels, bump, rolls, roll, heave, rack, radius, compliance):
    mm = 1e3
    for j, c in enumerate(v.corners):
        rows = bump[j]
        col = lambda q: np.array([r[q] for r in rows])   # noqa: E731
        k0 = int(np.argmin(np.abs(travels)))
        n = c.name
        res.add(f"camber_gain_{n}", K._slope_at_zero(travels * mm, col("camber") * DEG), "deg/mm",
                f"{n}: camber change per mm of bump (+ top outward)", summary=j in (0, 2))
        res.add(f"bump_steer_{n}", K._slope_at_zero(travels * mm, col("toe") * DEG), "deg/mm",
                f"{n}: toe change per mm of bump (+ toe-in)", summary=j in (0, 2))
        res.add(f"caster_{n}", col("caster")[k0] * DEG, "deg", f"{n}: caster angle at design (+ top rearward)")
        res.add(f"kingpin_inclination_{n}", col("kingpin")[k0] * DEG, "deg",
                f"{n}: kingpin inclination at design (+ top inboard)")
        res.add(f"scrub_radius_{n}", col("scrub_radius")[k0] * mm, "mm",
                f"{n}: scrub radius at design (+ axis meets the ground inboard of the contact centre)")
        res.add(f"caster_trail_{n}", col("caster_trail")[k0] * mm, "mm", f"{n}: caster trail at the ground")
        res.add(f"track_change_{n}", K._slope_at_zero(travels, col("contact_y")), "mm/mm",
                f"{n}: lateral (outward) motion of the contact point per mm of bump")
        res.add(f"wheelbase_change_{n}", K._slope_at_zero(travels, col("wheel_x")), "mm/mm",
                f"{n}: longitudinal (forward) motion of the wheel centre per mm of bump")
        res.add(f"motion_ratio_{n}", col("motion_ratio")[k0], "1",
                f"{n}: |d length / d wheel travel| of actuator '{c.act_names[0]}'")
        res.add(f"wheel_rate_{n}", col("wheel_rate")[k0] / mm, "N/mm",
                f"{n}: wheel rate of the linear springs at design", summary=j in (0, 2))
    for a, p in (("front", (0, 1)), ("rear", (2, 3))):
        rows = roll[a]
        cam = np.array([r["camber_ground"][0] for r in rows])
        st = np.array([r["steer"] for r in rows]).mean(axis=1)
        hz = np.array([h[1] for h in heave[a]])
        k0 = int(np.argmin(np.abs(travels)))
        res.add(f"roll_centre_height_{a}", hz[k0] * mm, "mm", f"{a} kinematic roll-centre height above the ground",
                summary=True)
        res.add(f"roll_centre_height_change_{a}", K._slope_at_zero(travels, hz), "mm/mm",
                f"{a} roll-centre height change per mm of heave (both wheels in bump)")
        res.add(f"roll_camber_{a}", K._slope_at_zero(rolls, cam), "deg/deg",
                f"{a}-left wheel's camber to the ground per degree of body roll (+ left side up)")
        res.add(f"roll_steer_{a}", K._slope_at_zero(rolls, st), "deg/deg",
                f"{a} axle's mean steer angle (+ left) per degree of body roll (+ left side up)", summary=True)
    if rack:
        swa = np.array([r["swa"] for r in rack])
        mean = np.array([r["steer"] for r in rack]).mean(axis=1)
        res.add("steering_ratio", 1.0 / K._slope_at_zero(swa, mean), "1",
                "overall steering ratio at straight ahead (steering-wheel / mean road-wheel angle)", summary=True)
        track = 2.0 * abs(K.corner_geometry(v.corners[0], 0.0, 0.0, radius[0])["contact"][1])
        k = int(np.argmin(np.abs(swa - swa[-1] / 2)))
        cam = np.array([r["camber"][0] for r in rack])
        res.add(f"steer_camber_{v.corners[0].name}", K._slope_at_zero(swa, cam), "deg/deg",
                "front-left camber change per degree of steering-wheel angle at straight ahead")
        res.add("ackermann_percent", _ackermann_percent(rack[k], track, v.wheelbase), "%",
                f"inner-outer steer difference as a share of Ackermann's at {math.degrees(swa[k]):.0f} deg "
                "of steering-wheel angle")
    for j, c in enumerate(v.corners):
        for load, (unit, per) in COMPLIANCE_LOADS.items():
            toe, camber = compliance[j][load]
            for q, value, what in (("steer", toe, "toe"), ("camber", camber, "camber")):
                res.add(f"compliance_{q}_{load}_{c.name}", value, unit,
                        f"{c.name}: {what} change per {per} (bushings; body and rack held; 0: rigid bushings)",
                        summary=j in (0, 2) and q == "steer" and load == "lateral")


def _compliance(v, m, x0, a0):
    """Per corner, {load: (toe, camber) change} (deg per kN or kN m) under each load of
    COMPLIANCE_LOADS, as the simulated car takes them: body at static equilibrium (``m``,
    ``x0``, ``a0``: ``suspension.static_state``), rack held, the compliance angles where
    the core's filter settles under the load alone (core.compliance.rate at zero angle,
    times its time constant), turned into the wheel by the model's own evaluation
    (core.compliance.apply, then the contact outputs' steer and camber,
    model.VehicleModel.aux) and compared with the unloaded wheel."""
    from ..core import compliance as cm
    from ..core import state as S
    from ..core import vehicle as vp

    comp = vp.no_compliance() if v.compliance is None else np.asarray(v.compliance, float)
    zero = np.zeros_like(x0)
    out = []
    for j, c in enumerate(v.corners):
        side = float(c.info[kin.INFO_SIDE])
        b = j * S.A_STRIDE
        forces = {"lateral": (0.0, -side * LOAD, 0.0),        # (Fx, Fy, Mz) in the tyre's axes
                  "longitudinal": (LOAD, 0.0, 0.0),
                  "aligning": (0.0, 0.0, -side * LOAD)}
        row = {}
        for load, (fx, fy, mz) in forces.items():
            rd, rf = cm.rate(comp, zero, j, fx, fy, mz)
            x = x0.copy()
            x[S.I_CSTEER + j] += rd * comp[j, vp.CP_TAU]
            x[S.I_CINCL + j] += rf * comp[j, vp.CP_TAU]
            a = m.aux(x)
            row[load] = (float(-side * (a[b + S.A_STEER] - a0[b + S.A_STEER]) * DEG * 1e3 / LOAD) + 0.0,
                         float((a[b + S.A_CAMBER] - a0[b + S.A_CAMBER]) * DEG * 1e3 / LOAD) + 0.0)
        out.append(row)
    return out


def _channels(res, v, travels, bump, rolls, roll, heave, rack):
    """Long form: one row per pose; sweep 0 bump (per corner), 1 roll, 2 heave (per axle),
    3 rack; quantities that do not apply are NaN."""
    cols = {k: [] for k in ("sweep", "corner", "input", "camber", "toe", "steer", "caster", "kingpin",
                            "scrub_radius", "caster_trail", "wheel_rate", "motion_ratio", "rc_height")}

    def row(sweep, corner, x, **q):
        cols["sweep"].append(sweep)
        cols["corner"].append(corner)
        cols["input"].append(x)
        for k in list(cols)[3:]:
            cols[k].append(q.get(k, math.nan))

    for j in range(4):
        for r in bump[j]:
            row(0, j, r["travel"], **{k: r[k] for k in QUANTITIES + ("wheel_rate", "motion_ratio")})
    for a, pair in (("front", (0, 1)), ("rear", (2, 3))):
        for r in roll[a]:
            for i, j in enumerate(pair):
                row(1, j, r["roll"], camber=r["camber_ground"][i], steer=r["steer"][i], rc_height=r["rc_height"])
        for z, h in zip(travels, heave[a]):
            row(2, pair[0], z, rc_height=h[1])
    for r in rack:
        for i in range(2):
            row(3, i, r["swa"], steer=r["steer"][i], camber=r["camber"][i], caster=r["caster"][i],
                scrub_radius=r["scrub_radius"][i])
    units = {"sweep": "0 bump, 1 roll, 2 heave, 3 rack", "corner": "0 FL 1 FR 2 RL 3 RR",
             "input": "m (bump, heave) | rad (roll, steering wheel)", "camber": "rad", "toe": "rad",
             "steer": "rad", "caster": "rad", "kingpin": "rad", "scrub_radius": "m", "caster_trail": "m",
             "wheel_rate": "N/m", "motion_ratio": "1", "rc_height": "m"}
    res.set_channels({k: (units[k], np.array(c, float)) for k, c in cols.items()})


def _figures(res, v, travels, bump, rolls, roll, rack):
    mm = travels * 1e3
    names = [c.name for c in v.corners]
    styles = ("-", "--", "-", "--")

    def per_corner(q, scale=DEG):
        return [Series(mm, np.array([r[q] for r in bump[j]]) * scale, names[j], styles[j]) for j in range(4)]

    res.figures.append(Figure("bump", "Wheel travel (bump +)", [
        Panel("wheel travel (mm)", "camber (deg)", per_corner("camber")),
        Panel("wheel travel (mm)", "toe (deg, + in)", per_corner("toe")),
        Panel("wheel travel (mm)", "caster (deg)", per_corner("caster")),
        Panel("wheel travel (mm)", "scrub radius (mm)", per_corner("scrub_radius", 1e3))]))
    rd = np.degrees(rolls)
    ser_c, ser_s, ser_rc = [], [], []
    for a in ("front", "rear"):
        rows = roll[a]
        ser_c.append(Series(rd, np.degrees([r["camber_ground"][0] for r in rows]), f"{a} left"))
        ser_s.append(Series(rd, np.degrees([np.mean(r["steer"]) for r in rows]), a))
        ser_rc.append(Series(rd, [r["rc_height"] * 1e3 for r in rows], a))
    res.figures.append(Figure("roll", "Body roll (+ left side up), wheels on the ground", [
        Panel("roll (deg)", "camber to ground (deg)", ser_c), Panel("roll (deg)", "mean steer (deg)", ser_s),
        Panel("roll (deg)", "roll-centre height (mm)", ser_rc)]))
    if rack:
        swa = np.degrees([r["swa"] for r in rack])
        res.figures.append(Figure("steering", "Steering (rack travel)", [
            Panel("steering-wheel angle (deg)", f"{q} (deg)",
                  [Series(swa, np.degrees([r[q][i] for r in rack]), names[i]) for i in range(2)])
            for q in ("steer", "camber", "caster")]))

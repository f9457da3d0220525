"""Kinematics and compliance rig: the suspension measured with the body held (no driving).

Per corner, from the linkage solve of ``core.kinematics`` (the same solve the dynamics
uses): camber, toe, caster, kingpin inclination, scrub radius, caster trail,
roll-centre height, motion ratios and wheel rate versus wheel travel (bump, + up),
versus body roll (wheels held on the ground plane, each corner's travel
-y_j tan(phi)) and, on steered corners, versus rack travel. Gradients at the design
position in the units K&C rigs report (deg/mm, deg/deg, mm/mm, N/mm).

Conventions (body frame B, REP 103): camber + top of the wheel outward; toe + toe-in;
steer + to the left; caster + steering axis top rearward; kingpin inclination + top
inboard; scrub radius + where the steering axis meets the ground inboard of the
contact-patch centre; caster trail + where it meets the ground ahead of it; roll
angle + left side of the body up. The steering axis runs through the lower ball joint
and the upper ball joint (double wishbone) or the strut's top mount (MacPherson). The
contact-patch centre lies a loaded radius (unloaded radius minus the static tyre
deflection) below the wheel centre in the wheel plane.

Roll centre (kinematic, SAE J670): each wheel's contact point, as a point of its upright,
moves perpendicular to the line joining it to the wheel's front-view instant centre;
the two lines of an axle meet at the roll centre. Height above the ground plane.

The procedure (sweeps, metrics, figures) is ``proving.kc_rig.kc``.

``corner_ratios`` and ``wheel_rate`` are the design figures (moved here from
``tools.design``, which prints them).
"""
from __future__ import annotations

import math

import numpy as np

from ..core import kinematics as kin
from ..core import vehicle as vp
from ..sim import vehicle_data as vd

H = 1e-5
CORNER_NAMES = ("FL", "FR", "RL", "RR")


# --------------------------------------------------------------- design figures
def _pose_z(corner, beta, rack=0.0):
    return kin.pose(corner, beta, rack)["wheel_center"][2]


def corner_ratios(corner, beta=0.0, rack=0.0):
    """Derivatives at beta of the quantities a designer sizes a corner with."""
    dz = (_pose_z(corner, beta + H, rack) - _pose_z(corner, beta - H, rack)) / (2 * H)   # m/rad
    p_lo, p_hi = kin.pose(corner, beta - H, rack), kin.pose(corner, beta + H, rack)
    act = []
    for k in range(int(corner.info[kin.INFO_N_ACT])):
        l_lo = np.linalg.norm(p_lo["actuator_lower"][k] - p_lo["actuator_upper"][k])
        l_hi = np.linalg.norm(p_hi["actuator_lower"][k] - p_hi["actuator_upper"][k])
        act.append((l_hi - l_lo) / (2 * H) / dz)          # dl/dz (m/m), < 0: compresses in bump
    arb = (p_hi["arb_link"][2] - p_lo["arb_link"][2]) / (2 * H) / dz
    a_lo, a_hi = kin.wheel_angles(corner, beta - H, rack), kin.wheel_angles(corner, beta + H, rack)
    camber_gain = (a_hi["camber"] - a_lo["camber"]) / (2 * H) / dz       # rad/m
    bump_steer = (a_hi["steer"] - a_lo["steer"]) / (2 * H) / dz          # rad/m
    track = (abs(a_hi["wheel_center"][1]) - abs(a_lo["wheel_center"][1])) / (2 * H) / dz
    steer_per_rack = vd.steer_per_rack(corner, beta, rack) if corner.info[kin.INFO_STEERED] else 0.0   # rad/m
    return {"dz_dbeta": dz, "actuator_dl_dz": act, "arb_dz_link_dz": arb,
            "camber_gain": camber_gain, "bump_steer": bump_steer, "track_gain": track,
            "steer_per_rack": steer_per_rack}


def wheel_rate(corner, beta=0.0):
    """Suspension wheel rate (N/m) from the linear springs, at beta."""
    r = corner_ratios(corner, beta)
    k = 0.0
    for i, ratio in enumerate(r["actuator_dl_dz"]):
        if corner.act[i, vp.A_SPRING_KIND] == vp.LAW_LINEAR:
            k += corner.act[i, vp.A_STIFFNESS] * ratio ** 2
    return k


def steering_ratio(vehicle):
    """Overall steering ratio at straight ahead (sim.vehicle_data.steering_ratio at design)."""
    return vd.steering_ratio(vehicle)


# -------------------------------------------------------------- corner geometry
def static_state(vehicle):
    """The car standing on the rig: (its model without aerodynamics, the state at static
    equilibrium, that state's outputs ``aux``)."""
    from ..core.equilibrium import static_equilibrium
    from ..core.model import VehicleModel
    m = VehicleModel(vehicle, aero=False)
    x = static_equilibrium(m)
    return m, x, m.aux(x)


def loaded_radii(vehicle, aux=None):
    """Loaded tyre radius (m) of each corner at static equilibrium (``aux``: the outputs
    of ``static_state``, when at hand)."""
    from ..core import state as S
    aux = static_state(vehicle)[2] if aux is None else aux
    return [float(aux[j * S.A_STRIDE + S.A_LOADED_RADIUS]) for j in range(4)]


def _down_in_wheel_plane(axis):
    d = np.array([0.0, 0.0, -1.0]) + axis[2] * axis
    return d / np.linalg.norm(d)


def corner_geometry(corner, beta, rack, radius):
    """Wheel angles, steering-axis figures and contact point of a corner at (beta, rack)."""
    p = kin.pose(corner, beta, rack)
    a = kin.wheel_angles(corner, beta, rack)
    side = float(corner.info[kin.INFO_SIDE])
    wc = p["wheel_center"]
    contact = wc + radius * _down_in_wheel_plane(p["spin_axis"])
    lo = p["lower_outer"]
    top = p["upper_outer"] if corner.info[kin.INFO_KIND] == kin.KIND_DOUBLE_WISHBONE \
        else corner.hp[kin.HP_STRUT_TOP]
    k = (top - lo) / np.linalg.norm(top - lo)
    g = lo + k * (contact[2] - lo[2]) / k[2]          # steering axis at the ground plane
    return {"camber": a["camber"], "toe": a["toe"], "steer": a["steer"], "wheel_center": wc,
            "contact": contact, "caster": math.atan2(-k[0], k[2]), "kingpin": math.atan2(-side * k[1], k[2]),
            "scrub_radius": side * (contact[1] - g[1]), "caster_trail": g[0] - contact[0]}


def contact_velocity(corner, beta, rack, radius, h=1e-5):
    """d/dbeta of the contact point as a point of the upright (front-view instant centre)."""
    p0 = kin.pose(corner, beta, rack)
    c0 = p0["wheel_center"] + radius * _down_in_wheel_plane(p0["spin_axis"])
    pts = []
    for b in (beta - h, beta + h):
        p = kin.pose(corner, b, rack)
        R = p["upright_R"] @ p0["upright_R"].T
        pts.append(p["wheel_center"] + R @ (c0 - p0["wheel_center"]))
    return (pts[1] - pts[0]) / (2 * h)


def roll_centre(cl, vl, cr, vr):
    """Intersection (y, z) of the lines through the contact points cl, cr perpendicular to
    their front-view velocities vl, vr (the lines to each wheel's instant centre)."""
    # points p with (p - c) . v = 0 in the y-z plane: v_y y + v_z z = c . v
    A = np.array([[vl[1], vl[2]], [vr[1], vr[2]]])
    b = np.array([cl[1] * vl[1] + cl[2] * vl[2], cr[1] * vr[1] + cr[2] * vr[2]])
    return np.linalg.solve(A, b)


def _travels_to_betas(corner, travels, rack=0.0):
    out = []
    for z in travels:
        out.append(0.0 if z == 0.0 and rack == 0.0 else kin.beta_for_wheel_travel(corner, float(z), rack))
    return np.array(out)


def _slope_at_zero(x, y):
    """Central slope at x = 0 from the two neighbouring samples of a symmetric sweep."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    k = int(np.argmin(np.abs(x)))
    return float((y[k + 1] - y[k - 1]) / (x[k + 1] - x[k - 1]))

"""The K&C rig against an independent solve of the linkages.

The reference is the rigid-body constraint solve of tests/core/test_kinematics_independent.py
(scipy least squares straight from the hardpoints, never calling core.kinematics). From
its poses this test re-derives, with its own arithmetic, the gradients the rig reports at
design: camber gain and bump steer (deg/mm, over +-3 mrad of lower-arm angle on the
reference), caster and kingpin inclination from the steering axis (lower ball joint to
upper ball joint or strut top mount), scrub radius, and the kinematic roll-centre height
from the two contact points' front-view velocities.

The compliance part against the vehicle file's own K&C coefficients (the rig turns the
wheels as the simulated car does and reads their toe and camber).

Tolerances: angles 0.01 deg, gradients 2e-4 deg/mm (the rig's central difference spans
+-5 mm), lengths 0.1 mm, roll-centre height 0.5 mm.
"""
import copy
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from vehicle_sim.config import vehicle as C
from vehicle_sim.config.steering import rigid_variant
from vehicle_sim.config.vehicle import reference_vehicle
from vehicle_sim.core import kinematics as kin
from vehicle_sim.proving import kc, suspension

CARS = ("paper_double_wishbone", "paper_macpherson")
_spec = importlib.util.spec_from_file_location(
    "kinematics_reference", Path(__file__).resolve().parents[1] / "core" / "test_kinematics_independent.py")
REF = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(REF)
DEG = 180 / math.pi


@pytest.fixture(scope="module", params=CARS)
def rig(request):
    v = reference_vehicle(request.param)
    return v, kc(v, travel=0.02, roll_deg=1.0, swa_max_deg=40.0), suspension.loaded_radii(v)


class Corner:
    """The reference solve of one corner, with the rig-independent derived quantities."""

    def __init__(self, corner, radius):
        self.ref = REF.Reference(corner)
        self.c, self.radius = corner, radius
        self.x0 = self.ref.solve(0.0, 0.0)
        self.z0 = self.ref.quantities(self.x0)["wheel_center"][2]

    def gradients(self, h=3e-3):
        """d(camber)/dz and d(toe)/dz (rad/m) from reference poses at beta = -+h."""
        qs = [self.ref.quantities(self.ref.solve(b, 0.0, self.x0)) for b in (-h, h)]
        dz = qs[1]["wheel_center"][2] - qs[0]["wheel_center"][2]
        return (qs[1]["camber"] - qs[0]["camber"]) / dz, (qs[1]["toe"] - qs[0]["toe"]) / dz

    def contact(self, x):
        q = self.ref.quantities(x)
        a = q["spin_axis"]
        down = np.array([0.0, 0.0, -1.0]) + a[2] * a
        return q["wheel_center"] + self.radius * down / np.linalg.norm(down)

    def contact_velocity(self, h=1e-5):
        """Front-view velocity (per rad of beta) of the design contact point as a point of the upright."""
        c0 = self.contact(self.x0)
        p0 = self.ref.lo0 + np.linalg.inv(self.ref.R_of(self.x0)) @ (c0 - self.ref.lo0 - self.x0[3:6])
        pts = [self.ref.place(self.ref.solve(b, 0.0, self.x0), p0) for b in (-h, h)]
        return (pts[1] - pts[0]) / (2 * h)

    def steering_axis(self):
        q = self.ref.quantities(self.x0)
        top = q["upper_outer"] if self.ref.dw else self.ref.top
        k = top - q["lower_outer"]
        return q["lower_outer"], k / np.linalg.norm(k)


_CORNERS = {}


def _corner(v, j, radius):
    key = (v.name, j)
    if key not in _CORNERS:
        _CORNERS[key] = Corner(v.corners[j], radius[j])
    return _CORNERS[key]


@pytest.mark.parametrize("j", range(4))
def test_camber_gain_and_bump_steer_equal_the_independent_solve(rig, j):
    v, res, radius = rig
    c = _corner(v, j, radius)
    camber, toe = (g * DEG / 1e3 for g in c.gradients())               # deg/mm
    name = v.corners[j].name
    assert res.value(f"camber_gain_{name}") == pytest.approx(camber, abs=2e-4)
    assert res.value(f"bump_steer_{name}") == pytest.approx(toe, abs=2e-4)


@pytest.mark.parametrize("j", range(4))
def test_caster_kingpin_and_scrub_radius_come_from_the_steering_axis_of_the_independent_solve(rig, j):
    v, res, radius = rig
    c = _corner(v, j, radius)
    lo, k = c.steering_axis()
    side = float(v.corners[j].info[kin.INFO_SIDE])
    contact = c.contact(c.x0)
    ground = lo + k * (contact[2] - lo[2]) / k[2]
    name = v.corners[j].name
    assert res.value(f"caster_{name}") == pytest.approx(math.degrees(math.atan2(-k[0], k[2])), abs=0.01)
    assert res.value(f"kingpin_inclination_{name}") == pytest.approx(math.degrees(math.atan2(-side * k[1], k[2])),
                                                                     abs=0.01)
    assert res.value(f"scrub_radius_{name}") == pytest.approx(1e3 * side * (contact[1] - ground[1]), abs=0.1)


@pytest.mark.parametrize("axle,pair", [("front", (0, 1)), ("rear", (2, 3))])
def test_roll_centre_height_is_where_the_contact_points_instant_centre_lines_meet(rig, axle, pair):
    v, res, radius = rig
    lines = []
    for j in pair:
        c = _corner(v, j, radius)
        lines.append((c.contact(c.x0), c.contact_velocity()))
    (cl, vl), (cr, vr) = lines
    # symmetric axle: the lines meet on the centre plane; line of the left contact point
    # perpendicular to its velocity, evaluated at y = 0
    z_rc = cl[2] + (cl[1] - 0.0) * vl[1] / vl[2]
    assert abs(cl[1] + cr[1]) < 1e-9
    assert res.value(f"roll_centre_height_{axle}") == pytest.approx(1e3 * (z_rc - cl[2]), abs=0.5)


def test_the_steering_ratio_of_the_rig_is_the_cars_16_to_1(rig):
    v, res, _ = rig
    assert res.value("steering_ratio") == pytest.approx(16.0, rel=0.01)


# compliance metric -> the vehicle file's key (K&C terms, deg/kN or deg/(kN m))
FILE_KEYS = {"compliance_steer_lateral": "toe_per_lateral_force",
             "compliance_camber_lateral": "camber_per_lateral_force",
             "compliance_steer_longitudinal": "toe_per_longitudinal_force",
             "compliance_camber_longitudinal": "camber_per_longitudinal_force",
             "compliance_steer_aligning": "toe_per_aligning_moment",
             "compliance_camber_aligning": "camber_per_aligning_moment"}


def _assert_rig_compliance_is_the_files(res, raw):
    """Every corner's six compliance figures equal the coefficients its axle's file section
    gives in K&C terms (absent: 0), on both sides: the rig reads the wheel the simulated car
    turns, so this checks the right corner's mirror signs, the compliance rotation and the
    outputs' toe and camber conventions together. 1e-9 deg/kN: the rotation is exact (it
    turns the wheel about body z and about its horizontal heading)."""
    for axle, corners in (("front", ("FL", "FR")), ("rear", ("RL", "RR"))):
        section = raw[axle].get("compliance") or {}
        assert section.get("units", "deg_per_kN") == "deg_per_kN"
        for metric, key in FILE_KEYS.items():
            for c in corners:
                got = res.value(f"{metric}_{c}")
                assert got == pytest.approx(section.get(key, 0.0), abs=1e-9), (metric, c)


def test_the_rigs_compliance_is_the_reference_cars_own(rig):
    v, res, _ = rig
    _assert_rig_compliance_is_the_files(res, v.raw)
    assert res.value("compliance_steer_lateral_FL") == pytest.approx(-0.30, abs=1e-9)    # nonzero: measured


def test_the_rig_measures_every_compliance_coefficient_with_its_sign_on_both_sides():
    """Six different nonzero coefficients per axle, front and rear unlike each other: each
    shows up in its own metric only, with the file's sign on the left and on the right."""
    d = copy.deepcopy(reference_vehicle("paper_double_wishbone").raw)
    d["front"]["compliance"] = {"units": "deg_per_kN", "toe_per_lateral_force": -0.21,
                                "camber_per_lateral_force": 0.17, "toe_per_longitudinal_force": 0.11,
                                "camber_per_longitudinal_force": -0.07, "toe_per_aligning_moment": 0.9,
                                "camber_per_aligning_moment": 0.3}
    d["rear"]["compliance"] = {"units": "deg_per_kN", "toe_per_lateral_force": 0.13,
                               "camber_per_lateral_force": 0.05, "toe_per_longitudinal_force": -0.04,
                               "camber_per_longitudinal_force": 0.02, "toe_per_aligning_moment": -0.6,
                               "camber_per_aligning_moment": -0.1}
    v = C.vehicle_from_dict(d, "<every compliance coefficient>")
    res = kc(v, travel=0.01, roll_deg=0.5, swa_max_deg=20.0)
    _assert_rig_compliance_is_the_files(res, d)


def test_a_car_with_rigid_bushings_has_zero_compliance():
    v = C.vehicle_from_dict(rigid_variant(reference_vehicle("paper_macpherson").raw), "<rigid>")
    res = kc(v, travel=0.01, roll_deg=0.5, swa_max_deg=20.0)
    for metric in FILE_KEYS:
        for c in ("FL", "FR", "RL", "RR"):
            assert res.value(f"{metric}_{c}") == 0.0


def test_wheel_rate_of_the_rig_is_spring_rate_times_motion_ratio_squared(rig):
    v, res, _ = rig
    for j, c in enumerate(v.corners):
        springs = [i for i in range(int(c.info[kin.INFO_N_ACT])) if c.act[i, 0] == 1]
        r = suspension.corner_ratios(c)
        k = sum(c.act[i, 1] * r["actuator_dl_dz"][i] ** 2 for i in springs)
        assert res.value(f"wheel_rate_{c.name}") == pytest.approx(k / 1e3, rel=1e-9)
        assert res.value(f"wheel_rate_{c.name}") == pytest.approx(20.0 if j < 2 else 22.0, rel=0.01)

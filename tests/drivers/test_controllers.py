"""Pure unit tests of vehicle_sim.drivers and their specifications (vehicle_sim.config.driver);
no ROS, no simulator."""

import math

import pytest
from hypothesis import given, settings, strategies as st

from vehicle_sim.config.driver import make_driver, path_from_spec
from vehicle_sim.drivers import (TWO_PI, Command, DriverConfigError, NoseSteering, Observation, PaperDriver, Path,
                                 ShiftSchedule, SineWithDwell, SpeedController, StandingStart, StepSteer,
                                 heading_from_quaternion, wrap_angle)


def obs(t=0.0, x=0.0, y=0.0, yaw=0.0, speed=20.0, engine_speed=300.0, gear=3):
    return Observation(t, x, y, yaw, speed, 0.0, engine_speed, gear)


# ---------------------------------------------------------------- paths

def test_straight_projection_signs_and_extension():
    p = Path.straight(100.0)
    pr = p.project(30.0, 2.0)
    assert pr.s == pytest.approx(30.0) and pr.lateral_error == pytest.approx(2.0)   # left = +
    assert p.project(30.0, -1.5).lateral_error == pytest.approx(-1.5)
    assert p.project(150.0, 1.0).s == pytest.approx(150.0)          # beyond the end: straight on
    assert p.project(-10.0, 0.5).lateral_error == pytest.approx(0.5)


def test_entry_arc_exit_geometry():
    R = 100.0
    p = Path.entry_arc_exit(R, math.pi / 2, entry=50.0, exit=20.0)
    assert p.length == pytest.approx(50.0 + R * math.pi / 2 + 20.0)
    x, y, h = p.pose(50.0 + R * math.pi / 2)                    # end of the quarter circle
    assert (x, y, h) == pytest.approx((150.0, 100.0, math.pi / 2))
    assert p.end == pytest.approx((150.0, 120.0, math.pi / 2))
    # a point outside the (left-turning) circle is to the right of the path
    c = (50.0, 100.0)
    ang = math.radians(-60)
    pr = p.project(c[0] + (R + 0.7) * math.sin(math.radians(30)), c[1] - (R + 0.7) * math.cos(math.radians(30)))
    assert pr.lateral_error == pytest.approx(-0.7, abs=1e-9)
    assert pr.curvature == pytest.approx(1.0 / R)
    assert ang < 0


def test_right_turn_arc_sign():
    p = Path([("arc", 50.0, -math.pi)])
    x, y, h = p.pose(50.0 * math.pi)
    assert (x, y) == pytest.approx((0.0, -100.0), abs=1e-9) and wrap_angle(h) == pytest.approx(math.pi)
    # heading -x there: +y is to the right of the path
    assert p.project(0.0, -100.0 + 0.3, s_hint=50 * math.pi).lateral_error == pytest.approx(-0.3, abs=1e-6)


def test_several_laps_are_followed_continuously_with_a_hint():
    R = 100.0
    p = Path.entry_arc_exit(R, 3 * TWO_PI, entry=10.0, exit=10.0)
    s = None
    last = 0.0
    for k in range(1, 400):                       # drive round the circle, 5 m at a time
        s_true = 10.0 + 5.0 * k
        x, y, _ = p.pose(s_true)
        pr = p.project(x, y, s)
        assert pr.s == pytest.approx(s_true, abs=1e-6)
        assert pr.s > last
        last = s = pr.s



@settings(max_examples=300, deadline=None)
@given(which=st.sampled_from(["lane change", "laps"]), u=st.floats(0.0, 1.0), ahead=st.floats(-25.0, 25.0),
       offset=st.floats(-2.0, 2.0))
def test_projection_with_a_hint_finds_the_point_it_was_built_from(which, u, ahead, offset):
    """Near a hint, the projection of a point ``offset`` m beside the path at s_true is
    s_true itself, on paths of many segments and of several laps (the segments outside
    the window are not searched)."""
    p = (Path.iso3888_double_lane_change(offset=3.5) if which == "lane change"
         else Path.entry_arc_exit(40.0, 3 * TWO_PI, entry=10.0, exit=10.0))
    s_true = -10.0 + u * (p.length + 20.0)
    x, y, h = p.pose(s_true)
    px, py = x - offset * math.sin(h), y + offset * math.cos(h)
    pr = p.project(px, py, s_hint=s_true - ahead)
    assert pr.s == pytest.approx(s_true, abs=1e-6)
    assert pr.lateral_error == pytest.approx(offset, abs=1e-6)

def test_iso3888_double_lane_change_offsets():
    p = Path.iso3888_double_lane_change(offset=3.5, approach=50.0, exit_length=100.0)
    # end of section 1 (65 m), section 3 is 3.5 m to the left, back on 0 after section 4
    assert p.pose(64.0)[1] == pytest.approx(0.0)
    segs = p.spec
    assert segs[0] == ("straight", 65.0)
    xs3 = [p.pose(s) for s in (p._segs[3].s0 + 1.0, p._segs[3].s0 + 24.0)]
    assert all(y == pytest.approx(3.5) for _, y, _ in xs3)
    assert all(h == pytest.approx(0.0, abs=1e-12) for _, _, h in xs3)
    x_end_change = p._segs[3].x0
    assert x_end_change == pytest.approx(65.0 + 30.0)          # lane change over 30 m of x
    assert p._segs[6].x0 == pytest.approx(65.0 + 30.0 + 25.0 + 25.0)
    assert p._segs[6].y0 == pytest.approx(0.0, abs=1e-12)
    assert p.end[1] == pytest.approx(0.0, abs=1e-9)


def test_path_from_spec_and_errors():
    p = path_from_spec({"segments": [{"straight": 10}, {"arc": {"radius": 20, "angle_deg": 90}}]}, (0, 0, 0))
    assert p.end == pytest.approx((30.0, 20.0, math.pi / 2))
    with pytest.raises(DriverConfigError, match=r"^field 'path\.segments\[1\]\.arc\.angel' = 1: unknown field"):
        path_from_spec({"segments": [{"straight": 10}, {"arc": {"radius": 20, "angel": 1}}]}, (0, 0, 0))
    with pytest.raises(DriverConfigError, match=r"^field 'path\.segments\[0\]\.straight' = -5: must be > 0$"):
        path_from_spec({"segments": [{"straight": -5}]}, (0, 0, 0))
    with pytest.raises(DriverConfigError, match=r"^field 'path\.direction' = 'up': expected one of left, right$"):
        path_from_spec({"type": "circle", "radius": 5, "direction": "up"}, (0, 0, 0))


def test_heading_from_quaternion():
    for yaw in (-3.0, -1.0, 0.0, 0.5, 2.9):
        q = (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
        assert heading_from_quaternion(*q) == pytest.approx(yaw)


# ---------------------------------------------------------------- steering

def test_nose_steering_steers_back_towards_the_path():
    st = NoseSteering(Path.straight(1000.0), gain=1.5, preview=10.0)
    assert st(obs(y=1.0)) == pytest.approx(-1.5)          # left of the path: steer right
    st.reset()
    assert st(obs(y=-0.4)) == pytest.approx(0.6)
    st.reset()
    # heading to the left on the line: the nose is left: steer right
    assert st(obs(yaw=0.1)) == pytest.approx(-1.5 * 10.0 * math.sin(0.1))
    st.reset()
    assert st(obs(y=100.0)) == pytest.approx(-4 * math.pi)      # clamped to the lock


def test_nose_steering_curvature_feedforward():
    R = 100.0
    p = Path.entry_arc_exit(R, TWO_PI, entry=0.0, exit=0.0)
    st = NoseSteering(p, gain=0.0, preview=0.0, feedforward=45.0)
    assert st(obs(x=0.0, y=0.0)) == pytest.approx(45.0 / R)


def test_paper_driver_holds_throttle_gear_and_clutch():
    d = PaperDriver(Path.straight(), gain=2.0, preview=5.0, throttle=0.9, gear=3)
    c = d.update(obs(y=0.5))
    assert (c.throttle, c.brake, c.clutch, c.gear) == (0.9, 0.0, 0.0, 3)
    assert c.steering_wheel_angle == pytest.approx(-1.0)


# ---------------------------------------------------------------- speed and gears

def test_speed_controller_throttle_brake_and_integral():
    sc = SpeedController(kp=0.3, ki=0.1)
    thr, brk = sc(20.0, 18.0, 0.0)
    assert thr == pytest.approx(0.6) and brk == 0.0
    thr, brk = sc(20.0, 25.0, 0.1)
    assert thr == 0.0 and brk > 0.0
    # integral action removes a steady error: constant error 1 m/s for 10 s
    sc = SpeedController(kp=0.0, ki=0.1)
    for k in range(101):
        thr, _ = sc(10.0, 9.0, 0.1 * k)
    assert thr == pytest.approx(1.0, rel=0.02)


def test_speed_controller_anti_windup():
    sc = SpeedController(kp=1.0, ki=1.0, max_throttle=1.0)
    for k in range(1000):                      # saturated for 100 s
        sc(30.0, 0.0, 0.1 * k)
    thr, brk = sc(30.0, 30.5, 100.1)          # overshoot: must brake or lift at once
    assert thr < 0.5


def test_shift_schedule_upshift_sequence():
    sh = ShiftSchedule(upshift_speed=550.0, downshift_speed=200.0, max_gear=5, clutch_in_time=0.1,
                       clutch_out_time=0.2, hold_time=1.0, initial_gear=2)
    assert sh(obs(t=0.0, engine_speed=400.0), 1.0) == (2, 0.0, 1.0)
    gear, clutch, thr = sh(obs(t=1.0, engine_speed=560.0), 1.0)      # shift starts
    assert (gear, clutch, thr) == (2, 1.0, 0.0)
    gear, clutch, thr = sh(obs(t=1.15, engine_speed=420.0), 1.0)     # new gear, clutch out
    assert gear == 3 and clutch == pytest.approx(0.75) and thr == 0.0
    assert sh(obs(t=1.35, engine_speed=420.0), 1.0) == (3, 0.0, 1.0)
    assert sh(obs(t=1.5, engine_speed=600.0), 1.0) == (3, 0.0, 1.0)  # hold time
    assert sh.shifts == [(1.0, 2, 3)]
    sh2 = ShiftSchedule(initial_gear=3)
    assert sh2(obs(t=5.0, engine_speed=150.0), 0.5)[:2] == (3, 1.0)  # downshift starts
    with pytest.raises(DriverConfigError, match="downshift_speed"):
        ShiftSchedule(upshift_speed=200.0, downshift_speed=300.0)


def test_standing_start_launch_then_shifts():
    d = StandingStart(Path.straight(), t_start=0.5, launch_time=1.0, launch_throttle=0.4)
    c = d.update(obs(t=0.0, speed=0.0, engine_speed=84.0, gear=0))
    assert (c.clutch, c.gear, c.throttle) == (1.0, 1, 0.0)
    c = d.update(obs(t=1.0, speed=1.0, engine_speed=150.0, gear=1))
    assert c.clutch == pytest.approx(0.5) and c.throttle == 0.4
    c = d.update(obs(t=2.0, speed=5.0, engine_speed=400.0, gear=1))
    assert (c.clutch, c.gear, c.throttle) == (0.0, 1, 1.0)
    c = d.update(obs(t=3.0, speed=12.0, engine_speed=600.0, gear=1))
    assert c.clutch == 1.0 and c.throttle == 0.0          # up-shift begins
    d.reset()
    assert d.update(obs(t=0.0, speed=0.0, gear=0)).clutch == 1.0


# ---------------------------------------------------------------- open-loop manoeuvres

def test_step_steer_profile():
    d = StepSteer(speed=20.0, amplitude=0.4, t_step=2.0, ramp_time=0.2)
    assert d.steer(1.9) == 0.0 and d.steer(2.1) == pytest.approx(0.2) and d.steer(5.0) == 0.4
    before = d.update(obs(t=1.99, speed=19.0))
    after = d.update(obs(t=2.5, speed=15.0))
    later = d.update(obs(t=3.0, speed=10.0))
    assert after.throttle == later.throttle            # throttle frozen at the step
    assert before.steering_wheel_angle == 0.0


def test_sine_with_dwell_profile_fmvss126():
    A, f = 1.5, 0.7
    d = SineWithDwell(amplitude=A, frequency=f, dwell=0.5, t_start=1.0)
    assert d.steer(1.0 + 0.25 / f) == pytest.approx(A)                  # first peak
    assert d.steer(1.0 + 0.75 / f) == pytest.approx(-A)                 # second peak ...
    assert d.steer(1.0 + 0.75 / f + 0.49) == pytest.approx(-A)          # ... held (dwell)
    assert d.steer(1.0 + 1.0 / f + 0.5 - 1e-9) == pytest.approx(0.0, abs=1e-6)
    assert d.steer(d.end_time + 1.0) == 0.0
    # continuous at the end of the dwell
    t1 = 1.0 + 0.75 / f + 0.5
    assert d.steer(t1 + 1e-6) == pytest.approx(-A, abs=1e-4)
    right = SineWithDwell(amplitude=A, frequency=f, t_start=1.0, direction="right")
    assert right.steer(1.0 + 0.25 / f) == pytest.approx(-A)
    assert d.update(obs(t=2.0)).throttle == 0.0                         # coasting


# ---------------------------------------------------------------- factory

def test_make_driver_types_and_errors():
    for spec in ({"type": "paper"}, {"type": "step_steer", "amplitude": 0.2},
                 {"type": "sine_with_dwell"}, {"type": "constant_radius", "radius": 40.0, "speed": 10.0},
                 {"type": "double_lane_change", "speed": 15.0}, {"type": "standing_start"},
                 {"type": "straight_braking"}, {"type": "constant", "throttle": 0.1, "gear": 1},
                 {"type": "path_follower", "speed": 5.0, "path": {"segments": [{"straight": 10}]}}):
        d = make_driver(spec)
        c = d.update(obs())
        assert isinstance(c, Command)
    with pytest.raises(DriverConfigError, match=r"^field 'driver\.gian' = 2: unknown field \(did you mean 'gain'\?\)"):
        make_driver({"type": "paper", "gian": 2})
    with pytest.raises(DriverConfigError, match=r"^field 'driver\.type' = 'bogus': expected one of paper, "):
        make_driver({"type": "bogus"})
    with pytest.raises(DriverConfigError, match=r"^field 'driver\.gear' = 3\.5: expected an integer$"):
        make_driver({"type": "paper", "gear": 3.5})
    with pytest.raises(DriverConfigError, match=r"^field 'driver\.gain' = nan: expected a finite number$"):
        make_driver({"type": "paper", "gain": float("nan")})
    with pytest.raises(DriverConfigError,
                       match=r"^field 'driver\.path' = \{.*\}: driver type 'step_steer' is open loop "
                             r"and takes no 'path'$"):
        make_driver({"type": "step_steer", "path": {"type": "circle", "radius": 5}})

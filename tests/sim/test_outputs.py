"""The one mapping from Simulator outputs to the state messages' fields
(vehicle_sim.sim.outputs), on the real Simulator: one value per slot path, the values
are outputs()' own, spin angles integrate the spin rate by the trapezoid rule between
full publishes, and the odometry fast path agrees bit for bit."""

import math
import os

import numpy as np
import pytest

from vehicle_sim.config.scenario import VEHICLE_DIR
from vehicle_sim.sim import outputs as O
from vehicle_sim.sim.simulator import Command, Simulator
from vehicle_sim.sim.topics import PARTIAL_KEYS, STATE_KEYS

DT = 1e-3


@pytest.fixture(scope="module")
def sim():
    return Simulator(os.path.join(VEHICLE_DIR, "paper_double_wishbone.yaml"), dt=DT)


def _moving(sim, steer=0.5):
    sim.reset(0.0, 0.0, 0.0, 15.0, 3)
    sim.set_command(Command(0.3, 0.0, 0.0, 3, steer))
    return O.StateValues(sim, DT)


def test_every_topic_yields_one_value_per_slot_path_and_a_partial_publish_only_the_partial_topics(sim):
    sv = _moving(sim)
    sim.step(50)
    full = sv.values(50, 50_000_000)
    assert set(full) == set(STATE_KEYS)
    for key, values in full.items():
        assert len(values) == len(O.FIELDS[key]), key
    assert set(sv.values(50, 50_000_000, full=False)) == set(PARTIAL_KEYS)
    assert set(sv.values(50, 50_000_000, want={"odom": True, "imu": False, "tf": True})) == {"odom", "tf"}


def test_the_values_are_the_simulators_outputs_in_si_units_with_the_stamp(sim):
    sv = _moving(sim)
    sim.step(120)
    o = sim.outputs()
    f = {k: O.as_fields(k, v) for k, v in sv.values(120, 1_234_000_000).items()}
    assert (f["odom"]["header.stamp.sec"], f["odom"]["header.stamp.nanosec"]) == (1, 234_000_000)
    assert f["clock"] == {"clock.sec": 1, "clock.nanosec": 234_000_000}
    assert [f["odom"][f"pose.pose.position.{c}"] for c in "xyz"] == o["position"]
    assert [f["odom"][f"twist.twist.angular.{c}"] for c in "xyz"] == o["angular_velocity_body"]
    assert [f["imu"][f"linear_acceleration.{c}"] for c in "xyz"] == o["imu_acceleration_body"]
    assert f["powertrain_state"]["gear"] == 3 and f["powertrain_state"]["engine_speed"] == o["engine_speed"]
    for j, wh in enumerate(o["wheels"]):
        assert f["tire_states"][f"corners[{j}].vertical_load"] == wh["vertical_load"]
        assert f["tire_states"][f"corners[{j}].contact_point.y"] == wh["contact_point"][1]
        assert f["suspension_state"][f"corners[{j}].wheel_travel"] == wh["wheel_travel"]
        assert f["joint_states"][f"position[{4 + j}]"] == wh["steer_angle"]
        assert f["joint_states"][f"velocity[{j}]"] == wh["wheel_spin_rate"]
        hp = sim.vehicle.corners[j].hp[10]
        assert f["tf"][f"transforms[{1 + j}].transform.translation.z"] == float(hp[2]) + wh["wheel_travel"]


def test_spin_angles_integrate_the_spin_rate_by_the_trapezoid_rule_between_full_publishes(sim):
    sv = _moving(sim, steer=0.0)
    k, angle = 0, [0.0] * 4
    js = O.as_fields("joint_states", sv.values(0, 0)["joint_states"])
    rate0 = [js[f"velocity[{j}]"] for j in range(4)]
    for n in (10, 10, 30):
        sim.step(n)
        sv.values(k + n, 0, full=False)                       # partial publishes do not integrate
        k += n
        js = O.as_fields("joint_states", sv.values(k, 0)["joint_states"])
        rate = [js[f"velocity[{j}]"] for j in range(4)]
        angle = [math.remainder(a + 0.5 * n * DT * (r0 + r), 2 * math.pi) for a, r0, r in zip(angle, rate0, rate)]
        assert [js[f"position[{j}]"] for j in range(4)] == angle
        assert all(r > 40.0 for r in rate)                     # 15 m/s on 0.31 m wheels: ~48 rad/s
        rate0 = rate
    assert sv.last_full_k == 50


def test_a_wheel_transform_is_steered_about_z_then_spun_about_y():
    steer, spin = 0.3, -1.1
    x, y, z, w = O.quat_zy(steer, spin)
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    c, s = math.cos(steer), math.sin(steer)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    c, s = math.cos(spin), math.sin(spin)
    Ry = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    assert np.allclose(R, Rz @ Ry, atol=1e-15)


def test_the_odometry_fast_path_gives_the_bits_of_the_outputs_path(sim):
    sv = O.StateValues(sim, DT)
    assert sv.enable_odom_fast_path()
    sv2 = _moving(sim, steer=-0.4)
    sv2.odom_fast = sv.odom_fast
    sim.step(333)
    fast = sv2.values(333, 7, want={"odom", "clock"})
    sv2.odom_fast = None
    slow = sv2.values(333, 7)
    assert set(fast) == {"odom", "clock"}
    assert [float(v).hex() for v in fast["odom"]] == [float(v).hex() for v in slow["odom"]]


#: message field -> Simulator.outputs() key, where they differ
_OUTPUT_KEY = {"column_torque": "steering_column_torque", "throttle": "throttle_applied"}


def test_every_number_of_the_state_messages_is_the_outputs_value_of_its_name(sim):
    """Every slot of the topics read from the readout vector (core/readout.py), by name
    against outputs(): a layout slip between the readout's blocks and the messages'
    fields would put one field's number in another's slot."""
    sv = _moving(sim, steer=0.7)
    sim.set_command(Command(0.0, 0.6, 0.0, 3, 0.7))    # braking in a turn: every force non-zero
    sim.step(400)
    o = sim.outputs()
    vals = sv.values(400, 0)
    n = 0
    for key in ("tire_states", "suspension_state"):
        for path, v in O.as_fields(key, vals[key]).items():
            if path.startswith("corners"):
                j, name = int(path[8]), path.split(".", 1)[1]
                wh = o["wheels"][j]
                want = wh["contact_point"]["xyz".index(name[-1])] if name.startswith("contact_point") else wh[name]
                assert v == want and type(v) is type(want), (path, v, want)
                n += 1
    for key in ("steering_state", "powertrain_state"):
        for path, v in O.as_fields(key, vals[key]).items():
            name = path.split("[")[0]
            if not path.startswith("header"):
                want = o[_OUTPUT_KEY.get(name, name)]
                want = want[int(path[-2])] if name == "half_shaft_torque" else want
                assert v == want, (path, v, want)
                n += 1
    assert n == 4 * (len(O.TIRE_FIELDS) + len(O.SUSPENSION_FIELDS)) + len(O.STEERING_FIELDS) + 11
    imu = O.as_fields("imu", vals["imu"])
    assert [imu[f"orientation.{c}"] for c in "xyzw"] == o["orientation_xyzw"]
    assert [imu[f"angular_velocity.{c}"] for c in "xyz"] == o["angular_velocity_body"]
    assert min(abs(w["longitudinal_force"]) for w in o["wheels"]) > 100.0
    assert min(abs(w["lateral_force"]) for w in o["wheels"]) > 100.0


def test_the_outputs_agree_with_an_independent_computation_from_the_state_and_the_evaluation(sim):
    """outputs() (one compiled readout) against the same quantities computed here in
    numpy from the state vector and the evaluation's auxiliary outputs: the rotation from
    SciPy, the Euler angles, the IMU's proper acceleration R^T (a + g e_z), the clutch slip."""
    from scipy.spatial.transform import Rotation

    from vehicle_sim.core import kinematics as kin
    from vehicle_sim.core import powertrain as pw
    from vehicle_sim.core import state as S

    _moving(sim, steer=-0.6)
    sim.step(300)
    offsets = {k: getattr(S, "A_" + a) for k, a in _FROM_AUX.items()}
    x = sim.x.copy()
    aux = sim.aux()
    o = sim.outputs(aux)
    R = Rotation.from_quat(x[S.QUAT]).as_matrix()
    yaw, roll, pitch = math.atan2(-R[0, 1], R[1, 1]), math.asin(R[2, 1]), math.atan2(-R[2, 0], R[2, 2])
    assert np.allclose([o["yaw"], o["roll"], o["pitch"]], [yaw, roll, pitch], rtol=0, atol=1e-14)
    assert abs(roll) > 1e-3 and abs(pitch) > 1e-4            # a turn: the body rolls and pitches
    assert np.allclose(o["velocity_body"], R.T @ x[S.VEL], rtol=1e-13, atol=1e-13)
    assert np.allclose(o["angular_velocity_body"], R.T @ x[S.OMEGA], rtol=1e-13, atol=1e-13)
    a_S = aux[S.A_ACC_S:S.A_ACC_S + 3]
    c, s = math.cos(yaw), math.sin(yaw)
    a_I = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ a_S
    assert np.allclose(o["acceleration_inertial"], a_I, rtol=0, atol=1e-12)
    g = sim.vehicle.gravity
    assert np.allclose(o["imu_acceleration_body"], R.T @ (a_I + [0.0, 0.0, g]), rtol=0, atol=1e-12)
    assert abs(o["lateral_acceleration"] - (R.T @ a_I)[1]) < 1e-12 and abs(o["lateral_acceleration"]) > 1.0
    assert o["speed"] == pytest.approx(float(np.hypot(*x[S.VEL][:2])), rel=1e-15)
    i_tot, _ = pw.gear_ratio(sim.model.packed.pt, 3)
    w_in = i_tot * float(np.dot(sim.model.packed.pt[pw.P_SHARE:pw.P_SHARE + 4], x[S.SPIN]))
    assert o["clutch_slip_speed"] == pytest.approx(x[S.I_ENGINE] - w_in, abs=1e-9)
    drv = aux[S.A_DRIVELINE:S.A_DRIVELINE + pw.N_DRV]
    assert o["half_shaft_torque"] == drv[pw.DRV_DRIVE_TORQUE:pw.DRV_DRIVE_TORQUE + 4].tolist()
    assert o["engine_torque"] == drv[pw.DRV_ENGINE_TORQUE] and o["clutch_locked"] is True
    for j, wh in enumerate(o["wheels"]):
        b = j * S.A_STRIDE
        side = sim.vehicle.corners[j].info[kin.INFO_SIDE]
        assert wh["camber_angle"] == side * aux[b + S.A_GAMMA]
        assert wh["wheel_travel"] == aux[b + S.A_WHEEL_Z] - sim.vehicle.corners[j].hp[kin.HP_WHEEL_CENTER, 2]
        assert wh["contact_point"] == aux[b + S.A_CONTACT:b + S.A_CONTACT + 3].tolist()
        assert (wh["beta"], wh["beta_rate"], wh["wheel_spin_rate"]) == (
            x[S.I_BETA + j], x[S.I_BETAD + j], x[S.I_SPIN + j])
        for key, a in offsets.items():
            assert wh[key] == aux[b + a], (j, key)
        assert wh["sliding"] is bool(aux[b + S.A_SLIDING] > 0.5) and wh["in_contact"] is True


#: outputs()' wheel keys read straight from an evaluation's auxiliary outputs (state.py A_*)
_FROM_AUX = {"vertical_load": "FZ", "longitudinal_force": "FX", "lateral_force": "FY", "slip_angle": "ALPHA",
             "longitudinal_slip": "KAPPA", "friction_utilisation": "UTIL", "steer_angle": "STEER",
             "spring_force": "SPRING", "damper_force": "DAMPER", "bump_stop_force": "STOP",
             "anti_roll_bar_force": "ARB", "actuator_length": "ACT_LEN", "drive_torque": "TDRIVE",
             "brake_torque": "TBRAKE", "aligning_moment": "MZ", "overturning_moment": "MX",
             "compliance_steer": "COMP_STEER", "compliance_camber": "COMP_CAMBER"}


def test_the_one_call_readout_gives_the_bits_of_the_evaluation_then_the_readout():
    """Simulator.readout() evaluates and reads out in one compiled call
    (core/readout.evaluate); with an evaluation's aux given it only reads out. Both give
    the same vector, bit for bit, over a run that throttles, brakes and steers; where the
    model cannot be evaluated the one call raises the ModelError the evaluation raises."""
    from vehicle_sim.core import state as S
    from vehicle_sim.core.model import ModelError

    sim = Simulator(os.path.join(VEHICLE_DIR, "paper_double_wishbone.yaml"))
    sim.reset(speed=25.0, gear=4)
    n = 0
    for k in range(120):
        sim.set_command(Command(throttle=0.5 if k < 60 else 0.0, brake=0.0 if k < 60 else 0.4, gear=4,
                                steering_wheel_angle=0.6 * math.sin(0.1 * k)))
        sim.step(10)
        one, two = sim.readout(), sim.readout(sim.aux())
        assert one == two, f"period {k}"
        n += len(one)
    assert n == 120 * len(one)
    sim.x[S.I_BETA] = 10.0                  # a linkage that cannot be assembled
    with pytest.raises(ModelError) as e1:
        sim.readout()
    with pytest.raises(ModelError) as e2:
        sim.aux()
    assert str(e1.value) == str(e2.value)

"""Sensor noise on: two lockstep runs with the same seed publish the same bytes; another
seed other bytes; the covariances in the messages are the configured variances; the
ground truth (/tf, tyre states) starts the same whatever noise is drawn (the driver then
reacts to the noisy odometry, so the runs part)."""

import pytest

from helpers_ros import STATE_TOPICS, full, scenario
from vehicle_sim.testing import RosTestEnv

NS = "/vehicle"
SCENARIO = scenario("paper_turn_double_wishbone")
NOISE = {"noise__imu__gyro_std": "[0.01,0.02,0.03]", "noise__imu__accel_bias_walk": "[0.05,0.05,0.05]",
         "noise__odom__pose_std": "[0.1,0.1,0.0,0.0,0.0,0.01]", "noise__wheel_speed_resolution": 0.5}


def run(domain_id, **params):
    with RosTestEnv(domain_id) as env:
        cols = {k: env.subscribe(full(NS, k), t, raw=True) for k, t in STATE_TOPICS.items()}
        # under load this process collects slower than the lockstep simulation publishes: a
        # reliable KEEP_LAST writer 50 deep once overwrote a tyre state before it was
        # delivered (two runs with one seed then differed by that message); lockstep's
        # automatic history is 10000 deep, more than the run's 101 messages per topic
        sim = env.sim(SCENARIO, mode="lockstep", duration=1.0, start_paused=True, **params)
        env.driver(SCENARIO)
        env.wait_for_publishers(*cols.values(), timeout=60)
        env.wait_for(lambda: env.node.count_subscribers(f"{NS}/odom") >= 2, 60, "the driver's odom subscription")
        env.call(f"{NS}/sim/resume")
        env.wait_for(lambda: sim.poll() is not None, 120, "the simulator to reach the duration", check_processes=False)
        assert sim.returncode == 0, sim.tail()
        # acknowledged is not yet taken by this process's callbacks: wait by stamp
        env.wait_for(lambda: all(c.last_stamp() >= 1.0 - 1e-9 for c in cols.values()), 30,
                     "the final state on every topic", check_processes=False)
        return {k: c.unique_data() for k, c in cols.items()}, {k: c.messages[-1] for k, c in cols.items()}


@pytest.mark.timeout(300)
def test_lockstep_runs_with_noise_are_byte_identical_for_one_seed(ros_isolation):
    runs = []
    for params in (dict(NOISE, noise__seed=7), dict(NOISE, noise__seed=7), dict(NOISE, noise__seed=8)):
        d = ros_isolation.allocate_ros_domain_id()
        try:
            runs.append(run(d, **params))
        finally:
            ros_isolation.release_ros_domain_id(d)
    (a, last), (b, _), (c, _) = runs
    assert a == b
    for k in ("imu", "odom", "joint_states"):
        assert a[k] != c[k], k
    # the ground truth at t = 0 does not depend on the noise drawn (another seed, other
    # noise: the same /tf and tyre states); after it the driver reacts to the noisy odometry
    assert a["/tf"][0] == c["/tf"][0] and a["tire_states"][0] == c["tire_states"][0]
    assert a["/tf"] != c["/tf"]
    imu, odom = last["imu"], last["odom"]
    assert list(imu.angular_velocity_covariance) == pytest.approx([1e-4, 0, 0, 0, 4e-4, 0, 0, 0, 9e-4])
    assert odom.pose.covariance[0] == pytest.approx(0.01) and odom.pose.covariance[35] == pytest.approx(1e-4)
    spin = last["joint_states"].velocity[:4]
    assert all(abs(v / 0.5 - round(v / 0.5)) < 1e-9 for v in spin)

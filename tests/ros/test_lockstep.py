"""Lockstep mode: two runs of the same scenario with the same controller produce
bit-identical message streams, and they equal the ROS-free run of the same driver
against the Simulator (the paper's driver, a lockstep smoke run)."""

import pytest

from helpers_ros import STATE_TOPICS, full, scenario
from vehicle_sim.testing import RosTestEnv, run_offline

NS = "/vehicle"
DURATION = 2.5
SCENARIO = scenario("paper_turn_double_wishbone")


def lockstep_run(domain_id):
    with RosTestEnv(domain_id) as env:
        topics = dict(STATE_TOPICS, command="vehicle_sim_msgs/msg/DriverCommand")
        cols = {k: env.subscribe(full(NS, k), t, raw=True) for k, t in topics.items()}
        # paused; the resume takes effect once the simulator's publishers have matched these
        # collectors and the driver (its odom subscription, its command publisher)
        # (lockstep's automatic writer history, 10000 deep, holds more than the run's
        # messages per topic: a collector slowed by a loaded machine loses none)
        sim = env.sim(SCENARIO, mode="lockstep", duration=DURATION, start_paused=True,
                      peers={"odom": 1, "command": 1})
        env.driver(SCENARIO)
        env.wait_for_publishers(*cols.values(), timeout=60)
        env.wait_for(lambda: env.node.count_subscribers(f"{NS}/odom") >= 2, 60, "the driver's odom subscription")
        env.call(f"{NS}/sim/resume")
        env.wait_for(lambda: sim.poll() is not None, 120, "the simulator to reach the duration",
                     check_processes=False)
        assert sim.returncode == 0, sim.tail()
        # the final state was acknowledged before the simulator exited; wait until this
        # process has taken it on every topic (and the driver's answer to it), by stamp
        states = [c for k, c in cols.items() if k != "command"]
        env.wait_for(lambda: all(c.last_stamp() >= DURATION - 1e-9 for c in states), 30,
                     "the final state on every topic", check_processes=False)
        env.wait_for(lambda: cols["command"].last_stamp() >= DURATION - 1e-9, 10,
                     "the driver's answer to the final state", check_processes=False)
        return {k: c.unique_data() for k, c in cols.items()}, {k: c.messages for k, c in cols.items()}


@pytest.mark.timeout(240)
def test_two_lockstep_runs_are_bit_identical_and_match_the_offline_run(ros_isolation):
    runs = []
    for _ in range(2):
        d = ros_isolation.allocate_ros_domain_id()
        try:
            runs.append(lockstep_run(d))
        finally:
            ros_isolation.release_ros_domain_id(d)
    (a, msgs), (b, _) = runs
    n = int(DURATION * 100) + 1
    assert len(a["odom"]) == n, f"{len(a['odom'])} odometry messages, expected {n}"
    assert len(a["command"]) == n                 # the driver answers the final state too
    for k in a:
        assert len(a[k]) == len(b[k]), f"{k}: {len(a[k])} vs {len(b[k])} messages"
        diff = [i for i, (x, y) in enumerate(zip(a[k], b[k])) if x != y]
        assert not diff, f"{k}: messages differ from index {diff[0]} ({len(diff)} differ)"

    # the same driver stepped against the Simulator directly gives the same numbers
    tr = run_offline(SCENARIO, duration=DURATION)
    odom = msgs["odom"]
    cmds = msgs["command"]
    assert len(tr.t) == n - 1 <= len(cmds)
    for i in range(len(tr.t)):
        p = odom[i].pose.pose.position
        assert (p.x, p.y) == (tr.x[i], tr.y[i]), f"period {i}: ROS ({p.x!r}, {p.y!r}) vs offline " \
                                                 f"({tr.x[i]!r}, {tr.y[i]!r})"
        assert cmds[i].steering_wheel_angle == tr.commands[i].steering_wheel_angle
        assert cmds[i].header.stamp == odom[i].header.stamp

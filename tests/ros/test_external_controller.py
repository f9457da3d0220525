"""The minimal external controller of docs/ros_api.md drives the simulator in lockstep
from another process (vsim sim + python docs/examples/minimal_controller.py)."""

import os
import sys

import pytest

from helpers_ros import REPO, scenario
from vehicle_sim.testing import RosTestEnv, expect_all, stamp_s


@pytest.mark.timeout(240)
def test_minimal_external_controller_in_lockstep(ros_domain_id):
    with RosTestEnv(ros_domain_id) as env:
        odom = env.subscribe("/vehicle/odom", "nav_msgs/msg/Odometry")
        cmd = env.subscribe("/vehicle/command", "vehicle_sim_msgs/msg/DriverCommand")
        sim = env.start("vsim", [sys.executable, "-m", "vehicle_sim.cli", "sim", scenario("step_steer"),
                                 "--mode", "lockstep", "--duration", "3", "-p", "initial.speed:=12.0",
                                 "-p", "initial.y:=0.5"])
        # lockstep waits for the controller: start it once this process's odometry
        # subscription is matched, or a loaded machine can run the 3 s before it is (this
        # collector once saw no message and no publisher)
        env.wait_for_publishers(odom, timeout=60)
        env.start("controller", [sys.executable, os.path.join(REPO, "docs", "examples", "minimal_controller.py")])
        env.wait_for(lambda: sim.poll() is not None, 90, "the simulation to reach 3 s", check_processes=False)
        assert sim.returncode == 0, sim.tail()
        # the final state was acknowledged before the simulator exited: wait until this
        # process has taken it (a loaded machine may need far more than a fixed spin)
        env.wait_for(lambda: odom.last_stamp() >= 3.0 - 1e-9, 30, "the final state", check_processes=False)
        assert odom.last_stamp() == pytest.approx(3.0)
        # every command answers the state of its period (the stamps match)
        stamps = {stamp_s(m) for m in odom.messages}
        expect_all(cmd.messages, lambda c: stamp_s(c) in stamps, "command stamps are state stamps",
                   show=lambda c: f"t={stamp_s(c):.3f}")
        last = odom.messages[-1]
        assert abs(last.pose.pose.position.y) < 0.5          # steered towards y = 0
        assert last.twist.twist.linear.x > 12.0              # accelerating towards 15 m/s

"""The minimal external controller of docs/ros_api.md drives the simulator in lockstep
from another process (vsim sim + python docs/examples/minimal_controller.py), or from the
simulator's own (vsim sim --component docs/examples/minimal_controller.py:Controller)."""

import os
import sys

import pytest

from helpers_ros import REPO, scenario
from vehicle_sim.testing import RosTestEnv, expect_all, stamp_s


CONTROLLER = os.path.join(REPO, "docs", "examples", "minimal_controller.py")


@pytest.mark.timeout(240)
@pytest.mark.parametrize("where", ["own_process", "composed"])
def test_minimal_external_controller_in_lockstep(ros_domain_id, where):
    with RosTestEnv(ros_domain_id) as env:
        odom = env.subscribe("/vehicle/odom", "nav_msgs/msg/Odometry")
        cmd = env.subscribe("/vehicle/command", "vehicle_sim_msgs/msg/DriverCommand")
        extra = ["--component", f"{CONTROLLER}:Controller"] if where == "composed" else []
        sim = env.start("vsim", [sys.executable, "-m", "vehicle_sim.cli", "sim", scenario("step_steer"),
                                 "--mode", "lockstep", "--duration", "3", "--paused", "-p", "initial.speed:=12.0",
                                 "-p", "initial.y:=0.5", *extra])
        if where == "own_process":
            env.start("controller", [sys.executable, CONTROLLER])
        # the 3 s run takes well under a second: it starts once this process's collectors
        # are matched with the simulator and the controller, or a loaded machine runs it
        # before they are (one collector once saw no message and no publisher, then the
        # other no command); a subscription the controller has not matched yet at t = 0
        # gets the period's state again (lockstep re-sends it while it waits)
        env.wait_for_publishers(odom, cmd, timeout=60)
        env.wait_for(lambda: env.node.count_subscribers("/vehicle/odom") >= 2, 60, "the controller's subscription")
        env.call("/vehicle/sim/resume", timeout=60)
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

"""The simulator with controllers in its process (vehicle_sim.ros.container): the command
line's groups, clear errors for a bad component, and a user's own rclpy node as a lockstep
controller on the simulator's executor. (That a composed run is the separate-process run
byte for byte: tests/ros/test_recording.py.)"""

import json
import subprocess
import sys
import textwrap

import pytest

from helpers_ros import scenario
from vehicle_sim.ros.container import ContainerError, split_args
from vehicle_sim.testing import RosTestEnv

NS = "/vehicle"


def test_the_command_line_splits_into_the_simulators_and_each_components_arguments():
    sim, comps = split_args(["--ros-args", "-p", "a:=1", "--component", "m:C", "--ros-args", "-p", "b:=2",
                             "--component", "n:D"])
    assert sim == ["--ros-args", "-p", "a:=1"]
    assert comps == [("m:C", ["--ros-args", "-p", "b:=2"]), ("n:D", [])]
    assert split_args([]) == ([], [])
    with pytest.raises(ContainerError, match="--component needs MODULE:CALLABLE"):
        split_args(["--component"])


def _container(env, *args):
    return subprocess.run([sys.executable, "-m", "vehicle_sim.ros.container", *args], capture_output=True,
                          text=True, timeout=120, env=env)


def test_a_component_that_cannot_be_loaded_or_configured_is_a_configuration_error(ros_env):
    r = _container(ros_env, "--component", "no_such_module:Node")
    assert r.returncode == 2
    assert "component 'no_such_module:Node': cannot import no_such_module" in r.stderr
    r = _container(ros_env, "--component", "driver_nodes.driver_node")
    assert r.returncode == 2 and "expected MODULE:CALLABLE" in r.stderr
    r = _container(ros_env, "--compnent", "driver_nodes.driver_node:DriverNode")
    assert r.returncode == 2
    assert "unexpected arguments ['--compnent', 'driver_nodes.driver_node:DriverNode'] for the simulator" in r.stderr
    sc = scenario("step_steer")
    r = _container(ros_env, "--ros-args", "-p", f"scenario:={sc}", "--component",
                   "driver_nodes.driver_node:DriverNode", "--ros-args", "-p", f"scenario:={sc}",
                   "-p", "contrl_rate:=50.0")
    assert r.returncode == 2, r.stderr
    assert "parameter 'contrl_rate' = 50.0" in r.stderr and "did you mean 'control_rate'" in r.stderr


#: a user's lockstep controller: an rclpy Node answering each state with a command stamped
#: with the state's stamp (constant throttle, straight ahead), on relative topic names (the
#: container's --namespace puts them in the simulator's)
USER_CONTROLLER = textwrap.dedent('''
    from nav_msgs.msg import Odometry
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from vehicle_sim_msgs.msg import DriverCommand


    class Constant(Node):
        def __init__(self, context=None, args=None):
            super().__init__("my_controller", context=context, cli_args=args)
            qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
            self.pub = self.create_publisher(DriverCommand, "command", qos)     # (in the namespace)
            self.create_subscription(Odometry, "odom", self.on_odom, qos)
            self.answered = set()

        def on_odom(self, m):
            t = (m.header.stamp.sec, m.header.stamp.nanosec)
            if t in self.answered:
                return
            self.answered.add(t)
            c = DriverCommand(throttle=0.2, gear=3)
            c.header.stamp = m.header.stamp
            self.pub.publish(c)
''')


@pytest.mark.timeout(180)
def test_a_users_rclpy_node_drives_the_simulator_in_lockstep_from_its_process(ros_domain_id, tmp_path):
    (tmp_path / "my_controller.py").write_text(USER_CONTROLLER)
    with RosTestEnv(ros_domain_id) as env:
        env.env["PYTHONPATH"] = f"{tmp_path}:{env.env.get('PYTHONPATH', '')}"
        odom = env.subscribe(f"{NS}/odom", "nav_msgs/msg/Odometry")
        sim = env.sim(None, mode="lockstep", duration=1.0, control_rate=100.0, publish_rate=100.0,
                      initial__speed=10.0, initial__gear=3, start_paused=True, peers={"odom": 1, "command": 1},
                      compose=[("my_controller:Constant", [])])
        env.call(f"{NS}/sim/resume", timeout=120)
        env.wait_for(lambda: sim.poll() is not None, 120, "the run's end", check_processes=False)
        assert sim.poll() == 0, sim.output()
        line = [ln for ln in sim.output().splitlines() if ln.startswith("vehicle_sim summary: ")][-1]
        s = json.loads(line.split(": ", 1)[1])
        assert s["sim_time"] == pytest.approx(1.0) and s["ticks"] == 100
        assert s["commands_received"] == 100 and s["commands_stale"] == 0 and s["lockstep_resends"] == 0, s
        assert "my_controller:Constant component on its executor" in sim.output()
        env.wait_for(lambda: len(odom) >= 101, 30, "the run's states")


@pytest.mark.parametrize("args,message", [
    (["step_steer", "--compose", "--on-driver-exit", "safe"], "with --compose the driver runs in the simulator's"),
    (["two_cars", "--compose"], "--compose is not supported for a fleet (two_cars)"),
    (["step_steer", "--compose", "--no-driver"], "--compose: --no-driver: nothing to run in the simulator's")])
def test_launch_refuses_compose_where_the_driver_must_be_a_process_of_its_own(ros_env, args, message):
    r = subprocess.run([sys.executable, "-m", "vehicle_sim.cli", "launch", *args], capture_output=True, text=True,
                       timeout=120, env=ros_env)
    assert r.returncode == 2 and message in r.stderr, r.stdout + r.stderr


#: a component whose callback fails at t = 0.5 s
FAILING_CONTROLLER = USER_CONTROLLER.replace("""        self.answered.add(t)""", """        self.answered.add(t)
        if t == (0, 500000000):
            raise RuntimeError("controller bug at 0.5 s")""")
assert FAILING_CONTROLLER != USER_CONTROLLER


@pytest.mark.timeout(180)
def test_an_exception_in_a_component_ends_the_run_with_the_summary_and_exit_1(ros_domain_id, tmp_path):
    (tmp_path / "my_controller.py").write_text(FAILING_CONTROLLER)
    with RosTestEnv(ros_domain_id) as env:
        env.env["PYTHONPATH"] = f"{tmp_path}:{env.env.get('PYTHONPATH', '')}"
        sim = env.sim(None, mode="lockstep", duration=2.0, initial__speed=10.0, initial__gear=3,
                      compose=[("my_controller:Constant", [])])
        env.wait_for(lambda: sim.poll() is not None, 120, "the run's end", check_processes=False)
        out = sim.output()
        assert sim.poll() == 1, out
        assert "RuntimeError: controller bug at 0.5 s" in out
        line = [ln for ln in out.splitlines() if ln.startswith("vehicle_sim summary: ")][-1]
        assert json.loads(line.split(": ", 1)[1])["sim_time"] == pytest.approx(0.5), line

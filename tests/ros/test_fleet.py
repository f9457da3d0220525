"""Two vehicles in one simulator (scenarios/two_cars.yaml), each with its own driver,
namespace and frame prefix, on one clock: launched twice in lockstep, every topic of both
cars is byte-identical; both advance together (the same stamps), one /clock; each car
is where its own driver takes it."""

import json
import signal
import sys
import tempfile

import pytest

from helpers_ros import scenario
from vehicle_sim.testing import RosTestEnv, stamp_ns

SCENARIO = scenario("two_cars")
CARS = ("car1", "car2")
_TMP = []


def env_tmp(env):
    d = tempfile.TemporaryDirectory(prefix="vsim-fleet-test-")
    _TMP.append(d)
    return d.name
TOPICS = {"odom": "nav_msgs/msg/Odometry", "tire_states": "vehicle_sim_msgs/msg/TireStates",
          "command": "vehicle_sim_msgs/msg/DriverCommand", "joint_states": "sensor_msgs/msg/JointState"}


END = 6.0                                          # scenarios/two_cars.yaml: duration


def summary_of(proc):
    line = [ln for ln in proc.output().splitlines() if "vehicle_sim summary: " in ln][-1]
    return json.loads(line.split("vehicle_sim summary: ", 1)[1])


def resume(env):
    """Call /sim/resume without waiting for the response: on a loaded machine the server
    may send it before it has discovered this client's response reader (Fast DDS then
    drops it), while the run itself has started; the run's end is what is waited for."""
    from std_srvs.srv import Trigger

    cli = env.node.create_client(Trigger, "/sim/resume")
    env.wait_for(cli.service_is_ready, 60, "the service /sim/resume")
    env.spin(0.5)                  # give discovery of the response path a moment
    cli.call_async(Trigger.Request())


def fleet_run(domain_id):
    """The fleet node and the two drivers started by hand (as vsim launch does), resumed
    once this test's subscriptions are matched with every publisher (so that nothing is
    missed at the start)."""
    from vehicle_sim.config import fleet

    with RosTestEnv(domain_id) as env:
        cols = {(c, k): env.subscribe(f"/{c}/{k}", t, raw=True) for c in CARS for k, t in TOPICS.items()}
        clock = env.subscribe("/clock", "rosgraph_msgs/msg/Clock", raw=True)
        tf = env.subscribe("/tf", "tf2_msgs/msg/TFMessage", raw=True)
        sim = env.start("fleet", [sys.executable, "-m", "vehicle_sim.ros.fleet_node", "--ros-args",
                                  "-p", f"scenario:={SCENARIO}", "-p", "start_paused:=true"])
        files = fleet.write_member_scenarios(fleet.load(SCENARIO), env_tmp(env))
        for c in CARS:
            env.driver(files[c], namespace=f"/{c}")
        env.wait_for_publishers(*cols.values(), clock, tf, timeout=60)
        env.wait_for_publishers(tf, count=2, timeout=60)
        for c in CARS:
            env.wait_for(lambda: env.node.count_subscribers(f"/{c}/odom") >= 2, 60, f"{c}'s driver")
        resume(env)
        env.wait_for(lambda: sim.poll() is not None, 240, "the fleet to reach the duration", check_processes=False)
        assert sim.returncode == 0, sim.tail(40)
        # the fleet exits once its readers acknowledged the last messages; wait until this
        # process has taken them (and the drivers' answers to the final state), by stamp:
        # its callbacks can be hundreds of messages behind the acknowledgements
        states = [c for (_, k), c in cols.items() if k != "command"] + [clock, tf]
        env.wait_for(lambda: all(c.last_stamp() >= END - 1e-9 for c in states), 30,
                     "the final state on every topic", check_processes=False)
        env.wait_for(lambda: all(c.last_stamp() >= END - 1e-9 for (_, k), c in cols.items() if k == "command"),
                     10, "the drivers' answers to the final state", check_processes=False)
        summary = summary_of(sim)
        return ({k: c.unique_data() for k, c in cols.items()}, clock.unique_data(), tf.unique_data(),
                {k: c.messages for k, c in cols.items()}, [m for m in tf.messages], summary)


@pytest.mark.timeout(600)
def test_a_two_vehicle_lockstep_scenario_is_byte_identical_on_rerun(ros_isolation):
    runs = []
    for _ in range(2):
        d = ros_isolation.allocate_ros_domain_id()
        try:
            runs.append(fleet_run(d))
        finally:
            ros_isolation.release_ros_domain_id(d)
    (a, clock_a, tf_a, msgs, tfs, summary), (b, clock_b, tf_b, _, _, _) = runs
    n = 601                                        # 6 s at 100 Hz, t = 0 included
    for key in a:
        assert a[key] == b[key], f"{key}: differs between the runs"
    assert clock_a == clock_b and tf_a == tf_b
    assert len(clock_a) == n                       # one /clock for the fleet
    for c in CARS:
        assert len(a[(c, "odom")]) == n
    stamps = {c: [stamp_ns(m) for m in msgs[(c, "odom")]] for c in CARS}
    assert stamps["car1"] == stamps["car2"]        # one clock: the same instants
    # frames: each car's own prefix
    assert {t.header.frame_id.split("/")[0] for m in tfs for t in m.transforms} == {"car1", "car2"}
    assert msgs[("car2", "odom")][0].header.frame_id == "car2/odom"
    # each is where its own driver takes it: car1 straight then turning left from y = 0 at
    # 22 m/s; car2 on its 50 m circle from y = 20 at 12 m/s
    o1, o2 = msgs[("car1", "odom")][-1], msgs[("car2", "odom")][-1]
    assert o1.pose.pose.position.x > 100 and abs(o2.twist.twist.linear.x - 12.0) < 0.5
    assert o2.pose.pose.position.y > 20.0 and o2.twist.twist.angular.z == pytest.approx(12.0 / 50.0, rel=0.1)
    assert set(summary["vehicles"]) == set(CARS)
    assert all(v["commands_received"] >= n - 1 and v["commands_rejected"] == 0 for v in summary["vehicles"].values())


@pytest.mark.timeout(300)
def test_vsim_launch_runs_a_scenario_with_several_vehicles_and_their_drivers(ros_domain_id):
    with RosTestEnv(ros_domain_id) as env:
        launch = env.launch(SCENARIO, "--progress", "0", "--duration", "2.0", wait_for_collectors=False)
        assert launch.wait(240) == 0, launch.tail(40)
        out = launch.output()
        assert "2 vehicles" in out and "all nodes connected: simulation running" in out
        summary = summary_of(launch)
        assert summary["sim_time"] == pytest.approx(2.0)
        assert {k: v["commands_received"] >= 199 for k, v in summary["vehicles"].items()} == \
            {"car1": True, "car2": True}


@pytest.mark.timeout(300)
def test_ctrl_c_stops_a_fleet_cleanly_with_its_summary(ros_domain_id):
    """SIGINT to vsim launch of a fleet (no duration): the fleet node stops at the next
    period with its context alive, prints its summary (stopped_by) and exits 0, as do the
    drivers."""
    with RosTestEnv(ros_domain_id) as env:
        clock = env.subscribe("/clock", "rosgraph_msgs/msg/Clock")
        launch = env.launch(SCENARIO, "--progress", "0", "--duration", "0", wait_for_collectors=False)
        env.wait_for(lambda: len(clock) and stamp_ns(clock.last()) >= 1_000_000_000, 240, "1 s of the run")
        launch.signal(signal.SIGINT)
        assert launch.wait(60) == 0, launch.tail(40)
        out = launch.output()
        assert "Traceback" not in out and "SIGKILL" not in out, out
        summary = summary_of(launch)
        assert summary["stopped_by"] == "SIGINT" and summary["sim_time"] >= 1.0, summary
        assert "vsim: done: sim exit code 0" in out

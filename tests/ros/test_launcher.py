"""vsim launch: runs a scenario to its duration and stops by itself; a dead driver does
not crash the simulator, the launcher names it and stops cleanly; SIGTERM is forwarded."""

import os
import re
import signal
import subprocess
import sys

import pytest

from helpers_ros import scenario
from vehicle_sim.testing import RosTestEnv, diagnostic_values

NS = "/vehicle"
STEP_STEER = scenario("step_steer")


def pid_of(proc, name, env):
    env.wait_for(lambda: re.search(rf"started {name} \(pid (\d+)\)", proc.output()), 30, f"{name} started")
    return int(re.search(rf"started {name} \(pid (\d+)\)", proc.output()).group(1))


@pytest.mark.timeout(120)
def test_launch_ends_by_itself_at_the_scenario_duration(ros_domain_id):
    with RosTestEnv(ros_domain_id) as env:
        odom = env.subscribe(f"{NS}/odom", "nav_msgs/msg/Odometry")
        launch = env.launch(STEP_STEER, "--duration", "1.5", "--no-record")
        code = launch.wait(90)
        out = launch.output()
        assert code == 0, out
        assert "all nodes connected: simulation running" in out
        assert "duration 1.5 s of simulation time reached" in out
        assert "vsim: done: sim exit code 0, driver exit code 0" in out
        env.wait_for(lambda: odom.last_stamp() >= 1.5 - 1e-9, 30, "the final state", check_processes=False)
        assert odom.last_stamp() == pytest.approx(1.5)


@pytest.mark.timeout(120)
def test_launch_reports_the_simulation_time_as_it_runs(ros_domain_id):
    with RosTestEnv(ros_domain_id) as env:
        launch = env.launch(STEP_STEER, "--mode", "realtime", "--duration", "4.0", "--progress", "1.0",
                            "--no-record")
        code = launch.wait(90)
        out = launch.output()
        assert code == 0, out
        lines = re.findall(r"simulation time ([\d.]+) of 4\.0 s, ([\d.]+) x real time", out)
        assert len(lines) >= 2, out
        times = [float(t) for t, _ in lines]
        assert times == sorted(times) and 0.0 < times[-1] <= 4.0
        # realtime mode does not run ahead of real time, but the launcher measures each
        # interval by when the /clock messages reach it: after a stall of either process
        # an interval can read more (two CPU hogs, 0.3 s intervals: 0.7, 1.3, 1.0, 1.0); over
        # 1 s intervals a 0.3 s stall moves it by 0.3. Keeping real time is a benchmark
        # figure (make bench), not this test's
        assert all(0.0 < float(r) < 2.0 for _, r in lines), lines


@pytest.mark.timeout(120)
def test_killed_driver_does_not_crash_the_simulator(ros_domain_id):
    with RosTestEnv(ros_domain_id) as env:
        diag = env.subscribe(f"{NS}/diagnostics", "diagnostic_msgs/msg/DiagnosticArray")
        odom = env.subscribe(f"{NS}/odom", "nav_msgs/msg/Odometry")
        cmd = env.subscribe(f"{NS}/command", "vehicle_sim_msgs/msg/DriverCommand")
        sim = env.sim(STEP_STEER, mode="realtime", duration=0.0, command_timeout=0.3, diagnostics_rate=10.0)
        drv = env.driver(STEP_STEER)
        env.wait_for(lambda: len(cmd) > 20, 60, "driver commands")
        drv.signal(signal.SIGKILL)
        drv.wait(10)
        start = len(diag)
        env.wait_for(lambda: any(diagnostic_values(m, "command")["watchdog_active"] == "true"
                                 for m in diag.messages[start:]), 10, "watchdog after the driver died")
        # still simulating and publishing: another 0.5 s of simulation time arrives (by stamp,
        # not a count over a wall-time window, which a stall of either process shortens)
        t = odom.last_stamp()
        env.wait_for(lambda: odom.last_stamp() >= t + 0.5, 30, "0.5 s more of simulation time")
        assert sim.poll() is None, sim.tail()
        assert sim.stop() == 0


@pytest.mark.timeout(120)
def test_launcher_reports_a_dead_driver_and_stops_cleanly(ros_domain_id):
    with RosTestEnv(ros_domain_id) as env:
        cmd = env.subscribe(f"{NS}/command", "vehicle_sim_msgs/msg/DriverCommand")
        launch = env.launch(STEP_STEER, "--mode", "realtime", "--duration", "60", "--no-record")
        env.wait_for(lambda: len(cmd) > 20, 60, "the driver to command the car")
        driver_pid = pid_of(launch, "driver", env)
        os.kill(driver_pid, signal.SIGKILL)
        code = launch.wait(30)
        out = launch.output()
        assert code == 1, out
        assert "vsim: node 'driver' died: exit code -9 (killed by SIGKILL); stopping the other nodes" in out
        assert "vsim: FAILED: node 'driver' exit code -9 (killed by SIGKILL)" in out
        assert "other nodes stopped: sim: exit code 0" in out
        assert '"mode": "realtime"' in out                 # the simulator's exit summary


@pytest.mark.timeout(120)
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_signals_are_forwarded_and_all_nodes_stop_cleanly(ros_domain_id, sig):
    with RosTestEnv(ros_domain_id) as env:
        cmd = env.subscribe(f"{NS}/command", "vehicle_sim_msgs/msg/DriverCommand")
        launch = env.launch(STEP_STEER, "--mode", "realtime", "--no-record")
        env.wait_for(lambda: len(cmd) > 5, 60, "the driver to command the car")
        sim_pid = pid_of(launch, "sim", env)
        launch.signal(sig)
        code = launch.wait(30)
        out = launch.output()
        assert code == 0, out
        assert f"vsim: {sig.name} received: stopping all nodes" in out
        assert "Traceback" not in out
        assert "vsim: done: sim exit code 0, driver exit code 0" in out
        with pytest.raises(ProcessLookupError):
            os.kill(sim_pid, 0)


@pytest.mark.timeout(180)
def test_a_signal_during_the_start_up_sequence_stops_every_node_cleanly(ros_domain_id):
    """SIGTERM to vsim launch as soon as it has started the simulator (which is still
    being built, the driver and the recorder perhaps not started yet): every node is
    stopped with it, nodes started after the signal included, without a SIGKILL or a
    traceback, and the launcher exits 0."""
    with RosTestEnv(ros_domain_id) as env:
        launch = env.launch(STEP_STEER, wait_for_collectors=False)
        env.wait_for(lambda: "started sim (pid" in launch.output(), 60, "the simulator's start")
        launch.signal(signal.SIGTERM)
        code = launch.wait(90)
        out = launch.output()
        assert code == 0, out
        assert "Traceback" not in out and "SIGKILL" not in out and "did not stop" not in out, out
        assert "vsim: SIGTERM received: stopping all nodes" in out


def test_launcher_rejects_a_bad_scenario(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("vehicle: paper_double_wishbone\nrates: {publish: 300}\n")
    r = subprocess.run([sys.executable, "-m", "vehicle_sim.cli", "launch", str(bad)], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 2
    assert f"{bad}: field 'rates.publish' = 300.0: must divide the physics rate" in r.stderr


#: lockstep runs ~10x real time and this test's collector lags it under load: the driver
#: was once killed at t = 7.4 s of an 8 s run (two CPU hogs), so lockstep gets room
DURATIONS = {"realtime": 8.0, "lockstep": 20.0}


@pytest.mark.timeout(240)
@pytest.mark.parametrize("mode", ["lockstep", "realtime"])
def test_on_driver_exit_safe_keeps_simulating_and_recording_on_the_safe_command(ros_domain_id, tmp_path, mode):
    """`--on-driver-exit safe`: after a SIGKILL of the driver the simulator and the recorder
    go on, the watchdog applies the safe command (recorded in the diagnostics), and the
    run ends at its duration with exit status 0 and the death reported."""
    from vehicle_sim.bag import BagReader

    DURATION = DURATIONS[mode]
    sc = tmp_path / "safe.yaml"
    sc.write_text(f"name: safe\nvehicle: paper_double_wishbone\ninitial: {{speed: 16.7, gear: 3}}\n"
                  f"driver: {{type: double_lane_change, speed: 16.7, gear: 3, offset: 3.5}}\n"
                  f"duration: {DURATION}\nmode: {mode}\ncommand_timeout: 0.3\n"
                  f"safe_command: {{throttle: 0.0, brake: 0.4, clutch: 1.0}}\n"
                  f"record: {{topics: [odom, command, diagnostics, /clock]}}\n")
    out_bag = tmp_path / "safe.mcap"
    with RosTestEnv(ros_domain_id) as env:
        odom = env.subscribe(f"{NS}/odom", "nav_msgs/msg/Odometry")
        launch = env.launch(sc, "--on-driver-exit", "safe", "--output", str(out_bag), "-p", "diagnostics_rate:=20.0")
        env.wait_for(lambda: odom.last_stamp() >= 1.0, 120, "1 s of simulation time")
        os.kill(pid_of(launch, "driver", env), signal.SIGKILL)
        code = launch.wait(120)
        out = launch.output()
        env.spin(0.2)
    assert code == 0, out
    assert ("vsim: node 'driver' died: exit code -9 (killed by SIGKILL); the simulation goes on with the safe "
            "command after command_timeout (--on-driver-exit safe)") in out
    assert f"duration {DURATION:g} s of simulation time reached" in out
    assert "the run went on without it on the safe command" in out
    if mode == "lockstep":      # the dead driver never acknowledges its odometry: 2 s, not 10
        assert "had not acknowledged the last messages within 2 s" in out, out
        assert "node 'driver' died during the run and never acknowledged" in out, out
    r = BagReader(out_bag)
    odom_t = r.columns(f"{NS}/odom")["stamp"] / 1e9
    cmd_t = r.columns(f"{NS}/command")["stamp"] / 1e9
    assert odom_t.max() == pytest.approx(DURATION), "the run did not reach its duration"
    t_kill = cmd_t.max()
    assert 0.9 <= t_kill < DURATION - 1.0, "the driver's commands should stop when it is killed"
    from rclpy.serialization import deserialize_message
    from diagnostic_msgs.msg import DiagnosticArray

    after = [(m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec, diagnostic_values(m, "command"))
             for m in map(lambda d: deserialize_message(d, DiagnosticArray), r.messages(f"{NS}/diagnostics")[1])]
    engaged = [t for t, d in after if d["watchdog_active"] == "true" and t > t_kill]
    assert engaged, "the recording does not show the watchdog engaged after the driver died"
    last = after[-1][1]
    assert (last["applied_throttle"], last["applied_brake"], last["applied_clutch"]) == ("0", "0.4", "1")


@pytest.mark.timeout(120)
def test_the_simulator_node_refuses_a_degenerate_vehicle_with_a_clear_error(ros_domain_id, tmp_path):
    """The issue's file (lower_rear equal to lower_front) used to run as NaN with
    model_errors 0 and exit 0: now the node exits 2 naming file, field, corner and why."""
    import yaml

    from vehicle_sim.config import vehicle as C

    d = C.reference_vehicle("paper_double_wishbone").raw
    d = yaml.safe_load(yaml.safe_dump(d))
    hp = d["front"]["suspension"]["hardpoints"]
    hp["lower_rear"] = list(hp["lower_front"])
    bad = tmp_path / "degenerate.yaml"
    bad.write_text(yaml.safe_dump(d))
    with RosTestEnv(ros_domain_id) as env:
        sim = env.sim(vehicle=str(bad), mode="realtime")
        code = sim.wait(90)
        out = sim.output()
    assert code == 2, out
    assert "Traceback" not in out
    assert (f"sim_node: configuration error: {bad}: field 'front.suspension.hardpoints.lower_rear' = "
            in out)
    assert "corner FL: the lower arm's hinge axis (lower_front to lower_rear) is 0 mm" in out

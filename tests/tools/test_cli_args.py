"""Command-line inputs refused with one clear line before anything runs: vsim's ROS
parameter overrides are NAME:=VALUE (a NAME=VALUE, the form `vsim test -p` takes,
reached rclpy as a traceback) naming a parameter the simulator declares (a misspelt one
was ignored, as ROS does), a fleet records per vehicle, the design report names a
file it cannot read."""
import pytest

from vehicle_sim.tools import cli


@pytest.mark.parametrize("argv, says", [
    (["sim", "-p", "publish_rate=200"], "vsim sim: -p 'publish_rate=200': expected NAME:=VALUE"),
    (["launch", "step_steer", "-p", ":=3"], "vsim launch: -p ':=3': expected NAME:=VALUE"),
    (["launch", "step_steer", "--driver-param", "gain"], "vsim launch: --driver-param 'gain': expected NAME:=VALUE"),
    (["launch", "step_steer", "--duration", "-1"], "vsim launch: --duration -1: must be >= 0"),
    (["sim", "--duration", "nan"], "vsim sim: --duration nan: must be >= 0"),
    (["sim", "-p", "publsh_rate:=200"],
     "vsim sim: -p 'publsh_rate:=200': the simulator has no parameter 'publsh_rate' (did you mean 'publish_rate'?)"),
    (["launch", "step_steer", "-p", "qwertz:=1"], "vsim launch: -p 'qwertz:=1': the simulator has no parameter"),
])
def test_a_bad_ros_override_or_duration_is_refused_before_any_node_starts(argv, says, capsys):
    assert cli.main(argv) == 2
    captured = capsys.readouterr()
    assert says in captured.err and "Traceback" not in captured.err
    assert "scenario" not in captured.out            # the launcher said nothing: nothing started


def test_a_recording_asked_of_a_fleet_launch_is_refused_before_any_node_starts(tmp_path, capsys):
    """Recording is per vehicle with several: an explicit --output was dropped silently."""
    out = tmp_path / "two.mcap"
    assert cli.main(["launch", "two_cars", "--duration", "1", "--output", str(out)]) == 2
    captured = capsys.readouterr()
    assert f"--output {out}: " in captured.err and "per vehicle" in captured.err
    assert "scenario" not in captured.out and not out.exists()


def test_the_design_report_names_an_unreadable_vehicle_file_without_a_traceback(tmp_path, capsys):
    from vehicle_sim.tools import design

    assert design.main([str(tmp_path / "none.yaml")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"design: {tmp_path / 'none.yaml'}: cannot read vehicle file") and "Traceback" not in err


def test_every_parameter_the_node_declares_is_known_to_the_check():
    """The check's list is what the node's configure() declares, name for name."""
    from vehicle_sim.ros import sim_params

    seen = []
    sim_params.configure(lambda name, default: (seen.append(name), default)[1], "/vehicle")
    assert set(seen) | {"use_sim_time"} == sim_params.declared_names()

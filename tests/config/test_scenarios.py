"""Scenario files: the shipped ones load; errors name the file, the field and the value."""

import os
import textwrap

import pytest

from vehicle_sim.config import scenario as S

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SHIPPED = sorted(f for f in os.listdir(os.path.join(REPO, "scenarios")) if f.endswith(".yaml"))
EXPECTED = {"paper_turn_double_wishbone.yaml", "paper_turn_macpherson.yaml", "step_steer.yaml",
            "sine_with_dwell.yaml", "double_lane_change.yaml", "standing_start.yaml",
            "straight_braking.yaml", "constant_radius.yaml"}


def test_expected_scenarios_are_shipped():
    assert EXPECTED <= set(SHIPPED)


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenario_loads_with_its_driver(name):
    from vehicle_sim.config import fleet

    path = os.path.join(REPO, "scenarios", name)
    # a scenario with several vehicles: each member is a single-vehicle scenario
    scenarios = [m.scenario for m in fleet.load(path).members] if fleet.is_fleet(path) else [S.load(path)]
    for sc in scenarios:
        assert os.path.isfile(sc.vehicle)
        assert sc.has_driver and sc.make_driver() is not None
        assert sc.duration and sc.duration > 0
        sc.terrain()


def test_shipped_name_resolution():
    assert S.load("step_steer").name == "step_steer"


def write(tmp_path, text, name="s.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return str(p)


# Every message has the one format "{file}: field '{path}' = {value!r}: {why}"
# (config/schema.py): the patterns below pin the file, the field, the value and the why.
@pytest.mark.parametrize("text, pattern", [
    ("initial: {speed: 3}\n", r"s\.yaml: field 'vehicle': missing required field$"),
    ("vehicle: nope\n", r"s\.yaml: field 'vehicle' = 'nope': no such vehicle file .*shipped vehicles: "
                        r"paper_double_wishbone, paper_macpherson\)$"),
    ("vehicle: paper_macpherson\nspeed: 3\n",
     r"s\.yaml: field 'speed' = 3: unknown field; allowed: command_max_age, command_timeout,"),
    ("vehicle: paper_macpherson\ninitial: {speed: -1}\n", r"s\.yaml: field 'initial\.speed' = -1: must be >= 0$"),
    ("vehicle: paper_macpherson\ninitial: {gear: 2.5}\n",
     r"s\.yaml: field 'initial\.gear' = 2\.5: expected an integer$"),
    ("vehicle: paper_macpherson\ninitial: {gear: 0, speed: {power_balance: {throttle: 0.9}}}\n",
     r"s\.yaml: field 'initial\.gear' = 0: the power balance needs a forward gear$"),
    ("vehicle: paper_macpherson\ninitial: {gear: 3, speed: {power_balance: {throttle: 1.5}}}\n",
     r"s\.yaml: field 'initial\.speed\.power_balance\.throttle' = 1\.5: must be <= 1$"),
    ("vehicle: paper_macpherson\ninitial: {gear: 3, speed: {power_balance: {}}}\n",
     r"s\.yaml: field 'initial\.speed\.power_balance\.throttle': missing required field$"),
    ("vehicle: paper_macpherson\ninitial: {gear: 3, speed: {balance: 0.9}}\n",
     r"s\.yaml: field 'initial\.speed\.balance' = 0\.9: unknown field \(did you mean 'power_balance'\?\); "
     r"allowed: power_balance$"),
    ("vehicle: paper_macpherson\nroad: {friction: 0.0}\ninitial: {gear: 3, speed: {power_balance: {throttle: 0.9}}}\n",
     r"s\.yaml: field 'initial\.speed\.power_balance' = \{'throttle': 0\.9\}: .*driven tyres cannot carry "
     r".* on friction 0"),
    ("vehicle: paper_macpherson\ninitial: {yaw: .nan}\n",
     r"s\.yaml: field 'initial\.yaw' = nan: expected a finite number$"),
    ("vehicle: paper_macpherson\nmode: turbo\n",
     r"s\.yaml: field 'mode' = 'turbo': expected one of realtime, fast, lockstep$"),
    ("vehicle: paper_macpherson\nrates: {physics: 1000, publish: 300}\n",
     r"s\.yaml: field 'rates\.publish' = 300\.0: must divide the physics rate 1000 Hz"),
    ("vehicle: paper_macpherson\nrates: {publsh: 100}\n",
     r"s\.yaml: field 'rates\.publsh' = 100: unknown field \(did you mean 'publish'\?\); "
     r"allowed: control, diagnostics, physics, publish$"),
    ("vehicle: paper_macpherson\nsafe_command: {brake: 2}\n",
     r"s\.yaml: field 'safe_command\.brake' = 2: must be <= 1$"),
    ("vehicle: paper_macpherson\nduration: 0\n", r"s\.yaml: field 'duration' = 0: must be > 0$"),
    ("vehicle: paper_macpherson\nduration: .nan\n",
     r"s\.yaml: field 'duration' = nan: expected a finite number$"),
    ("vehicle: paper_macpherson\nroad: {terrain: grid, file: missing.npz}\n",
     r"s\.yaml: field 'road\.file' = 'missing\.npz': no such height-grid file"),
    ("vehicle: paper_macpherson\nroad: {friction: -1}\n", r"s\.yaml: field 'road\.friction' = -1: must be >= 0$"),
    ("vehicle: paper_macpherson\nroad: {slope: [0.1]}\n",
     r"s\.yaml: field 'road\.slope' = \[0\.1\]: expected 2 items$"),
    ("vehicle: paper_macpherson\nroad: {friction_patches: [[0, 10, 5, 1, 0.3]]}\n",
     r"s\.yaml: field 'road\.friction_patches\[0\]' = \[0, 10, 5, 1, 0\.3\]: expected \[x0, x1, y0, y1, mu\] "
     r"with x0 < x1 and y0 < y1$"),
    ("vehicle: paper_macpherson\ndriver: {gain: 1}\n", r"s\.yaml: field 'driver\.type': missing required field"),
    ("vehicle: paper_macpherson\ndriver: {type: paper, gain: fast}\n",
     r"s\.yaml: field 'driver\.gain' = 'fast': expected a finite number$"),
    ("vehicle: paper_macpherson\ndriver: {type: paper, path: {segments: [{straight: 0}]}}\n",
     r"s\.yaml: field 'driver\.path\.segments\[0\]\.straight' = 0: must be > 0$"),
    ("vehicle: paper_macpherson\nrecord: {topics: [1, 2]}\n",
     r"s\.yaml: field 'record\.topics' = \[1, 2\]: expected a list of topic names"),
    ("vehicle: [\n", r"s\.yaml: not valid YAML"),
])
def test_errors_name_file_field_and_value(tmp_path, text, pattern):
    with pytest.raises(S.ScenarioError, match=pattern):
        S.load(write(tmp_path, text))


def test_missing_file_is_reported(tmp_path):
    with pytest.raises(S.ScenarioError, match="cannot read scenario file"):
        S.load(str(tmp_path / "none.yaml"))


def test_vehicle_path_relative_to_the_scenario_and_defaults(tmp_path):
    from vehicle_sim.config.vehicle import resolved_yaml_text

    src = os.path.join(S.VEHICLE_DIR, "paper_double_wishbone.yaml")
    (tmp_path / "cars").mkdir()
    dst = tmp_path / "cars" / "mine.yaml"
    dst.write_text(resolved_yaml_text(src))                  # self-contained: no base file beside it
    sc = S.load(write(tmp_path, "vehicle: cars/mine.yaml\ninitial: {yaw_deg: 90}\nrecord: [odom]\n"))
    assert sc.vehicle == str(dst)
    assert sc.initial.yaw == pytest.approx(1.5707963267948966)
    assert sc.record_topics == ["odom"]
    assert (sc.mode, sc.physics_rate, sc.publish_rate, sc.control_rate) == ("realtime", 1000.0, 100.0, 100.0)
    assert sc.safe_command == {"throttle": 0.0, "brake": 0.5, "clutch": 1.0, "gear": None,
                               "steering_wheel_angle": None}
    assert not sc.has_driver


def test_initial_speed_from_the_power_balance_depends_on_gear_and_road(tmp_path):
    def speed(gear, mu):
        sc = S.load(write(tmp_path, f"vehicle: paper_macpherson\nroad: {{friction: {mu}}}\n"
                                    f"initial: {{gear: {gear}, speed: {{power_balance: {{throttle: 0.9}}}}}}\n"))
        assert sc.initial.speed_from["gear"] == gear and sc.initial.speed_from["throttle"] == 0.9
        return sc.initial.speed
    assert speed(2, 1.2) < speed(3, 1.2) < speed(4, 1.2)
    assert speed(3, 0.6) < speed(3, 1.2)            # more slip on a slippery road: lower road speed


def test_vsim_check_reports_the_power_balance_and_fails_on_a_bad_file(tmp_path, capsys):
    from vehicle_sim.tools import cli
    bad = write(tmp_path, "vehicle: paper_macpherson\ninitial: {gear: 0, speed: {power_balance: {throttle: 0.9}}}\n")
    good = os.path.join(REPO, "scenarios", "paper_turn_macpherson.yaml")
    assert cli.main(["check", good]) == 0
    out = capsys.readouterr().out
    assert "from the power balance in gear 5 at throttle 0.9" in out
    assert cli.main(["check", good, bad]) == 2
    assert "FAIL" in capsys.readouterr().out


def test_a_load_without_the_power_balance_leaves_only_the_initial_speed_unsolved():
    """The driver node loads its scenario without solving the power balance (it never uses
    the initial speed): everything else is the same, and the speed is NaN, not a number
    that could pass for a solved one."""
    import math

    full = S.load("paper_turn_double_wishbone")
    lean = S.load("paper_turn_double_wishbone", solve_power_balance=False)
    assert math.isfinite(full.initial.speed) and full.initial.speed > 50.0
    assert math.isnan(lean.initial.speed) and lean.initial.speed_from == {"throttle": 0.9, "gear": 5,
                                                                          "solved": False}
    for sc in (full, lean):
        sc.initial.speed, sc.initial.speed_from = None, None
    assert lean.initial == full.initial and lean.driver == full.driver
    assert (lean.control_rate, lean.namespace, lean.duration) == (full.control_rate, full.namespace, full.duration)
    assert type(lean.make_driver()) is type(full.make_driver())
    # the request is still checked: a power balance needs a forward gear either way
    with pytest.raises(S.ScenarioError, match=r"initial\.gear.*forward gear"):
        S.from_dict({"vehicle": "paper_macpherson", "initial": {"gear": 0, "speed": {"power_balance": {"throttle": 0.9}}}},
                    solve_power_balance=False)

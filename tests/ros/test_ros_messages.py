"""The custom interfaces exist with the documented fields, types and constants."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

CORNER_CONSTANTS = {"FL": 0, "FR": 1, "RL": 2, "RR": 3}

EXPECTED_FIELDS = {
    "DriverCommand": {
        "header": "std_msgs/Header",
        "throttle": "double",
        "brake": "double",
        "clutch": "double",
        "gear": "int8",
        "steering_wheel_angle": "double",
    },
    "TireState": {
        "vertical_load": "double",
        "longitudinal_force": "double",
        "lateral_force": "double",
        "slip_angle": "double",
        "longitudinal_slip": "double",
        "sliding": "boolean",
        "friction_utilisation": "double",
        "contact_point": "geometry_msgs/Point",
        "wheel_spin_rate": "double",
        "camber_angle": "double",
        "steer_angle": "double",
        "in_contact": "boolean",
        "aligning_moment": "double",
        "overturning_moment": "double",
    },
    "TireStates": {
        "header": "std_msgs/Header",
        "corners": "vehicle_sim_msgs/TireState[4]",
    },
    "SuspensionCorner": {
        "beta": "double",
        "beta_rate": "double",
        "wheel_travel": "double",
        "spring_force": "double",
        "damper_force": "double",
        "bump_stop_force": "double",
        "anti_roll_bar_force": "double",
        "actuator_length": "double",
        "compliance_steer": "double",
        "compliance_camber": "double",
    },
    "SuspensionState": {
        "header": "std_msgs/Header",
        "corners": "vehicle_sim_msgs/SuspensionCorner[4]",
    },
    "PowertrainState": {
        "header": "std_msgs/Header",
        "engine_speed": "double",
        "engine_torque": "double",
        "gear": "int8",
        "clutch_engagement": "double",
        "clutch_slip_speed": "double",
        "clutch_locked": "boolean",
        "half_shaft_torque": "double[4]",
        "throttle": "double",
    },
    "SteeringState": {
        "header": "std_msgs/Header",
        "steering_wheel_angle": "double",
        "steering_wheel_rate": "double",
        "steering_wheel_torque": "double",
        "column_torque": "double",
        "rack_travel": "double",
        "rack_rate": "double",
        "rack_force": "double",
        "assist_force": "double",
    },
    "DrivingTask": {
        "header": "std_msgs/Header",
        "run": "uint32",
        "path": "nav_msgs/Path",
        "target_speed": "double",
        "pedals_released": "boolean",
        "gear": "int8",
    },
}


def message_class(name):
    import vehicle_sim_msgs.msg

    return getattr(vehicle_sim_msgs.msg, name)


@pytest.mark.parametrize("name", sorted(EXPECTED_FIELDS))
def test_message_has_exactly_the_documented_fields_in_order(name):
    fields = message_class(name).get_fields_and_field_types()
    assert list(fields.items()) == list(EXPECTED_FIELDS[name].items())


def test_gear_constants_name_reverse_and_neutral():
    for cls in (message_class("DriverCommand"), message_class("PowertrainState")):
        assert cls.GEAR_REVERSE == -1
        assert cls.GEAR_NEUTRAL == 0


@pytest.mark.parametrize("name", ["TireStates", "SuspensionState", "PowertrainState"])
def test_corner_index_constants_are_fl_fr_rl_rr(name):
    cls = message_class(name)
    assert {c: getattr(cls, c) for c in CORNER_CONSTANTS} == CORNER_CONSTANTS


@pytest.mark.parametrize("name", ["TireStates", "SuspensionState"])
def test_per_corner_messages_hold_exactly_four_corners(name):
    assert len(message_class(name)().corners) == 4


def test_half_shaft_torque_has_one_entry_per_corner():
    assert len(message_class("PowertrainState")().half_shaft_torque) == 4


FIELD_LINE = re.compile(r"^(?P<type>[A-Za-z][\w/]*(\[\d*\])?)\s+(?P<name>[a-z]\w*)\s*(#.*)?$")


@pytest.mark.parametrize("path", sorted((ROOT / "msgs" / "msg").glob("*.msg")), ids=lambda p: p.name)
def test_every_field_is_documented_by_a_comment(path):
    """Each field declaration has a comment (unit, frame, sign) on the line before it."""
    lines = path.read_text().splitlines()
    undocumented = []
    for i, line in enumerate(lines):
        m = FIELD_LINE.match(line.strip())
        if not m or "=" in line.split("#")[0]:
            continue  # not a field (comment, blank, constant)
        before = lines[i - 1].strip() if i else ""
        if not (before.startswith("#") or "#" in line):
            undocumented.append(m["name"])
    assert undocumented == []


def test_installed_definitions_match_the_sources():
    from ament_index_python.packages import get_package_share_directory

    share = Path(get_package_share_directory("vehicle_sim_msgs")) / "msg"
    for src in (ROOT / "msgs" / "msg").glob("*.msg"):
        assert (share / src.name).read_text() == src.read_text(), src.name

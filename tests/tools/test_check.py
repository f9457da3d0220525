"""``vsim check``: every file is validated by the loaders the simulator uses (scenario,
its vehicle with the linkage geometry, road, driver, initial state), so a broken vehicle
is a one-line FAIL naming file, field and value -- exit status 2, no traceback."""
import copy
import subprocess
import sys

import pytest
import yaml

from vehicle_sim.config import vehicle as C
from vehicle_sim.tools import check

BROKEN = {   # the broken vehicle files: name -> (mutation, field named in the error)
    "degenerate_hinge": (lambda d: _hp(d).__setitem__("lower_rear", list(_hp(d)["lower_front"])),
                         "front.suspension.hardpoints.lower_rear"),
    "missing_field": (lambda d: d["chassis"].pop("mass"), "chassis.mass"),
    "negative_mass": (lambda d: d["chassis"].__setitem__("mass", -5.0), "chassis.mass"),
    "string_for_a_number": (lambda d: d["front"]["tire"].__setitem__("vertical_stiffness", "2.0e5"),
                            "front.tire.vertical_stiffness"),
    "unknown_key": (lambda d: d["rear"].__setitem__("wheelbase", 2.0), "rear.wheelbase"),
    "unsolvable_hardpoints": (lambda d: _hp(d).__setitem__("tie_rod_outer", [-0.15, 0.66, 0.5]),
                              "front.suspension.hardpoints.tie_rod_outer"),
    "nan_mass": (lambda d: d["chassis"].__setitem__("mass", float("nan")), "chassis.mass"),
}


def _hp(d):
    return d["front"]["suspension"]["hardpoints"]


@pytest.fixture(scope="module")
def broken(tmp_path_factory):
    """{name: (vehicle file, scenario file naming it)}."""
    root = tmp_path_factory.mktemp("broken")
    base = C.reference_vehicle("paper_double_wishbone").raw
    out = {}
    for name, (mutate, _) in BROKEN.items():
        d = copy.deepcopy(base)
        mutate(d)
        v = root / f"{name}.yaml"
        v.write_text(yaml.safe_dump(d, sort_keys=False))
        sc = root / f"scenario_{name}.yaml"
        sc.write_text(yaml.safe_dump({"vehicle": str(v), "duration": 1.0, "mode": "lockstep"}))
        out[name] = (v, sc)
    return out


def _vsim_check(*files):
    r = subprocess.run([sys.executable, "-m", "vehicle_sim.tools.cli", "check", *map(str, files)],
                       capture_output=True, text=True, timeout=300)
    return r.returncode, r.stdout, r.stderr


def test_vsim_check_fails_every_broken_vehicle_and_every_scenario_using_one(broken):
    files = [f for pair in broken.values() for f in pair]
    code, out, err = _vsim_check(*files)
    assert code == 2
    assert "Traceback" not in out + err and err == ""
    lines = out.splitlines()
    assert len(lines) == len(files) and all(line.startswith("FAIL ") for line in lines)
    for (name, (v, sc)), line_v, line_sc in zip(broken.items(), lines[::2], lines[1::2]):
        field = BROKEN[name][1]
        assert line_v.startswith(f"FAIL {v}: field '{field}'")
        assert line_sc.startswith(f"FAIL {sc}: field 'vehicle' = '{v}': invalid vehicle: {v}: field '{field}'")


def test_vsim_check_passes_the_shipped_files_and_says_what_it_checked():
    from vehicle_sim.config import scenario as S
    from vehicle_sim.config.drive import DEFAULT_TIR

    files = [f"{S.VEHICLE_DIR}/{n}.yaml" for n in C.shipped_vehicles()] + [DEFAULT_TIR, "step_steer"]
    code, out, err = _vsim_check(*files)
    assert code == 0, out + err
    oks = [line for line in out.splitlines() if line.startswith("ok ")]
    assert len(oks) == len(files)
    assert "vehicle paper_macpherson" in out and "steering-wheel lock +-8.000 rad" in out
    assert "MF parameters" in out and "step_steer, vehicle paper_double_wishbone.yaml" in out


def test_file_kinds_are_told_apart_by_suffix_and_fields(broken, tmp_path):
    v, sc = broken["negative_mass"]
    assert (check.kind_of(v), check.kind_of(sc)) == ("vehicle", "scenario")
    assert check.kind_of(tmp_path / "t.tir") == "tire" and check.kind_of(tmp_path / "h.npz") == "grid"


def test_a_missing_file_is_a_fail_line_not_a_traceback(tmp_path):
    code, out, err = _vsim_check(tmp_path / "nothing.tir", tmp_path / "nothing.yaml")
    assert code == 2 and "Traceback" not in out + err
    assert [line[:4] for line in out.splitlines()] == ["FAIL", "FAIL"]


def test_a_tyre_file_with_a_value_out_of_range_fails_naming_the_file_and_the_value(tmp_path):
    from vehicle_sim.config.drive import DEFAULT_TIR

    text = open(DEFAULT_TIR).read()
    bad = tmp_path / "bad.tir"
    lines = [("FNOMIN = -4000" if line.split("=")[0].strip() == "FNOMIN" else line) for line in text.splitlines()]
    assert lines != text.splitlines()
    bad.write_text("\n".join(lines) + "\n")
    code, out, err = _vsim_check(bad)
    assert code == 2 and "Traceback" not in out + err
    assert out.startswith(f"FAIL {bad}: FNOMIN must be > 0, got -4000.0")

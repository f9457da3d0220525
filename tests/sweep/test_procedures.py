"""Procedures plug in as metrics of a scenario sweep and as a sweep's base, by
file.py:function and by their name in vehicle_sim.proving."""
import os

import pyarrow.parquet as pq
import pytest
import yaml

from vehicle_sim.sweep import spec as S
from vehicle_sim.sweep.cli import main, prepare

PROC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "procedures_for_tests.py")


def test_a_procedure_metric_sees_each_variant_vehicle_including_another_car(tmp_path):
    raw = {"base": {"scenario": "step_steer", "duration": 0.2}, "design": {"method": "grid"},
           "parameters": {"scenario.vehicle": ["paper_double_wishbone", "paper_macpherson"],
                          "vehicle.chassis.mass": [800.0, 900.0]},
           "metrics": {"mass": {"procedure": f"{PROC}:static_axle_load", "value": "total_mass"},
                       "weight": {"procedure": f"{PROC}:static_axle_load", "params": {"gravity_scale": 2.0},
                                  "value": "weight"},
                       "front_kind": {"procedure": f"{PROC}:static_axle_load", "value": "front_kind"},
                       "final_speed": {"channel": "speed", "stat": "final"}}}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(raw))
    assert main([str(tmp_path / "s.yaml"), "--workers", "0", "--out", str(tmp_path / "out"), "--quiet"]) == 0
    rows = pq.read_table(tmp_path / "out" / "runs.parquet").to_pylist()
    assert [r["status"] for r in rows] == ["ok"] * 4
    by = {(r["scenario.vehicle"], r["vehicle.chassis.mass"]): r for r in rows}
    for car in ("paper_double_wishbone", "paper_macpherson"):
        assert by[car, 900.0]["mass"] - by[car, 800.0]["mass"] == pytest.approx(100.0, abs=1e-9)
        assert by[car, 900.0]["weight"] == pytest.approx(2.0 * 9.81 * by[car, 900.0]["mass"])
    # each run's procedure saw its own car
    assert [by["paper_double_wishbone", m]["front_kind"] for m in (800.0, 900.0)] == [0.0, 0.0]
    assert [by["paper_macpherson", m]["front_kind"] for m in (800.0, 900.0)] == [1.0, 1.0]


def test_a_procedure_base_is_called_with_the_variant_vehicle_and_params(tmp_path):
    raw = {"base": {"procedure": f"{PROC}:static_axle_load", "vehicle": "paper_double_wishbone"},
           "design": {"method": "zip"},
           "parameters": {"params.gravity_scale": [1.0, 0.5], "vehicle.front.x": [1.176, 1.3]},
           "metrics": {"L": {"value": "wheelbase"}, "W": {"value": "weight"}}}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(raw))
    assert main([str(tmp_path / "s.yaml"), "--workers", "0", "--out", str(tmp_path / "out"), "--quiet"]) == 0
    rows = pq.read_table(tmp_path / "out" / "runs.parquet").to_pylist()
    assert rows[0]["L"] == pytest.approx(1.176 + 1.274) and rows[1]["L"] == pytest.approx(1.3 + 1.274)
    assert rows[1]["W"] == pytest.approx(0.5 * rows[0]["W"])


def test_a_proving_ground_procedure_named_as_the_base_runs_on_each_variant(tmp_path):
    """By name, as docs/sweeps.md shows (it once returned the registry's (callable,
    description) pair, and every run failed); the K&C rig's compliance follows the
    varied coefficient."""
    raw = {"base": {"procedure": "kc", "vehicle": "paper_double_wishbone",
                    "params": {"travel": 0.01, "roll_deg": 0.5, "swa_max_deg": 20.0}},
           "design": {"method": "grid"},
           "parameters": {"vehicle.front.compliance.toe_per_lateral_force": [-0.3, -0.1]},
           "metrics": {"toe_fl": {"value": "compliance_steer_lateral_FL"},
                       "toe_fr": {"value": "compliance_steer_lateral_FR"}}}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(raw))
    assert main([str(tmp_path / "s.yaml"), "--workers", "0", "--out", str(tmp_path / "out"), "--quiet"]) == 0
    rows = pq.read_table(tmp_path / "out" / "runs.parquet").to_pylist()
    assert [r["status"] for r in rows] == ["ok", "ok"]
    for r in rows:
        k = r["vehicle.front.compliance.toe_per_lateral_force"]
        assert r["toe_fl"] == pytest.approx(k, abs=1e-9) and r["toe_fr"] == pytest.approx(k, abs=1e-9)


def test_an_unknown_procedure_is_a_sweep_file_error_before_any_run(tmp_path):
    raw = {"base": {"scenario": "step_steer", "duration": 0.2}, "parameters": {"driver.amplitude": [0.1]},
           "metrics": {"k": {"procedure": f"{PROC}:no_such_thing", "value": "x"}}}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(raw))
    with pytest.raises(S.SweepError, match="has no 'no_such_thing'"):
        prepare(str(tmp_path / "s.yaml"))

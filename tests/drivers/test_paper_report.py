"""vehicle_sim.paper turns two recordings of the paper's turn into figures and a report
(the shipped example recordings, made through the ROS graph by
``python -m vehicle_sim.recorder --make-examples``), and the paper's result holds in
them: a_y = v^2/R in the steady turn, no limit cycle, the two cars alike."""
import os

import numpy as np

from vehicle_sim import paper

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
SCENARIOS = ["paper_turn_double_wishbone", "paper_turn_macpherson"]


def test_figures_and_report_from_the_example_recordings(tmp_path):
    bags = [os.path.join(REPO, "bags", f"{s}.mcap") for s in SCENARIOS]
    written, rows, cmp = paper.analyse(bags, SCENARIOS, str(tmp_path))
    names = sorted(os.path.basename(p) for p in written)
    assert names == ["fig2_steering.png", "fig3_sliding_utilisation.png", "fig4_lateral_acceleration.png",
                     "report.md"]
    for p in written:
        assert os.path.getsize(p) > 1000
    for r in rows:
        assert np.isfinite([r["speed"], r["ay"], r["v2r"], r["steer"]]).all()
        assert abs(r["ay"] / r["v2r"] - 1.0) < 0.02       # steady turn: a_y = v^2 / R
        assert r["p2p"] < 0.05                             # deg: the driver settles, no limit cycle
        assert r["settle"] < 10.0                          # s after the arc entry
        assert r["exit_steer"] < 0.05                      # deg: straight ahead again after the exit
    assert cmp["ay_diff"] < 0.05                           # the two cars turn alike ...
    assert abs(cmp["steer_diff_rel"]) < 0.03               # ... and steer alike (measured 0.7 %)
    assert cmp["rms"] < 0.5                                # deg, over the whole run (measured 0.12)
    text = open(os.path.join(tmp_path, "report.md")).read()
    assert "power balance" in text and "150 m-radius" in text and "the same for both cars" in text


def test_steady_speed_reports_the_scenarios_power_balance():
    b = paper.steady_speed(os.path.join(REPO, "scenarios", "paper_turn_macpherson.yaml"))
    assert b["gear"] == 3 and b["throttle"] == 0.9 and b["rev_limited"]
    assert 25.0 < b["speed"] < b["limit_speed"]

"""The benchmark's output: its JSON line carries every figure the issue asks for.

No timing is asserted (figures depend on the machine and its load); what is
checked is that each figure is there, finite and consistent with the others.
"""
import json
import math
import pathlib
import sys

import pytest

from vehicle_sim.config.vehicle import reference_vehicle
from vehicle_sim.core.model import VehicleModel
from vehicle_sim.tools import bench, bench_profile


def _compliant_car():
    """The MacPherson car with a compliant steering column and compliance steer and camber
    (tests/core/steering_helpers.py): the rack is a coordinate, every piece has work."""
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "core"))
    from steering_helpers import COLUMN, COMPLIANCE_FRONT, COMPLIANCE_REAR, RACK, configured
    return configured(column=COLUMN, rack=RACK, front=COMPLIANCE_FRONT, rear=COMPLIANCE_REAR)


@pytest.mark.parametrize("car", ["paper_macpherson", "compliant"])
def test_profile_breakdown_names_every_piece_and_sums_to_the_whole(car):
    v = _compliant_car() if car == "compliant" else reference_vehicle(car)
    m = VehicleModel(v)
    x, u = bench_profile.state_after(m, 0.05)
    prof = bench_profile.profile(m, x, u, reps=20, blocks=2)
    assert set(prof["breakdown"]) == set(bench_profile.PIECES)
    assert prof["us_per_eval"] > 0.0
    for k, v in prof["breakdown"].items():
        assert math.isfinite(v), k
        # rest and bias_terms (the call with velocity terms less the one without) are
        # differences of two timings: on a loaded machine they can come out negative
        # (bias_terms once did, -0.87 us, under two CPU hogs); the others are timings
        if k not in ("rest", "bias_terms"):
            assert v > 0.0, k
    assert math.isclose(sum(prof["breakdown"].values()), prof["us_per_eval"], rel_tol=1e-9)
    assert set(prof["rest_detail"]) == set(bench_profile.REST_PIECES)
    assert math.isclose(sum(prof["rest_detail"].values()), prof["breakdown"]["rest"], rel_tol=1e-9,
                        abs_tol=1e-9)
    for k, v in prof["rest_detail"].items():
        assert math.isfinite(v), k
        if k != "other":
            assert v > 0.0, k


def test_bench_json_line_holds_the_real_time_factors_and_the_breakdown(capsys):
    bench.main(["--seconds", "0.05", "--repeat", "1", "--no-peer", "--no-ros",
                "--profile-reps", "10"])
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    for key in bench.CARS:
        assert out[f"rtf_{key}"] > 0.0
        assert out[f"cpu_rtf_{key}"] > 0.0
        assert out["us_per_eval"][key] > 0.0
        assert set(out["breakdown_us"][key]) == set(bench_profile.PIECES)
        assert set(out["rest_detail_us"][key]) == set(bench_profile.REST_PIECES)
    assert len(out["loadavg"]) == 3


def test_stall_episodes_are_runs_of_late_deadlines():
    from vehicle_sim.tools.bench_nodes import episodes

    assert episodes([]) == 0
    assert episodes([False, True, True, True, False, False, True, False, True]) == 3
    assert episodes([True, False, True, True]) == 2      # a run at the start counts


@pytest.mark.parametrize("a,t_a,b,t_b", [(10, 30000, 5, 30000), (3, 60000, 12, 30000), (29, 30000, 17, 30000)])
def test_stall_ratio_interval_is_the_exact_binomial_one(a, t_a, b, t_b):
    """The interval of bench_nodes.rate_ratio against an independent construction: the
    Clopper-Pearson bounds on p found as roots of the binomial tail probabilities."""
    from scipy.optimize import brentq
    from scipy.stats import binom
    from vehicle_sim.tools.bench_nodes import rate_ratio

    n = a + b
    p_lo = brentq(lambda p: binom.sf(a - 1, n, p) - 0.025, 1e-12, 1 - 1e-12)     # P(X >= a) = 2.5 %
    p_hi = brentq(lambda p: binom.cdf(a, n, p) - 0.025, 1e-12, 1 - 1e-12)        # P(X <= a) = 2.5 %
    ratio, lo, hi = rate_ratio(a, t_a, b, t_b)
    assert ratio == pytest.approx((a / t_a) / (b / t_b), rel=1e-12)
    assert lo == pytest.approx(p_lo / (1 - p_lo) * t_b / t_a, rel=1e-7)
    assert hi == pytest.approx(p_hi / (1 - p_hi) * t_b / t_a, rel=1e-7)
    assert lo < ratio < hi


def test_stall_ratio_interval_edges():
    from vehicle_sim.tools.bench_nodes import rate_ratio

    ratio, lo, hi = rate_ratio(0, 30000, 4, 30000)
    assert ratio == 0.0 and lo == 0.0 and 0.5 < hi < 5.0
    ratio, lo, hi = rate_ratio(3, 30000, 0, 30000)        # no bare-loop stall: no upper bound
    assert ratio == 3.0 and hi is None and 0.0 < lo < 3.0
    _, lo, hi = rate_ratio(8, 30000, 8, 30000)            # equal counts: symmetric on a log scale
    assert lo * hi == pytest.approx(1.0, rel=1e-9)

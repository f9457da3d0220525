"""Fixed-step integrators against SciPy's adaptive reference."""
import numpy as np
import pytest

from helpers import CARS, equilibrium, vehicle
from vehicle_sim.core import state as S
from vehicle_sim.core.model import VehicleModel


def _transient_start(name):
    """Moving at 15 m/s, 8 mm below equilibrium, with roll, pitch and yaw rates
    and suspension rates: a 2 s transient with every state active and the
    tyres in contact throughout (smooth right-hand side)."""
    x = equilibrium(name).copy()
    x[S.I_POS + 2] -= 0.008
    x[S.VEL] = [15.0, 0.3, 0.0]
    x[S.OMEGA] = [0.15, -0.1, 0.2]
    x[S.BETAD] = [0.2, -0.1, 0.05, 0.1]
    return x


@pytest.mark.parametrize("name", CARS)
def test_rk4_at_1ms_agrees_with_solve_ivp_within_1e_4_relative_on_every_state(name):
    m = VehicleModel(vehicle(name))
    x0 = _transient_start(name)
    u = m.zero_input()
    u[S.U_STEER] = 0.5
    ref = m.solve_ivp(x0, u, 2.0, rtol=1e-10, atol=1e-12)
    assert ref.success
    x_ref = ref.y[:, -1]
    x = m.step(x0.copy(), u, 1e-3, 2000, "rk4")
    # quaternion sign is arbitrary only up to the double cover; both start equal
    err = np.abs(x - x_ref)
    scale = np.abs(x_ref)
    near_zero = scale < 1e-2
    rel = np.where(near_zero, 0.0, err / np.where(near_zero, 1.0, scale))
    print(f"{name}: max relative {rel.max():.2e}, max absolute (near-zero states) "
          f"{err[near_zero].max() if near_zero.any() else 0:.2e}, solve_ivp evaluations {ref.nfev}")
    assert rel.max() < 1e-4
    assert np.all(err[near_zero] < 1e-6)
    # the run moved: these are not trivially equal states
    assert np.abs(x - x0).max() > 1.0


@pytest.mark.parametrize("method,order", [("euler", 1), ("semi_implicit_euler", 1), ("rk4", 4)])
def test_integrators_converge_at_their_order(method, order):
    name = CARS[0]
    m = VehicleModel(vehicle(name))
    x0 = _transient_start(name)
    u = m.zero_input()
    t_end = 0.2
    ref = m.solve_ivp(x0, u, t_end, rtol=1e-11, atol=1e-13).y[:, -1]
    errs = []
    for dt in (2e-4, 1e-4) if order == 1 else (4e-3, 2e-3):
        x = m.step(x0.copy(), u, dt, int(round(t_end / dt)), method)
        errs.append(np.abs(x[S.BETAD] - ref[S.BETAD]).max())
    ratio = errs[0] / errs[1]
    print(f"{method}: error ratio on halving dt {ratio:.2f} (expected {2 ** order})")
    assert 0.7 * 2 ** order < ratio < 1.4 * 2 ** order


def test_the_integrator_study_reproduces_the_compiled_rk4():
    """tests/core/integrator_study.py drives the stages from Python with the compiled loop's
    bookkeeping; its RK4 at 1 ms must be today's integrator (to rounding), or its rows
    would measure the harness rather than the methods. The compliant car exercises the
    rack as a coordinate."""
    import json

    import integrator_study as study
    from speed_reference import REFERENCE, manoeuvre
    from vehicle_sim.config import vehicle as C

    with open(REFERENCE) as f:
        car = json.load(f)["cars"]["macpherson_compliant"]
    compiled = manoeuvre(C.vehicle_from_dict(car["vehicle"], "<compliant>"), duration=2.0)
    counts = []
    python = study.manoeuvre(C.vehicle_from_dict(car["vehicle"], "<compliant>"), "rk4", 1e-3, duration=2.0,
                             evaluations=counts)
    assert counts == [4000.0]                                    # four per 1 ms step
    assert np.abs(compiled[-1] - compiled[0]).max() > 1.0        # it moved
    assert study.deviation(python, compiled) < 1e-10
    # and a different method is not the same (the comparison can fail)
    other = study.manoeuvre(C.vehicle_from_dict(car["vehicle"], "<compliant>"), "ssprk3", 1e-3, duration=2.0)
    assert study.deviation(other, compiled) > 1e-8

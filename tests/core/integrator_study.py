"""Would a cheaper integrator meet issue #14's tolerance? A study, run by hand:

    python tests/core/integrator_study.py            # about 1 min

Issue #14 asks for a core whose states stay within 1e-6 relative of today's after a 10 s
manoeuvre (tests/core/test_speed_tolerance.py checks it). Every RK4 step costs four model
evaluations, so an integrator with fewer evaluations per simulated second would raise the
real-time factor in proportion. This study runs the speed reference's manoeuvre
(speed_reference.py: its three cars, 10 s, 10 ms control periods) with candidate methods
at the simulator's 1 kHz (and RK4 at other steps) and prints, per method, the largest
deviation from today's compiled RK4 at 1 ms, in the metric of test_speed_tolerance.py
(per state component, relative to the largest magnitude that component reaches).

Multistep methods (Adams-Bashforth, and Adams-Bashforth-Moulton as predictor and
corrector) take one or two evaluations per step, but their history must restart at every
command change (every 10 ms here, as from any controller), which costs them RK4 steps.

The stages are driven from Python through ``VehicleModel.derivative`` (the compiled
evaluation) with the compiled loop's bookkeeping around each step (``_step``); for RK4
at 1 ms that reproduces the compiled integrator to rounding
(tests/core/test_integrators.py checks it), so the other rows differ by their method only.
RK4 at 0.5 ms stands in for the converged solution: its row is today's own discretisation
error, the floor against which the tolerance can be read.
"""
import json
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from speed_reference import DURATION_S, REFERENCE  # noqa: E402

#: explicit Runge-Kutta methods as (a rows, b): stage i evaluates at x + dt * sum_j a[i][j] k_j
TABLEAUS = {
    "rk4": (((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)), (1 / 6, 1 / 3, 1 / 3, 1 / 6)),
    "ssprk3": (((), (1.0,), (0.25, 0.25)), (1 / 6, 1 / 6, 2 / 3)),
    "kutta3": (((), (0.5,), (-1.0, 2.0)), (1 / 6, 2 / 3, 1 / 6)),
    "midpoint": (((), (0.5,)), (0.0, 1.0)),
}
#: Adams-Bashforth (4th order) weights of f_n, f_n-1, f_n-2, f_n-3, and Adams-Moulton's of
#: f_n+1 (the predicted state's), f_n, f_n-1, f_n-2: multistep methods, one or two
#: evaluations per step. The command changes every control period, so their history is
#: restarted there (RK4 steps until it is full again, as each new period starts).
AB4 = (55 / 24, -59 / 24, 37 / 24, -9 / 24)
AM4 = (9 / 24, 19 / 24, -5 / 24, 1 / 24)
MULTISTEP = ("ab4", "abm4")
#: (method, dt in s) rows of the study
CASES = (("rk4", 5e-4), ("rk4", 2e-3), ("ssprk3", 1e-3), ("kutta3", 1e-3), ("midpoint", 1e-3),
         ("midpoint", 5e-4), ("ab4", 1e-3), ("abm4", 1e-3))


def _step(model, x, u, dt, method, aux0, hist):
    """One step of ``method`` with the compiled loop's bookkeeping
    (core/integrators.integrate): spin signs before it, the first evaluation's outputs
    for the mode updates, the quaternion renormalised after it. ``hist``: the multistep
    methods' past derivatives, newest first (updated in place). Returns (the new state,
    the evaluations it took)."""
    from vehicle_sim.core import integrators
    from vehicle_sim.core import powertrain as pw
    from vehicle_sim.core import state as S

    for j in range(4):
        w = x[S.I_SPIN + j]
        model.disc[pw.D_SPIN_SIGN + j] = 1 if w > 0.0 else (-1 if w < 0.0 else 0)
    f = model.derivative(x, u, aux=aux0)
    if method in MULTISTEP:
        hist[:] = [f] + hist[:3]
    if method in MULTISTEP and len(hist) == 4:
        xn = x + dt * sum(c * fk for c, fk in zip(AB4, hist))
        n_eval = 1
        if method == "abm4":
            fp = model.derivative(xn, u)
            xn = x + dt * (AM4[0] * fp + sum(c * fk for c, fk in zip(AM4[1:], hist)))
            n_eval = 2
    else:
        a, b = TABLEAUS["rk4" if method in MULTISTEP else method]
        k = [f]
        for row in a[1:]:
            xs = x.copy()
            for aij, kj in zip(row, k):
                xs += dt * aij * kj
            k.append(model.derivative(xs, u))
        xn = x.copy()
        for bi, ki in zip(b, k):
            xn += dt * bi * ki
        n_eval = len(b)
    xn[S.QUAT] /= math.sqrt(float(np.dot(xn[S.QUAT], xn[S.QUAT])))
    integrators.update_modes(xn, u, model.P, model.disc, aux0)
    return xn, n_eval


def manoeuvre(vehicle, method="rk4", dt=1e-3, duration=DURATION_S, evaluations=None):
    """speed_reference.manoeuvre with ``method`` at ``dt`` (stages from Python): the
    states every second. ``evaluations``: a list that receives the count of model
    evaluations per simulated second."""
    from vehicle_sim.core import state as S
    from vehicle_sim.sim.simulator import Command, Simulator

    sim = Simulator(vehicle)
    sim.reset(speed=20.0, gear=3)
    x, aux0 = sim.x.copy(), np.zeros(S.N_AUX)
    per_period = int(round(0.01 / dt))
    out, n_eval = [x.copy()], 0
    for k in range(int(round(duration / 0.01))):
        sim.set_command(Command(throttle=0.25, gear=3, steering_wheel_angle=math.sin(2.0 * math.pi * 0.5 * k * 0.01)))
        hist = []                              # a new command: the multistep history restarts
        for _ in range(per_period):
            x, n = _step(sim.model, x, sim.u, dt, method, aux0, hist)
            n_eval += n
        if (k + 1) % 100 == 0:
            out.append(x.copy())
    if evaluations is not None:
        evaluations.append(n_eval / duration)
    return np.array(out)


def deviation(got, ref):
    """test_speed_tolerance.py's metric: the largest |got - ref| over the samples, per
    component relative to the largest magnitude it reaches in ``ref``."""
    return float((np.abs(got - ref) / (np.max(np.abs(ref), axis=0) + 1e-12)).max())


def main():
    from speed_reference import manoeuvre as compiled_rk4
    from vehicle_sim.config import vehicle as C

    with open(REFERENCE) as f:
        cars = json.load(f)["cars"]
    print(f"{'method':9s} {'dt ms':>5s} {'evals/s':>8s}  " + "  ".join(f"{n:>22s}" for n in sorted(cars))
          + "   (deviation from today's RK4 at 1 ms)")
    today = {n: compiled_rk4(C.vehicle_from_dict(c["vehicle"], f"<{n}>")) for n, c in cars.items()}
    rows = {}
    for method, dt in CASES:
        counts = []
        devs = {n: deviation(manoeuvre(C.vehicle_from_dict(c["vehicle"], f"<{n}>"), method, dt,
                                       evaluations=counts), today[n])
                for n, c in cars.items()}
        evals = counts[0]
        rows[f"{method}@{dt * 1e3:g}ms"] = {"evals_per_s": evals, "deviation": devs}
        print(f"{method:9s} {dt * 1e3:5.2f} {evals:8.0f}  " + "  ".join(f"{devs[n]:22.2e}" for n in sorted(cars)),
              flush=True)
    print(json.dumps(rows))


if __name__ == "__main__":
    main()

"""Compile the physics core into numba's on-disk cache before parallel work needs it.

    python -m vehicle_sim.tools.warm

A first run on a machine (or after a change to ``vehicle_sim/core``: the cache is keyed
by its sources, core/__init__.py) compiles the core: this warm-up took 96 s on an idle
2-core VM (155 s before the evaluation was typed once for both its callers). Processes
that start together on a cold cache each compile it: ``make test`` runs this first, so
that its two ROS-free workers find the cache filled instead of compiling it twice. What
it compiles is what every simulation needs: both reference cars (double wishbone,
MacPherson) stepped with the default integrator and their outputs, and the power balance
and static equilibrium of the paper's scenario.
"""

from __future__ import annotations

import sys
import time


def warm():
    from ..config import scenario as S
    from ..config import vehicle as C
    from ..sim.simulator import Simulator

    S.load("paper_turn_double_wishbone")            # power balance, static equilibrium
    for car in ("paper_double_wishbone", "paper_macpherson"):
        sim = Simulator(C.reference_vehicle(car))
        sim.step(2)
        sim.outputs()


def main(argv=None):
    t0 = time.perf_counter()
    warm()
    print(f"warm: the physics core is compiled and cached ({time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

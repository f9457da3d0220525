"""Suspension design figures of a vehicle file, computed from its geometry.

``python -m vehicle_sim.tools.design FILE.yaml [...]`` prints, per corner at
static equilibrium: installation ratios (actuator length and anti-roll-bar
link travel per metre of wheel travel), wheel and ride rates, ride
frequency and damping ratio, camber gain, bump steer, and the overall
steering ratio at the straight-ahead position. These are the figures the
reference cars were sized with (see their YAML headers).
"""
from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from ..config import vehicle as C
from ..config.schema import ConfigError
from ..core import kinematics as kin
from ..core import state as S
from ..core import vehicle as vp
# The design figures are the K&C rig's gradients at the design position: computed there.
from ..proving.suspension import corner_ratios, wheel_rate  # noqa: F401  (re-exported)
from ..sim import vehicle_data as vd


def report(vehicle, x_eq=None, aux=None):
    lines = [f"{vehicle.name}: total mass {vehicle.total_mass:.2f} kg, wheelbase {vehicle.wheelbase:.3f} m"]
    beta = np.zeros(4) if x_eq is None else x_eq[S.BETA]
    for j, c in enumerate(vehicle.corners):
        r = corner_ratios(c, beta[j])
        kw = wheel_rate(c, beta[j])
        kt = c.tire[vp.T_STIFFNESS]
        kr = kw * kt / (kw + kt)
        cw = sum(c.act[i, vp.A_DAMPING] * q ** 2 for i, q in enumerate(r["actuator_dl_dz"])
                 if c.act[i, vp.A_DAMPER_KIND] == vp.LAW_LINEAR)
        line = (f"  {c.name}: beta {beta[j]:+.4f} rad, dz/dbeta {r['dz_dbeta']:.4f} m/rad, "
                f"dl/dz {', '.join(f'{q:+.3f}' for q in r['actuator_dl_dz'])}, "
                f"wheel rate {kw / 1e3:.2f} kN/m, ride rate {kr / 1e3:.2f} kN/m, "
                f"wheel damping {cw:.0f} N s/m, "
                f"camber gain {math.degrees(r['camber_gain']) * 0.025:+.3f} deg/25 mm, "
                f"bump steer {math.degrees(r['bump_steer']) * 0.01:+.4f} deg/10 mm")
        if aux is not None:
            fz = aux[j * S.A_STRIDE + S.A_FZ]
            m_sprung = fz / vehicle.gravity - c.part_mass.sum()
            f = math.sqrt(kr / m_sprung) / (2 * math.pi)
            zeta = cw / (2 * math.sqrt(kw * m_sprung))
            line += f", load {fz:.0f} N, ride {f:.2f} Hz, damping ratio {zeta:.2f}"
        lines.append(line)
    if any(c.info[kin.INFO_STEERED] for c in vehicle.corners):
        lines.append(f"  steering ratio {vd.steering_ratio(vehicle, beta):.2f}:1 "
                     "(steering wheel : road wheel, straight ahead)")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+")
    args = ap.parse_args(argv)
    from ..core.equilibrium import static_equilibrium
    from ..core.model import VehicleModel
    for f in args.files:
        try:
            v = C.load_vehicle(f)
        except ConfigError as e:
            print(f"design: {e}", file=sys.stderr)
            return 2
        m = VehicleModel(v)
        x = static_equilibrium(m)
        print(report(v, x, m.aux(x)))
    return 0


if __name__ == "__main__":
    sys.exit(main())

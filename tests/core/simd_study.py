"""Would a compiled language, or the four corners computed together, make the core
faster? A study of the tyre forces, run by hand (needs gcc and glibc >= 2.35):

    python tests/core/simd_study.py            # a few seconds

The Magic Formula's combined-slip forces (``magic_formula.combined_iso``: Fx, Fy and
what the aligning moment reuses) hold most of an evaluation's transcendental calls
(about 20 per corner) and the larger part of the tyres' time. simd_study/mf_forces.c
ports them line by line to C. The study compiles it twice and times three versions on
the same 4096 random inputs (loads, slips, camber of the reference car's tyre):

* numba: the core's own compiled function, in a compiled loop;
* C, one corner per call: gcc -O3 -march=native with exact IEEE arithmetic (no fast-math,
  no FMA contraction); it must give numba's bits, which checks the port;
* C, four corners per pass: the same source with gcc's vectorizer (``omp simd``,
  -ffast-math) calling glibc's four-wide libmvec atan, sin, cos and exp, as the four
  corners of one evaluation would be computed side by side in vector registers.

It prints the time per corner of each and the largest relative difference of the
vectorized results from numba's.
"""
import ctypes
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.join(HERE, "simd_study", "mf_forces.c")
EXACT = ["-O3", "-march=native", "-fno-fast-math", "-ffp-contract=off"]
VECTOR = ["-O3", "-march=native", "-ffast-math", "-fopenmp-simd"]


def build(tmp):
    """The two shared libraries (exact, vectorized) in ``tmp``, from SOURCE and a header
    of magic_formula's parameter indices."""
    from vehicle_sim.core.tires import magic_formula as mf

    header = os.path.join(tmp, "mf_idx.h")
    with open(header, "w") as f:
        f.write("".join(f"#define {n} {getattr(mf, n)}\n" for n in mf.PARAM_NAMES))
    libs = {}
    for name, flags in (("exact", EXACT), ("vector", VECTOR)):
        out = os.path.join(tmp, f"mf_{name}.so")
        subprocess.run(["gcc", *flags, f'-DMF_IDX_H="{header}"', "-shared", "-fPIC", "-o", out, SOURCE,
                        "-lmvec", "-lm"], check=True)
        lib = ctypes.CDLL(out)
        for fn in (lib.loop1, lib.loop4):
            fn.restype = ctypes.c_double
            fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int64, ctypes.c_int64, ctypes.c_void_p]
        libs[name] = lib
    return libs


def inputs(n=4096, seed=1):
    """(Fz [N], kappa, tan alpha, sin gamma) rows over the tyre's working range."""
    rng = np.random.default_rng(seed)
    return np.ascontiguousarray(np.column_stack([rng.uniform(1500.0, 6000.0, n), rng.uniform(-0.15, 0.15, n),
                                                 rng.uniform(-0.2, 0.2, n), rng.uniform(-0.05, 0.05, n)]))


def main(reps=200, rounds=3):
    from numba import njit
    from vehicle_sim.config.vehicle import reference_vehicle
    from vehicle_sim.core import dynamics
    from vehicle_sim.core.model import VehicleModel
    from vehicle_sim.core.tires import magic_formula as mf

    @njit(nogil=True, error_model="numpy")
    def numba_loop(p, inp, reps, out):
        s = 0.0
        for r in range(reps):
            for i in range(inp.shape[0]):
                fx, fy, fy0, svyk = mf.combined_iso(p, inp[i, 0], inp[i, 1], inp[i, 2], inp[i, 3], 1.0)
                s += fx + fy
                if r == 0:
                    out[i, 0], out[i, 1], out[i, 2], out[i, 3] = fx, fy, fy0, svyk
        return s

    p = np.ascontiguousarray(VehicleModel(reference_vehicle("paper_double_wishbone")).P[dynamics.PAR_MF][0])
    inp = inputs()
    n = inp.shape[0]
    ref = np.zeros((n, 4))
    numba_loop(p, inp, 1, ref)
    with tempfile.TemporaryDirectory() as tmp:
        libs = build(tmp)
        runs = {"numba": lambda o, r: numba_loop(p, inp, r, o),
                "C, one corner per call": lambda o, r: libs["exact"].loop1(p.ctypes.data, inp.ctypes.data, n, r,
                                                                          o.ctypes.data),
                "C, four corners per pass": lambda o, r: libs["vector"].loop4(p.ctypes.data, inp.ctypes.data, n, r,
                                                                             o.ctypes.data)}
        best = {k: float("inf") for k in runs}
        outs = {}
        for k, f in runs.items():
            outs[k] = np.zeros((n, 4))
            f(outs[k], 1)
        for _ in range(rounds):               # alternating, best of ``rounds``
            for k, f in runs.items():
                o = np.zeros((n, 4))
                t = time.perf_counter()
                f(o, reps)
                best[k] = min(best[k], (time.perf_counter() - t) / (reps * n))
    exact = np.array_equal(outs["C, one corner per call"], ref)
    rel = float(np.max(np.abs(outs["C, four corners per pass"] - ref) / np.maximum(np.abs(ref), 1.0)))
    for k, t in best.items():
        print(f"{k:26s} {t * 1e9:7.1f} ns per corner   ({best['numba'] / t:.2f} x numba)")
    print(f"C one corner per call gives numba's bits: {exact}; four corners per pass differ from numba's by "
          f"at most {rel:.1e} relative (to max(|value|, 1 N))")
    return 0 if exact else 1


if __name__ == "__main__":
    sys.exit(main())

"""Would a compiled language, or the four corners computed together, make the core
faster? A study of the tyre forces, run by hand (needs gcc and glibc >= 2.35):

    python tests/core/simd_study.py            # under a minute, most of it numba compiling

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
  corners of one evaluation would be computed side by side in vector registers;
* numba with arctan, sine and cosine of its own (simd_study/elementary.py: branch-free
  polynomials, within 2 ulp of glibc's), one corner per call and in a loop over corners
  that LLVM vectorizes four-wide. The Magic Formula is the core's source with its
  math.atan, math.sin and math.cos calls replaced by those (``lanes_variant``: a copy in
  a temporary directory; magic_formula.py is untouched). Three things make LLVM's loop
  vectorizer take the loop, found by bisecting the formula: no libm call in it (llvmlite
  has no vector math library, so any math.atan keeps the loop scalar), every helper on
  the path inlined (a call that LLVM does not inline, such as ``_sin_n_atan`` once the
  polynomials are in it, keeps it scalar too), and the tyre parameters as a tuple rather
  than an array (with the array, LLVM would need a run-time overlap check of each of the
  ~100 parameter loads against the output, and gives up: the same loop stays scalar).

It prints the time per corner of each, the largest relative difference of the C and numba
variants' results from the core's, and whether the numba loops came out vectorized.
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


LIBM_CALLS = ("math.atan(", "math.sin(", "math.cos(")


def lanes_variant(tmp):
    """The core's magic_formula.py with its arctan, sine and cosine taken from
    simd_study/elementary.py and its small helpers inlined by numba, imported from
    ``tmp`` as the module ``mf_lanes``."""
    import importlib
    import re

    from vehicle_sim.core.tires import magic_formula as mf

    with open(mf.__file__) as f:
        src = f.read()
    anchor = "from numba import njit\n"
    if anchor not in src:
        raise RuntimeError(f"magic_formula.py has no line {anchor!r} to put the import after")
    src = src.replace(anchor, anchor + "import elementary as el\n", 1)
    for call in LIBM_CALLS:
        src = src.replace(call, "el." + call[len("math."):])
    src = re.sub(r"@njit\(\*\*_JIT\)\ndef (_\w+)\(", r"@njit(inline='always', **_JIT)\ndef \1(", src)
    path = os.path.join(tmp, "mf_lanes.py")
    with open(path, "w") as f:
        f.write(src)
    for d in (tmp, os.path.join(HERE, "simd_study")):
        if d not in sys.path:
            sys.path.insert(0, d)
    sys.modules.pop("mf_lanes", None)
    return importlib.import_module("mf_lanes")


def numba_lanes(tmp):
    """(loop, vectorized): a compiled loop of the variant's combined forces over the
    columns of (Fz, kappa, tan alpha, sin gamma), and whether LLVM made it four-wide."""
    from numba import njit

    mfl = lanes_variant(tmp)

    @njit(nogil=True, error_model="numpy")
    def lanes_loop(p, fz, kappa, ta, gs, reps, out):
        s = 0.0
        for r in range(reps):
            for i in range(fz.shape[0]):
                fx, fy, fy0, svyk, _, _ = mfl.combined_with_coeffs(p, fz[i], kappa[i], ta[i], gs[i], 1.0)
                out[0, i], out[1, i], out[2, i], out[3, i] = fx, fy, fy0, svyk
            s += out[0, 0]
        return s

    def vectorized(p_kind):
        for sig in lanes_loop.signatures:
            if str(sig[0]).startswith(p_kind):
                return "<4 x double>" in lanes_loop.inspect_llvm(sig)
        return None

    return lanes_loop, vectorized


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
    cols = [np.ascontiguousarray(inp[:, k]) for k in range(4)]
    p_tuple = tuple(float(v) for v in p)
    with tempfile.TemporaryDirectory() as tmp:
        libs = build(tmp)
        lanes_loop, vectorized = numba_lanes(tmp)

        def lanes(params):
            def run(o, r):
                t = np.zeros((4, n))
                lanes_loop(params, *cols, r, t)
                o[:] = t.T
            return run

        runs = {"numba": lambda o, r: numba_loop(p, inp, r, o),
                "C, one corner per call": lambda o, r: libs["exact"].loop1(p.ctypes.data, inp.ctypes.data, n, r,
                                                                          o.ctypes.data),
                "C, four corners per pass": lambda o, r: libs["vector"].loop4(p.ctypes.data, inp.ctypes.data, n, r,
                                                                             o.ctypes.data),
                "numba, own atan/sin/cos, parameter array": lanes(p),
                "numba, own atan/sin/cos, parameter tuple": lanes(p_tuple)}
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
        vec = {"array": vectorized("array"), "UniTuple": vectorized("UniTuple")}
    exact = np.array_equal(outs["C, one corner per call"], ref)

    def rel(k):
        return float(np.max(np.abs(outs[k] - ref) / np.maximum(np.abs(ref), 1.0)))

    for k, t in best.items():
        print(f"{k:42s} {t * 1e9:7.1f} ns per corner   ({best['numba'] / t:.2f} x numba)")
    print(f"C one corner per call gives numba's bits: {exact}; differences from numba's values, relative to "
          f"max(|value|, 1 N): C four corners per pass {rel('C, four corners per pass'):.1e}, numba with its own "
          f"atan/sin/cos {rel('numba, own atan/sin/cos, parameter tuple'):.1e}")
    print(f"numba loop vectorized (four-wide): with the parameter array {vec['array']}, with the tuple "
          f"{vec['UniTuple']}")
    return 0 if exact and vec["UniTuple"] else 1


if __name__ == "__main__":
    sys.exit(main())

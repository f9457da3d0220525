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
  math.atan, math.sin and math.cos calls replaced by those (``lanes_variant``: copies of
  magic_formula.py and mf_moments.py in a temporary directory; the core is untouched).
  Three things make LLVM's loop vectorizer take the loop, found by bisecting the formula:
  no libm call in it (llvmlite has no vector math library, so one math.atan keeps the
  loop scalar), every helper on the path inlined (a call LLVM does not inline, such as
  ``_sin_n_atan`` once the polynomials are in it, keeps it scalar too), and the tyre
  parameters as a tuple: with the parameter array the same loop stays scalar (likely
  because LLVM would need a run-time check that the output does not overlap each of the
  ~100 parameter loads).

Then, in the core's shape: one evaluation's four corners, one pass, called again and
again with a new input each time. ``one_evaluation``: the forces and moments
(``mf_moments.wrench_tg``), the core's loop over the corners against one four-wide pass
of the variant, with each axle's parameters picked per lane, and with one parameter set
for all four (the reference cars' four rows are equal). ``c_one_evaluation``: the forces
(``combined_iso``), the core's loop against one call of the C four-wide pass from
compiled code. One pass has no long loop to spread its set-up over (numba: building the
parameter tuples, picking them per lane, the overlap checks), so numba gains less there.

It prints the time of each, the largest relative difference of the C and numba variants'
results from the core's, and whether the numba loops came out vectorized.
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
        lib.once4.restype = None
        lib.once4.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
        libs[name] = lib
    return libs


def inputs(n=4096, seed=1):
    """(Fz [N], kappa, tan alpha, sin gamma) rows over the tyre's working range."""
    rng = np.random.default_rng(seed)
    return np.ascontiguousarray(np.column_stack([rng.uniform(1500.0, 6000.0, n), rng.uniform(-0.15, 0.15, n),
                                                 rng.uniform(-0.2, 0.2, n), rng.uniform(-0.05, 0.05, n)]))


LIBM_CALLS = ("math.atan(", "math.sin(", "math.cos(")


def _rewrite(module, tmp, name, imports):
    """``module``'s source with libm's arctan, sine and cosine replaced by elementary.py's
    and its small helpers inlined by numba, written to ``tmp`` as ``name``.py."""
    import re

    with open(module.__file__) as f:
        src = f.read()
    anchor = "from numba import njit\n"
    if anchor not in src:
        raise RuntimeError(f"{module.__name__} has no line {anchor!r} to put the import after")
    src = src.replace(anchor, anchor + "import elementary as el\n", 1)
    for old, new in imports:
        src = src.replace(old, new)
    for call in LIBM_CALLS:
        src = src.replace(call, "el." + call[len("math."):])
    src = re.sub(r"@njit\(\*\*_JIT\)\ndef (_\w+)\(", r"@njit(inline='always', **_JIT)\ndef \1(", src)
    with open(os.path.join(tmp, name + ".py"), "w") as f:
        f.write(src)


def lanes_variant(tmp):
    """The core's magic_formula.py and mf_moments.py with their arctan, sine and cosine
    taken from simd_study/elementary.py and their small helpers inlined by numba,
    imported from ``tmp`` as the modules ``mf_lanes`` and ``mfm_lanes``."""
    import importlib

    from vehicle_sim.core.tires import magic_formula as mf
    from vehicle_sim.core.tires import mf_moments as mfm

    _rewrite(mf, tmp, "mf_lanes", ())
    _rewrite(mfm, tmp, "mfm_lanes", (("from .magic_formula import", "from mf_lanes import"),))
    for d in (tmp, os.path.join(HERE, "simd_study")):
        if d not in sys.path:
            sys.path.insert(0, d)
    for name in ("mf_lanes", "mfm_lanes"):
        sys.modules.pop(name, None)
    return importlib.import_module("mf_lanes"), importlib.import_module("mfm_lanes")


def numba_lanes(tmp):
    """(loop, vectorized): a compiled loop of the variant's combined forces over the
    columns of (Fz, kappa, tan alpha, sin gamma), and whether LLVM made it four-wide."""
    from numba import njit

    mfl, _ = lanes_variant(tmp)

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


CORNERS_SOURCE = """
from numba import njit

import mfm_lanes as mfml
from vehicle_sim.core.tires import mf_moments as mfm

_JIT = dict(nogil=True, error_model="numpy")


@njit(inline="always", **_JIT)
def as_tuple(a):
    return {as_tuple}


@njit(inline="always", **_JIT)
def pick(c, a, b):
    return {pick}


@njit(inline="always", **_JIT)
def put(tout, i, w):
    # a corner's (Fx, Fy, Mx, My, Mz) into the outputs' column i
    tout[0, i] = w[0]
    tout[1, i] = w[1]
    tout[2, i] = w[2]
    tout[3, i] = w[3]
    tout[4, i] = w[4]


@njit(**_JIT)
def four_wide(pm, tin, tout, n, n_front):
    pf = as_tuple(pm[0])
    pr = as_tuple(pm[2])
    for i in range(n):
        p = pick(i < n_front, pf, pr)
        put(tout, i, mfml.wrench_tg(p, tin[0, i], tin[1, i], tin[2, i], tin[3, i], tin[4, i], tin[5, i]))


@njit(**_JIT)
def four_wide_same(pm, tin, tout, n):
    p = as_tuple(pm[0])
    for i in range(n):
        put(tout, i, mfml.wrench_tg(p, tin[0, i], tin[1, i], tin[2, i], tin[3, i], tin[4, i], tin[5, i]))


@njit(**_JIT)
def run_four_wide(pm, tin, tout, reps, n, n_front):
    for _ in range(reps):
        four_wide(pm, tin, tout, n, n_front)
        tin[0, 0] += 1e-9                 # a new input each time: nothing is hoisted


@njit(**_JIT)
def run_four_wide_same(pm, tin, tout, reps, n, n_front):
    for _ in range(reps):
        four_wide_same(pm, tin, tout, n)
        tin[0, 0] += 1e-9


@njit(**_JIT)
def run_core(pm, tin, tout, reps, n, n_front):
    for _ in range(reps):
        for i in range(4):
            put(tout, i, mfm.wrench_tg(pm[i], tin[0, i], tin[1, i], tin[2, i], tin[3, i], tin[4, i], tin[5, i]))
        tin[0, 0] += 1e-9
"""


def corners_module(tmp, n_par):
    """The compiled loops of ``one_evaluation``, as a module written to ``tmp`` (numba
    inlines ``inline='always'`` helpers named as module globals, not as a closure's
    variables: a closure here kept the loop scalar). as_tuple(a) is (a[0], ...,
    a[n_par - 1]) and pick(c, a, b) the tuple of (a[i] if c else b[i]), written out in
    chunks of 16 (Python builds a longer tuple display through a list, which numba cannot
    compile)."""
    import importlib

    def chunks(fmt):
        return " + ".join("(" + ", ".join(fmt.format(i=i) for i in range(k, min(n_par, k + 16))) + ",)"
                          for k in range(0, n_par, 16))

    lanes_variant(tmp)
    with open(os.path.join(tmp, "corners_lanes.py"), "w") as f:
        f.write(CORNERS_SOURCE.format(as_tuple=chunks("a[{i}]"), pick=chunks("a[{i}] if c else b[{i}]")))
    sys.modules.pop("corners_lanes", None)
    return importlib.import_module("corners_lanes")


def _best_of(runs, tin, out_shape, call, rounds, reps):
    """Each of ``runs`` ({name: compiled run}) called as ``call(f, t_in, t_out, reps)``
    on a fresh copy of ``tin``: (outputs of a first single call, best s per repetition
    over ``rounds`` alternating rounds) by name."""
    outs = {}
    for k, f in runs.items():
        outs[k] = np.zeros(out_shape)
        call(f, tin.copy(), outs[k], 1)
    best = {k: float("inf") for k in runs}
    for _ in range(rounds):
        for k, f in runs.items():
            t_in, t_out = tin.copy(), np.zeros(out_shape)
            t = time.perf_counter()
            call(f, t_in, t_out, reps)
            best[k] = min(best[k], (time.perf_counter() - t) / reps)
    return outs, best


def _rel_diff(a, ref):
    """Largest difference relative to max(|ref|, 1 N)."""
    return float(np.max(np.abs(a - ref) / np.maximum(np.abs(ref), 1.0)))


def one_evaluation(tmp, p_mf, rounds=5, reps=20000):
    """The tyre forces and moments (``mf_moments.wrench_tg``) of one evaluation's four
    corners, as the core would compute them: the core's loop over the corners (libm),
    against one four-wide pass of the variant, its parameters picked per lane from the
    core's rows of each axle (front: corners 0, 1; rear: 2, 3), and against the same pass
    with one parameter set for all four (the reference cars' four rows are equal).
    Returns (s per evaluation of each, largest relative difference, vectorized)."""
    m = corners_module(tmp, p_mf.shape[1])
    # rows Fz [N], kappa, tan alpha, sin gamma (ISO), road friction, speed [m/s]
    tin = np.array([[3500.0, 4000.0, 3000.0, 4500.0], [0.02, -0.03, 0.05, 0.0], [0.03, 0.05, -0.02, 0.01],
                    [0.01, -0.02, 0.0, 0.02], [1.0, 1.0, 0.9, 1.0], [20.0, 20.0, 20.0, 20.0]])
    pm = np.ascontiguousarray(p_mf)
    runs = {"core": m.run_core, "four wide": m.run_four_wide, "four wide, one parameter set": m.run_four_wide_same}
    outs, best = _best_of(runs, tin, (5, 4), lambda f, t_in, t_out, r: f(pm, t_in, t_out, r, 4, 2), rounds, reps)
    rel = max(_rel_diff(outs[k], outs["core"]) for k in runs if k != "core")
    vec = all("<4 x double>" in f.inspect_llvm(f.signatures[0]) for f in (m.four_wide, m.four_wide_same))
    return best, rel, vec


def c_one_evaluation(once4, p, rounds=5, reps=20000):
    """The combined forces of one evaluation's four corners: the core's loop over them
    (numba, glibc) against one call of the C four-wide pass (``once4``, from compiled
    code: no Python in between), which loads the parameters again at each call as an
    evaluation would. Returns (s per evaluation of each, largest relative difference)."""
    from numba import njit

    from vehicle_sim.core.tires import magic_formula as mf

    @njit(nogil=True, error_model="numpy")
    def run_core(p, tin, tout, reps):
        for _ in range(reps):
            for i in range(4):
                fx, fy, fy0, svyk = mf.combined_iso(p, tin[i, 0], tin[i, 1], tin[i, 2], tin[i, 3], 1.0)
                tout[i, 0] = fx
                tout[i, 1] = fy
                tout[i, 2] = fy0
                tout[i, 3] = svyk
            tin[0, 0] += 1e-9                 # a new input each time: nothing is hoisted

    @njit(nogil=True, error_model="numpy")
    def run_c(p, tin, tout, reps):
        for _ in range(reps):
            once4(p.ctypes, tin.ctypes, tout.ctypes)
            tin[0, 0] += 1e-9

    # rows: corners; columns Fz [N], kappa, tan alpha, sin gamma (ISO)
    tin = np.array([[3500.0, 0.02, 0.03, 0.01], [4000.0, -0.03, 0.05, -0.02], [3000.0, 0.05, -0.02, 0.0],
                    [4500.0, 0.0, 0.01, 0.02]])
    runs = {"core": run_core, "C four wide": run_c}
    outs, best = _best_of(runs, tin, (4, 4), lambda f, t_in, t_out, r: f(p, t_in, t_out, r), rounds, reps)
    return best, _rel_diff(outs["C four wide"], outs["core"])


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
        t_c, rel_c = c_one_evaluation(libs["vector"].once4, p)
    exact = np.array_equal(outs["C, one corner per call"], ref)

    def rel(k):
        return _rel_diff(outs[k], ref)

    for k, t in best.items():
        print(f"{k:42s} {t * 1e9:7.1f} ns per corner   ({best['numba'] / t:.2f} x numba)")
    print(f"C one corner per call gives numba's bits: {exact}; differences from numba's values, relative to "
          f"max(|value|, 1 N): C four corners per pass {rel('C, four corners per pass'):.1e}, numba with its own "
          f"atan/sin/cos {rel('numba, own atan/sin/cos, parameter tuple'):.1e}")
    print(f"numba loop vectorized (four-wide): with the parameter array {vec['array']}, with the tuple "
          f"{vec['UniTuple']}")
    with tempfile.TemporaryDirectory() as tmp:
        t_eval, rel_eval, vec_eval = one_evaluation(tmp, VehicleModel(reference_vehicle(
            "paper_double_wishbone")).P[dynamics.PAR_MF])
    same = t_eval["four wide, one parameter set"]
    print(f"one evaluation's four corners, forces and moments (mf_moments.wrench_tg): core {t_eval['core'] * 1e9:.0f} "
          f"ns, four wide with per-axle parameters {t_eval['four wide'] * 1e9:.0f} ns "
          f"({t_eval['core'] / t_eval['four wide']:.2f} x), with one parameter set {same * 1e9:.0f} ns "
          f"({t_eval['core'] / same:.2f} x); vectorized {vec_eval}; {rel_eval:.1e} from the core's")
    print(f"one evaluation's four corners, forces only (magic_formula.combined_iso): core {t_c['core'] * 1e9:.0f} "
          f"ns, C four wide {t_c['C four wide'] * 1e9:.0f} ns ({t_c['core'] / t_c['C four wide']:.2f} x; "
          f"{rel_c:.1e} from the core's)")
    return 0 if exact and vec["UniTuple"] and vec_eval else 1


if __name__ == "__main__":
    sys.exit(main())

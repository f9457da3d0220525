"""The SIMD study's arctan, sine and cosine (tests/core/simd_study/elementary.py) against
libm's (glibc's, within 1 ulp of the exact values), at dense samples over their ranges and
at the special values; and its coefficients are those its fit (elementary_fit.py) makes."""
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from numba import njit

sys.path.insert(0, str(Path(__file__).parent / "simd_study"))
import elementary as el  # noqa: E402
import elementary_fit  # noqa: E402


@njit
def _atan_all(x, out):
    for i in range(x.shape[0]):
        out[i] = el.atan(x[i])


@njit
def _sin_cos_all(x, s, c):
    for i in range(x.shape[0]):
        s[i] = el.sin(x[i])
        c[i] = el.cos(x[i])


def _ulps(got, ref):
    return np.abs(got - ref) / np.spacing(np.abs(ref))


def _samples(rng, lo, hi, n):
    """Uniform on [lo, hi], log-uniform magnitudes of both signs down to 1e-300, and the
    neighbours of the reduction's switch points."""
    mags = 10.0 ** rng.uniform(-300, math.log10(hi), n)
    sw = np.array([el.TAN_PI_8, 1.0, 1.0 / el.TAN_PI_8, math.pi / 4, math.pi / 2, 3 * math.pi / 4, math.pi])
    near = np.concatenate([np.nextafter(sw, 0.0), sw, np.nextafter(sw, np.inf)])
    x = np.concatenate([rng.uniform(lo, hi, n), mags, -mags, near, -near])
    return x[np.abs(x) <= hi]


def test_atan_within_two_ulp_everywhere():
    rng = np.random.default_rng(7)
    x = np.concatenate([_samples(rng, -20.0, 20.0, 200_000), 10.0 ** rng.uniform(-300, 308, 20_000)])
    out = np.empty_like(x)
    _atan_all(x, out)
    ref = np.array([math.atan(v) for v in x])
    assert _ulps(out, ref).max() <= 2.0
    neg = np.empty_like(x)
    _atan_all(-x, neg)
    assert np.array_equal(neg, -out)                       # odd, exactly


def test_sin_cos_within_2_3e_16_absolute():
    rng = np.random.default_rng(8)
    x = np.concatenate([_samples(rng, -10.0, 10.0, 200_000), rng.uniform(-el.REDUCE_MAX, el.REDUCE_MAX, 20_000)])
    s, c = np.empty_like(x), np.empty_like(x)
    _sin_cos_all(x, s, c)
    ref_s = np.array([math.sin(v) for v in x])
    ref_c = np.array([math.cos(v) for v in x])
    assert np.abs(s - ref_s).max() <= 2.3e-16
    assert np.abs(c - ref_c).max() <= 2.3e-16
    s2, c2 = np.empty_like(x), np.empty_like(x)
    _sin_cos_all(-x, s2, c2)
    assert np.array_equal(s2, -s) and np.array_equal(c2, c)     # odd and even, exactly
    small = np.abs(x) < 0.5                                      # and relative where sin is small
    assert _ulps(s[small], ref_s[small]).max() <= 2.0


def test_special_values():
    x = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, 1e300])
    a, s, c = np.empty_like(x), np.empty_like(x), np.empty_like(x)
    _atan_all(x, a)
    _sin_cos_all(x, s, c)
    assert a[0] == 0.0 and not math.copysign(1.0, a[0]) < 0 and math.copysign(1.0, a[1]) < 0
    assert a[2] == math.pi / 2 and a[3] == -math.pi / 2 and math.isnan(a[4])
    assert a[5] == 5e-324 and a[6] == math.pi / 2
    assert s[0] == 0.0 and math.copysign(1.0, s[1]) < 0 and c[0] == 1.0 and c[1] == 1.0
    assert all(math.isnan(v) for v in (s[2], s[3], s[4], c[2], c[3], c[4]))


def test_coefficients_are_the_fits():
    atan, sin, cos = elementary_fit.coefficients()
    assert atan == el.ATAN and sin == el.SIN and cos == el.COS


@pytest.mark.parametrize("x", [0.3, -1.7, 12.0, -400.0])
def test_compiled_inline_and_python_agree(x):
    """The numba functions are inlined where they are used; called from Python they give
    the same bits as inside compiled code."""
    out = np.empty(1)
    _atan_all(np.array([x]), out)
    assert el.atan(x) == out[0]


def test_the_study_replaces_every_libm_call(tmp_path):
    """simd_study.lanes_variant rewrites magic_formula.py: no arctan, sine or cosine of
    libm's is left in the copy (one would keep LLVM from vectorizing the loop)."""
    sys.path.insert(0, str(Path(__file__).parent))
    import simd_study

    simd_study.lanes_variant(str(tmp_path))
    src = (tmp_path / "mf_lanes.py").read_text()
    assert "import elementary as el" in src
    assert not any(call in src for call in simd_study.LIBM_CALLS)
    assert "el.atan(" in src and "el.sin(" in src and "el.cos(" in src

"""arctan, sine and cosine as branch-free polynomials, for tests/core/simd_study.py: with
these in place of libm's, numba computes the Magic Formula's forces of four corners side
by side in AVX2 registers (libm's calls stop LLVM's loop vectorizer: llvmlite has no
vector math library). A measurement, not shipped code.

Called one at a time they are no faster than glibc's (3-10 ns each here, like
glibc's): the gain is only in the vectorized loop.

Accuracy (tests/core/test_simd_elementary.py, against glibc's, which is within 1 ulp of
the exact values): arctan within 2 ulp everywhere; sine and cosine within 2.3e-16
absolute for |x| <= REDUCE_MAX (1e5; beyond it the reduction loses digits: the Magic
Formula's arguments, C arctan(...), are a few radians). Exact at 0 with its sign, odd and
even symmetry exact, arctan(+-inf) = +-pi/2 rounded, NaN in NaN out.

Method: Cody and Waite's scheme.
* arctan x: t = min(|x|, 1/|x|) (arctan x = pi/2 - arctan(1/x)); above tan(pi/8),
  u = (t - 1)/(t + 1) and pi/4 is added back; on |u| <= tan(pi/8), arctan u =
  u + u z Pa(z), z = u^2; the sign of x restored by copysign.
* sine and cosine: n = round(2x/pi), r = x - n pi/2 with pi/2 split in three parts (the
  first two with 33 significant bits, so that n times them is exact for |n| < 2^20);
  on |r| <= pi/4, sin r = r + r z Ps(z) and cos r = 1 - z/2 + z^2 Pc(z); the quadrant
  n mod 4 picks and signs them.
Every choice is a select: no data-dependent branch. The polynomials Pa, Ps, Pc are
least-squares fits of relative error on those ranges, made by elementary_fit.py (the
test checks these constants are its output).
"""
from __future__ import annotations

import math

from numba import njit

_JIT = dict(cache=True, nogil=True, error_model="numpy")

# elementary_fit.py: constant term first
ATAN = (-0.3333333333333324, 0.19999999999897478, -0.1428571426595309, 0.1111110962800865,
        -0.09090852303170467, 0.07691050903408732, -0.0664957179468118, 0.05736091548025829,
        -0.04482589132175023, 0.022740899439452785)
SIN = (-0.16666666666666666, 0.008333333333333331, -0.00019841269841265027, 2.7557319219312613e-06,
       -2.5052106224154404e-08, 1.6058530424872803e-10, -7.586632631912777e-13)
COS = (0.041666666666666664, -0.0013888888888888887, 2.4801587301584632e-05, -2.755731922139311e-07,
       2.0876755788044938e-09, -1.1470460450438793e-11, 4.745848289083854e-14)

TAN_PI_8 = 0.41421356237309503
PI_4 = 0.7853981633974483
PI_2 = 1.5707963267948966           # pi/2 rounded, and what it leaves out
PI_2_LO = 6.123233995736766e-17
PI_2_1 = 1.5707963267341256         # pi/2 = PI_2_1 + PI_2_2 + PI_2_3 (33, 33, 53 bits)
PI_2_2 = 6.077100506303966e-11
PI_2_3 = 2.0222662487959506e-21
TWO_OVER_PI = 0.6366197723675814
REDUCE_MAX = 1e5                    # |x| up to which sine and cosine keep their accuracy


@njit(**_JIT)
def atan(x):
    """arctan x [rad], within 2 ulp."""
    ax = abs(x)
    inv = ax > 1.0
    ia = 1.0 / ax
    t = ia if inv else ax
    mid = t > TAN_PI_8
    u_mid = (t - 1.0) / (t + 1.0)
    u = u_mid if mid else t
    z = u * u
    a = ATAN
    q = ((((((((a[9] * z + a[8]) * z + a[7]) * z + a[6]) * z + a[5]) * z + a[4]) * z + a[3]) * z
          + a[2]) * z + a[1]) * z + a[0]
    r = u + u * z * q
    r_mid = r + PI_4
    r = r_mid if mid else r
    r_inv = (PI_2 - r) + PI_2_LO
    r = r_inv if inv else r
    return math.copysign(r, x)


@njit(**_JIT)
def _reduced(x):
    """(sin r, cos r, n mod 4) with x = r + n pi/2, |r| <= pi/4 (|x| <= REDUCE_MAX)."""
    y = x * TWO_OVER_PI
    n = math.copysign(math.floor(abs(y) + 0.5), y)     # rounded half away from 0: odd in x
    r = ((x - n * PI_2_1) - n * PI_2_2) - n * PI_2_3
    z = r * r
    s, c = SIN, COS
    ps = ((((s[6] * z + s[5]) * z + s[4]) * z + s[3]) * z + s[2]) * z + s[1]
    pc = ((((c[6] * z + c[5]) * z + c[4]) * z + c[3]) * z + c[2]) * z + c[1]
    sr = r + r * z * (ps * z + s[0])
    sr = x if x == 0.0 else sr      # sin(-0) = -0
    cr = 1.0 - 0.5 * z + z * z * (pc * z + c[0])
    return sr, cr, int(n) & 3


@njit(**_JIT)
def sin(x):
    """sin x, within 2.3e-16 absolute for |x| <= REDUCE_MAX."""
    sr, cr, m = _reduced(x)
    v = cr if m & 1 else sr
    v_neg = -v
    return v_neg if m & 2 else v


@njit(**_JIT)
def cos(x):
    """cos x, within 2.3e-16 absolute for |x| <= REDUCE_MAX."""
    sr, cr, m = _reduced(x)
    v = sr if m & 1 else cr
    v_neg = -v
    return v_neg if (m + 1) & 2 else v

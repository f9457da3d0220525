"""Where the coefficients of elementary.py (the SIMD study's arctan, sine and cosine) come
from: a least-squares fit, in the standard library's decimal arithmetic (80 digits), of
the part of each function beyond its leading terms, run by hand or by
tests/core/test_simd_elementary.py:

    python tests/core/simd_study/elementary_fit.py     # prints the three tuples, about a second

On the reduced argument ranges of elementary.py (|u| <= tan(pi/8) for arctan, |r| <= pi/4
for sine and cosine), with z = u^2 or r^2:

    arctan u = u + u z Pa(z)          Pa(0) = -1/3,   degree 9
    sin r    = r + r z Ps(z)          Ps(0) = -1/6,   degree 6
    cos r    = 1 - z/2 + z^2 Pc(z)    Pc(0) = 1/24,   degree 6

Each P is fitted to the exact function (Taylor series summed to 80 digits) at 400
Chebyshev points in z, weighted by 1/|P| (relative error), the powers of z scaled to [0, 1]
for the normal equations' sake; the coefficients are then rounded to double. At these
degrees the functions evaluated in double stay within 2 ulp (arctan) and 2.3e-16 absolute
(sine, cosine) of glibc's (test_simd_elementary.py).
"""
from decimal import Decimal, getcontext

DIGITS = 80
POINTS = 400


def _pi():
    """pi to the context's precision (Machin: 16 atan(1/5) - 4 atan(1/239))."""
    return 16 * _atan_series(Decimal(1) / 5) - 4 * _atan_series(Decimal(1) / 239)


def _atan_series(u):
    total, term, k, z = Decimal(0), u, 0, u * u
    eps = Decimal(10) ** -(DIGITS + 5)
    while abs(term) > eps:
        total += term / (2 * k + 1) if k % 2 == 0 else -term / (2 * k + 1)
        term *= z
        k += 1
    return total


def _sin_cos_series(r):
    s, c, term, k = Decimal(0), Decimal(0), Decimal(1), 0
    eps = Decimal(10) ** -(DIGITS + 5)
    while k < 4 or abs(term) > eps:   # term = r^k / k!
        if k % 4 == 0:
            c += term
        elif k % 4 == 1:
            s += term
        elif k % 4 == 2:
            c -= term
        else:
            s -= term
        k += 1
        term = term * r / k
    return s, c


def _tail_atan(z):
    if z == 0:
        return Decimal(-1) / 3
    u = z.sqrt()
    return (_atan_series(u) - u) / (u * z)


def _tail_sin(z):
    if z == 0:
        return Decimal(-1) / 6
    r = z.sqrt()
    return (_sin_cos_series(r)[0] - r) / (r * z)


def _tail_cos(z):
    if z == 0:
        return Decimal(1) / 24
    r = z.sqrt()
    return (_sin_cos_series(r)[1] - 1 + z / 2) / (z * z)


def _solve(a, b):
    """a x = b by Gaussian elimination with partial pivoting (lists of Decimals)."""
    n = len(b)
    m = [row[:] + [b[i]] for i, row in enumerate(a)]
    for c in range(n):
        piv = max(range(c, n), key=lambda r: abs(m[r][c]))
        m[c], m[piv] = m[piv], m[c]
        for r in range(c + 1, n):
            f = m[r][c] / m[c][c]
            for k in range(c, n + 1):
                m[r][k] -= f * m[c][k]
    x = [Decimal(0)] * n
    for r in range(n - 1, -1, -1):
        x[r] = (m[r][n] - sum(m[r][k] * x[k] for k in range(r + 1, n))) / m[r][r]
    return x


def fit(tail, z_max, degree):
    """Coefficients (constant first, as doubles) of the weighted least-squares polynomial
    of ``tail`` on [0, z_max]."""
    pi = _pi()
    ts = []                                   # points in t = z / z_max, on [0, 1]
    for i in range(POINTS):
        theta = pi * (2 * i + 1) / (2 * POINTS)
        ts.append((1 - _sin_cos_series(theta)[1]) / 2)
    rows, rhs = [], []
    for t in ts:
        f = tail(t * z_max)
        w = 1 / abs(f)
        rows.append([t ** j * w for j in range(degree + 1)])
        rhs.append(f * w)
    n = degree + 1
    ata = [[sum(r[i] * r[j] for r in rows) for j in range(n)] for i in range(n)]
    atb = [sum(r[i] * y for r, y in zip(rows, rhs)) for i in range(n)]
    c = _solve(ata, atb)
    return tuple(float(cj / z_max ** j) for j, cj in enumerate(c))


def coefficients():
    """(arctan, sine, cosine) coefficient tuples, as elementary.py holds them."""
    getcontext().prec = DIGITS
    pi = _pi()
    t8 = (1 - _sin_cos_series(pi / 4)[1]) / _sin_cos_series(pi / 4)[0]     # tan(pi/8)
    return (fit(_tail_atan, t8 * t8, 9), fit(_tail_sin, (pi / 4) ** 2, 6), fit(_tail_cos, (pi / 4) ** 2, 6))


if __name__ == "__main__":
    for name, c in zip(("ATAN", "SIN", "COS"), coefficients()):
        print(f"{name} = ({', '.join(repr(x) for x in c)})")

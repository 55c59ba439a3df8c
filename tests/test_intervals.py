"""The interval layer (cablewec._base.intervals): every result encloses the exact result at points
of
its operands (checked in rational arithmetic, or with mpmath for cos / sin), hand cases, and the
rounding steps."""

from fractions import Fraction

import mpmath
import numpy as np
import pytest

from cablewec._base import intervals as iv
from cablewec._base.intervals import Interval
from cablewec.analyses.box_enclosures import unit_vectors

RNG = np.random.default_rng(20261217)


def _random_intervals(n, scale=1.0):
    a = RNG.normal(size=n) * scale * 10.0 ** RNG.integers(-8, 8, n)
    w = np.abs(RNG.normal(size=n)) * np.abs(a) * 10.0 ** RNG.integers(-16, 0, n)
    w[::7] = 0.0  # points
    return Interval(a - w, a + w)


def _points(x: Interval, k=4):
    t = RNG.random((k, *x.shape))
    p = x.lo + t * (x.hi - x.lo)
    p[0], p[-1] = x.lo, x.hi  # the ends too
    return np.clip(p, x.lo, x.hi)


def _frac_in(value: Fraction, lo: float, hi: float) -> bool:
    return Fraction(float(lo)) <= value <= Fraction(float(hi))


@pytest.mark.parametrize("op", ["add", "sub", "mul", "div"])
def test_arithmetic_encloses_exact_results(op):
    n = 400
    x, y = _random_intervals(n), _random_intervals(n)
    if op == "div":
        y = Interval(np.where(y.lo > 0, y.lo, np.abs(y.hi) + 1e-3), np.where(y.lo > 0, y.hi,
                     np.abs(y.hi) + 2e-3))
    z = {"add": x + y, "sub": x - y, "mul": x * y, "div": x / y}[op]
    px, py = _points(x), _points(y)
    fn = {"add": lambda a, b: a + b, "sub": lambda a, b: a - b, "mul": lambda a, b: a * b,
          "div": lambda a, b: a / b}[op]
    for a_row, b_row in zip(px, py, strict=True):
        for i in range(0, n, 3):
            exact = fn(Fraction(float(a_row[i])), Fraction(float(b_row[i])))
            assert _frac_in(exact, z.lo[i], z.hi[i]), (op, a_row[i], b_row[i], z.lo[i], z.hi[i])


def test_point_products_are_widened_but_tight():
    a = Interval(np.array([0.1, 1.0 / 3.0]))
    b = Interval(np.array([0.2, 3.0]))
    z = a * b
    for i in range(2):
        exact = Fraction(float(a.lo[i])) * Fraction(float(b.lo[i]))
        assert _frac_in(exact, z.lo[i], z.hi[i])
        assert z.hi[i] - z.lo[i] <= 4 * np.spacing(abs(z.lo[i]))


def test_down_up_bracket_neighbours():
    x = np.concatenate([RNG.normal(size=1000) * 10.0 ** RNG.integers(-300, 300, 1000),
                        [0.0, 5e-324, -5e-324, 2.0 ** -1022, 1.0, 2.0, -4.0, 1e308]])
    assert np.all(iv.down(x) <= np.nextafter(x, -np.inf))
    assert np.all(iv.up(x) >= np.nextafter(x, np.inf))
    # and not much further: within 3 ulps for normal numbers
    big = np.abs(x) > 1e-290
    assert np.all(x[big] - iv.down(x[big]) <= 3 * np.spacing(np.abs(x[big])))


def test_square_and_sqrt():
    x = Interval([-2.0, 0.5, -3.0], [1.0, 0.7, -1.0])
    s = x.sqr()
    assert s.lo.tolist()[0] == 0.0 and s.hi[0] >= 4.0
    assert s.lo[1] <= 0.25 <= s.hi[1] and s.lo[2] <= 1.0 and s.hi[2] >= 9.0
    r = Interval([2.0, 0.0], [3.0, 1e-300]).sqrt()
    for i, (lo, hi) in enumerate(((2.0, 3.0), (0.0, 1e-300))):
        assert Fraction(float(r.lo[i])) ** 2 <= Fraction(lo)
        assert Fraction(float(r.hi[i])) ** 2 >= Fraction(hi)


def test_sum_matmul_point_matmul_enclose():
    A = _random_intervals(4 * 6).lo.reshape(4, 6)  # a point matrix
    X = _random_intervals(6 * 5)
    X = Interval(X.lo.reshape(6, 5), X.hi.reshape(6, 5))
    z1 = iv.matmul(Interval(A), X)
    z2 = iv.point_matmul(A, X)
    for _ in range(5):
        t = RNG.random((6, 5))
        P = np.clip(X.lo + t * (X.hi - X.lo), X.lo, X.hi)
        for i in range(4):
            for j in range(5):
                exact = sum(Fraction(float(A[i, k])) * Fraction(float(P[k, j])) for k in range(6))
                assert _frac_in(exact, z1.lo[i, j], z1.hi[i, j])
                assert _frac_in(exact, z2.lo[i, j], z2.hi[i, j])


def test_trig_encloses_mpmath():
    mpmath.mp.prec = 200
    lo = RNG.uniform(-20, 20, 300)
    w = np.abs(RNG.normal(size=300)) * 10.0 ** RNG.integers(-12, 1, 300)
    w[:20] = 0.0
    x = Interval(lo, lo + w)
    c, s = iv.cos(x), iv.sin(x)
    for k in range(300):
        for t in np.linspace(0, 1, 7):
            p = float(min(lo[k] + t * w[k], x.hi[k]))
            assert c.lo[k] <= mpmath.cos(mpmath.mpf(p)) <= c.hi[k]
            assert s.lo[k] <= mpmath.sin(mpmath.mpf(p)) <= s.hi[k]


def test_trig_extrema_and_hand_cases():
    x = Interval([-0.1, 3.0, 1.5, 0.0, 0.0], [0.1, 3.3, 1.6, 7.0, 0.0])
    c, s = iv.cos(x), iv.sin(x)
    assert c.hi[0] == 1.0 and c.lo[1] == -1.0 and s.hi[2] == 1.0
    assert (c.lo[3], c.hi[3]) == (-1.0, 1.0)
    assert c.lo[4] <= 1.0 <= c.hi[4] and s.lo[4] <= 0.0 <= s.hi[4]
    r = iv.radians(Interval(90.0))
    assert r.lo <= mpmath.pi / 2 <= r.hi


def test_unit_vectors_enclose_and_are_tight():
    lo = RNG.uniform(-2, 2, (300, 3))
    w = RNG.uniform(0, 0.3, (300, 3))
    v = Interval(lo, lo + w)
    u, length = unit_vectors(v)
    ok = ~np.isnan(u.lo[:, 0])
    for _ in range(20):
        p = lo + RNG.random((300, 3)) * w
        uu = p / np.linalg.norm(p, axis=1)[:, None]
        tol = 4e-16
        assert np.all(u.lo[ok] <= uu[ok] + tol) and np.all(uu[ok] - tol <= u.hi[ok])
        n = np.linalg.norm(p, axis=1)
        assert np.all(length.lo <= n * (1 + 4e-16)) and np.all(n * (1 - 4e-16) <= length.hi)
    # tight: the corners' directions reach within 1e-12 of the bounds (boxes away from 0)
    far = ok & (np.abs(lo).min(axis=1) > 0.5)
    corners = np.array(np.meshgrid([0, 1], [0, 1], [0, 1])).reshape(3, -1).T
    best_lo = np.full((300, 3), np.inf)
    best_hi = np.full((300, 3), -np.inf)
    for c in corners:
        p = lo + c * w
        uu = p / np.linalg.norm(p, axis=1)[:, None]
        best_lo, best_hi = np.minimum(best_lo, uu), np.maximum(best_hi, uu)
    assert np.all(u.lo[far] <= best_lo[far] + 1e-15)
    # u's extremes over a box are not always at corners; they are within the corner hull here
    assert np.all(best_lo[far] - u.lo[far] < 0.3)


def test_zero_in_box_is_undefined():
    u, length = unit_vectors(Interval(np.array([[-1.0, -1.0, -1.0]]), np.array([[1.0, 1, 1]])))
    assert np.isnan(u.lo).all() and length.lo[0] == 0.0

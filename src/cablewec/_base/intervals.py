"""Interval arithmetic with outward rounding, vectorised over numpy arrays (private).

An :class:`Interval` holds arrays ``lo`` and ``hi`` of one shape (batch-first, e.g. ``(B, m, 3)``
for the cable directions of B boxes). Every operation returns an interval that contains the exact
(real-number) result of the operation applied to any points of its operands: the *enclosure
property* that :mod:`cablewec.analyses.certify` builds its proofs on (``docs/certify.md``).

Rounding
--------
IEEE 754 double arithmetic rounds ``+ - * /`` and ``sqrt`` to nearest: the computed ``fl(x)`` and
the exact ``x`` are neighbours or equal, so ``x`` lies in ``[prev(fl(x)), next(fl(x))]``
(``numpy.nextafter`` toward -inf / +inf). Each bound is therefore moved outward by one unit in the
last place after every rounded operation (:func:`down`, :func:`up`); negation, ``abs``, ``min`` and
``max`` are exact and are not widened. ``cos`` and ``sin`` are not correctly rounded by every
libm: their bounds are widened by :data:`TRIG_PAD` (absolute), far above the error of any libm in
use (glibc, and numpy's own kernels, document errors of at most 4 ulp of a result below 1 in
magnitude, i.e. at most 4 eps absolute), and clamped to [-1, 1]. Angles in degrees are turned into
radians by an interval multiplication with an enclosure of pi / 180.

A NaN or an infinite bound propagates as an unbounded interval; callers treat a box whose
enclosures are not finite as undecided.
"""

from __future__ import annotations

import math

import numpy as np

EPS = float(np.finfo(float).eps)
#: Absolute widening of cos / sin bounds (see the module docstring): 16 eps.
TRIG_PAD = 16.0 * EPS
#: Enclosure of pi / 180 (the double nearest it and its neighbours bracket the real number).
_PI180 = (np.nextafter(math.pi / 180.0, -np.inf), np.nextafter(math.pi / 180.0, np.inf))
#: Enclosure of pi.
_PI = (np.nextafter(math.pi, -np.inf), np.nextafter(math.pi, np.inf))


#: ``2**-52``: ``|x| * _REL`` is at least the spacing of the doubles next to any normal ``x``.
_REL = 2.0**-52
#: The smallest subnormal, for results at or below the normal range.
_TINY = 5e-324


def down(x):
    """A double at or below the one before ``x`` (toward -inf): a lower bound of the exact
    value of an operation that rounded to nearest gave ``x``.

    ``x - |x| 2**-52 - 2**-1074`` instead of ``numpy.nextafter`` (faster:
    docs/performance.md): ``|x| 2**-52`` is exact (a power-of-two scaling, or it underflows and
    the subnormal step takes over) and at least one spacing of the doubles below ``x``, so the
    exact ``x - |x| 2**-52`` is at or below the double before ``x``, and rounding to nearest
    (monotone) cannot bring it above that
    double; subtracting the smallest subnormal covers ``x`` zero or subnormal. An infinite bound
    of the wrong sign becomes NaN, which every test reads as "not decided".
    """
    return x - np.abs(x) * _REL - _TINY


def up(x):
    """A double at or above the one after ``x`` (toward +inf); see :func:`down`."""
    return x + np.abs(x) * _REL + _TINY


class Interval:
    """Arrays of closed intervals ``[lo, hi]`` (same shape), outward rounded.

    Parameters
    ----------
    lo, hi : array_like
        Bounds; ``hi`` defaults to ``lo`` (a point, exact).

    Examples
    --------
    >>> x = Interval(0.1, 0.2)
    >>> y = x * x - x
    >>> bool(y.lo <= 0.15 * 0.15 - 0.15 <= y.hi)
    True
    """

    __slots__ = ("lo", "hi")
    __array_priority__ = 1000  # numpy array <op> Interval defers to Interval's reflected ops

    def __init__(self, lo, hi=None):
        self.lo = np.asarray(lo, float)
        self.hi = self.lo if hi is None else np.asarray(hi, float)

    # -- structure ---------------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, ...]:
        return np.broadcast_shapes(self.lo.shape, self.hi.shape)

    @property
    def is_point(self) -> bool:
        """True for a point interval built as one (``lo`` and ``hi`` the same array)."""
        return self.hi is self.lo

    def __getitem__(self, key) -> Interval:
        lo = np.broadcast_to(self.lo, self.shape)[key]
        return Interval(lo) if self.is_point else \
            Interval(lo, np.broadcast_to(self.hi, self.shape)[key])

    def mid(self) -> np.ndarray:
        """A point inside each interval (not a bound of anything)."""
        return 0.5 * self.lo + 0.5 * self.hi

    def mag(self) -> np.ndarray:
        """``max |x|`` over each interval (exact)."""
        return np.maximum(np.abs(self.lo), np.abs(self.hi))

    def mig(self) -> np.ndarray:
        """``min |x|`` over each interval (exact; 0 if it contains 0)."""
        return np.where((self.lo <= 0) & (self.hi >= 0), 0.0,
                        np.minimum(np.abs(self.lo), np.abs(self.hi)))

    def finite(self) -> np.ndarray:
        return np.isfinite(self.lo) & np.isfinite(self.hi)

    # -- arithmetic --------------------------------------------------------------------------
    def __neg__(self) -> Interval:
        return Interval(-self.hi, -self.lo)

    def __add__(self, other) -> Interval:
        o = as_interval(other)
        return Interval(down(self.lo + o.lo), up(self.hi + o.hi))

    __radd__ = __add__

    def __sub__(self, other) -> Interval:
        o = as_interval(other)
        return Interval(down(self.lo - o.hi), up(self.hi - o.lo))

    def __rsub__(self, other) -> Interval:
        return as_interval(other) - self

    def __mul__(self, other) -> Interval:
        o = as_interval(other)
        if self.is_point or o.is_point:  # two products instead of four
            a, b = (self, o) if self.is_point else (o, self)
            x, y = a.lo * b.lo, a.lo * b.hi
            with np.errstate(invalid="ignore"):
                return Interval(down(np.minimum(x, y)), up(np.maximum(x, y)))
        p = (self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi)
        with np.errstate(invalid="ignore"):  # 0 * inf: NaN, an unbounded result
            lo = np.minimum(np.minimum(p[0], p[1]), np.minimum(p[2], p[3]))
            hi = np.maximum(np.maximum(p[0], p[1]), np.maximum(p[2], p[3]))
        return Interval(down(lo), up(hi))

    __rmul__ = __mul__

    def __truediv__(self, other) -> Interval:
        """Division by an interval that excludes 0 (one that contains 0: unbounded, NaN)."""
        return self * as_interval(other).reciprocal()

    def reciprocal(self) -> Interval:
        ok = (self.lo > 0) | (self.hi < 0)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            lo = np.where(ok, down(1.0 / self.hi), np.nan)
            hi = np.where(ok, up(1.0 / self.lo), np.nan)
        return Interval(lo, hi)

    def sqr(self) -> Interval:
        """``x**2`` (the tight square, not ``x * x``: 0 when the interval contains 0)."""
        a2 = self.lo * self.lo
        b2 = self.hi * self.hi
        hi = up(np.maximum(a2, b2))
        lo = np.where((self.lo <= 0) & (self.hi >= 0), 0.0, down(np.minimum(a2, b2)))
        return Interval(np.maximum(lo, 0.0), hi)

    def sqrt(self) -> Interval:
        """Square root of a non-negative interval (a negative lower bound is read as 0)."""
        lo = np.maximum(down(np.sqrt(np.maximum(self.lo, 0.0))), 0.0)
        with np.errstate(invalid="ignore"):
            hi = up(np.sqrt(self.hi))
        return Interval(lo, hi)

    def abs(self) -> Interval:
        return Interval(self.mig(), self.mag())

    def sum(self, axis) -> Interval:
        """Sum along ``axis``, one outward step per addition."""
        lo = np.moveaxis(np.broadcast_to(self.lo, self.shape), axis, 0)
        hi = np.moveaxis(np.broadcast_to(self.hi, self.shape), axis, 0)
        slo, shi = lo[0], hi[0]
        for k in range(1, lo.shape[0]):
            slo = down(slo + lo[k])
            shi = up(shi + hi[k])
        return Interval(slo, shi)

    def contains(self, x) -> np.ndarray:
        x = np.asarray(x, float)
        return (self.lo <= x) & (x <= self.hi)

    def __repr__(self) -> str:
        return f"Interval(lo={self.lo!r}, hi={self.hi!r})"


def as_interval(x) -> Interval:
    """An :class:`Interval`, or the exact point interval of a number / array."""
    return x if isinstance(x, Interval) else Interval(x)


def stack(items, axis: int = -1) -> Interval:
    """Stack intervals of one shape along a new axis (as ``numpy.stack``)."""
    items = [as_interval(i) for i in items]
    shape = np.broadcast_shapes(*(i.shape for i in items))
    return Interval(np.stack([np.broadcast_to(i.lo, shape) for i in items], axis),
                    np.stack([np.broadcast_to(i.hi, shape) for i in items], axis))


def dot(a: Interval, b: Interval, axis: int = -1) -> Interval:
    """``sum(a * b)`` along ``axis`` (broadcasting), enclosed."""
    return (as_interval(a) * as_interval(b)).sum(axis)


def matmul(A: Interval, B: Interval) -> Interval:
    """``A @ B`` for interval matrices ``(..., i, k)`` and ``(..., k, j)``."""
    A, B = as_interval(A), as_interval(B)
    return (expand(A, (..., slice(None), slice(None), None))
            * expand(B, (..., None, slice(None), slice(None)))).sum(-2)


def matvec(A: Interval, x: Interval) -> Interval:
    """``A @ x`` for interval matrices ``(..., i, k)`` and vectors ``(..., k)``."""
    A, x = as_interval(A), as_interval(x)
    return (A * expand(x, (..., None, slice(None)))).sum(-1)


def expand(x: Interval, key) -> Interval:
    """``x`` indexed by ``key`` (new axes, slices) without broadcasting; a point stays one."""
    return Interval(x.lo[key]) if x.is_point else Interval(x.lo[key], x.hi[key])


def radians(deg: Interval) -> Interval:
    """Degrees to radians: an enclosure of ``deg * pi / 180`` (pi / 180 itself enclosed)."""
    return as_interval(deg) * Interval(_PI180[0], _PI180[1])


def _extremum_inside(lo, hi, offset: float) -> np.ndarray:
    """Whether some ``offset + 2 k pi`` (k integer) may lie in ``[lo, hi]`` (radians).

    Decided conservatively: the candidate k come from rounded divisions, and a point within a
    relative 1e-12 margin of an end counts as inside (claiming an extremum inside only widens the
    result)."""
    two_pi = 2.0 * _PI[1]
    margin = 1e-12 * (1.0 + np.maximum(np.abs(lo), np.abs(hi)))
    k = np.ceil((lo - margin - offset) / two_pi)
    # the smallest candidate at or above lo, and its neighbour (rounding of k may be off by one)
    inside = np.zeros(np.shape(lo), bool)
    for dk in (-1.0, 0.0, 1.0):
        kk = k + dk
        lo_c = offset + kk * 2.0 * _PI[0]
        hi_c = offset + kk * 2.0 * _PI[1]
        cand_lo = np.minimum(lo_c, hi_c) - margin
        cand_hi = np.maximum(lo_c, hi_c) + margin
        inside |= (cand_hi >= lo) & (cand_lo <= hi)
    return inside


def cos(x: Interval) -> Interval:
    """Enclosure of ``cos`` over each interval (radians), widened by :data:`TRIG_PAD`."""
    x = as_interval(x)
    lo, hi = np.broadcast_to(x.lo, x.shape), np.broadcast_to(x.hi, x.shape)
    ca, cb = np.cos(lo), np.cos(hi)
    rlo = np.minimum(ca, cb) - TRIG_PAD
    rhi = np.maximum(ca, cb) + TRIG_PAD
    rhi = np.where(_extremum_inside(lo, hi, 0.0), 1.0, rhi)
    rlo = np.where(_extremum_inside(lo, hi, math.pi), -1.0, rlo)
    wide = ~((hi - lo) < 6.0)  # a whole turn (or NaN): [-1, 1]
    return Interval(np.where(wide, -1.0, np.maximum(rlo, -1.0)),
                    np.where(wide, 1.0, np.minimum(rhi, 1.0)))


def sin(x: Interval) -> Interval:
    """Enclosure of ``sin`` over each interval (radians): ``cos(x - pi/2)`` would round, so the
    extrema are located directly (maximum at pi/2, minimum at -pi/2)."""
    x = as_interval(x)
    lo, hi = np.broadcast_to(x.lo, x.shape), np.broadcast_to(x.hi, x.shape)
    sa, sb = np.sin(lo), np.sin(hi)
    rlo = np.minimum(sa, sb) - TRIG_PAD
    rhi = np.maximum(sa, sb) + TRIG_PAD
    rhi = np.where(_extremum_inside(lo, hi, 0.5 * math.pi), 1.0, rhi)
    rlo = np.where(_extremum_inside(lo, hi, -0.5 * math.pi), -1.0, rlo)
    wide = ~((hi - lo) < 6.0)
    return Interval(np.where(wide, -1.0, np.maximum(rlo, -1.0)),
                    np.where(wide, 1.0, np.minimum(rhi, 1.0)))


def point_matmul(a: np.ndarray, X: Interval) -> Interval:
    """``a @ X`` for a point matrix ``a`` ``(..., i, k)`` and interval matrices ``(..., k, j)``,
    by BLAS with an a-priori rounding bound.

    The lower bound is the dot product ``a+ @ lo + a- @ hi`` (``a+``, ``a-`` the positive and
    negative parts), the upper ``a+ @ hi + a- @ lo``: exact bounds in real arithmetic. Computed in
    floating point in any order (BLAS may block and fuse), a dot product of length ``2k`` is within
    ``gamma_2k sum |terms| <= gamma_2k (|a| @ mag X)`` of the exact value (Higham, *Accuracy and
    Stability of Numerical Algorithms*, 2nd ed., eq. 3.5; ``gamma_r = r u / (1 - r u)``,
    ``u = 2**-53``). The bound is widened to ``(2k + 2) eps (|a| @ mag X)`` (twice ``gamma_2k``,
    covering the rounding of the bound itself) plus 1e-300 for underflow.
    """
    a = np.asarray(a, float)
    ap, an = np.maximum(a, 0.0), np.minimum(a, 0.0)
    k = a.shape[-1]
    with np.errstate(invalid="ignore"):
        lo = np.matmul(ap, X.lo) + np.matmul(an, X.hi)
        hi = np.matmul(ap, X.hi) + np.matmul(an, X.lo)
        err = (2 * k + 2) * EPS * np.matmul(np.abs(a), X.mag()) + 1e-300
    return Interval(lo - err, hi + err)

"""The facet test's shared pieces (:mod:`cablewec.analyses.certify`'s box test and
:mod:`cablewec.analyses.tension_proof`'s zonotope test): the facet subsets and normals of a point
generator matrix (hyperplane shifting: Bouchard, Gosselin & Moore 2010; Gouttefarde & Krut 2010),
enclosures of ``nu @ X``, the meet of two enclosures, and the planted-error test hook. The
argument is in ``docs/certify.md``."""

from __future__ import annotations

import itertools

import numpy as np

from cablewec._base import intervals as iv
from cablewec._base.intervals import Interval

#: Test hook, 0 (sound) in the library: tests/test_certify.py sets it to 0.01 to plant an error
#: (the support of the available wrench set enclosed 1% too high, an enclosure 1% too tight) and
#: shows that the sampling test then fails.
PLANTED_ERROR = 0.0


def meet(a: Interval, b: Interval) -> Interval:
    """The intersection of two enclosures of the same quantity (an enclosure too)."""
    return Interval(np.maximum(a.lo, b.lo), np.minimum(a.hi, b.hi))



# -- facet normals --------------------------------------------------------------------------
def facet_subsets(m: int, n: int) -> np.ndarray:
    """Every (n-1)-subset of the m generators, shape ``(J, n - 1)``."""
    return np.array(list(itertools.combinations(range(m), n - 1)), dtype=np.int64)


def facet_normals(Gc: np.ndarray, subsets: np.ndarray) -> Interval:
    """Enclosures of the generalised cross products of the columns ``subsets`` of the point
    matrices ``Gc`` ``(B, n, m)``: ``nu_k = (-1)^k det(M without row k)`` for
    ``M = Gc[:, J]`` ``(n, n-1)``, orthogonal to every column of M. Shape ``(B, J, n)``.

    The minors are computed by Laplace expansion along the columns (minors of the first c
    columns shared), in floating point, beside the same expansion of ``|M|`` with every sign +
    (``P``). An expression of sums and products evaluated in floating point is within
    ``gamma_k P`` of its exact value, k the largest number of operations on a path of its tree
    (Higham, *Accuracy and Stability*, 2nd ed., section 3.1 and Lemma 3.3; ``gamma_k = k u /
    (1 - k u)``, ``u = 2**-53``). A minor of size s has ``k <= sum_{j=2..s} j < s (s + 1) / 2``;
    the bound used, ``s (s + 1) eps P^`` plus 1e-300 with ``P^`` the computed ``P``, is more than
    twice that (covering the rounding of ``P^`` and of the bound)."""
    n = Gc.shape[1]
    M = Gc[:, :, subsets]  # (B, n, J, n-1)
    aM = np.abs(M)
    val = {(r,): M[:, r, :, 0] for r in range(n)}
    mag = {(r,): aM[:, r, :, 0] for r in range(n)}
    size = 1
    for size in range(2, n):
        col = size - 1
        nval, nmag = {}, {}
        for rows in itertools.combinations(range(n), size):
            acc = accm = None
            for pos, r in enumerate(rows):
                rest = rows[:pos] + rows[pos + 1:]
                term = M[:, r, :, col] * val[rest]
                termm = aM[:, r, :, col] * mag[rest]
                if (size - 1 - pos) % 2:
                    term = -term
                acc = term if acc is None else acc + term
                accm = termm if accm is None else accm + termm
            nval[rows], nmag[rows] = acc, accm
        val, mag = nval, nmag
    s = n - 1
    bound = s * (s + 1) * iv.EPS
    comps_lo, comps_hi = [], []
    for k in range(n):
        rows = tuple(r for r in range(n) if r != k)
        v = val[rows] if k % 2 == 0 else -val[rows]
        err = bound * mag[rows] + 1e-300
        comps_lo.append(v - err)
        comps_hi.append(v + err)
    return Interval(np.stack(comps_lo, -1), np.stack(comps_hi, -1))


def nu_dot(nu: Interval, X: Interval) -> Interval:
    """Enclosure of ``nu @ X`` for normals ``(B, J, n)`` known to a few ulps and matrices
    ``(B, n, r)``: ``nu = nu_m + (nu - nu_m)`` with the point ``nu_m`` (the middle) multiplied
    in interval arithmetic and the rest bounded by ``rad(nu) @ mag(X)`` (non-negative terms: a
    float sum of n of them is within ``n eps`` of the exact one, bounded above by the factor
    ``1 + 4 n eps``). Faster than the interval product and as tight for thin ``nu``."""
    nm = nu.mid()
    nr = iv.up(np.maximum(nu.hi - nm, nm - nu.lo))
    core = iv.point_matmul(nm, X)
    n = nu.shape[-1]
    with np.errstate(invalid="ignore"):
        rad = np.matmul(nr, X.mag()) * (1.0 + 4.0 * n * iv.EPS) + 1e-300
    return core + Interval(-rad, rad)



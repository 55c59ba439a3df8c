"""Named scratch space of the compiled kernels.

One convention for every kernel (zonotope, planar, sections, tiny LP):

* The work arrays a thread needs are allocated once per chunk of poses by a ``new_*`` function
  below, grouped by concept into namedtuples; nothing is unpacked by position.
* Functions called once per chunk or per pose take bundles (``pose_facets(..., facets, elim,
  z0)``); the hot helpers called per direction or per simplex step take the arrays they use, and
  their callers unpack the bundles by field name *before* the loop (``C, hp, hm, good =
  f.C, f.hp, f.hm, f.good``). Reading a field takes a reference (an atomic increment and
  decrement) that numba does not prune across loops and branches: bundles handed to the
  per-direction helpers made the planar path and the tiny LP slower (docs/performance.md).
* A ``prange`` body never reads a bundle's fields: it calls one serial chunk function that
  allocates and uses them. numba's parallel passes do not see that a namedtuple's field is the
  array it holds and drop writes through it as dead code (numba 0.68: an inlined helper filling
  ``bundle.tau`` in a ``prange`` loop left it unwritten).

Shapes: K facet pairs, n wrench components, m cables.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

#: The facet set of Z at a pose: unit normals ``C`` ``(K, n)``, support values ``hp``, ``hm``
#: ``(K,)`` and ``good`` ``(K,)`` (False: the subset is dependent and gives no facet).
Facets = namedtuple("Facets", ["C", "hp", "hm", "good"])

#: Work arrays of a null vector by complete pivoting: ``A`` ``(n-1, n)``, ``perm`` (int) and
#: ``x`` ``(n,)``.
Elimination = namedtuple("Elimination", ["A", "perm", "x"])

#: Tensions recovered from a supporting facet: ``tau`` ``(m,)``, the point ``wstar`` ``(n,)`` they
#: must reach, and the square system of the subset's own tensions: ``inJ`` ``(m,)`` (bool),
#: ``M`` ``(n-1, n-1)``, ``b``, ``y`` ``(n-1,)``, ``perm`` ``(n,)`` (int).
Tensions = namedtuple("Tensions", ["tau", "wstar", "inJ", "M", "b", "y", "perm"])

#: The line ``w0 + t e`` against the facets: ``av[k] = c_k.e``, ``bv[k] = c_k.w0`` ``(K,)``.
Slabs = namedtuple("Slabs", ["av", "bv"])

#: Each facet's tension system factored once per pose (many directions): the LU factors
#: ``LU`` ``(K, n-1, n-1)`` and pivots ``piv`` ``(K, n-1)`` of the minor without row ``drop[k]``
#: (-1: singular), and the signs ``sgn`` ``(K, m)`` of ``c_k.s_i``.
Factors = namedtuple("Factors", ["LU", "piv", "drop", "sgn"])

#: Facet selection in basis coordinates (n > 3): ``G = B^-1 S`` ``(n, m)``, ``Binv`` ``(n, n)``,
#: the basis column of each row ``bcol`` ``(n,)`` and row of each column ``brow`` ``(m,)``, the
#: centre ``z0b`` ``(n,)`` in basis coordinates; the sparse normals ``Yv``, ``Ys`` ``(K, n)``
#: with ``ny`` ``(K,)`` non-zeros and their support values ``hp``, ``hm``, ``good`` ``(K,)``;
#: work arrays ``nbc`` (int), ``coln`` ``(m,)``, ``NJ`` (int), ``Ms`` ``(n, n)``, ``ys``; the
#: direction and point in basis coordinates ``ep``, ``wp``, and a world normal ``c`` ``(n,)``.
BasisFacets = namedtuple("BasisFacets", ["G", "Binv", "bcol", "brow", "z0b", "Yv", "Ys", "ny",
                                         "hp", "hm", "good", "nbc", "coln", "NJ", "Ms", "ys",
                                         "ep", "wp", "c"])

#: Everything one thread of :func:`cablewec._kernels.zonotope.all_fixed_from_w` works in: the
#: bundles above and the centre of Z, ``z0`` ``(n,)``.
ZonotopeScratch = namedtuple("ZonotopeScratch", ["facets", "elim", "tensions", "slabs",
                                                 "factors", "basis", "z0"])

#: One thread of the tiny-LP simplex: the float matrix ``ws`` and the integer matrix ``iw``
#: whose rows are named by the layout constants of :mod:`cablewec._kernels.tiny_lp`.
LpScratch = namedtuple("LpScratch", ["ws", "iw"])


@njit(cache=True, inline="always")
def facets_at(sets, p):
    """The :class:`Facets` of pose p from a bundle of per-pose arrays (leading axis P)."""
    return Facets(sets.C[p], sets.hp[p], sets.hm[p], sets.good[p])


@njit(cache=True, inline="always")
def factors_at(sets, p):
    """The :class:`Factors` of pose p from a bundle of per-pose arrays (leading axis P)."""
    return Factors(sets.LU[p], sets.piv[p], sets.drop[p], sets.sgn[p])


@njit(cache=True)
def new_facets(K, n):
    return Facets(np.empty((K, n)), np.empty(K), np.empty(K), np.empty(K, np.bool_))


@njit(cache=True)
def new_elimination(n):
    return Elimination(np.empty((n - 1, n)), np.empty(n, np.int64), np.empty(n))


@njit(cache=True)
def new_tensions(n, m):
    return Tensions(np.empty(m), np.empty(n), np.empty(m, np.bool_), np.empty((n - 1, n - 1)),
                    np.empty(n - 1), np.empty(n - 1), np.empty(n, np.int64))


@njit(cache=True)
def new_slabs(K):
    return Slabs(np.empty(K), np.empty(K))


@njit(cache=True)
def new_factors(K, n, m):
    return Factors(np.empty((K, n - 1, n - 1)), np.empty((K, n - 1), np.int64),
                   np.empty(K, np.int64), np.empty((K, m)))


@njit(cache=True)
def new_basis_facets(K, n, m):
    return BasisFacets(np.empty((n, m)), np.empty((n, n)), np.empty(n, np.int64),
                       np.empty(m, np.int64), np.empty(n), np.empty((K, n)),
                       np.empty((K, n), np.int64), np.empty(K, np.int64), np.empty(K),
                       np.empty(K), np.empty(K, np.bool_), np.empty(m, np.int64), np.empty(m),
                       np.empty(n, np.int64), np.empty((n, n)), np.empty(n), np.empty(n),
                       np.empty(n), np.empty(n))


@njit(cache=True)
def new_zonotope_scratch(K, n, m):
    return ZonotopeScratch(new_facets(K, n), new_elimination(n), new_tensions(n, m),
                           new_slabs(K), new_factors(K, n, m), new_basis_facets(K, n, m),
                           np.empty(n))


@njit(cache=True)
def new_lp_scratch(nrow, width, nint):
    """Zeroed ``ws`` ``(nrow, width)`` and ``iw`` ``(nint, width)``."""
    return LpScratch(np.zeros((nrow, width)), np.zeros((nint, width), np.int64))

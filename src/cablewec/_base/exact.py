"""Correctly rounded dot products, for the numbers printed from one LP's tensions.

``a @ tau`` in floating point rounds each product, and BLAS may fuse multiply and add: four
tensions pinned at 10 N on a symmetric layout give ``6.7e-16`` instead of the exact 0.
:func:`exact_matvec` computes ``A @ x`` exactly in rational arithmetic and rounds once, so a
value that is 0 for the LP's data is printed as 0. It is for one pose's handful of numbers (the
reference's value, the achieved wrench), not for batches.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np


def exact_matvec(A, x) -> np.ndarray:
    """``A @ x`` correctly rounded: ``A`` ``(r, k)``, ``x`` ``(k,)`` -> ``(r,)``.

    Examples
    --------
    >>> a = np.array([[-0.0015624999999999999, 0.0015624999999999999] * 2])
    >>> float(exact_matvec(a, [5120.0, 5120.0, 5120.0, 5120.0])[0])
    0.0
    """
    A = np.atleast_2d(np.asarray(A, float))
    xs = [Fraction(float(v)) for v in np.asarray(x, float)]
    if not all(np.isfinite(A.ravel())):
        return A @ np.asarray(x, float)
    return np.array([float(sum((Fraction(float(a)) * v for a, v in zip(row, xs, strict=True)),
                               Fraction(0))) for row in A])

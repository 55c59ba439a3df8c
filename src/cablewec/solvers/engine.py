"""The exact fast engine (placeholder: hands every case to HiGHS and marks it)."""

from __future__ import annotations

import numpy as np

from ..result import BY_HIGHS


def solve_batch(W, frames, query, *, want_tensions=False):
    """Solve Eq. 7 for wrench matrices ``(P, n, m+1)`` and frames ``(D, n, n)``.

    Returns values ``(P, D)``, status ``(P, D)``, solver ``(P, D)``, tensions ``(P, D, m)``/None.
    """
    from ..evaluate import reference_batch

    v, s, t = reference_batch(W, frames, query, want_tensions=want_tensions)
    return v, s, np.full(s.shape, BY_HIGHS, dtype=np.int8), t

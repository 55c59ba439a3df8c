"""The tolerances of :mod:`cablewec._base.tolerances` as the compiled kernels take them.

Compiled code never reads a tolerance as a numba global (numba freezes globals into its on-disk
cache, and a change in :mod:`cablewec._base.tolerances` would meet stale code): each kernel takes a
float64 vector of them as an argument. A kernel family declares its *layout* here once -- the
names, in order, and the index of each -- and :func:`tolerance_vector` builds the vector from it.
"""

from __future__ import annotations

import numpy as np

#: The zonotope kernels (:mod:`.zonotope`, :mod:`.planar`, ...): ENGINE_TENSION_RTOL is made
#: absolute by the tension scale (max t_max).
ZONOTOPE = ("ENGINE_NORMAL_RTOL", "ENGINE_CERT_RTOL", "ENGINE_MARGIN_RTOL", "ENGINE_GRAZING_COS",
            "ENGINE_TENSION_RTOL")
Z_NORMAL, Z_CERT, Z_MARGIN, Z_GRAZING, Z_TENSION = range(len(ZONOTOPE))

#: The extremes over all directions (:mod:`.sections`).
SECTIONS = ("ENGINE_NORMAL_RTOL", "EXTREMES_BOUNDARY_RTOL", "EXTREMES_NORMAL_RTOL",
            "EXTREMES_FLAT_RTOL")
S_NORMAL, S_BOUNDARY, S_QUALITY, S_FLAT = range(len(SECTIONS))

#: The tiny-LP simplex (:mod:`.tiny_lp`; its vector goes on with the scaled bounds).
TINY_LP = ("TINY_LP_PIVOT_TOL", "TINY_LP_PRICE_TOL", "TINY_LP_HARRIS_TOL", "TINY_LP_PHASE1_TOL",
           "TINY_LP_PRIMAL_RTOL", "TINY_LP_GAP_RTOL", "TINY_LP_COND_MAX", "TINY_LP_INFEAS_RTOL",
           "TINY_LP_MAX_PIVOTS_PER_COLUMN", "TINY_LP_DEGENERATE_PIVOTS_BEFORE_BLAND",
           "TINY_LP_ROW_RTOL", "TINY_LP_KNIFE_RTOL", "TINY_LP_KNIFE_FLOOR")
(L_PIVOT, L_PRICE, L_HARRIS, L_PHASE1, L_PRIMAL, L_GAP, L_COND, L_INFEAS, L_ITER, L_DEGEN,
 L_ROWTOL, L_KNIFE, L_KNIFE0) = range(len(TINY_LP))


def tolerance_vector(layout: tuple[str, ...], scales: dict[str, float] | None = None):
    """The tolerances named in ``layout``, in its order, as a float64 vector; a tolerance named
    in ``scales`` is multiplied by its scale (a relative tolerance made absolute)."""
    from cablewec._base import tolerances as tol

    scales = scales or {}
    return np.array([float(getattr(tol, name)) * scales[name] if name in scales
                     else float(getattr(tol, name)) for name in layout])


def zonotope_tolerances(t_scale: float) -> np.ndarray:
    """:data:`ZONOTOPE`, the tension tolerance absolute for the tension scale ``t_scale``."""
    return tolerance_vector(ZONOTOPE, {"ENGINE_TENSION_RTOL": max(t_scale, 1e-300)})

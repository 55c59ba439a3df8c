"""The exact fast engine behind ``evaluate(..., solver="auto")``.

It answers the LP of Eq. 7 for many poses and directions at once, in compiled code on every core,
and certifies every answer it gives; a case it cannot certify is handed to the HiGHS reference
(:mod:`cablewec.solvers.highs`) and marked ``BY_HIGHS``. Two paths:

* **all else fixed** (Eq. 4-5, ``query.all_fixed``, the paper's default): ray shooting in the
  available wrench set, a zonotope whose facets follow in closed form from (n-1)-subsets of the
  columns of S (:mod:`cablewec._kernels.zonotope`). One facet set per pose answers every
  direction. An optimum is certified by the tensions of its supporting facet (within bounds,
  reproducing the wrench), an infeasibility by a gap between two valid facet bounds wider than
  their rounding.
* **bounded or free components** (Eq. 6-7): a dense bounded-variable simplex for tiny LPs
  (:mod:`cablewec._kernels.tiny_lp`), which certifies its optima by duality and its
  infeasibilities by a Farkas vector.

All-fixed queries take the zonotope path first -- unless it has far more facets than there are
directions to share them (many cables, few directions: :func:`tiny_lp_first`) -- and a case the
first path cannot settle without being borderline is retried by the other. Degenerate and borderline
cases (Z flat at a rank-deficient pose, a direction grazing a facet, a line touching Z within
the feasibility band) go to HiGHS, as does anything the simplex cannot certify: the engine never
returns an uncertified number. Batches of at most SERIAL_LPS LPs run on one thread.
"""

from __future__ import annotations

import itertools
import math
from contextlib import contextmanager

import numpy as np
from numba import get_num_threads, set_num_threads

from cablewec import _kernels  # noqa: F401  (sets the OpenMP wait policy before threads start)
from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec._base.status import BY_ENGINE, BY_HIGHS, OPTIMAL
from cablewec._kernels import chunk_count
from cablewec._kernels.codes import RETRY, status_of
from cablewec._kernels.facets import wrench_scale_from_python
from cablewec.model.query import Kind, Query, frame_noise
from cablewec.solvers.highs import solve_pairs

#: All-fixed queries go to the tiny-LP simplex first when the zonotope has more than this many
#: facet pairs per direction asked (see :func:`tiny_lp_first`); 0: always, None: never.
TINY_LP_FIRST_FACETS_PER_DIRECTION: int | None = 200
#: Batches of at most this many LPs (poses x directions) run on the calling thread only: waking
#: the worker threads costs tens of microseconds on an idle machine and milliseconds on a busy one.
SERIAL_LPS = 500


# ---------------------------------------------------------------------------------------------
# query data


def facet_subsets(t_min: np.ndarray, t_max: np.ndarray, n: int) -> np.ndarray:
    """The (n-1)-subsets of cables with a tension range (``t_max > t_min``), ``(K, n-1)`` int64.

    A cable whose tension is pinned (``t_min == t_max``) is a zero generator of the zonotope: it
    shifts the centre but spans no facet.
    """
    active = np.flatnonzero(np.asarray(t_max) > np.asarray(t_min))
    count = facet_count(t_min, t_max, n)
    if count > tol.MAX_FACETS:
        raise CablewecError(
            f"{active.size} cables with a tension range span C({active.size}, {n - 1}) = "
            f"{count} facet pairs, more than the {tol.MAX_FACETS} the exact facet method "
            f"enumerates (memory)", field="cables")
    combos = list(itertools.combinations(active.tolist(), n - 1))
    if not combos:
        return np.zeros((0, n - 1), dtype=np.int64)
    return np.ascontiguousarray(np.array(combos, dtype=np.int64))


def facet_count(t_min: np.ndarray, t_max: np.ndarray, n: int) -> int:
    """The number of facet pairs of the zonotope, ``C(m', n - 1)`` for the ``m'`` cables with a
    tension range."""
    active = int(np.sum(np.asarray(t_max) > np.asarray(t_min)))
    return math.comb(active, n - 1) if active >= n - 1 else 0


def fixed_values(query: Query) -> np.ndarray:
    """``v`` ``(n,)``: the query's fixed values in its frame (FIXED components; 0 elsewhere, the
    objective included)."""
    v = np.where(query.kind == Kind.FIXED, query.lo, 0.0)
    v[query.objective_index] = 0.0
    return v


def direction_data(frames: np.ndarray, query: Query) -> tuple[np.ndarray, np.ndarray, float]:
    """The line of an all-fixed query in each frame: ``e`` ``(D, n)`` = the objective axis and
    ``w0`` ``(D, n)`` = the fixed values in world axes (objective 0); and ``|v|``."""
    v = fixed_values(query)
    E = np.ascontiguousarray(frames[:, :, query.objective_index])
    W0 = np.ascontiguousarray(np.einsum("dij,j->di", frames, v))
    return E, W0, float(np.linalg.norm(v))


def wrench_scale(W: np.ndarray, query: Query) -> float:
    """The wrench scale ("wscale" of :mod:`cablewec._base.tolerances`) of the pose ``W`` ``(n,
    m+1)``
    for ``query``: its one definition, :func:`cablewec._kernels.facets.wrench_scale`, with the
    2-norm of :func:`fixed_values`."""
    vnorm = float(np.linalg.norm(fixed_values(query)))
    return float(wrench_scale_from_python(np.asarray(W, dtype=np.float64), query.t_min,
                                          query.t_max, vnorm))


@contextmanager
def _threads_for(lps: int):
    """Run the compiled kernels on one thread for small batches (see SERIAL_LPS)."""
    if lps > SERIAL_LPS:
        yield
        return
    before = get_num_threads()
    set_num_threads(1)
    try:
        yield
    finally:
        set_num_threads(before)


def _validate(frames: np.ndarray, n: int) -> np.ndarray:
    frames = np.ascontiguousarray(frames, dtype=np.float64)
    if frames.ndim != 3 or frames.shape[1:] != (n, n):
        raise ValueError(f"frames must have shape (D, {n}, {n}), got {frames.shape}")
    return frames


# ---------------------------------------------------------------------------------------------
# where the wrench matrices come from


class _Wrenches:
    """The wrench matrices of a batch: given (``W``), or built in compiled code from poses only
    when and where a path needs them (the tiny-LP path takes ``T.T @ W`` built in one pass).

    The compiled geometry knows point anchors only: a robot with swivel pulleys
    (:mod:`cablewec.model.pulleys`) has its W built at once by the reference,
    :func:`cablewec.model.wrench_matrix.wrench_matrix`, and the batch is one of given W."""

    def __init__(self, *, W=None, robot=None, poses=None, query=None):
        if W is None and robot.has_pulleys:
            from cablewec.model.wrench_matrix import wrench_matrix

            W = wrench_matrix(robot, poses, extra_wrench=query.extra_wrench, strict=False)
            robot = poses = None
        self._W = W
        self.robot, self.poses, self.query = robot, poses, query
        if W is not None:
            self.P, self.n, m1 = W.shape
        else:
            from cablewec._kernels import geometry
            from cablewec.model.wrench_matrix import constant_wrench

            self.P, self.n, m1 = poses.shape[0], robot.n, robot.m + 1
            self._we = np.ascontiguousarray(constant_wrench(robot, query.extra_wrench))
            self._geo = geometry.geometry_arrays(robot)
        self.m = m1 - 1

    def full(self) -> np.ndarray:
        """W ``(P, n, m + 1)``."""
        if self._W is None:
            from cablewec._kernels import geometry

            self._W = np.empty((self.P, self.n, self.m + 1))
            if self.P:
                mode, a3, b3, rows, zero = self._geo
                geometry.wrench_batch(self.poses, mode, a3, b3, rows, self._we, zero,
                                      chunk_count(self.P), self._W)
        return self._W

    def subset(self, idx) -> _Wrenches:
        """The same for the poses ``idx``."""
        if self._W is not None:
            return _Wrenches(W=np.ascontiguousarray(self._W[idx]))
        return _Wrenches(robot=self.robot, poses=np.ascontiguousarray(self.poses[idx]),
                         query=self.query)

    def frame_rows(self, T: np.ndarray, out: np.ndarray) -> None:
        """``out[p] = T.T @ W[p]`` (Eq. 3)."""
        from cablewec._kernels import geometry

        if self._W is not None or self.P == 0:
            geometry.frame_rows_batch(self.full(), T, frame_noise(), chunk_count(self.P), out)
        else:
            mode, a3, b3, rows, zero = self._geo
            geometry.frame_wrench_batch(self.poses, mode, a3, b3, rows, self._we, zero, T,
                                        frame_noise(), chunk_count(self.P), out)

    def reference(self, p: int) -> np.ndarray:
        """Pose p's W for HiGHS: from :func:`cablewec.model.wrench_matrix.wrench_matrix` when the
        batch was given as poses."""
        if self.poses is None:
            return self._W[p]
        from cablewec.model.wrench_matrix import wrench_matrix

        return wrench_matrix(self.robot, self.poses[p:p + 1],
                             extra_wrench=self.query.extra_wrench, strict=False)[0]


# ---------------------------------------------------------------------------------------------
# the two compiled paths


def _zonotope(src, frames, query, want):
    """All-else-fixed queries by ray shooting in the zonotope: kernel codes ``(P, D)``."""
    from cablewec._kernels import zonotope as zk
    from cablewec._kernels.tolerance_vectors import zonotope_tolerances

    W = src.full() if isinstance(src, _Wrenches) else src
    P, n, m1 = W.shape
    m = m1 - 1
    D = frames.shape[0]
    E, W0, vnorm = direction_data(frames, query)
    subsets = facet_subsets(query.t_min, query.t_max, n)
    t_lo = np.ascontiguousarray(query.t_min, dtype=np.float64)
    t_hi = np.ascontiguousarray(query.t_max, dtype=np.float64)
    tols = zonotope_tolerances(float(np.max(np.abs(t_hi))))
    values = np.empty((P, D))
    codes = np.empty((P, D), dtype=np.int8)
    taus = np.full((P, D, m), np.nan) if want else np.empty((1, 1, m))
    if P and D:
        if P < 4 * get_num_threads() and D > 1:
            zk.all_fixed_few_poses(W, subsets, t_lo, t_hi, E, W0, vnorm, tols, want,
                                   chunk_count(P * D), values, codes, taus)
        elif n == 3:
            from cablewec._kernels.planar import all_fixed_planar

            all_fixed_planar(W, subsets, t_lo, t_hi, E, W0, vnorm, tols, want, chunk_count(P),
                             values, codes, taus)
        else:
            zk.all_fixed_from_w(W, subsets, t_lo, t_hi, E, W0, vnorm, tols, want, chunk_count(P),
                                values, codes, taus)
    return codes, values, (taus if want else None)


def _tiny_lp(src, frames, query, want):
    """Any query by the certified tiny-LP simplex, one batch of poses per direction; kernel
    codes ``(P, D)`` (uncertified cases RETRY)."""
    from cablewec._kernels.tiny_lp import frame_lp_codes

    src = src if isinstance(src, _Wrenches) else _Wrenches(W=src)
    P, n, m = src.P, src.n, src.m
    D = frames.shape[0]
    values = np.empty((P, D))
    codes = np.empty((P, D), dtype=np.int8)
    taus = np.full((P, D, m), np.nan) if want else None
    if P == 0:
        return codes, values, taus
    M = np.empty((P, n, m + 1))
    kind = np.asarray(query.kind, dtype=np.int8)
    for d in range(D):
        src.frame_rows(frames[d], M)
        with _threads_for(P):
            code, val, tau = frame_lp_codes(M, kind, query.lo, query.hi, query.t_min,
                                            query.t_max, want)
        codes[:, d] = code
        values[:, d] = val
        if want:
            taus[:, d] = tau
    return codes, values, taus


def _retry(path, src, frames, query, want, codes, values, taus):
    """Run ``path`` on the cases marked RETRY, direction by direction, and merge."""
    for d in np.unique(np.nonzero(codes == RETRY)[1]):
        rows = np.flatnonzero(codes[:, d] == RETRY)
        c2, v2, t2 = path(src.subset(rows), frames[d:d + 1], query, want)
        codes[rows, d] = c2[:, 0]
        values[rows, d] = v2[:, 0]
        if want:
            taus[rows, d] = t2[:, 0]


def tiny_lp_first(query: Query, n: int, D: int) -> bool:
    """Route an all-fixed query to the tiny-LP simplex first?

    The zonotope path is preferred: it tells a borderline case (the line touching Z, grazing a
    facet) from a clear one and hands it to HiGHS, and one facet set serves every direction of
    a pose. But its cost grows with the number of facet pairs, K = C(m, n - 1) (cables with a
    tension range), while the simplex's barely grows with m: the zonotope path is the faster
    with few facet pairs per direction, the simplex with many (measured: docs/performance.md).
    So the simplex goes first when ``K > TINY_LP_FIRST_FACETS_PER_DIRECTION * D``: from 12
    spatial cables with one direction per pose (never for the paper's 8), from 21 planar ones;
    the zonotope path then retries what the simplex cannot certify.
    """
    if TINY_LP_FIRST_FACETS_PER_DIRECTION is None:
        return False
    facets = facet_count(query.t_min, query.t_max, n)
    return facets > TINY_LP_FIRST_FACETS_PER_DIRECTION * D


def _solve(src, frames, query, want):
    if query.all_fixed and (src.m < src.n
                            or facet_count(query.t_min, query.t_max, src.n) > tol.MAX_FACETS):
        # fewer cables than dofs (Z is flat: no facet bounds the line), or too many facets to
        # enumerate: the simplex, then HiGHS
        first, second = _tiny_lp, None
    elif query.all_fixed:
        first, second = ((_tiny_lp, _zonotope) if tiny_lp_first(query, src.n, len(frames))
                         else (_zonotope, _tiny_lp))
    else:
        first, second = _tiny_lp, None
    codes, values, taus = first(src, frames, query, want)
    if second is not None and np.any(codes == RETRY):
        _retry(second, src, frames, query, want, codes, values, taus)
    status = status_of(codes)  # HANDOFF, and RETRY left over: HiGHS answers
    who = np.full(codes.shape, BY_ENGINE, dtype=np.int8)
    hand = np.argwhere(status < 0)
    if hand.size:
        pairs = [tuple(x) for x in hand.tolist()]
        who[tuple(hand.T)] = BY_HIGHS
        solve_pairs(src.reference, frames, query, pairs, values, status, taus)
    values[status != OPTIMAL] = np.nan
    if taus is not None:
        taus[status != OPTIMAL] = np.nan
    return values, status, who, taus


# ---------------------------------------------------------------------------------------------
# public entry points


def solve_batch(W, frames, query: Query, *, want_tensions: bool = False):
    """Solve Eq. 7 for wrench matrices ``W`` ``(P, n, m+1)`` and frames ``(D, n, n)``.

    Parameters
    ----------
    W : ndarray, shape (P, n, m + 1)
        Wrench matrices ``[S w_e]`` (Eq. 2); a pose whose W holds NaN is ``invalid_pose``.
    frames : ndarray, shape (D, n, n)
        Direction frames T (Eq. 3).
    query : Query
        The query; its own frame is ignored in favour of ``frames``.
    want_tensions : bool
        Also return optimal tensions.

    Returns
    -------
    values : ndarray, shape (P, D)
        The WEC (NaN unless optimal).
    status : ndarray of int8, shape (P, D)
        :mod:`cablewec.evaluation.result` status codes.
    solver : ndarray of int8, shape (P, D)
        ``BY_ENGINE`` or, where the engine handed the case over, ``BY_HIGHS``.
    tensions : ndarray, shape (P, D, m), or None
        Optimal tensions (NaN unless optimal) when ``want_tensions``.
    """
    W = np.ascontiguousarray(W, dtype=np.float64)
    if W.ndim != 3 or W.shape[1] != len(query.kind) or W.shape[2] != len(query.t_min) + 1:
        raise ValueError(f"W must have shape (P, {len(query.kind)}, {len(query.t_min) + 1}), "
                         f"got {W.shape}")
    frames = _validate(frames, W.shape[1])
    with _threads_for(W.shape[0] * frames.shape[0]):
        return _solve(_Wrenches(W=W), frames, query, bool(want_tensions))


def solve_poses(robot, poses, frames, query: Query, *, want_tensions: bool = False):
    """As :func:`solve_batch` for poses ``(P, pose_dim)`` (radians), W built in compiled code.

    The fast path of :func:`cablewec.evaluation.evaluate`; a case handed to HiGHS gets its W from
    :func:`cablewec.model.wrench_matrix.wrench_matrix`, the reference.
    """
    poses = np.ascontiguousarray(poses, dtype=np.float64)
    frames = _validate(frames, robot.n)
    src = _Wrenches(robot=robot, poses=poses, query=query)
    with _threads_for(poses.shape[0] * frames.shape[0]):
        return _solve(src, frames, query, bool(want_tensions))

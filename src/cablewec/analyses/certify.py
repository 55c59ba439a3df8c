"""Certified WEC over boxes of poses: *proven* / *refuted* / *undecided* (issue 14).

For the paper-default query (every component but the objective fixed, Eq. 7 with ``k = n - 1``)
the WEC at a pose is a ray shot in the available wrench set. In the direction frame
``M = T^T W = [A | b]`` (Eq. 2-3); with ``tau_mid`` the middle of the tension box and the half
generators ``g_i = A_i h_i`` (``h = (t_max - t_min) / 2``) the cables produce
``A tau = c + G s``, ``c = A tau_mid``, ``s in [-1, 1]^m``. The WEC at pose p is at least v iff
some ``f >= v`` has ``d_f(p) = f e + w~ - b(p) - c(p)`` in the symmetric zonotope
``Z0(p) = G(p) [-1, 1]^m`` (e the objective's unit vector, ``w~`` the fixed values).

A box B of poses is tested with interval enclosures of ``A``, ``b`` over B
(:mod:`cablewec.analyses.box_enclosures`, outward rounded):

* **proven** (WEC >= v at every pose of B) -- take the point matrix ``G_c`` (the middle of the
  enclosure of G) and ``Delta_i = G_i(p) - G_c,i`` enclosed over B. For every pose,
  ``Z0_c = G_c [-1,1]^m`` is inside ``Z0(p) + K`` with ``K = {Delta s}``, so by the cancellation
  law of support functions ``Z0_c (-) K`` (the points x with ``x + K`` inside ``Z0_c``) is inside
  ``Z0(p)``. ``G_c`` is a fixed point matrix: its facet normals ``nu_J`` (generalised cross
  products of the (n-1)-subsets J of its columns; hyperplane shifting, Bouchard, Gosselin & Moore
  2010; Gouttefarde & Krut 2010) are enclosed by interval arithmetic on exact data. If for one
  candidate ``f >= v`` and every J::

      sum_i |nu_J . g_c,i|  -  sum_i max |nu_J . Delta_i|  -  max |nu_J . d_f|   >=  0

  over B (lower bounds), and some J has ``sum_i |nu_J . g_c,i| > 0`` (which makes ``G_c`` of rank
  n, so the inequalities of all J are a complete facet description of ``Z0_c``), then
  ``d_f(p) + K`` is inside ``Z0_c`` and ``d_f(p)`` inside ``Z0(p)`` at every pose: proven. The
  rank of ``G(p)`` itself never enters: a box holding a singular pose can be proven.
* **proven**, second test, for boxes of positions (and one angle about a world axis, robots
  with the wrench point at the origin and no lever of the weight) whose centre looks feasible:
  the affine tension policy ``tau_c + K (p - p_c)`` (K from the first-order condition) plus a
  correction shown to exist by the zonotope test on the second-order residual
  (:func:`cablewec.analyses.tension_proof.tension_proof`).
* **refuted** (WEC < v, or infeasible, at every pose) -- for any vector nu,
  ``x in Z0(p)`` implies ``nu . x <= sum_i |nu . g_i(p)|``. With ``F`` an upper bound of
  ``max f`` over B (the support of ``Z0`` along e), if some ``+-nu_J`` has
  ``nu.d_v - sum_i |nu.g_i| + (F - v) min(nu.e, 0) > 0`` over B (lower bound), no ``f`` in
  ``[v, F]`` is feasible (and none above F): refuted. ``F < v`` refutes too.
* **refuted**, second test, for the same kinds of boxes whose centre looks infeasible: an
  affine Farkas certificate ``nu_c + N (p - p_c)`` with ``nu_obj >= 0`` fixed
  (:func:`cablewec.analyses.tension_proof.dual_refutation`).
* otherwise **undecided**; so is any box where a cable may have zero length (its direction is
  undefined there) or an enclosure is not finite.

The loop (branch and prune, Gouttefarde, Daney & Merlet, IEEE T-RO 27(1), 2011) bisects
undecided boxes along their widest axis (relative to the region) until ``depth`` bisections or
every side below ``tolerance``. ``docs/certify.md`` has the argument in full.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from cablewec._base import intervals as iv
from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec._base.intervals import Interval
from cablewec.analyses import box_enclosures, box_facets
from cablewec.analyses import tension_proof as _tension_proof
from cablewec.analyses.box_enclosures import BoxRows, frame_matrices, row_ranges
from cablewec.analyses.box_facets import facet_normals, facet_subsets, meet, nu_dot
from cablewec.analyses.grid import _unknown_axis, base_pose_of, parse_grid, read_ends
from cablewec.analyses.tension_proof import dual_refutation, frame_derivatives, tension_proof
from cablewec.evaluation.evaluate import evaluate
from cablewec.evaluation.result import OPTIMAL
from cablewec.model.features import covers, require_features
from cablewec.model.query import Kind, Query
from cablewec.model.robot import PLANE_AXES, Robot
from cablewec.model.wrench_matrix import weight_lever


class Verdict:
    """What a box of poses is, for the WEC bound ``WEC >= min_value``: plain int codes (not an
    ``IntEnum``, whose numpy lookups can swallow a Ctrl-C: :class:`cablewec.model.query.Kind`)."""

    UNDECIDED = 0
    PROVEN = 1
    REFUTED = 2


VERDICTS = ("undecided", "proven", "refuted")


@dataclass(frozen=True, eq=False)
class Region:
    """A box of poses to certify: gridded axes with their ranges, the rest from a base pose.

    Attributes
    ----------
    names : tuple of str
        Axes, in the order given (pose coordinate names).
    lo, hi : ndarray, shape (k,)
        Their ranges, m and degrees.
    index : tuple of int
        Position of each axis in the pose vector.
    base : ndarray, shape (pose_dim,)
        The pose of the other coordinates, angles in **degrees**.
    dim : int
        Position coordinates of a pose.
    """

    names: tuple[str, ...]
    lo: np.ndarray
    hi: np.ndarray
    index: tuple[int, ...]
    base: np.ndarray
    dim: int

    def is_angle(self, name: str) -> bool:
        return self.index[self.names.index(name)] >= self.dim

    @property
    def measure(self) -> float:
        return float(np.prod(self.hi - self.lo))

    def pose_boxes(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Full pose boxes ``(B, pose_dim)`` (m, degrees) of axis boxes ``(B, k)``."""
        plo = np.broadcast_to(self.base, (lo.shape[0], self.base.size)).copy()
        phi = plo.copy()
        for a, j in enumerate(self.index):
            plo[:, j], phi[:, j] = lo[:, a], hi[:, a]
        return plo, phi

    def to_dict(self) -> dict:
        return {n: {"lo": float(a), "hi": float(b), "unit": "deg" if self.is_angle(n) else "m"}
                for n, a, b in zip(self.names, self.lo, self.hi, strict=True)}


def parse_region(robot: Robot, specs, base_pose=None) -> Region:
    """A :class:`Region` from specs ``AXIS=LO:HI`` (m; angles in degrees), one per axis.

    Parameters
    ----------
    robot : Robot
    specs : list of str
    base_pose : str, array_like or None
        The coordinates not in a spec: a ``--pose`` text (degrees), a pose ``(pose_dim,)`` in
        radians, or None (zero).

    Examples
    --------
    >>> from cablewec.model.robot import Robot
    >>> r = Robot(model="planar", plane="xy", anchors=[[-1, 0], [1, 0], [0, 1]],
    ...           attachments=[[0, 0]] * 3, t_min=0, t_max=1)
    >>> parse_region(r, ["x=-1:1", "y=0:0.5"]).measure
    1.0
    """
    if isinstance(specs, str):
        specs = [specs]
    if not specs:
        raise CablewecError("give at least one --grid AXIS=LO:HI", field="grid")
    form = "expected AXIS=LO:HI (e.g. x=-1:1)"
    names, los, his = [], [], []
    for spec in specs:
        name, eq, rng = str(spec).partition("=")
        name = name.strip().lower()
        parts = rng.split(":")
        if not eq or not name or len(parts) != 2:
            raise CablewecError(f"{form}, got {spec!r}", field="grid")
        if name not in robot.pose_names:
            raise _unknown_axis(robot, name, spec)
        if name in names:
            raise CablewecError(f"axis {name!r} is given twice", field="grid")
        ends = read_ends(parts, ("LO", "HI"), spec)
        if max(abs(ends[0]), abs(ends[1])) > tol.MAX_INPUT_MAGNITUDE:
            raise CablewecError(f"the ends of {spec!r} must be at most "
                                f"{tol.MAX_INPUT_MAGNITUDE:g} in magnitude", field="grid")
        if not ends[0] < ends[1]:
            raise CablewecError(f"{spec!r}: LO must be below HI", field="grid")
        names.append(name)
        los.append(ends[0])
        his.append(ends[1])
    base = base_pose_of(robot, base_pose)
    base[robot.dim:] = np.degrees(base[robot.dim:])
    for a in ("angle", "rx", "ry", "rz"):
        if a in names and (abs(los[names.index(a)]) > 360 or abs(his[names.index(a)]) > 360):
            raise CablewecError(f"the range of {a!r} must lie within -360:360 degrees",
                                field="grid")
    return Region(names=tuple(names), lo=np.array(los), hi=np.array(his),
                  index=tuple(robot.pose_names.index(n) for n in names), base=base,
                  dim=robot.dim)


def check_query(robot: Robot, query: Query) -> None:
    """Refuse a query the certificate does not cover (only every-other-component-fixed)."""
    if not query.all_fixed:
        raise CablewecError("certify covers the paper-default query only (every component but "
                            "the objective fixed, --fix NAME=V allowed); --bound and --free are "
                            "not covered yet", field="query")
    if robot.m < robot.n:
        raise CablewecError(f"certify needs at least n = {robot.n} cables, this robot has "
                            f"{robot.m}", field="query")


# -- the tension box, exactly -------------------------------------------------------------------
def _exact_halves(t_min: np.ndarray, t_max: np.ndarray):
    """``tau_mid`` and half widths ``h_in <= h <= h_out`` (doubles): ``tau_mid +- h_in`` lies
    inside ``[t_min, t_max]`` and ``tau_mid +- h_out`` outside it, exactly (checked in rational
    arithmetic), so the zonotope of ``h_in`` is inside the true one and that of ``h_out``
    contains it."""
    mid = 0.5 * t_min + 0.5 * t_max
    h_in, h_out = np.empty_like(mid), np.empty_like(mid)
    for i, (a, b, c) in enumerate(zip(t_min, t_max, mid, strict=True)):
        fa, fb, fc = Fraction(float(a)), Fraction(float(b)), Fraction(float(c))
        h = 0.5 * (float(b) - float(a))
        lo, hi = h, h
        while lo > 0 and (fc - Fraction(lo) < fa or fc + Fraction(lo) > fb):
            lo = float(np.nextafter(lo, 0.0))
        while fc - Fraction(hi) > fa or fc + Fraction(hi) < fb:
            hi = float(np.nextafter(hi, np.inf))
        h_in[i], h_out[i] = max(lo, 0.0), hi
    return mid, h_in, h_out


# -- one batch of boxes -----------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class _Problem:
    robot: Robot
    query: Query
    v: float
    obj: int
    fixed: np.ndarray
    mid: np.ndarray
    h_in: np.ndarray
    h_out: np.ndarray
    subsets: np.ndarray
    min_length: float


def _problem(robot: Robot, query: Query, v: float) -> _Problem:
    fixed = np.where(query.kind == Kind.FIXED, query.lo, 0.0)
    mid, h_in, h_out = _exact_halves(np.asarray(query.t_min, float),
                                     np.asarray(query.t_max, float))
    return _Problem(robot, query, float(v), query.objective_index, fixed, mid, h_in, h_out,
                    facet_subsets(robot.m, robot.n),
                    tol.ZERO_CABLE_LENGTH_RTOL * robot.length_scale)


#: Spatial boxes whose largest position side is above this (times the robot's length scale) get
#: the cone bound (:func:`cablewec.analyses.box_enclosures.row_ranges`) in the facet test; on
#: smaller ones it rarely changes a verdict and costs a quarter of the time (planar boxes, cheap,
#: always get it: there it keeps the facet test tight enough for the planted-error test).
CONE_MIN_SIDE = 0.04


#: Trial values of f per box when choosing the one to prove with (:func:`_candidates`).
CANDIDATE_TRIALS = 17


def _candidates(p: _Problem, hc: Interval, pert: np.ndarray, nd0: Interval,
                nobj: Interval) -> np.ndarray:
    """Objective values ``f >= v`` to try proving with, ``(B, 2)``: v, and the trial value of
    ``[v, f_hi]`` (``f_hi`` the box centre's estimated WEC) with the largest estimated least
    slack ``min_J (h_J - pert_J - |nu_J . d_0 + f nu_J . e|)``, a concave function of f. The
    estimates use middles of enclosures: they choose where to try, never decide (any
    ``f >= v`` is a valid try)."""
    h, a, e = hc.mid(), nd0.mid(), nobj.mid()
    with np.errstate(divide="ignore", invalid="ignore"):
        ok = np.abs(e) > 1e-12 * np.maximum(h, 1e-300)
        e1 = np.where(ok, (h - a) / e, np.nan)
        e2 = np.where(ok, (-h - a) / e, np.nan)
        f_hi = np.nanmin(np.where(ok, np.maximum(e1, e2), np.inf), axis=1)
    v = p.v
    top = np.where(np.isfinite(f_hi) & (f_hi > v), f_hi, v)
    t = np.linspace(0.0, 1.0, CANDIDATE_TRIALS)
    f = v + (top - v)[:, None] * t[None, :]  # (B, K)
    with np.errstate(invalid="ignore"):
        slack = (h - pert)[:, :, None] - np.abs(a[:, :, None] + f[:, None, :] * e[:, :, None])
        best = np.nanargmax(np.where(np.isnan(slack), -np.inf, slack).min(axis=1), axis=1)
    chosen = f[np.arange(f.shape[0]), best]
    return np.maximum(np.stack([np.full_like(chosen, v), chosen], 1), v)


def _rotation_axis(robot: Robot, fixed_angles: np.ndarray) -> tuple[int | None, bool]:
    """``(axis, allowed)`` for the tension test: the world axis of the one angle a box may
    vary (planar: the plane's normal; spatial: rz with rx, ry fixed), and whether this robot
    allows it (wrench point at the origin, no lever of the weight)."""
    plain = not np.any(robot.wrench_point != 0.0) and not np.any(weight_lever(robot) != 0.0)
    if robot.planar:
        return PLANE_AXES[robot.plane][2], plain
    return 2, plain and bool(np.all(fixed_angles[:2]))


def _tension_test(p: _Problem, rows, box_lo: np.ndarray, box_hi: np.ndarray,
                  todo: np.ndarray) -> np.ndarray:
    """The tension test alone on the boxes ``todo`` (see :func:`_derivative_tests`)."""
    B = box_lo.shape[0]
    return _derivative_tests(p, rows, box_lo, box_hi, todo, np.zeros(B, bool), None)[0]


def _derivative_tests(p: _Problem, rows, box_lo: np.ndarray, box_hi: np.ndarray,
                      prove: np.ndarray, refute: np.ndarray, nu) -> tuple[np.ndarray, np.ndarray]:
    """The tests that use derivatives of A (:mod:`cablewec.analyses.tension_proof`): the tension
    test (for ``f = v``) on the boxes ``prove``, the dual refutation (trial normals ``nu``
    ``(B, J, n)``) on the boxes ``refute``; for boxes of positions, or of positions and one
    angle about a world axis (planar angle; spatial rz with rx, ry fixed) for robots whose
    wrench point is the platform origin and whose weight has no lever (there ``b`` is constant
    over a box). Returns ``(proven, refuted)``."""
    robot, q = p.robot, p.query
    if not covers(robot, _tension_proof.SUPPORTED):  # its derivatives are the point model's
        return np.zeros(box_lo.shape[0], bool), np.zeros(box_lo.shape[0], bool)
    dim = robot.dim
    fixed = box_lo[:, dim:] == box_hi[:, dim:]  # (B, angles)
    still = np.all(fixed, axis=1)
    axis, allowed = _rotation_axis(robot, np.ones(fixed.shape[1], bool))
    turning = np.zeros_like(still)
    if allowed:
        turning = ~fixed[:, -1] & np.all(fixed[:, :-1], axis=1)
    out = np.zeros(box_lo.shape[0], bool)
    refuted = np.zeros(box_lo.shape[0], bool)
    t_min, t_max = np.asarray(q.t_min, float), np.asarray(q.t_max, float)
    e = np.zeros(robot.n)
    e[p.obj] = 1.0
    for sel, rot in ((still, None), (turning, axis)):
        idx = np.flatnonzero(sel & (prove | refute))
        if idx.size == 0:
            continue
        lo, hi = box_lo[idx], box_hi[idx]
        pc = 0.5 * lo + 0.5 * hi
        pc[:, dim:] = np.where(lo[:, dim:] == hi[:, dim:], lo[:, dim:], pc[:, dim:])
        centre = frame_matrices(robot, q.frame, pc, pc, q.extra_wrench)
        sub = BoxRows(**{k: getattr(rows, k)[idx] for k in ("A", "b", "length", "v", "r", "u")})
        y = Interval(p.v) * Interval(e) + (Interval(p.fixed) - sub.b)
        cols = list(range(dim)) + ([robot.pose_dim - 1] if rot is not None else [])
        delta = Interval(lo[:, cols], hi[:, cols]) - Interval(pc[:, cols])
        axes = [PLANE_AXES[robot.plane][j] for j in range(2)] if robot.planar else [0, 1, 2]
        dAs = frame_derivatives(robot, q.frame, sub, axes, rot)
        j = np.flatnonzero(refute[idx])
        if j.size:
            refuted[idx[j]] = dual_refutation(sub.A[j], centre.A[j], [d[j] for d in dAs], y[j],
                                              delta[j], nu[idx[j]], p.subsets, p.obj, t_min,
                                              t_max)
        j = np.flatnonzero(prove[idx] & ~refuted[idx])
        if j.size:
            out[idx[j]] = tension_proof(robot, q.frame, _rows_of(sub, j), _rows_of(centre, j),
                                        y[j], delta[j], axes, t_min, t_max, p.mid,
                                        rot_axis=rot, dAs=[d[j] for d in dAs])
    return out, refuted


def _rows_of(rows: BoxRows, j: np.ndarray) -> BoxRows:
    """The boxes ``j`` of ``rows``."""
    return BoxRows(**{k: getattr(rows, k)[j] for k in ("A", "b", "length", "v", "r", "u")})


def box_verdicts(p: _Problem, box_lo: np.ndarray, box_hi: np.ndarray) -> np.ndarray:
    """Verdict codes ``(B,)`` of pose boxes ``(B, pose_dim)`` (m, degrees)."""
    robot, q = p.robot, p.query
    B = box_lo.shape[0]
    rows = frame_matrices(robot, q.frame, box_lo, box_hi, q.extra_wrench)
    A, b = rows.A, rows.b
    Gc = (A * Interval(p.h_in)).mid()  # the point generator matrix G_c
    nu = facet_normals(Gc, p.subsets)  # (B, J, n)
    # nu . A_i(p) over the box: the cone bound met with the entry-wise one
    R = nu_dot(nu, A)  # (B, J, m)
    big = np.flatnonzero(robot.planar | (np.max(box_hi[:, :robot.dim] - box_lo[:, :robot.dim],
                                                axis=1) > CONE_MIN_SIDE * robot.length_scale))
    if big.size:  # the cone bound pays on large boxes only (small ones: the derivative tests)
        Rb = meet(row_ranges(robot, q.frame, _rows_of(rows, big), nu[big]), R[big])
        R = Interval(R.lo.copy(), R.hi.copy())
        R.lo[big], R.hi[big] = Rb.lo, Rb.hi
    Ec = nu_dot(nu, Interval(Gc))  # nu . g_c,i
    hc = Ec.abs().sum(-1)  # (B, J): the support of Z0_c along nu
    pert = Interval((R * Interval(p.h_in) - Ec).mag()).sum(-1).hi  # support of K along nu
    fb = Interval(p.fixed) - b  # (B, n)
    nd0 = (nu * iv.expand(fb, (slice(None), None))).sum(-1) - (R * Interval(p.mid)).sum(-1)
    nobj = nu[..., p.obj]
    # proven: some candidate f >= v with d_f + K inside Z0_c
    cand = _candidates(p, hc, pert, nd0, nobj)  # (B, F)
    proven = np.zeros(B, bool)
    for k in range(cand.shape[1]):
        nd = nd0 + Interval(cand[:, k:k + 1]) * nobj
        slack = Interval(hc.lo) - Interval(pert) - Interval(nd.mag())
        proven |= np.all(slack.lo + box_facets.PLANTED_ERROR * hc.lo >= 0, axis=1)
    proven &= np.any(hc.lo > 0, axis=1)  # G_c has rank n: the facets describe Z0_c
    # refuted: F bounds the objective over the box; a separating +-nu for every f in [v, F]
    e = np.zeros((B, 1, robot.n))
    e[..., p.obj] = 1.0
    Re = meet(row_ranges(robot, q.frame, rows, Interval(e)),
               iv.expand(A[:, p.obj, :], (slice(None), None)))[:, 0, :]  # (B, m)
    d0obj = fb[:, p.obj] - (Re * Interval(p.mid)).sum(-1)
    F = (Interval(Re.mag()) * Interval(p.h_out)).sum(-1) - d0obj
    F = F.hi
    H = (Interval(R.mag()) * Interval(p.h_out)).sum(-1).hi  # >= sum_i |nu . g_i(p)|
    ndv = nd0 + Interval(p.v) * nobj
    span = Interval(np.maximum(iv.up(F - p.v), 0.0))[:, None]  # >= F - v, rounded up
    refuted = F < p.v
    for sgn in (1.0, -1.0):
        nv = ndv if sgn > 0 else -ndv
        ne = nobj if sgn > 0 else -nobj
        low = Interval(nv.lo) - Interval(H) + span * Interval(np.minimum(ne.lo, 0.0))
        refuted |= np.any(low.lo > 0, axis=1)
    und = ~proven & ~refuted
    guess = (hc.mid() - np.abs(nd0.mid() + p.v * nobj.mid())).min(axis=1) > 0  # centre: WEC >= v?
    more_p, more_r = _derivative_tests(p, rows, box_lo, box_hi, und & guess, und & ~guess,
                                       nu.mid())
    proven |= more_p
    refuted |= more_r
    bad = ~(np.all(rows.length.lo > p.min_length, axis=1) & np.all(A.finite(), axis=(1, 2))
            & np.all(b.finite(), axis=1) & np.isfinite(F))
    out = np.full(B, Verdict.UNDECIDED, dtype=np.int8)
    out[proven & ~refuted] = Verdict.PROVEN
    out[refuted & ~proven] = Verdict.REFUTED
    out[bad] = Verdict.UNDECIDED
    return out


# -- branch and prune ---------------------------------------------------------------------------
#: Boxes tested per batch: bounds the memory of the enclosures (spatial: about 60 MB).
CERTIFY_CHUNK = 1024
#: Most bisections of a box (a level per bisection).
MAX_DEPTH = 64
#: Default time budget (s) of a refinement that neither depth nor tolerance bounds: it stops at
#: an undecided measure below ``undecided_target`` (1 %) of the region or before a level that
#: would end past this.
DEFAULT_TIME_LIMIT = 60.0
#: Largest number of boxes one level may test: past it the undecided boxes are not split
#: (they stay undecided, and the summary says the limit was reached). A level of this size takes
#: long on 2 cores (the time per box: docs/performance.md).
MAX_LEVEL_BOXES = 2 * 10**6


@dataclass(frozen=True, eq=False)
class CertifyResult:
    """Boxes of poses with their verdicts for ``WEC >= min_value`` (:func:`certify`).

    Attributes
    ----------
    region : Region
    lo, hi : ndarray, shape (B, k)
        The final boxes over the region's axes (m, degrees); they tile the region.
    verdict : ndarray of int8, shape (B,)
        :class:`Verdict` codes.
    min_value : float
    unit : str
    depth : int
        The deepest level of bisections the refinement reached.
    tolerance : float or None
    boxes_tested : int
        Boxes the test ran on (every level of the loop).
    box_limit_reached : bool
        The loop stopped early: the next level would have exceeded ``MAX_LEVEL_BOXES``.
    seconds : float
        Wall time of the branch and prune.
    stopped : str
        What ended the refinement: every box decided, the undecided target, the time limit,
        the depth, the tolerance or the box limit.
    time_limit : float or None
    sampled : dict or None
        The sampled estimate (:func:`sample_region`): grid counts, the fraction of grid poses
        with WEC >= v, its measure, seconds.
    sample_grid : Grid or None
    sample_values : ndarray or None
        The WEC at the sample grid's poses (NaN where not optimal), shape ``grid.shape``.
    query : dict
    robot : str
    """

    region: Region
    lo: np.ndarray
    hi: np.ndarray
    verdict: np.ndarray
    min_value: float
    unit: str
    depth: int
    tolerance: float | None
    boxes_tested: int
    box_limit_reached: bool
    seconds: float
    stopped: str
    time_limit: float | None
    sampled: dict | None
    sample_grid: object | None
    sample_values: np.ndarray | None
    query: dict
    robot: str

    @property
    def axes(self) -> tuple[str, ...]:
        return self.region.names

    def measures(self) -> dict[str, float]:
        """Measure (m^k x deg^j) of each verdict's boxes."""
        vol = np.prod(self.hi - self.lo, axis=1)
        return {name: float(math.fsum(vol[self.verdict == code]))
                for code, name in enumerate(VERDICTS)}

    def counts(self) -> dict[str, int]:
        return {name: int(np.sum(self.verdict == code)) for code, name in enumerate(VERDICTS)}

    @property
    def measure_unit(self) -> str:
        parts = ["deg" if self.region.is_angle(n) else "m" for n in self.axes]
        m, d = parts.count("m"), parts.count("deg")
        return " ".join(u for u in (f"m^{m}" if m > 1 else ("m" if m else ""),
                                    f"deg^{d}" if d > 1 else ("deg" if d else "")) if u)

    def to_dict(self) -> dict:
        meas = self.measures()
        total = self.region.measure
        return {
            "robot": self.robot,
            "axes": list(self.axes),
            "region": self.region.to_dict(),
            "base_pose": self.region.base.tolist(),
            "min_value": self.min_value,
            "unit": self.unit,
            "measure_unit": self.measure_unit,
            "region_measure": total,
            "measures": meas,
            "fractions": {k: v / total for k, v in meas.items()},
            "boxes": self.counts(),
            "depth": self.depth,
            "tolerance": self.tolerance,
            "boxes_tested": self.boxes_tested,
            "box_limit_reached": self.box_limit_reached,
            "stopped": self.stopped,
            "time_limit": self.time_limit,
            "seconds": self.seconds,
            "sampled": self.sampled,
            "query": self.query,
        }

    def boxes(self) -> dict:
        """``{"axes": [...], "units": [...], "boxes": [{"lo", "hi", "verdict"}]}`` (m, deg)."""
        units = ["deg" if self.region.is_angle(n) else "m" for n in self.axes]
        return {"axes": list(self.axes), "units": units, "min_value": self.min_value,
                "boxes": [{"lo": a.tolist(), "hi": b.tolist(), "verdict": VERDICTS[int(c)]}
                          for a, b, c in zip(self.lo, self.hi, self.verdict, strict=True)]}

    def columns(self) -> dict[str, np.ndarray]:
        """The boxes as table columns: ``AXIS_lo``, ``AXIS_hi`` per axis, ``verdict`` (text)."""
        cols: dict[str, np.ndarray] = {}
        for a, name in enumerate(self.axes):
            cols[f"{name}_lo"] = self.lo[:, a]
            cols[f"{name}_hi"] = self.hi[:, a]
        cols["verdict"] = np.array(VERDICTS, dtype=str)[self.verdict]
        return cols


def bisections_for(region: Region, tolerance: float) -> int:
    """Bisections that bring every side of the region's boxes to at most ``tolerance``: the sum
    over axes of ``ceil(log2(width / tolerance))`` (0 for an axis already that narrow)."""
    w = np.asarray(region.hi - region.lo, float)
    with np.errstate(divide="ignore"):
        per = np.ceil(np.log2(np.maximum(w / tolerance, 1.0)))
    return int(np.sum(per)) if np.all(np.isfinite(per)) else MAX_DEPTH + 1


def smallest_tolerance(region: Region) -> float:
    """The smallest tolerance :func:`bisections_for` keeps within ``MAX_DEPTH``: the one that
    halves every axis the same number of times, ``MAX_DEPTH`` in all."""
    w = np.asarray(region.hi - region.lo, float)
    k = int(np.sum(w > 0))
    return max(float(np.max(w)) / 2.0 ** (MAX_DEPTH // max(k, 1)), resolution(region))


def resolution(region: Region) -> float:
    """The region's floating-point resolution: 64 ulps of its largest coordinate magnitude. A
    box side below it cannot be bisected into distinct halves reliably."""
    big = float(np.max(np.maximum(np.abs(region.lo), np.abs(region.hi)), initial=0.0))
    return 64.0 * float(np.spacing(max(big, np.finfo(float).tiny)))


def _split(lo: np.ndarray, hi: np.ndarray, scale: np.ndarray):
    """Bisect boxes ``(B, k)`` along their widest axis relative to ``scale``."""
    axis = np.argmax((hi - lo) / scale, axis=1)
    rows = np.arange(lo.shape[0])
    midv = 0.5 * (lo[rows, axis] + hi[rows, axis])
    lo2, hi2 = lo.copy(), hi.copy()
    hi1 = hi.copy()
    hi1[rows, axis] = midv
    lo2[rows, axis] = midv
    return np.concatenate([lo, lo2]), np.concatenate([hi1, hi2])


def _limits(region: Region, depth, tolerance, time_limit, undecided_target):
    """The refinement's limits, checked: ``(depth, time_limit, adaptive)`` (see
    :func:`certify`; ``adaptive``: neither depth nor tolerance given)."""
    if depth is not None and (int(depth) != depth or depth < 0 or depth > MAX_DEPTH):
        raise CablewecError(f"depth must be an integer from 0 to {MAX_DEPTH}, got {depth}",
                            field="depth")
    if tolerance is not None and not (math.isfinite(tolerance) and tolerance > 0):
        raise CablewecError(f"tolerance must be a positive number, got {tolerance}",
                            field="tolerance")
    if time_limit is not None and not (math.isfinite(time_limit) and time_limit > 0):
        raise CablewecError(f"the time limit must be a positive number of seconds, got "
                            f"{time_limit}", field="time_limit")
    if not (math.isfinite(undecided_target) and 0 <= undecided_target < 1):
        raise CablewecError(f"the undecided target must be a fraction in [0, 1), got "
                            f"{undecided_target}", field="undecided_target")
    adaptive = depth is None and tolerance is None
    if tolerance is not None:
        needed = bisections_for(region, tolerance)
        if tolerance < resolution(region):
            raise CablewecError(
                f"a tolerance of {tolerance:g} is below the region's floating-point resolution "
                f"({resolution(region):.3g}): give at least {smallest_tolerance(region):.3g}",
                field="tolerance")
        if needed > MAX_DEPTH and depth is None:
            raise CablewecError(
                f"a tolerance of {tolerance:g} needs {needed} bisections of this region, more "
                f"than the {MAX_DEPTH} allowed: give a larger one (at least "
                f"{smallest_tolerance(region):.3g}) or a depth", field="tolerance")
        if depth is None:
            depth = needed
    if depth is None:
        depth = MAX_DEPTH
        if time_limit is None:
            time_limit = DEFAULT_TIME_LIMIT
    return int(depth), time_limit, adaptive


def _refine(p: _Problem, region: Region, *, depth: int, tolerance, time_limit,
            undecided_target: float, adaptive: bool, progress, from_tolerance: bool = False):
    """Branch and prune (Gouttefarde, Daney & Merlet 2011): test every box of a level, keep the
    decided ones (and those at the tolerance), bisect the undecided, until a limit stops it.
    Returns the final boxes ``lo, hi`` ``(B, k)``, their verdicts, the depth reached, the boxes
    tested, whether the box limit was reached, and what stopped the refinement."""
    t0 = time.perf_counter()
    scale = region.hi - region.lo
    total = region.measure
    lo, hi = region.lo[None].copy(), region.hi[None].copy()
    done_lo, done_hi, done_v = [], [], []
    tested = 0
    limited = False
    stopped = "every box decided"
    undecided_measure = total
    kept_undecided = 0.0
    reached = 0
    for level in range(depth + 1):
        reached = level
        verdict = np.empty(lo.shape[0], np.int8)
        for s in range(0, lo.shape[0], CERTIFY_CHUNK):
            plo, phi = region.pose_boxes(lo[s:s + CERTIFY_CHUNK], hi[s:s + CERTIFY_CHUNK])
            verdict[s:s + CERTIFY_CHUNK] = box_verdicts(p, plo, phi)
        tested += lo.shape[0]
        und = verdict == Verdict.UNDECIDED
        undecided_measure = kept_undecided + float(np.prod(hi[und] - lo[und], axis=1).sum())
        if progress is not None:
            if adaptive:
                left = undecided_measure / total if total > 0 else 0.0
                progress(int(round(1000 * min(1.0, (1 - left) / (1 - undecided_target)))), 1000)
            else:
                progress(level + 1, depth + 1)
        if level == depth:
            keep = np.ones(lo.shape[0], bool)
            if und.any():
                stopped = (f"depth {depth}" if not from_tolerance else
                           "tolerance (every undecided box is at most that size)")
        elif tolerance is not None:
            keep = ~und | np.all(hi - lo <= tolerance, axis=1)
        else:
            keep = ~und
        split = und & ~keep
        elapsed = time.perf_counter() - t0
        rate = tested / max(elapsed, 1e-9)  # boxes per second so far
        if level < depth and split.any():
            if adaptive and total > 0 and undecided_measure <= undecided_target * total:
                keep[:] = True
                split[:] = False
                stopped = f"undecided below {100 * undecided_target:g}% of the region"
            elif time_limit is not None and elapsed + 2 * int(split.sum()) / rate > time_limit:
                keep[:] = True
                split[:] = False
                stopped = f"time limit {time_limit:g} s (the next level would pass it)"
            elif 2 * int(split.sum()) > MAX_LEVEL_BOXES:
                keep[:] = True
                split[:] = False
                limited = True
                stopped = f"box limit (a level would test more than {MAX_LEVEL_BOXES:g} boxes)"
        elif level < depth and und.any():
            stopped = "tolerance (every undecided box is at most that size)"
        done_lo.append(lo[keep])
        done_hi.append(hi[keep])
        done_v.append(verdict[keep])
        kept_undecided += float(np.prod(hi[keep & und] - lo[keep & und], axis=1).sum())
        if not split.any():
            break
        lo, hi = _split(lo[split], hi[split], scale)
    return (np.concatenate(done_lo), np.concatenate(done_hi), np.concatenate(done_v), reached,
            tested, limited, stopped)


def certify(robot: Robot, *, region: Region, query: Query, min_value: float,
            depth: int | None = None, tolerance: float | None = None,
            samples: int | None = None, solver: str = "auto",
            undecided_target: float = 0.01, time_limit: float | None = None,
            progress: Callable[[int, int], None] | None = None) -> CertifyResult:
    """Split ``region`` into boxes proven / refuted / undecided for ``WEC >= min_value``.

    Parameters
    ----------
    robot : Robot
    region : Region
        From :func:`parse_region` (m, degrees).
    query : Query
        A paper-default query (every component but the objective fixed, Eq. 7 with
        ``k = n - 1``; fixed values other than 0 allowed).
    min_value : float
        The bound v (N or N m).
    depth : int, optional
        Bisections allowed (a box of depth d has been halved d times along some axis), at most
        ``MAX_DEPTH``. A level never tests more than ``MAX_LEVEL_BOXES`` boxes.
    tolerance : float, optional
        Boxes whose every side is at most this (m, degrees) are not split further; without
        ``depth``, the depth is the bisections this takes (:func:`bisections_for`), and a
        tolerance that would take more than ``MAX_DEPTH`` is refused.
    undecided_target : float
        Without ``depth`` and ``tolerance`` (the default): refine until the undecided boxes
        measure at most this fraction of the region, or until ``time_limit``.
    time_limit : float, optional
        Seconds: no level is started that the boxes-per-second rate so far says would end past
        it (default ``DEFAULT_TIME_LIMIT`` when neither depth nor tolerance is given, else
        none). ``CertifyResult.stopped`` says what ended the refinement.
    samples : int, optional
        Points per axis of the sampled estimate (the WEC on a grid over the region, ends
        included, by ``solver``); None: no estimate.
    solver : {"auto", "engine", "highs"}
        For the sampled estimate only; the verdicts are computed without an LP.
    progress : callable(done, total), optional

    Returns
    -------
    CertifyResult

    Notes
    -----
    The test of one box is :func:`box_verdicts`; its soundness argument is in the module
    docstring and ``docs/certify.md``.
    """
    require_features(robot, box_enclosures.SUPPORTED, analysis="certify")
    check_query(robot, query)
    v = float(min_value)
    if not math.isfinite(v) or abs(v) > tol.MAX_INPUT_MAGNITUDE:
        raise CablewecError(f"the minimum value must be a finite number at most "
                            f"{tol.MAX_INPUT_MAGNITUDE:g} in magnitude, got {min_value}",
                            field="min_value")
    from_tolerance = depth is None and tolerance is not None
    depth, time_limit, adaptive = _limits(region, depth, tolerance, time_limit,
                                          undecided_target)
    p = _problem(robot, query, v)
    t0 = time.perf_counter()
    lo, hi, verdict, reached, tested, limited, stopped = _refine(
        p, region, depth=depth, tolerance=tolerance, time_limit=time_limit,
        undecided_target=undecided_target, adaptive=adaptive, progress=progress,
        from_tolerance=from_tolerance)
    seconds = time.perf_counter() - t0
    sampled = grid = values = None
    if samples is not None:
        sampled, grid, values = sample_region(robot, region, query, v, samples, solver=solver)
    return CertifyResult(region=region, lo=lo, hi=hi, verdict=verdict, min_value=v,
                         unit=query.unit,
                         depth=reached, tolerance=tolerance, boxes_tested=tested,
                         box_limit_reached=limited, seconds=seconds, stopped=stopped,
                         time_limit=time_limit,
                         sampled=sampled, sample_grid=grid, sample_values=values,
                         query=query.to_dict(), robot=robot.name)


#: Largest sample grid whose values are kept for the figure.
KEEP_SAMPLES = 4 * 10**6


def sample_region(robot: Robot, region: Region, query: Query, min_value: float, samples: int,
                  *, solver: str = "auto"):
    """The sampled estimate: the WEC on a grid of ``samples`` points per axis over the region
    (ends included), the fraction of its poses with ``WEC >= min_value`` (optimal status) and
    that fraction of the region's measure.

    Returns
    -------
    summary : dict
    grid : Grid
    values : ndarray or None
        WEC at the grid's poses, shape ``grid.shape`` (kept up to ``KEEP_SAMPLES`` poses).
    """
    if int(samples) != samples or samples < 2:
        raise CablewecError(f"samples must be an integer of at least 2, got {samples}",
                            field="samples")
    base = region.base.copy()
    base[region.dim:] = np.radians(base[region.dim:])
    specs = [f"{n}={float(a)!r}:{float(b)!r}:{int(samples)}"
             for n, a, b in zip(region.names, region.lo, region.hi, strict=True)]
    grid = parse_grid(robot, specs, base)
    t0 = time.perf_counter()
    keep = grid.size <= KEEP_SAMPLES
    values = np.empty(grid.size) if keep else None
    hits = 0
    chunk = 262144
    for s in range(0, grid.size, chunk):
        e = min(grid.size, s + chunk)
        res = evaluate(robot, grid.pose_chunk(s, e), query, solver=solver)
        val = np.where(res.status[:, 0] == OPTIMAL, res.values[:, 0], np.nan)
        hits += int(np.sum(val >= min_value))
        if keep:
            values[s:e] = val
    frac = hits / grid.size
    summary = {"points_per_axis": int(samples), "points": int(grid.size), "at_least": hits,
               "fraction": frac, "measure": frac * region.measure, "solver": solver,
               "seconds": time.perf_counter() - t0}
    return summary, grid, None if values is None else values.reshape(grid.shape)

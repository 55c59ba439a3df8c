"""Extremes over all directions of the WEC (paper Section 3.1, Fig. 4): the minimum guaranteed
force (or torque) at a pose, and the maximum one.

With every component other than the objective's held at 0 (Eq. 4-5 with ``w~_R = 0``), the WEC
along a unit direction d is the radial function of the *section* of the available wrench set Z
(the zonotope ``{w_e + S tau : t_min <= tau <= t_max}``) by the objective's space::

    Sigma = {x : [x; 0] in Z}   (force objective: x = f, torque 0; torque objective: x = t, f 0)
    WEC(d) = max {t : t d in Sigma}.

Every facet of Z (normal c = [c_x; c_o], support value h(c), see
:mod:`cablewec._kernels.zonotope`) gives a plane ``c_x . x <= h(c)`` of Sigma, and

* :func:`min_wec` -- ``min over d of WEC(d)`` is the distance from 0 to the nearest such plane,
  ``min h(c) / |c_x|``: exact, no direction sampling (a redundant plane lies farther away and
  never wins). The minimising direction is that plane's unit normal.
* :func:`max_wec` -- ``max over d of WEC(d)`` is the largest ``|x|`` over Sigma, reached at a
  vertex: exact for planar robots (the polygon's vertices; for a planar torque the larger of the
  two senses about the normal), sampled for spatial ones (the best of ``samples`` directions
  spread evenly on the sphere, each exact: a lower bound on the maximum, ``exact`` False).

If 0 is not in Sigma, some directions are infeasible and there is no minimum over all of them:
status ``infeasible``. A pose whose Z is flat (rank S < n, e.g. a point platform) is answered in
the range of S; an ill-conditioned pose gets ``solver_error`` (no number).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec._base.status import INFEASIBLE, INVALID_POSE, OPTIMAL, SOLVER_ERROR, STATUSES
from cablewec.model.pose import as_poses
from cablewec.model.query import make_query
from cablewec.model.robot import Robot

#: Directions sampled on the sphere by :func:`max_wec` for spatial robots (Fibonacci lattice).
DEFAULT_SAMPLES = 1024
#: Poses per chunk: memory stays bounded whatever the number of poses.
CHUNK = 65536


@dataclass(frozen=True)
class ExtremeWec:
    """Minimum or maximum over all directions of the WEC at each pose.

    Attributes
    ----------
    value : ndarray, shape (P,)
        The extreme WEC (N or N·m); NaN unless the status is optimal.
    direction : ndarray, shape (P, k)
        A unit direction achieving it (NaN unless optimal): for a force, ``(P, dim)`` in the
        plane's coordinates (planar) or world axes (spatial); for a spatial torque ``(P, 3)``
        world axes; for a planar torque ``(P, 1)``, +1 or -1 about the plane's normal.
    status : ndarray of int8, shape (P,)
        :mod:`cablewec.evaluation.result` codes: optimal, infeasible (0 is outside the section: some
        directions are infeasible), invalid_pose, solver_error (ill-conditioned pose).
    poses : ndarray, shape (P, pose_dim)
        Poses, angles in radians.
    extreme : {"min", "max"}
    objective : {"force", "torque"}
    unit : str
    exact : bool
        False for a sampled maximum (spatial robots): ``value`` is then the best of ``samples``
        directions, a lower bound on the true maximum.
    samples : int or None
        Number of sampled directions when not exact.
    """

    value: np.ndarray
    direction: np.ndarray
    status: np.ndarray
    poses: np.ndarray
    extreme: str
    objective: str
    unit: str
    exact: bool
    samples: int | None = None
    planar: bool = field(default=False, repr=False)

    def to_dict(self) -> dict:
        ok = self.status == OPTIMAL
        v = self.value[ok]
        return {
            "extreme": self.extreme,
            "objective": self.objective,
            "unit": self.unit,
            "exact": bool(self.exact),
            "samples": self.samples,
            "poses": int(self.value.size),
            "status_counts": {s.value: int(np.sum(self.status == i))
                              for i, s in enumerate(STATUSES)},
            "min": float(v.min()) if v.size else None,
            "max": float(v.max()) if v.size else None,
            "values": [None if not o else float(x) for x, o in zip(self.value, ok, strict=True)],
            "directions": [None if not o else d.tolist()
                           for d, o in zip(self.direction, ok, strict=True)],
            "status": [STATUSES[int(s)].value for s in self.status],
        }


def sphere_samples(count: int) -> np.ndarray:
    """``count`` unit vectors ``(count, 3)`` spread evenly on the sphere (Fibonacci lattice)."""
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    phi = np.pi * (3.0 - np.sqrt(5.0)) * i
    return np.ascontiguousarray(np.column_stack([r * np.cos(phi), r * np.sin(phi), z]))


#: The world planes a spatial minimum may be restricted to, and their axes (0 x, 1 y, 2 z).
SECTION_PLANES = {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}


def _section_indices(robot: Robot, objective: str, plane: str | None = None) -> np.ndarray:
    if plane is not None:
        if robot.planar:
            raise CablewecError("every direction of a planar robot is in its plane: the minimum "
                                "over all directions is the one over its plane", field="plane")
        if plane not in SECTION_PLANES:
            raise CablewecError(f"the plane is one of {', '.join(SECTION_PLANES)}, got "
                                f"{plane!r}", field="plane")
        off = 0 if objective == "force" else 3
        return np.array([off + a for a in SECTION_PLANES[plane]], dtype=np.int64)
    if robot.planar:
        return np.array([0, 1] if objective == "force" else [2], dtype=np.int64)
    return np.array([0, 1, 2] if objective == "force" else [3, 4, 5], dtype=np.int64)


def _extreme(robot, poses, which, objective, tension, extra_wrench, samples, plane=None):
    from cablewec._kernels import chunk_count, geometry, sections
    from cablewec._kernels.codes import REDUCED, status_of
    from cablewec._kernels.tolerance_vectors import SECTIONS, tolerance_vector
    from cablewec.model.wrench_matrix import cable_exits, constant_wrench, wrench_matrix
    from cablewec.solvers.engine import facet_subsets

    if not isinstance(robot, Robot):
        raise CablewecError(f"robot must be a Robot, got {type(robot).__name__}", field="robot")
    if objective not in ("force", "torque"):
        raise CablewecError(f"objective must be 'force' or 'torque', got {objective!r}",
                            field="objective")
    # validates tension bounds and the extra wrench exactly as a query does (every other
    # component free: the k-rule of Eq. 7 is not this function's -- a robot with fewer cables
    # than dofs, e.g. one that lost cables, has a flat Z and is answered in the range of S)
    from cablewec.model.direction import component_names

    obj = 0 if objective == "force" else (2 if robot.planar else 3)
    others = [c for j, c in enumerate(component_names(robot)) if j != obj]
    q = make_query(robot, objective=objective, free=others, tension=tension,
                   extra_wrench=extra_wrench)
    poses = as_poses(robot, poses)
    P, n = poses.shape[0], robot.n
    xi = _section_indices(robot, objective, plane)
    k = xi.size
    sampled = which == 1 and k == 3
    if sampled:
        samples = DEFAULT_SAMPLES if samples is None else int(samples)
        if samples < 1:
            raise CablewecError(f"samples must be >= 1, got {samples}", field="samples")
        sph = sphere_samples(samples)
    else:
        sph = np.zeros((1, 3))
    we = np.ascontiguousarray(constant_wrench(robot, q.extra_wrench))
    mode, a3, b3, rows, zero = geometry.geometry_arrays(robot)
    subsets = facet_subsets(q.t_min, q.t_max, n)
    t_lo = np.ascontiguousarray(q.t_min, dtype=np.float64)
    t_hi = np.ascontiguousarray(q.t_max, dtype=np.float64)
    tols = tolerance_vector(SECTIONS)
    values = np.empty(P)
    dirs = np.empty((P, k))
    codes = np.empty(P, dtype=np.int8)
    for start in range(0, P, CHUNK):
        stop = min(P, start + CHUNK)
        sl = slice(start, stop)
        if robot.has_pulleys:
            # the kernel builds W from point anchors: each pose's cables leave from the
            # pulleys' leaving points (the point model with those as anchors, wrench_matrix's W)
            exits = cable_exits(robot, poses[sl])
            for j, p in enumerate(range(start, stop)):
                one = slice(p, p + 1)
                sections.extremes_from_poses(poses[one], mode, np.ascontiguousarray(exits[j]),
                                             b3, rows, we, zero, subsets, t_lo, t_hi, xi, which,
                                             sph, tols, 1, values[one], dirs[one], codes[one])
            continue
        sections.extremes_from_poses(poses[sl], mode, a3, b3, rows, we, zero, subsets, t_lo,
                                     t_hi, xi, which, sph, tols, chunk_count(stop - start),
                                     values[sl], dirs[sl], codes[sl])
    status = status_of(codes)  # REDUCED: answered below
    for p in np.flatnonzero(codes == REDUCED):
        W = wrench_matrix(robot, poses[p:p + 1], extra_wrench=q.extra_wrench, strict=False)[0]
        st, val, d = _reduced(W, t_lo, t_hi, xi, which, sph)
        status[p], values[p], dirs[p] = st, val, d
    values[status != OPTIMAL] = np.nan
    dirs[status != OPTIMAL] = np.nan
    return ExtremeWec(value=values, direction=dirs, status=status, poses=poses,
                      extreme="min" if which == 0 else "max", objective=objective, unit=q.unit,
                      exact=not sampled, samples=samples if sampled else None,
                      planar=robot.planar)


def _reduced(W, t_lo, t_hi, xi, which, sph):
    """A pose whose Z is flat (rank S = r < n): the section in the range of S.

    ``[x; 0]`` is in Z iff ``N^T ([x; 0] - z0) = 0`` (N spans the complement of range S) and
    ``U^T ([x; 0] - z0)`` lies in the full-dimensional zonotope ``{U^T S_a D u : |u| <= 1}`` of
    R^r, whose facets come from (r-1)-subsets of the columns ``U^T s_i``.
    """
    from cablewec._kernels import sections
    from cablewec._kernels.codes import status_of
    from cablewec._kernels.facets import wrench_scale_from_python

    n, m = W.shape[0], W.shape[1] - 1
    k = xi.size
    nan_dir = np.full(k, np.nan)
    if not np.all(np.isfinite(W)):
        return INVALID_POSE, np.nan, nan_dir
    S, we = W[:, :m], W[:, m]
    rad = 0.5 * (t_hi - t_lo)
    z0 = we + S @ (0.5 * (t_lo + t_hi))
    act = rad > 0
    Sa, ra = S[:, act], rad[act]
    wscale = wrench_scale_from_python(W, t_lo, t_hi, 0.0)
    band = tol.EXTREMES_BOUNDARY_RTOL * wscale
    if Sa.shape[1] == 0:
        U, sv = np.eye(n), np.zeros(0)
    else:
        U, sv, _ = np.linalg.svd(Sa)
    top = sv[0] if sv.size else 0.0
    r = int(np.sum(sv > tol.RANK_RTOL * top)) if top > 0 else 0
    if np.any((sv > tol.RANK_RTOL * top) & (sv <= tol.EXTREMES_RANK_RTOL * top)) or r == n:
        return SOLVER_ERROR, np.nan, nan_dir
    Ur, N = U[:, :r], U[:, r:]
    Nx = N[xi, :]  # (k, n - r)
    rhs = N.T @ z0  # the section needs Nx^T x = rhs
    nx_sv = np.linalg.svd(Nx, compute_uv=False) if Nx.size else np.zeros(0)
    big = max(1.0, float(nx_sv.max()) if nx_sv.size else 0.0)
    qx = int(np.sum(nx_sv > tol.EXTREMES_RANK_RTOL * big))
    if np.any((nx_sv > tol.RANK_RTOL * big) & (nx_sv <= tol.EXTREMES_RANK_RTOL * big)):
        return SOLVER_ERROR, np.nan, nan_dir
    # facet planes of the reduced zonotope, in x-space: a.x <= b
    Sr = Ur.T @ Sa  # (r, ma)
    normals = []
    if r == 1:
        normals = [np.array([1.0])]
    elif r >= 2:
        for J in itertools.combinations(range(Sr.shape[1]), r - 1):
            M = Sr[:, list(J)].T  # (r-1, r)
            _, s2, vt = np.linalg.svd(M)
            if s2[-1] < tol.ENGINE_NORMAL_RTOL * s2[0]:
                continue
            if s2[-1] < tol.EXTREMES_NORMAL_RTOL * s2[0]:
                return SOLVER_ERROR, np.nan, nan_dir
            normals.append(vt[-1])
    A, b = [], []
    for cr in normals:
        h = float(np.sum(np.abs(cr @ Sr) * ra))
        cw = Ur @ cr  # the same plane in world components
        A += [cw[xi], -cw[xi]]
        b += [h + cw @ z0, h - cw @ z0]
    A = np.ascontiguousarray(np.array(A, dtype=np.float64).reshape(-1, k))
    b = np.ascontiguousarray(np.array(b, dtype=np.float64))
    if qx > 0:
        # Sigma lies in a proper affine subspace of R^k: it must pass through 0 ...
        if np.linalg.norm(rhs) > band:
            return INFEASIBLE, np.nan, nan_dir
        # ... and 0 must be in Z
        if np.any(b < -band):
            return INFEASIBLE, np.nan, nan_dir
        # directions out of the subspace reach only t = 0
        ux, _, _ = np.linalg.svd(Nx)
        if which == 0 or qx == k:
            return OPTIMAL, 0.0, ux[:, 0].copy()
        return SOLVER_ERROR, np.nan, nan_dir
    if np.linalg.norm(rhs) > band:
        return INFEASIBLE, np.nan, nan_dir
    d = np.empty(k)
    code, val = sections.section_extreme_from_python(A, b, A.shape[0], band, which, sph, d)
    st = int(status_of(code, unanswered=SOLVER_ERROR))
    return st, (val if st == OPTIMAL else np.nan), (d if st == OPTIMAL else nan_dir)


def min_wec(robot: Robot, poses, *, objective: str = "force", tension=None,
            extra_wrench=None, plane: str | None = None) -> ExtremeWec:
    """The minimum over ALL unit directions d of the WEC along d, every other component at 0.

    For a force: ``min_d max{t : [t d; 0] in Z}`` = the distance from 0 to the nearest facet of
    the torque-free section of Z (paper Fig. 4b, the minimum guaranteed force), exact. For a
    torque, the same with the force-free section.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (P, pose_dim)
        Poses, angles in radians.
    objective : {"force", "torque"}
    tension : (t_min, t_max), optional
        Tension bounds (scalars or shape (m,)); default the robot's.
    extra_wrench : array_like, shape (n,), optional
        Wrench added to the robot's external wrench, world axes.
    plane : {"xy", "xz", "yz"}, optional
        Spatial robots: the minimum over the unit directions d in this world plane only (a
        great circle). Along such a d the WEC is the radial function of the section of Z by
        the plane (the other force -- or torque -- component and the whole torque -- or force
        -- at 0), a polygon ``{y : [P y; 0] in Z}`` whose edges lie on the facet planes of Z
        restricted to the plane: the minimum is again the distance from 0 to the nearest of
        them, ``min h(c) / |P^T c_x|``, exact. ``direction`` is then ``(P, 2)``, in the
        plane's two axes.

    Returns
    -------
    ExtremeWec
        ``value (P,)``, ``direction (P, k)``, ``status (P,)``; ``exact`` True.

    Examples
    --------
    A point platform pulled along +-x and +-y with tensions in [0, 10]: the force section is the
    square |f_x|, |f_y| <= 10, so the minimum is 10 (along an axis).

    >>> from cablewec.model.robot import Robot
    >>> r = Robot(model="planar", plane="xy", anchors=[[1, 0], [-1, 0], [0, 1], [0, -1]],
    ...           attachments=[[0, 0]] * 4, t_min=0, t_max=10)
    >>> float(round(min_wec(r, [0, 0, 0]).value[0], 9))
    10.0
    """
    return _extreme(robot, poses, 0, objective, tension, extra_wrench, None, plane)


def max_wec(robot: Robot, poses, *, objective: str = "force", tension=None, extra_wrench=None,
            samples: int | None = None) -> ExtremeWec:
    """The maximum over all unit directions d of the WEC along d, every other component at 0.

    The farthest point of the section from 0 (a vertex): exact for planar robots; for spatial
    robots the best of ``samples`` directions (default :data:`DEFAULT_SAMPLES`) spread evenly on
    the sphere, each evaluated exactly -- a lower bound on the maximum (``exact`` False).

    Parameters are those of :func:`min_wec`, plus ``samples`` (spatial only).

    Examples
    --------
    >>> from cablewec.model.robot import Robot
    >>> r = Robot(model="planar", plane="xy", anchors=[[1, 0], [-1, 0], [0, 1], [0, -1]],
    ...           attachments=[[0, 0]] * 4, t_min=0, t_max=10)
    >>> res = max_wec(r, [0, 0, 0])
    >>> float(round(res.value[0], 9)), res.exact
    (14.142135624, True)
    """
    return _extreme(robot, poses, 1, objective, tension, extra_wrench, samples)

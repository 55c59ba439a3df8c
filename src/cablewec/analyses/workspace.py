"""Workspaces at a fixed orientation (paper section 3): the Static Equilibrium Workspace (SEW)
and the Statically Feasible Workspace (SFW) -- a membership mask over a grid, its area or volume,
and its outline.

Definitions (decided; see ``docs/analyses.md``)
------------------------------------------------

* **SEW** -- *wrench closure*: the poses at which the platform can be held in equilibrium with
  every cable tension strictly positive and no external wrench, i.e. ``S`` has rank n and
  ``S tau = 0`` has a solution with all ``tau_i > 0`` (a positive self-stress). Tension *bounds*
  and the external wrench play no part: with a positive self-stress the cables balance any
  external wrench, gravity included, given enough tension. This is the paper's wording for
  section 3.1 ("static equilibrium ... while maintaining positive tensions in all the cables") and
  it is what makes Fig. 3's "the crossed robot has the wider SEW" hold; the bounded alternative
  (equilibrium with ``5 <= tau <= 100`` N and ``w_e = 0``) is this module's SFW of those robots
  and makes it hold too (numbers in ``docs/analyses.md``). A robot with ``m <= n`` cables has an
  empty SEW. Computed as the tension factor of the best self-stress
  (:mod:`cablewec.analyses.tension_factor`, ``bounded=False``, ``w_e = 0``):
  in the SEW iff rank S = n and that factor exceeds ``tolerances.SEW_TF_MIN``. Unless
  ``solver="highs"``, closed forms answer ``m = n + 1`` (the self-stress minors) and ``m = n + 2``
  (:func:`positive_kernel_2d`); for ``m > n + 2`` the engine answers (:func:`_sew_engine`: the
  TF bounded below by a static-feasibility query, above by :func:`tf_upper_bound`), HiGHS only
  the poses whose TF lies between ``SEW_TF_OUTSIDE`` and ``SEW_TF_INSIDE`` or not certified.
* **SFW** -- the poses at which static equilibrium against the external wrench (gravity, the
  file's external wrench and the query's extra wrench) can be obtained with tensions inside their
  bounds: ``exists tau_min <= tau <= tau_max`` with ``S tau + w_e = 0`` (an LP feasibility).
  With ``solver="auto"`` and ``m >= n`` it is answered by the WEC engine: the all-fixed WEC along
  ``+p`` and along ``-p`` (every other component fixed at 0) bound the interval of values that
  force can take with the rest of the wrench at 0, and the pose is in the SFW iff 0 lies in it (both
  values ``>= -SFW_ATOL_RTOL * max(tau_max)``). With ``m < n`` (underactuated: the equilibrium
  equations are over-determined) or ``solver="highs"``, HiGHS answers the feasibility LP directly.

Membership is exact (it is an LP answer); the *size* (area / volume) and the *outline* are grid
estimates: the size is the number of member grid points times the grid cell, the outline is the
0.5 contour of the mask (marching squares), within half a cell of the true boundary.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec._base.views import Labelled, provided
from cablewec.analyses.grid import Grid, is_pose_list, parse_grid
from cablewec.analyses.tension_factor import _tension_bounds, tension_factor_raw
from cablewec.evaluation.evaluate import evaluate
from cablewec.evaluation.result import BY_ENGINE, BY_HIGHS, INFEASIBLE, OPTIMAL, SOLVERS
from cablewec.model.pose import as_poses
from cablewec.model.query import equilibrium_query
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import external_wrench, structure_matrix, structure_rank
from cablewec.solvers import highs
from cablewec.solvers.choice import check_solver, resolve

KINDS = ("sew", "sfw")
#: Poses per engine batch of the SEW (m > n + 2): bounds the memory of W and of the facet normals.
SEW_CHUNK = 65536
KIND_NAMES = {"sew": "Static Equilibrium Workspace", "sfw": "Statically Feasible Workspace",
              "grid": "whole grid"}


@dataclass(frozen=True)
class Membership:
    """Workspace membership of a batch of poses.

    Attributes
    ----------
    kind : {"sew", "sfw"}
    inside : ndarray of bool, shape (P,)
    invalid : ndarray of bool, shape (P,)
        Poses with a zero-length cable (never inside).
    solver : ndarray of int8, shape (P,)
        Who answered (``result.SOLVERS`` codes).
    poses : ndarray, shape (P, pose_dim)
        Radians.
    """

    kind: str
    inside: np.ndarray
    invalid: np.ndarray
    solver: np.ndarray
    poses: np.ndarray

    def to_dict(self) -> dict:
        return {"kind": self.kind, "name": KIND_NAMES[self.kind], "poses": int(self.inside.size),
                "inside": int(self.inside.sum()), "invalid": int(self.invalid.sum()),
                "by_highs": int(np.sum(self.solver == BY_HIGHS))}


def _check(kind: str, solver: str) -> None:
    if kind not in KINDS:
        raise CablewecError(f"workspace must be one of {', '.join(KINDS)}, got {kind!r}",
                            field="kind")
    check_solver(solver)


def positive_kernel_2d(S: np.ndarray) -> np.ndarray:
    """Wrench closure of full-rank ``S`` ``(P, n, n + 2)``: is there ``z > 0`` with ``S z = 0``?

    The kernel is a plane with orthonormal basis ``N`` ``(m, 2)``; ``z = N c > 0`` for some
    ``c`` iff the rows ``N_i`` (vectors of the plane) all lie in an open half-plane, i.e. their
    directions leave a circular gap wider than pi. The gap must exceed pi by
    ``tolerances.SEW_TF_MIN`` (radians) and every row must be longer than ``SEW_TF_MIN``.
    Returns a mask ``(P,)``.
    """
    S = np.asarray(S, float)
    P, n, m = S.shape
    vt = np.linalg.svd(S)[2]  # (P, m, m)
    rows = np.transpose(vt[:, n:, :], (0, 2, 1))  # (P, m, 2)
    norm = np.linalg.norm(rows, axis=2)
    ang = np.sort(np.arctan2(rows[:, :, 1], rows[:, :, 0]), axis=1)
    gaps = np.diff(np.concatenate([ang, ang[:, :1] + 2 * np.pi], axis=1), axis=1)
    return (np.max(gaps, axis=1) > np.pi + tol.SEW_TF_MIN) & np.all(norm > tol.SEW_TF_MIN,
                                                                    axis=1)


def tf_upper_bound(S: np.ndarray, stop: float = 0.0, block: int = 64,
                   chunk: int = 1 << 17) -> np.ndarray:
    """A certified upper bound on the best self-stress's tension factor, ``(P,)``.

    ``TF = max { r : S z = 0, r <= z_i <= 1 }`` (the SEW's LP). For any vector ``c``, with
    ``a = S.T c``, ``P = sum_i max(a_i, 0)`` and ``N = sum_i max(-a_i, 0)``, every such ``z``
    has ``r P <= sum_{a_i > 0} a_i z_i = sum_{a_i < 0} |a_i| z_i <= N``: ``TF <= N / P`` (and
    ``P / N`` for ``-c``). ``c`` needs no accuracy: only the rounding of ``a`` counts, bounded by
    ``2 n eps sum_j |c_j| |S_ji|`` and added against the bound. The candidates are the normals
    of every (n - 1)-subset of columns (:func:`_subset_normals`), ``block`` subsets at a time; a
    pose whose bound is already at most ``stop`` is not tried further. When the pose is not in
    wrench closure the cone ``{c : S.T c >= 0}`` of a full-rank ``S`` has an extreme ray, normal
    to n - 1 independent columns, whose ``N`` is 0 up to rounding: the bound is then of the order
    of the rounding (1e-15). (Over all facet normals ``min(N / P, P / N)`` is the TF itself: the
    facets of ``{S z : t <= z <= 1}`` have these normals for every t.) ``inf`` where no subset
    gives a finite bound.
    """
    S = np.asarray(S, float)
    P, n, m = S.shape
    subsets = np.array(list(itertools.combinations(range(m), n - 1)), dtype=np.int64)
    out = np.full(P, np.inf)
    eps = np.finfo(float).eps
    for k0 in range(0, subsets.shape[0], block):
        sub = subsets[k0:k0 + block]
        todo = np.flatnonzero(out > stop)
        step = max(1, chunk // sub.shape[0])
        for a0 in range(0, todo.size, step):
            idx = todo[a0:a0 + step]
            Sc = S[idx]
            # the subsets' columns, one array (C, K) per coordinate: (n - 1, n, C, K)
            c = _subset_normals(np.ascontiguousarray(np.transpose(Sc[:, :, sub], (3, 1, 0, 2))))
            a = np.zeros((idx.size, sub.shape[0], m))
            e = np.zeros_like(a)
            for r in range(n):
                a += c[r][:, :, None] * Sc[:, None, r, :]
                e += np.abs(c[r])[:, :, None] * np.abs(Sc[:, None, r, :])
            e *= 2.0 * n * eps
            pos_lo = np.sum(np.maximum(a - e, 0.0), axis=2)
            pos_hi = np.sum(np.maximum(a + e, 0.0), axis=2)
            neg_lo = np.sum(np.maximum(-a - e, 0.0), axis=2)
            neg_hi = np.sum(np.maximum(e - a, 0.0), axis=2)
            with np.errstate(divide="ignore", invalid="ignore"):
                b = np.minimum(np.where(pos_lo > 0, neg_hi / pos_lo, np.inf),
                               np.where(neg_lo > 0, pos_hi / neg_lo, np.inf))
            out[idx] = np.minimum(out[idx], np.min(b, axis=1) * (1 + 4 * m * eps))
    return out


def _subset_normals(cols: np.ndarray) -> np.ndarray:
    """Unit vectors normal to n - 1 vectors in R^n: ``cols`` ``(n - 1, n, *batch)`` (vector,
    coordinate, batch) -> ``(n, *batch)``.

    Modified Gram--Schmidt, twice, then the unit vector e_k with the largest residual, projected
    onto the complement (twice). Vectorised over the batch with one contiguous array per
    coordinate: one LAPACK call per small matrix costs microseconds, far more than its
    arithmetic. A dependent subset gives some unit vector (any vector gives a valid bound in
    :func:`tf_upper_bound`; only a normal gives a tight one).
    """
    k, n = cols.shape[:2]
    Q = np.zeros_like(cols)
    for j in range(k):
        v = cols[j].copy()
        scale = np.sqrt(np.sum(v * v, axis=0))
        for _ in range(2):
            for i in range(j):
                v -= np.sum(Q[i] * v, axis=0) * Q[i]
        norm = np.sqrt(np.sum(v * v, axis=0))
        Q[j] = np.where(norm > 1e-12 * scale, v / np.where(norm > 0, norm, 1.0), 0.0)
    best = np.argmax(1.0 - np.sum(Q * Q, axis=0), axis=0)  # (batch): e_k farthest from span Q
    c = (np.arange(n).reshape((n,) + (1,) * best.ndim) == best).astype(float)
    for _ in range(2):
        for i in range(k):
            c -= np.sum(Q[i] * c, axis=0) * Q[i]
    return c / np.sqrt(np.sum(c * c, axis=0))


def _fixed_frames(frame: np.ndarray, planar: bool) -> np.ndarray:
    """``frame`` and the frame turned by 180 degrees about its last force axis (d and o / o1
    reversed, in the torque block too: still a frame), ``(2, n, n)``: the all-fixed WEC along
    +d and -d bound the interval of forces along d achievable with the rest of the wrench at 0."""
    turn = np.diag([-1.0, -1.0, 1.0] if planar else [-1.0, -1.0, 1.0, -1.0, -1.0, 1.0])
    return np.stack([frame, frame @ turn])


def _sew_engine(robot: Robot, S: np.ndarray):
    """Wrench closure of full-rank ``S`` ``(F, n, m)`` by the engine: ``inside (F,)``,
    ``solver (F,)``, equal to the HiGHS TF route's ``TF > SEW_TF_MIN``.

    In this order:

    * **inside** when ``TF >= SEW_TF_INSIDE`` is certified. ``TF >= t`` iff ``S z = 0`` has a
      solution with ``t <= z <= 1`` (scale the best self-stress to max 1): a static-feasibility
      query with ``w_e = 0`` and those bounds, answered as the SFW is -- the all-fixed WEC along
      +d and -d bound the interval of forces along d reachable with the rest of the wrench at
      0. When both exceed ``SEW_WEC_MARGIN_RTOL * sum_i |s_i|`` (ten times the engine's
      agreement tolerance) the exact values are positive, 0 is inside the interval and
      ``TF >= SEW_TF_INSIDE > SEW_TF_MIN``. The threshold itself cannot be asked this way: at
      bounds ``[SEW_TF_MIN, 1]`` every pose outside the SEW is within ``SEW_TF_MIN sum_i |s_i|``
      of feasible, inside the engine's 1e-9 band of borderline cases, and would go to HiGHS
      (measured: 268 of 534 outside poses of a 10-cable grid; none at 1e-6).
    * **outside** when :func:`tf_upper_bound` certifies ``TF <= SEW_TF_OUTSIDE``.
    * the rest (TF between the two, or a certificate that failed): the HiGHS TF LP itself,
      ``TF > SEW_TF_MIN`` -- the HiGHS route's own answer.

    The engine's answer is the HiGHS route's whenever HiGHS's TF is within
    ``SEW_TF_MIN - SEW_TF_OUTSIDE`` of the exact one (its feasibility tolerance is 1e-10 of the
    tensions). ``solver`` is HiGHS wherever HiGHS solved an LP for the pose (a case the engine
    handed over, or the TF LP).
    """
    from cablewec.solvers.engine import solve_batch

    F, n, m = S.shape
    q = equilibrium_query(robot, tension=(tol.SEW_TF_INSIDE, 1.0))
    W = np.concatenate([S, np.zeros((F, n, 1))], axis=2)
    values, status, w, _ = solve_batch(W, _fixed_frames(q.frame, robot.planar), q)
    low = np.min(np.where(status == OPTIMAL, values, -np.inf), axis=1)
    inside = low > tol.SEW_WEC_MARGIN_RTOL * np.sum(np.linalg.norm(S, axis=1), axis=1)
    who = np.max(w, axis=1).astype(np.int8)
    rest = np.flatnonzero(~inside)
    if rest.size:
        hard = rest[tf_upper_bound(S[rest], stop=tol.SEW_TF_OUTSIDE) > tol.SEW_TF_OUTSIDE]
        if hard.size:
            value, _, st, _ = tension_factor_raw(robot, np.zeros((hard.size, robot.pose_dim)),
                                                 S[hard], np.zeros((hard.size, n)),
                                                 robot.t_min, robot.t_max, bounded=False,
                                                 solver="highs")
            inside[hard] = (st == OPTIMAL) & (np.nan_to_num(value, nan=0.0) > tol.SEW_TF_MIN)
            who[hard] = BY_HIGHS
    return inside, who


def _sew(robot: Robot, poses, solver, progress):
    """Wrench closure: rank S = n and a strictly positive self-stress. Full-rank poses only are
    tested (the others are outside): unless ``solver="highs"``, closed forms for m = n + 1 (the
    self-stress minors) and m = n + 2 (:func:`positive_kernel_2d`), the engine for m > n + 2
    (:func:`_sew_engine`; ``solver="auto"`` sends a job of at most ``choice.SMALL_JOB_LPS``
    poses to HiGHS whole); else the TF LP (HiGHS)."""
    P, n, m = poses.shape[0], robot.n, robot.m
    S = structure_matrix(robot, poses, strict=False)
    invalid = ~np.all(np.isfinite(S), axis=(1, 2))
    inside = np.zeros(P, bool)
    who = np.full(P, BY_ENGINE, np.int8)
    if m <= n:  # wrench closure needs at least n + 1 cables
        return inside, invalid, who
    rank = np.zeros(P, int)
    rank[~invalid] = structure_rank(S[~invalid])
    full = np.flatnonzero((~invalid) & (rank == n))
    if full.size == 0:
        return inside, invalid, who
    if solver != "highs" and m == n + 2:
        inside[full] = positive_kernel_2d(S[full])
        if progress is not None:
            progress(P, P)
        return inside, invalid, who
    if m > n + 2 and resolve(solver, P) == "engine":
        for a in range(0, full.size, SEW_CHUNK):
            idx = full[a:a + SEW_CHUNK]
            inside[idx], who[idx] = _sew_engine(robot, S[idx])
            if progress is not None:
                progress(P - full.size + idx.size + a, P)
        return inside, invalid, who
    value, _, status, w = tension_factor_raw(robot, poses[full], S[full], np.zeros((full.size, n)),
                                             robot.t_min, robot.t_max, bounded=False,
                                             solver=solver, progress=progress)
    inside[full] = (status == OPTIMAL) & (np.nan_to_num(value, nan=0.0) > tol.SEW_TF_MIN)
    who[full] = w
    return inside, invalid, who


def _sfw_highs(robot, poses, t_min, t_max, extra, progress):
    P = poses.shape[0]
    S = structure_matrix(robot, poses, strict=False)
    we = external_wrench(robot, poses, extra)
    invalid = ~np.all(np.isfinite(S), axis=(1, 2))
    inside = np.zeros(P, bool)
    todo = np.flatnonzero(~invalid)
    step = max(1, todo.size // 50)
    for j, p in enumerate(todo):
        st, _ = highs.static_feasibility(S[p], we[p], t_min, t_max)
        if st not in (OPTIMAL, INFEASIBLE):
            raise CablewecError(f"HiGHS could not decide static feasibility at pose {p}",
                                field="workspace")
        inside[p] = st == OPTIMAL
        if progress is not None and (j + 1) % step == 0:
            progress(j + 1 + int(invalid.sum()), P)
    return inside, invalid, np.full(P, BY_HIGHS, np.int8)


def _sfw_engine(robot, poses, t_min, t_max, extra, progress):
    q = equilibrium_query(robot, tension=(t_min, t_max), extra_wrench=extra)
    frames = _fixed_frames(q.frame, robot.planar)
    batch = evaluate(robot, poses, q, directions=frames, solver="engine", progress=progress)
    atol = tol.SFW_ATOL_RTOL * max(float(np.max(t_max)), 1e-300)
    ok = np.all(batch.status == OPTIMAL, axis=1)
    low = np.min(np.where(batch.status == OPTIMAL, batch.values, -np.inf), axis=1)
    inside = ok & (low >= -atol)
    invalid = np.any(batch.status == 2, axis=1)  # INVALID_POSE
    who = np.max(batch.solver, axis=1).astype(np.int8)
    return inside, invalid, who


def membership(robot: Robot, poses, *, kind: str = "sew", tension=None, extra_wrench=None,
               solver: str = "auto",
               progress: Callable[[int, int], None] | None = None) -> Membership:
    """Which poses lie in the SEW or the SFW (definitions in the module docstring).

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (P, pose_dim)
        Poses, angles in radians.
    kind : {"sew", "sfw"}
    tension : (t_min, t_max), optional
        Tension bounds for the SFW (scalars or shape (m,)); default the robot's. The SEW ignores
        them.
    extra_wrench : array_like, shape (n,), optional
        Added to the robot's external wrench for the SFW (the SEW ignores it).
    solver : {"auto", "engine", "highs"}
    progress : callable(done, total), optional

    Returns
    -------
    Membership
        ``inside (P,)``, ``invalid (P,)``, ``solver (P,)``.

    Examples
    --------
    The paper's crossed robot: its centre is in the SEW, a pose near the top edge is not.

    >>> from cablewec import load_robot
    >>> r = load_robot("examples/planar_crossed.toml")
    >>> membership(r, [[0, 0, 0], [0, 0.95, 0]], kind="sew").inside.tolist()
    [True, False]
    """
    _check(kind, solver)
    poses = as_poses(robot, poses)
    if kind == "sew":
        inside, invalid, who = _sew(robot, poses, solver, progress)
    else:
        t_min, t_max = _tension_bounds(robot, tension)
        extra = None if extra_wrench is None else np.asarray(extra_wrench, float)
        if extra is not None and extra.shape != (robot.n,):
            raise CablewecError(f"the extra external wrench has {robot.n} components, got "
                                f"{extra.size}", field="extra_wrench")
        if resolve(solver, poses.shape[0]) == "engine":
            inside, invalid, who = _sfw_engine(robot, poses, t_min, t_max, extra, progress)
        else:
            inside, invalid, who = _sfw_highs(robot, poses, t_min, t_max, extra, progress)
    for a in (inside, invalid, who, poses):
        a.setflags(write=False)
    return Membership(kind=kind, inside=inside, invalid=invalid, solver=who, poses=poses)


# -- over a grid ---------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Workspace(Labelled):
    """A workspace over a regular grid of poses, or membership along a list of poses.

    Over a :class:`~cablewec.analyses.pose_list.PoseList` (a trajectory, a point cloud) the
    membership of each pose is the same exact answer, but a list has no cells: it has no size
    (``size`` and ``unit`` are None), no outline and no slices; ``bounding_box`` is the range of
    the member poses' coordinates.

    Attributes
    ----------
    kind : {"sew", "sfw"}
    grid : Grid or PoseList
    mask : ndarray of bool, shape ``grid.shape``
        Membership of each grid pose (index ``[i, j, ...]`` = i-th value of the first axis ...).
    solver : ndarray of int8, shape ``grid.shape``
    robot_name : str
    tension : (ndarray (m,), ndarray (m,))
        The bounds used (SFW).
    robot : Robot or None
        The robot (for :meth:`plot`).
    """

    kind: str
    grid: Grid
    mask: np.ndarray
    solver: np.ndarray
    robot_name: str = ""
    tension: tuple = field(default=(), repr=False)
    robot: Robot | None = field(default=None, repr=False)

    def to_xarray(self, *, labels: bool = True):
        """The workspace as an :class:`xarray.Dataset` over the grid's axes
        (:func:`cablewec.io.labelled.workspace_dataset`): ``inside`` (bool) and ``solver``
        (text), shape ``grid.shape``; kind, size and unit in the attributes.
        ``labels=False``: ``status`` / ``solver`` as ``int8`` codes with the CF ``flag_values``
        / ``flag_meanings``, the data set the ``.nc`` / ``.zarr`` outputs hold
        (:mod:`cablewec.io.gridded`)."""
        workspace_dataset = provided("workspace_dataset")

        return workspace_dataset(self, labels=labels)

    def plot(self):
        """The figure of ``cablewec workspace --out``: member grid points shaded, the outline
        in green, the robot sketched in (spatial: each slice's outline in 3-D).

        Returns
        -------
        matplotlib.figure.Figure
        """
        draw_workspace, make_figure = provided("draw_workspace", "make_figure")
        from cablewec.analyses.pose_list import no_figure_of

        if self.robot is None:
            raise CablewecError("this workspace carries no robot to draw (compute it with "
                                "cablewec.workspace)", field="workspace")
        no_figure_of(self.grid, "a workspace")
        return make_figure(lambda fig: draw_workspace(fig, self, self.robot))

    # -- size --------------------------------------------------------------------------------
    @property
    def is_pose_list(self) -> bool:
        """Over a list of poses (no grid: no size, outline or slices)?"""
        return is_pose_list(self.grid)

    @property
    def measured_axes(self) -> tuple[int, ...]:
        """Grid axes with more than one value: the ones the size is measured over (none for a
        pose list)."""
        if self.is_pose_list:
            return ()
        return tuple(i for i, a in enumerate(self.grid.axes) if a.size > 1)

    @property
    def cell(self) -> float:
        """Measure of one grid cell over :attr:`measured_axes` (product of spacings)."""
        out = 1.0
        for i in self.measured_axes:
            a = self.grid.axes[i]
            out *= abs(float(a[-1] - a[0])) / (a.size - 1)
        return out

    @property
    def thin(self) -> bool | None:
        """True when the workspace has no interior at this grid: no grid cell has all its
        corners inside (a curve such as the 2-cable SFW, or isolated points); None for a pose
        list."""
        if self.is_pose_list:
            return None
        return bool(self.mask.any()) and not _has_full_cell(self.mask, self.measured_axes)

    @property
    def size(self) -> float | None:
        """Area (2 position axes, m^2), volume (3, m^3) ...: member points times the cell; 0
        for a :attr:`thin` workspace (a line has no area, however many grid points lie on
        it); None for a pose list (points have no cells)."""
        if self.is_pose_list:
            return None
        return 0.0 if self.thin else float(self.mask.sum()) * self.cell

    @property
    def unit(self) -> str | None:
        """Unit of :attr:`size` (None for a pose list)."""
        if self.is_pose_list:
            return None
        parts = ["deg" if self.grid.is_angle(self.grid.names[i]) else "m"
                 for i in self.measured_axes]
        m = parts.count("m")
        deg = parts.count("deg")
        out = [] if m == 0 else ["m" if m == 1 else f"m^{m}"]
        if deg:
            out.append("deg" if deg == 1 else f"deg^{deg}")
        return "·".join(out) or "1"

    @property
    def fraction(self) -> float:
        """Fraction of grid points inside."""
        return float(self.mask.mean()) if self.mask.size else 0.0

    # -- outline -----------------------------------------------------------------------------
    def outline(self, index: int | None = None) -> list[np.ndarray]:
        """The boundary of the workspace in the first two grid axes, as closed polylines.

        Parameters
        ----------
        index : int, optional
            For a grid of three or more axes: the slice ``mask[:, :, index]`` (later axes must
            hold one value). Required for 3-axis grids.

        Returns
        -------
        list of ndarray, each shape (K, 2)
            Points ``(axis0, axis1)``; the 0.5 contour of the mask, padded so that a workspace
            touching the grid's edge is closed along that edge.
        """
        mask = self.mask
        if self.is_pose_list:
            raise CablewecError("a list of poses has no outline (give a grid)", field="grid")
        if mask.ndim < 2:
            raise CablewecError("an outline needs a grid of at least two axes", field="grid")
        if mask.ndim > 2:
            if index is None:
                raise CablewecError("give the slice index of the outline of a 3-axis grid",
                                    field="index")
            from cablewec._base import arguments

            k = arguments.integer(index, "index")
            slices = mask.reshape(mask.shape[0], mask.shape[1], -1)
            if not -slices.shape[2] <= k < slices.shape[2]:
                raise CablewecError(f"the slice index is 0 to {slices.shape[2] - 1}, got {k}",
                                    field="index")
            mask = slices[:, :, k]
        return mask_outline(self.grid.axes[0], self.grid.axes[1], mask)

    def slice_sizes(self) -> list[float]:
        """Area (first two axes) of each slice along the third axis (3-axis grids)."""
        if self.mask.ndim != 3:
            raise CablewecError("slice sizes need a grid of three axes", field="grid")
        a0, a1 = self.grid.axes[0], self.grid.axes[1]
        cell = 1.0
        for a in (a0, a1):
            cell *= abs(float(a[-1] - a[0])) / max(a.size - 1, 1)
        return [0.0 if not _has_full_cell(self.mask[:, :, k], (0, 1))
                else float(self.mask[:, :, k].sum()) * cell for k in range(self.mask.shape[2])]

    def bounding_box(self) -> dict[str, list[float]] | None:
        """Per grid axis, the range of member points (None if empty); for a pose list, per
        coordinate of the file."""
        if not self.mask.any():
            return None
        if self.is_pose_list:
            cols = self.grid.coordinates()
            return {n: [float(v[self.mask].min()), float(v[self.mask].max())]
                    for n, v in cols.items() if n != "pose"}
        out = {}
        for i, (name, a) in enumerate(zip(self.grid.names, self.grid.axes, strict=True)):
            other = tuple(j for j in range(self.mask.ndim) if j != i)
            hit = np.flatnonzero(self.mask.any(axis=other) if other else self.mask)
            ends = sorted((float(a[hit[0]]), float(a[hit[-1]])))  # a descending axis too
            out[name] = ends
        return out

    def to_dict(self) -> dict:
        d = {
            "kind": self.kind,
            "name": KIND_NAMES[self.kind],
            "robot": self.robot_name,
            "grid": self.grid.to_dict(),
            "points": int(self.mask.size),
            "inside": int(self.mask.sum()),
            "fraction": self.fraction,
            "size": self.size,
            "size_unit": self.unit,
            "thin": self.thin,
            "bounding_box": self.bounding_box(),
            "by_highs": int(np.sum(self.solver == BY_HIGHS)),
            "solver_counts": {s: int(np.sum(self.solver == i)) for i, s in enumerate(SOLVERS)},
        }
        if self.kind == "sfw" and self.tension:
            d["tension_min"] = np.asarray(self.tension[0]).tolist()
            d["tension_max"] = np.asarray(self.tension[1]).tolist()
        if self.mask.ndim == 3:
            d["slice_axis"] = self.grid.names[2]
            d["slices"] = [float(v) for v in self.grid.axes[2]]
            d["slice_sizes"] = self.slice_sizes()
        return d

    def result_table(self):
        """The workspace's one table (:func:`cablewec.io.labelled.workspace_table`), which
        every output format, :meth:`to_xarray` and ``to_pandas()`` take."""
        workspace_table = provided("workspace_table")

        return workspace_table(self)

    def table(self) -> dict[str, np.ndarray]:
        """Columns for :func:`cablewec.io.output.write_table` (:meth:`result_table`): grid
        coordinates, ``inside``, ``solver``."""
        return self.result_table().columns()


def _has_full_cell(mask: np.ndarray, axes) -> bool:
    """Does some cell of the grid over ``axes`` have every corner True?"""
    m = np.asarray(mask, bool)
    if not m.any():
        return False
    for ax in axes:
        if m.shape[ax] < 2:
            return False
        m = np.logical_and(np.take(m, range(m.shape[ax] - 1), axis=ax),
                           np.take(m, range(1, m.shape[ax]), axis=ax))
    return bool(m.any())


def mask_outline(x: np.ndarray, y: np.ndarray, mask: np.ndarray) -> list[np.ndarray]:
    """Closed polylines ``(K, 2)`` around the True cells of ``mask[i, j]`` at ``(x[i], y[j])``."""
    import contourpy

    mask = np.asarray(mask, bool)
    if not mask.any() or x.size < 2 or y.size < 2:
        return []
    xp, yp, z = padded_mask(x, y, mask)
    gen = contourpy.contour_generator(xp, yp, z.T, line_type="Separate")
    return [np.asarray(seg, float) for seg in gen.lines(0.5)]


def padded_mask(x: np.ndarray, y: np.ndarray, mask: np.ndarray):
    """``(xp, yp, z)``: increasing axes one point wider each side (a hair outside the grid) and
    ``z[i, j]`` = 1.0 at the True points of ``mask`` (0 on the border added), so that the 0.5
    contour of ``z`` closes around every True point, those on the grid's edge included."""
    mask = np.asarray(mask, bool)
    eps_x = 1e-9 * max(abs(float(x[-1] - x[0])), 1e-300)
    eps_y = 1e-9 * max(abs(float(y[-1] - y[0])), 1e-300)
    sx = 1.0 if x[-1] > x[0] else -1.0
    sy = 1.0 if y[-1] > y[0] else -1.0
    xp = np.concatenate([[x[0] - sx * eps_x], x, [x[-1] + sx * eps_x]])
    yp = np.concatenate([[y[0] - sy * eps_y], y, [y[-1] + sy * eps_y]])
    z = np.zeros((x.size + 2, y.size + 2))
    z[1:-1, 1:-1] = mask
    if sx < 0:
        xp, z = xp[::-1], z[::-1]
    if sy < 0:
        yp, z = yp[::-1], z[:, ::-1]
    return xp, yp, z


def workspace(robot: Robot, grid: Grid, *, kind: str = "sew", tension=None, extra_wrench=None,
              solver: str = "auto",
              progress: Callable[[int, int], None] | None = None) -> Workspace:
    """The SEW or SFW of ``robot`` over a grid of poses (fixed orientation: the grid's base pose).

    Parameters
    ----------
    robot : Robot
    grid : Grid
        From :func:`cablewec.analyses.grid.parse_grid` (or :func:`default_grid`).
    kind : {"sew", "sfw"}
    tension, extra_wrench, solver, progress
        As :func:`membership`.

    Returns
    -------
    Workspace
        ``mask`` of shape ``grid.shape``, size, outline.
    """
    _check(kind, solver)
    mem = membership(robot, grid.poses(), kind=kind, tension=tension, extra_wrench=extra_wrench,
                     solver=solver, progress=progress)
    t = _tension_bounds(robot, tension)
    mask = mem.inside.reshape(grid.shape)
    who = mem.solver.reshape(grid.shape)
    return Workspace(kind=kind, grid=grid, mask=mask, solver=who, robot_name=robot.name,
                     tension=t, robot=robot)


def whole_grid(robot: Robot, grid: Grid) -> Workspace:
    """The trivial workspace: every grid pose (``kind="grid"``)."""
    return Workspace(kind="grid", grid=grid, mask=np.ones(grid.shape, bool),
                     solver=np.zeros(grid.shape, np.int8), robot_name=robot.name,
                     tension=(robot.t_min, robot.t_max), robot=robot)


def anchor_box(robot: Robot) -> list[tuple[float, float]]:
    """Range of the frame anchors along each position axis (the robot's frame box)."""
    a = np.asarray(robot.anchors, float)
    return [(float(a[:, j].min()), float(a[:, j].max())) for j in range(robot.dim)]


def default_grid(robot: Robot, *, count: int = 101, slices: int = 3, base_pose=None) -> Grid:
    """A grid over the frame anchors' box, ``count`` points per axis.

    Planar: both plane axes. Spatial: ``x`` and ``y`` over the box and ``slices`` horizontal
    slices ``z`` evenly inside the box (ends excluded: for ``slices=3`` at its quarter heights).
    """
    if int(count) < 2:
        raise CablewecError(f"a grid needs at least 2 points per axis, got {count}",
                            field="grid")
    box = anchor_box(robot)
    names = robot.axis_names
    specs = [f"{names[j]}={box[j][0]!r}:{box[j][1]!r}:{int(count)}" for j in range(2)]
    if not robot.planar:
        lo, hi = box[2]
        k = max(1, int(slices))
        zs = lo + (hi - lo) * (np.arange(1, k + 1) / (k + 1))
        if k == 1:
            specs.append(f"z={float(zs[0])!r}:{float(zs[0])!r}:1")
        else:
            specs.append(f"z={float(zs[0])!r}:{float(zs[-1])!r}:{k}")
    return parse_grid(robot, specs, base_pose)

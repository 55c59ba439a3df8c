"""The Tension Factor (TF) of Pham, Yeo, Yang & Chen (2009), the isotropy index the paper compares
the WEC with (section 3.1, Fig. 4d).

The TF of a tension distribution ``tau`` is ``min_i tau_i / max_i tau_i``: 1 when every cable pulls
equally, 0 when a cable goes slack. A pose has many equilibrium distributions when the robot is
redundant (``m > n``), so the index needs a rule for *which* one. cablewec takes the **best**
one -- the equilibrium distribution that maximises the TF -- because it is well-defined for every
cable count, needs no arbitrary choice (unlike "the minimum-2-norm solution shifted into the
positive cone", which depends on how it is shifted), and for the paper's planar robots (``m = n+1``,
``w_e = 0``) it is *the* TF of Pham et al.: the self-stresses ``S tau = 0`` are then one ray
``tau = s k``, all distributions share the same ratio ``min|k| / max|k|``.

Two variants (``bounded``):

* ``bounded=True`` (default): over the equilibria within the tension bounds,
  ``TF = max { min tau / max tau : S tau + w_e = 0, tau_min <= tau <= tau_max }``. Undefined
  (status ``infeasible``) outside the Statically Feasible Workspace. By the Charnes--Cooper change
  of variables ``z = tau / max(tau)``, ``lam = 1 / max(tau)`` it is the LP::

      max r  s.t.  S z + lam w_e = 0,  r <= z_i <= 1,  lam tau_min <= z <= lam tau_max,  lam >= 0

  and ``tau = z / lam``.
* ``bounded=False``: over every equilibrium with non-negative tensions, no upper bound,
  ``TF = sup { min tau / max tau : S tau + w_e = 0, tau >= 0 }``, the LP above without the
  ``lam``-bounds (``lam = 0`` -- a pure self-stress -- is the limit of ever larger tensions). With
  ``w_e = 0`` this is Pham et al.'s TF of a pose in wrench closure, and 0 where no positive
  self-stress exists. Always defined (status ``optimal``) at a valid pose.

For ``m = n + 1`` cables, full-rank ``S`` and ``w_e = 0`` both variants have a closed form from the
self-stress ``k_i = (-1)^i det(S without column i)`` (``S k = 0``), computed vectorised; any other
case is solved by HiGHS, one LP per pose, and marked (``result.BY_HIGHS``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec.evaluation.result import (
    BY_ENGINE,
    BY_HIGHS,
    INFEASIBLE,
    INVALID_POSE,
    OPTIMAL,
    SOLVER_ERROR,
    SOLVERS,
    STATUSES,
)
from cablewec.model.pose import as_poses, pose_to_degrees
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import external_wrench, structure_matrix, structure_rank
from cablewec.solvers import highs
from cablewec.solvers.choice import check_solver


@dataclass(frozen=True)
class TensionFactor:
    """The Tension Factor at each pose.

    Attributes
    ----------
    value : ndarray, shape (P,)
        TF in [0, 1]; NaN unless ``status`` is optimal.
    tensions : ndarray, shape (P, m)
        The distribution it is taken at: in N when ``bounded``; when not bounded, the normalised
        distribution ``z = tau / max(tau)`` (max 1; a pure self-stress when ``w_e`` is balanced
        only in the limit of infinite tensions). NaN unless optimal.
    status : ndarray of int8, shape (P,)
        ``result.STATUSES`` codes: ``infeasible`` (bounded only) = no equilibrium within bounds.
    solver : ndarray of int8, shape (P,)
        ``result.SOLVERS`` codes: closed form (``engine``) or HiGHS.
    poses : ndarray, shape (P, pose_dim)
        Radians.
    bounded : bool
    """

    value: np.ndarray
    tensions: np.ndarray
    status: np.ndarray
    solver: np.ndarray
    poses: np.ndarray
    bounded: bool

    def to_dict(self) -> dict:
        ok = self.status == OPTIMAL
        v = self.value[ok]
        return {
            "index": "tension_factor",
            "bounded": bool(self.bounded),
            "poses": int(self.value.size),
            "defined": int(v.size),
            "status_counts": {s.value: int(np.sum(self.status == i))
                              for i, s in enumerate(STATUSES)},
            "min": float(v.min()) if v.size else None,
            "max": float(v.max()) if v.size else None,
            "mean": float(v.mean()) if v.size else None,
            "by_highs": int(np.sum(self.solver == BY_HIGHS)),
        }


def self_stress(S: np.ndarray) -> np.ndarray:
    """Self-stress of ``m = n + 1`` cables: ``k_i = (-1)^i det(S_{-i})``, shape ``(P, m)``.

    ``S @ k = 0`` for every ``S`` ``(P, n, n + 1)`` (Laplace expansion of the singular matrix
    ``[S_j; S]``); ``k`` is non-zero exactly when ``rank S = n``, and then spans the kernel.
    """
    S = np.asarray(S, float)
    P, n, m = S.shape
    if m != n + 1:
        raise CablewecError(f"a self-stress in closed form needs m = n + 1 cables, got m={m}, "
                            f"n={n}", field="cable")
    out = np.empty((P, m))
    for i in range(m):
        out[:, i] = (-1.0) ** i * np.linalg.det(np.delete(S, i, axis=2))
    return out


def _closed_form(S, t_min, t_max, bounded):
    """TF for m = n+1, w_e = 0, rank n (checked by the caller): value, tensions, status."""
    k = self_stress(S)
    sign = np.where(np.sum(k, axis=1) >= 0, 1.0, -1.0)
    k = k * sign[:, None]
    kmax = np.max(np.abs(k), axis=1)
    z = k / kmax[:, None]
    positive = np.all(z > 0, axis=1)
    r = np.where(positive, np.min(z, axis=1), 0.0)
    P, m = z.shape
    status = np.full(P, OPTIMAL, dtype=np.int8)
    if not bounded:
        tens = np.where(positive[:, None], z, np.nan)
        # no positive self-stress: the best is tau = 0 (r = 0); report z = 0
        tens[~positive] = 0.0
        return r, tens, status
    with np.errstate(divide="ignore", invalid="ignore"):
        s_lo = np.max(t_min[None, :] / z, axis=1)
        s_hi = np.min(t_max[None, :] / z, axis=1)
    feasible = positive & (s_lo <= s_hi * (1 + tol.AGREEMENT_RTOL))
    tens = np.where(feasible[:, None], s_lo[:, None] * z, np.nan)
    status[~feasible] = INFEASIBLE
    return np.where(feasible, r, np.nan), tens, status


def _lp(S, we, t_min, t_max, bounded):
    """One TF LP (Charnes--Cooper) with HiGHS. Returns status, value, tensions."""
    n, m = S.shape
    # variables x = [z (m), lam, r]; maximise r
    c = np.zeros(m + 2)
    c[-1] = -1.0
    A_eq = np.hstack([S, we[:, None], np.zeros((n, 1))])
    rows = [np.hstack([-np.eye(m), np.zeros((m, 1)), np.ones((m, 1))])]  # r - z <= 0
    rhs = [np.zeros(m)]
    if bounded:
        rows.append(np.hstack([-np.eye(m), t_min[:, None], np.zeros((m, 1))]))  # lam tmin - z
        rows.append(np.hstack([np.eye(m), -t_max[:, None], np.zeros((m, 1))]))  # z - lam tmax
        rhs += [np.zeros(m), np.zeros(m)]
    lo = np.concatenate([np.zeros(m), [0.0, -np.inf]])
    hi = np.concatenate([np.ones(m), [np.inf, 1.0]])
    st, x, _, _ = highs.solve_lp(c, A_ub=np.vstack(rows), b_ub=np.concatenate(rhs), A_eq=A_eq,
                                 b_eq=np.zeros(n), lo=lo, hi=hi)
    if st != OPTIMAL:
        return SOLVER_ERROR, np.nan, None
    z, lam, r = x[:m], x[m], float(x[-1])
    r = max(r, 0.0)
    if not bounded:
        zmax = np.max(z)
        return OPTIMAL, r, (z / zmax if zmax > 0 else np.zeros(m))
    if lam > 0 and r > 0:
        return OPTIMAL, r, z / lam
    # r = 0: either no equilibrium within bounds, or one with a slack cable (tau_min = 0)
    st, tau = highs.static_feasibility(S, we, t_min, t_max)
    if st != OPTIMAL:
        return st, np.nan, None
    return OPTIMAL, float(np.min(tau) / np.max(tau)) if np.max(tau) > 0 else 0.0, tau


def tension_factor(robot: Robot, poses, *, tension=None, extra_wrench=None,
                   bounded: bool = True, solver: str = "auto",
                   progress: Callable[[int, int], None] | None = None) -> TensionFactor:
    """The Tension Factor (Pham et al. 2009) at each pose, at its TF-maximising distribution.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (P, pose_dim)
        Poses, angles in radians.
    tension : (t_min, t_max), optional
        Tension bounds (scalars or shape (m,)); default the robot's. Used when ``bounded``.
    extra_wrench : array_like, shape (n,), optional
        Added to the robot's external wrench ``w_e`` (gravity + the file's), world axes.
    bounded : bool
        Maximise over equilibria within the tension bounds (default) or over all with
        ``tau >= 0`` (see the module docstring for both LPs).
    solver : {"auto", "engine", "highs"}
        ``"auto"``: closed form where it applies (``m = n + 1``, rank n, ``w_e = 0``), HiGHS
        otherwise; ``"highs"``: one HiGHS LP per pose.
    progress : callable(done, total), optional

    Returns
    -------
    TensionFactor
        value ``(P,)``, tensions ``(P, m)``, status ``(P,)``, solver ``(P,)``.

    Examples
    --------
    >>> from cablewec.model.robot import Robot
    >>> r = Robot(model="planar", plane="xy", anchors=[[-1, 0], [1, 0], [0, 1], [0, -1]],
    ...           attachments=[[0, 0]] * 4, t_min=1, t_max=10)
    >>> round(float(tension_factor(r, [[0.0, 0.0, 0.0]]).value[0]), 12)
    1.0
    """
    check_solver(solver)
    poses = as_poses(robot, poses)
    t_min, t_max = _tension_bounds(robot, tension)
    S = structure_matrix(robot, poses, strict=False)
    we = external_wrench(robot, poses, extra_wrench)
    value, tens, status, who = tension_factor_raw(robot, poses, S, we, t_min, t_max,
                                                  bounded=bounded, solver=solver,
                                                  progress=progress)
    for a in (value, tens, status, who, poses):
        a.setflags(write=False)
    return TensionFactor(value=value, tensions=tens, status=status, solver=who, poses=poses,
                         bounded=bool(bounded))


def tension_factor_raw(robot: Robot, poses: np.ndarray, S: np.ndarray, we: np.ndarray,
                       t_min: np.ndarray, t_max: np.ndarray, *, bounded: bool, solver: str,
                       progress=None):
    """:func:`tension_factor` on precomputed ``S`` ``(P, n, m)`` (NaN = invalid pose) and
    ``w_e`` ``(P, n)``. Returns value ``(P,)``, tensions ``(P, m)``, status ``(P,)``,
    solver ``(P,)``."""
    P, m, n = poses.shape[0], robot.m, robot.n
    value = np.full(P, np.nan)
    tens = np.full((P, m), np.nan)
    status = np.full(P, INVALID_POSE, dtype=np.int8)
    who = np.full(P, BY_HIGHS, dtype=np.int8)
    valid = np.all(np.isfinite(S), axis=(1, 2))
    todo = np.flatnonzero(valid)
    if solver != "highs" and m == n + 1 and todo.size:
        zero_we = np.all(we[todo] == 0, axis=1)
        full = structure_rank(S[todo]) == n
        fast = todo[zero_we & full]
        if fast.size:
            v, t, s = _closed_form(S[fast], t_min, t_max, bounded)
            value[fast], tens[fast], status[fast] = v, t, s
            who[fast] = BY_ENGINE
            todo = todo[~(zero_we & full)]
    done = P - todo.size
    step = max(1, todo.size // 50)
    for j, p in enumerate(todo):
        st, v, t = _lp(S[p], we[p], t_min, t_max, bounded)
        status[p], value[p] = st, v
        if t is not None:
            tens[p] = t
        if progress is not None and (j + 1) % step == 0:
            progress(done + j + 1, P)
    if progress is not None:
        progress(P, P)
    value[status != OPTIMAL] = np.nan
    tens[status != OPTIMAL] = np.nan
    return value, tens, status, who


def _tension_bounds(robot: Robot, tension) -> tuple[np.ndarray, np.ndarray]:
    if tension is None:
        return np.asarray(robot.t_min, float), np.asarray(robot.t_max, float)
    lo = np.broadcast_to(np.asarray(tension[0], float), (robot.m,)).copy()
    hi = np.broadcast_to(np.asarray(tension[1], float), (robot.m,)).copy()
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise CablewecError("tension bounds must be finite numbers", field="tension")
    if np.any(lo < 0) or np.any(lo > hi):
        raise CablewecError("tension bounds must satisfy 0 <= min <= max", field="tension")
    return lo, hi


def tension_factor_table(robot: Robot, tf: TensionFactor) -> dict[str, np.ndarray]:
    """Columns for :func:`cablewec.io.output.write_table`: pose, tf, status, solver, tensions."""
    deg = pose_to_degrees(robot, tf.poses)
    cols = {name: deg[:, j] for j, name in enumerate(robot.pose_names)}
    cols["tf"] = np.asarray(tf.value)
    cols["status"] = np.array([STATUSES[int(s)].value for s in tf.status])
    cols["solver"] = np.array([SOLVERS[int(s)] for s in tf.solver])
    for i in range(robot.m):
        cols[f"tau{i + 1}"] = np.asarray(tf.tensions[:, i])
    return cols

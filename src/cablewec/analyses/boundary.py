"""The boundary of a planar workspace (or of one slice of a spatial one) located between grid
points: each vertex of the grid outline (:meth:`Workspace.outline`, which puts it halfway along a
grid edge whose two ends differ in membership) moved along that edge to where membership
changes, found by sampling the edge (:data:`SAMPLES` points, :data:`ROUNDS` rounds, each round
one batched call of :func:`cablewec.analyses.workspace.membership`: to 1/256 of the grid step).
The outline keeps its topology; only its vertices move, so the figure loses the stair steps a
coarse grid draws. A slice ``mask[:, :, k]`` of a grid of three or more axes is refined at the
poses of that slice: the grid's base pose with the later axes at the slice's values.
"""

from __future__ import annotations

import numpy as np

from cablewec.analyses.workspace import Workspace, _has_full_cell, membership

#: Samples per edge and round, and rounds: the boundary to 1/(SAMPLES + 1)**ROUNDS of the grid
#: step (1/256), in ROUNDS batched membership calls.
SAMPLES = 15
ROUNDS = 2


def _edge_of(px: float, py: float, x: np.ndarray, y: np.ndarray, tol: float):
    """``(i0, j0, i1, j1)``: the grid edge whose midpoint is ``(px, py)``, or None (a vertex on
    the grid's own border)."""
    ix = np.flatnonzero(np.abs(x - px) <= tol)
    iy = np.flatnonzero(np.abs(y - py) <= tol)
    if iy.size and not ix.size:  # on a row: between two columns
        j = int(iy[0])
        i = int(np.searchsorted(x, px)) - 1 if x[-1] > x[0] else None
        if i is None or i < 0 or i + 1 >= x.size:
            return None
        return i, j, i + 1, j
    if ix.size and not iy.size:  # on a column: between two rows
        i = int(ix[0])
        j = int(np.searchsorted(y, py)) - 1 if y[-1] > y[0] else None
        if j is None or j < 0 or j + 1 >= y.size:
            return None
        return i, j, i, j + 1
    return None


def _slice_base(g, mask_shape, index: int | None) -> np.ndarray:
    """The grid's base pose (radians) with the axes after the first two at the values of slice
    ``index`` (C order over those axes, as :meth:`Workspace.outline` counts slices)."""
    base = np.array(g.base, float)
    later = tuple(mask_shape[2:])
    if not later:
        return base
    for c, i in enumerate(np.unravel_index(int(index), later), start=2):
        j = g.index[c]
        v = float(g.axes[c][int(i)])
        base[j] = np.radians(v) if j >= g.dim else v
    return base


def refined_outline(ws: Workspace, *, index: int | None = None, extra_wrench=None,
                    rounds: int = ROUNDS, solver: str = "auto") -> list[np.ndarray]:
    """The outline of a planar workspace, or of one slice of a workspace over three or more
    axes, with its vertices on the membership boundary.

    Parameters
    ----------
    ws : Workspace
        Over a grid whose first two axes have increasing values, carrying its robot
        (``ws.robot``); otherwise, and for a workspace (slice) without interior (no grid cell
        with every corner inside, :attr:`Workspace.thin`), the grid outline is returned as it is.
    index : int, optional
        For a grid of three or more axes (required there): the slice, as
        :meth:`Workspace.outline` takes it (``mask[:, :, index]`` of a 3-axis grid).
    extra_wrench : array_like, shape (n,), optional
        The one the SFW was computed with (the SEW ignores it).
    rounds : int
        Rounds of :data:`SAMPLES` membership tests along each boundary edge.
    solver : {"auto", "engine", "highs"}

    Returns
    -------
    list of ndarray, shape (K, 2)
        Closed polylines in the grid's first two axes (their units).
    """
    lines = ws.outline(index)
    robot = ws.robot
    g = ws.grid
    full = np.asarray(ws.mask, bool)
    mask = full if full.ndim == 2 else full.reshape(full.shape[0], full.shape[1], -1)[
        :, :, int(index)]
    thin = not _has_full_cell(mask, (0, 1))
    if robot is None or thin or not lines or rounds < 1:
        return lines
    base = _slice_base(g, full.shape, index)
    x, y = np.asarray(g.axes[0], float), np.asarray(g.axes[1], float)
    if not (np.all(np.diff(x) > 0) and np.all(np.diff(y) > 0)):
        return lines
    tol = 1e-9 * max(float(x[-1] - x[0]), float(y[-1] - y[0]))
    where, inner, outer = [], [], []
    for k, line in enumerate(lines):
        for v, (px, py) in enumerate(line):
            e = _edge_of(float(px), float(py), x, y, tol)
            if e is None:
                continue
            i0, j0, i1, j1 = e
            a, b = (i0, j0), (i1, j1)
            if mask[a] == mask[b]:
                continue
            if not mask[a]:
                a, b = b, a
            where.append((k, v))
            inner.append((x[a[0]], y[a[1]]))
            outer.append((x[b[0]], y[b[1]]))
    if not where:
        return lines
    lo = np.array(inner, float)
    hi = np.array(outer, float)
    tension = ws.tension if ws.tension else None
    t = np.arange(1, SAMPLES + 1) / (SAMPLES + 1)  # interior samples of each edge
    for _ in range(int(rounds)):
        pts = lo[:, None, :] + t[None, :, None] * (hi - lo)[:, None, :]  # (E, S, 2)
        flat = pts.reshape(-1, 2)
        poses = np.repeat(base[None], len(flat), axis=0)
        for c in range(2):
            j = g.index[c]
            poses[:, j] = np.radians(flat[:, c]) if j >= g.dim else flat[:, c]
        inside = membership(robot, poses, kind=ws.kind, tension=tension,
                            extra_wrench=extra_wrench, solver=solver).inside
        inside = inside.reshape(len(lo), SAMPLES)
        # the first sample outside, going from the inner end: the boundary is just before it
        first_out = np.where(inside.all(axis=1), SAMPLES, np.argmin(inside, axis=1))
        tk = np.concatenate([[0.0], t, [1.0]])
        a = tk[first_out][:, None]
        b = tk[first_out + 1][:, None]
        lo, hi = lo + a * (hi - lo), lo + b * (hi - lo)
    out = [np.array(line, float) for line in lines]
    for (k, v), p in zip(where, 0.5 * (lo + hi), strict=True):
        out[k][v] = p
    for line, orig in zip(out, lines, strict=True):  # closed rings stay closed
        if len(orig) > 1 and np.array_equal(orig[0], orig[-1]):
            line[-1] = line[0]
    return out

"""Lists of poses (a trajectory, a point cloud) read from a CSV file, evaluated in file order.

The file's first line names its columns; each later line is one pose. Columns (any order):

* the position coordinates, required: ``x, y`` / ``x, z`` / ``y, z`` (planar, by plane) or
  ``x, y, z`` (spatial), in m;
* the orientation, optional: planar ``angle``; spatial ``rx, ry, rz`` (degrees; with an Euler
  convention other than cablewec's, :mod:`cablewec.model.orientations`, the sequence's first, second
  and third angles, all three) or a quaternion ``qw, qx, qy, qz`` (normalised; not zero).

A coordinate the file does not give takes the value of a base pose (``--pose``), as the
coordinates a grid does not grid. Blank lines and lines starting with ``#`` are skipped.

A :class:`PoseList` answers what :class:`cablewec.analyses.grid.Grid` answers for a WEC map
(``size``, ``shape``, ``pose_chunk``, ``coordinates`` ...): a map over it has the columns of a
grid map plus ``pose``, the 0-based index of the pose in the file.
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass

import numpy as np

from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec._base.numbers import read_float
from cablewec._base.reading import read_text
from cablewec.analyses.grid import PoseCoordinates, is_pose_list
from cablewec.model.orientations import DEFAULT_EULER, check_sequence
from cablewec.model.pose import pose_to_degrees, spatial_angles
from cablewec.model.robot import Robot

QUATERNION_COLUMNS = ("qw", "qx", "qy", "qz")
#: The :attr:`PoseList.source` of poses given as an array.
ARRAY_SOURCE = "<array>"


@dataclass(frozen=True, eq=False)
class PoseList(PoseCoordinates):
    """Poses in file order.

    Attributes
    ----------
    poses_deg : ndarray, shape (P, pose_dim)
        The poses, angles in degrees of cablewec's convention (``Rz Ry Rx``).
    names : tuple of str
        The pose coordinates a map writes: the positions, and the angles when the file gives an
        orientation.
    pose_names, dim, base
        As :class:`cablewec.analyses.grid.Grid` (``base`` in radians).
    source : str
        The file.
    """

    poses_deg: np.ndarray
    names: tuple[str, ...]
    pose_names: tuple[str, ...]
    dim: int
    base: np.ndarray
    source: str

    @property
    def size(self) -> int:
        return int(self.poses_deg.shape[0])

    @property
    def shape(self) -> tuple[int, ...]:
        return (self.size,)

    def coordinates(self, start: int = 0, stop: int | None = None) -> dict[str, np.ndarray]:
        """``pose`` (the index in the file) and the coordinates of :attr:`names` of poses
        ``start:stop`` (m, degrees)."""
        stop = self.size if stop is None else stop
        out = {"pose": np.arange(start, stop)}
        for n in self.names:
            out[n] = self.poses_deg[start:stop, self.pose_names.index(n)]
        return out

    def pose_chunk(self, start: int, stop: int) -> np.ndarray:
        """Poses ``start:stop``, shape ``(stop - start, pose_dim)``, radians."""
        out = np.array(self.poses_deg[start:stop], float)
        out[:, self.dim:] = np.radians(out[:, self.dim:])
        return out

    def poses(self) -> np.ndarray:
        return self.pose_chunk(0, self.size)

    def to_dict(self) -> dict:
        base = np.array(self.base, float)
        base[self.dim:] = np.degrees(base[self.dim:])
        return {"poses_file": self.source, "points": self.size, "columns": list(self.names),
                "base_pose": dict(zip(self.pose_names, base.tolist(), strict=True)),
                "order": "file order"}


def _header(robot: Robot, header: list[str], src: str, euler: str) -> tuple[list[str], str]:
    """The columns, checked; and the orientation they give: "", "angles" or "quat"."""
    cols = [c.strip() for c in header]
    angles = list(robot.pose_names[robot.dim:])
    valid = list(robot.pose_names) + ([] if robot.planar else list(QUATERNION_COLUMNS))
    for i, c in enumerate(cols):
        if c not in valid:
            raise CablewecError(f"unknown column {c!r}; the columns are {', '.join(valid)}",
                                source=f"{src}:1", field=c or f"column {i + 1}")
        if c in cols[:i]:
            raise CablewecError(f"column {c!r} is given twice", source=f"{src}:1", field=c)
    for c in robot.pose_names[:robot.dim]:
        if c not in cols:
            raise CablewecError(f"missing column {c!r}: a pose file gives the position "
                                f"({', '.join(robot.axis_names)}) of every pose",
                                source=f"{src}:1", field=c)
    has_q = [c for c in QUATERNION_COLUMNS if c in cols]
    has_a = [c for c in angles if c in cols]
    if has_q and has_a:
        raise CablewecError("give the orientation once: angles or a quaternion",
                            source=f"{src}:1", field=has_q[0])
    if has_q:
        miss = [c for c in QUATERNION_COLUMNS if c not in cols]
        if miss:
            raise CablewecError(f"missing column {miss[0]!r}: a quaternion is qw, qx, qy, qz",
                                source=f"{src}:1", field=miss[0])
        return cols, "quat"
    if has_a and euler != DEFAULT_EULER:
        miss = [c for c in angles if c not in cols]
        if miss:
            raise CablewecError(f"missing column {miss[0]!r}: angles in the Euler convention "
                                f"{euler} come three together", source=f"{src}:1",
                                field=miss[0])
    return cols, "angles" if has_a else ""


def no_figure_of(grid, what: str) -> None:
    """Refuse the figure of ``what`` (a result) over a list of poses: the figures draw grids."""
    if is_pose_list(grid):
        raise CablewecError(f"{what} over a list of poses has no figure (a figure draws a "
                            f"grid): use to_pandas() or to_xarray()", field="grid")


def check_pose_source(*, grid_given: bool, poses, euler: str | None) -> None:
    """Refuse a grid and a poses file together, and an Euler convention (of the file's angle
    columns) without a poses file: for the analyses that take either (one line, the field
    ``grid`` or ``euler``)."""
    if poses is not None and grid_given:
        raise CablewecError("give the poses either as a grid or as a poses file (--poses "
                            "FILE.csv), not both", field="grid")
    if poses is None and euler is not None:
        raise CablewecError("an Euler convention is that of the angle columns of a poses file "
                            "(--poses FILE.csv); a gridded angle is rx, ry, rz (Rz Ry Rx)",
                            field="euler")


def read_pose_list(robot: Robot, path, *, euler: str | None = None, base=None) -> PoseList:
    """Read a CSV file of poses (see the module docstring), or take the poses as an array.

    Parameters
    ----------
    robot : Robot
    path : path-like, or array_like, shape (P, pose_dim) or (P, dim)
        The file; or the poses themselves, as the columns of a file with every pose coordinate
        (``x, y, angle`` / ``x, y, z, rx, ry, rz``, m and degrees, the angles in the ``euler``
        convention) or the position only (the orientation from ``base``).
    euler : str, optional
        Euler convention of the angle columns (default cablewec's ``"xyz"``).
    base : ndarray, shape (pose_dim,), optional
        The pose (radians) giving the coordinates the file does not; default all 0.

    Raises
    ------
    CablewecError
        One line naming the file and line, the column and the problem.
    """
    is_file = isinstance(path, str | os.PathLike)
    src = str(path) if is_file else ARRAY_SOURCE
    euler = DEFAULT_EULER if euler is None else check_sequence(euler)
    if euler != DEFAULT_EULER and robot.planar:
        raise CablewecError("a planar robot has one angle, about the plane's normal: Euler "
                            "conventions are for spatial robots", field="euler")
    base = np.zeros(robot.pose_dim) if base is None else np.asarray(base, float)
    if not is_file:
        cols, vals = _array_columns(robot, path)
        return _pose_list(robot, cols, "angles" if len(cols) > robot.dim else "", vals, base,
                          euler, src, lambda i: f"{src}[{i}]")
    text = read_text(path, "a poses file")
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines())
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise CablewecError(f"empty: expected a header naming the columns "
                            f"({','.join(robot.pose_names)}) and one pose per line",
                            source=src)
    rows = list(csv.reader([ln for _, ln in lines]))
    cols, orient = _header(robot, rows[0], src, euler)
    if len(rows) < 2:
        raise CablewecError("no poses: only a header", source=src)
    P = len(rows) - 1
    vals = np.empty((P, len(cols)))
    for r, (row, (lineno, _)) in enumerate(zip(rows[1:], lines[1:], strict=True)):
        where = f"{src}:{lineno}"
        if len(row) != len(cols):
            raise CablewecError(f"expected {len(cols)} values ({', '.join(cols)}), got "
                                f"{len(row)}", source=where)
        for j, (c, cell) in enumerate(zip(cols, row, strict=True)):
            try:
                v = read_float(cell)  # ASCII blanks around it only
            except ValueError:
                raise CablewecError(f"expected a number, got {cell.strip()!r}", source=where,
                                    field=c) from None
            if not math.isfinite(v):
                raise CablewecError(f"must be a finite number, got {cell.strip()}",
                                    source=where, field=c)
            if abs(v) > tol.MAX_INPUT_MAGNITUDE:
                raise CablewecError(f"values must be at most {tol.MAX_INPUT_MAGNITUDE:g} in "
                                    f"magnitude", source=where, field=c)
            vals[r, j] = v
    return _pose_list(robot, cols, orient, vals, base, euler, src,
                      lambda i: f"{src}:{lines[1 + i][0]}")


def _array_columns(robot: Robot, values) -> tuple[list[str], np.ndarray]:
    """The columns and values ``(P, k)`` of poses given as an array (m, degrees)."""
    from cablewec._base import arguments

    vals = arguments.floats(values, "poses", what="pose values")
    if vals.ndim == 0:
        raise CablewecError(f"poses are the path of a poses file (CSV) or an array (P, "
                            f"{robot.pose_dim}), got {arguments.describe(values)}", field="poses")
    if vals.ndim == 1 and vals.size in (robot.dim, robot.pose_dim):
        vals = vals[None, :]
    if vals.ndim != 2 or vals.shape[0] == 0 or vals.shape[1] not in (robot.dim, robot.pose_dim):
        names = ",".join(robot.pose_names)
        raise CablewecError(f"poses as an array have shape (P, {robot.pose_dim}) ({names}; m, "
                            f"degrees) or (P, {robot.dim}) (the position), got {vals.shape}",
                            field="poses")
    if np.any(np.abs(vals) > tol.MAX_INPUT_MAGNITUDE):
        raise CablewecError(f"pose values must be at most {tol.MAX_INPUT_MAGNITUDE:g} in "
                            f"magnitude", field="poses")
    return list(robot.pose_names[:vals.shape[1]]), vals


def _pose_list(robot: Robot, cols: list[str], orient: str, vals: np.ndarray, base: np.ndarray,
               euler: str, src: str, row_source) -> PoseList:
    """The poses of the columns ``cols`` with values ``vals`` ``(P, len(cols))`` (m, degrees),
    the other coordinates from ``base`` (radians); ``row_source(i)``: where row i came from."""
    P = vals.shape[0]
    poses = np.empty((P, robot.pose_dim))
    poses[:] = base
    for j, c in enumerate(cols):
        if c in robot.pose_names:
            k = robot.pose_names.index(c)
            poses[:, k] = np.radians(vals[:, j]) if k >= robot.dim else vals[:, j]
    if orient == "quat":
        q = vals[:, [cols.index(c) for c in QUATERNION_COLUMNS]]
        norms = np.linalg.norm(q, axis=1)
        bad = np.flatnonzero(~(norms > tol.QUATERNION_MIN_NORM))
        if bad.size:
            raise CablewecError(f"a zero quaternion (norm {norms[bad[0]]:g}) is no rotation",
                                source=row_source(int(bad[0])), field="qw")
        poses[:, 3:] = spatial_angles(quats=q)
    elif orient == "angles" and not robot.planar and euler != DEFAULT_EULER:
        poses[:, 3:] = spatial_angles(np.degrees(poses[:, 3:]), euler=euler)
    names = robot.pose_names if orient else robot.pose_names[:robot.dim]
    return PoseList(poses_deg=pose_to_degrees(robot, poses), names=tuple(names),
                    pose_names=tuple(robot.pose_names), dim=robot.dim, base=base, source=src)

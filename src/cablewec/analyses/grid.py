"""Regular grids of poses for WEC maps (paper section 3: Fig. 3, 6 and 8 are WEC maps over x, y).

A grid is given as one spec per gridded pose coordinate, ``AXIS=START:STOP:COUNT``: ``COUNT``
evenly spaced values from ``START`` to ``STOP``, both ends included (:func:`axis_values`). ``AXIS``
is one of the robot's pose coordinates (:attr:`cablewec.model.robot.Robot.pose_names`): a position
axis
(``x``, ``y`` / ``x``, ``z`` / ``y``, ``z`` for a planar robot in plane ``"xy"`` / ``"xz"`` /
``"yz"``; ``x``, ``y``, ``z`` spatial), in m, or an angle (planar ``angle``; spatial ``rx``,
``ry``, ``rz``) in degrees. The coordinates not gridded keep the value of a base pose.

The values are the exact ones of the spec, ``START + i (STOP - START) / (COUNT - 1)`` computed in
rational arithmetic from the decimal texts, each rounded once to the nearest double: with
``x=-1:1:201`` the value 7 is -0.93 exactly as ``float("-0.93")`` (not the
``-0.9299999999999999`` of ``numpy.linspace``), so that a written coordinate is the short text the
spec implies and reads back to the value computed with.

Poses are enumerated in C order over the specs as given: the first spec varies slowest, so that
``values.reshape(grid.shape)[i, j]`` belongs to the first axis' ``i``-th and the second axis'
``j``-th value.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from cablewec._base.errors import CablewecError
from cablewec._base.numbers import read_float, read_fraction, read_int
from cablewec.model.pose import as_poses, parse_pose
from cablewec.model.robot import Robot

#: Largest number of poses a grid may hold.
MAX_GRID_POINTS = 10**9
#: Integers below this are exact doubles (numerators and denominators of :func:`axis_values`).
_EXACT_INT = 2**53


def axis_values(start: str | float, stop: str | float, count: int) -> np.ndarray:
    """``count`` evenly spaced values from ``start`` to ``stop`` (both included), each the
    double nearest to the exact value ``start + i (stop - start) / (count - 1)``.

    ``start`` and ``stop`` are decimal texts (as typed; their value is the decimal written) or
    floats (their exact binary value). The values are computed in rational arithmetic and rounded
    once, so a value with a short decimal form is that decimal's double: its ``repr`` is the
    short text. Vectorised where numerator and denominator are exact doubles (one correctly
    rounded division), else one :class:`fractions.Fraction` per value.

    Examples
    --------
    >>> axis_values("-1", "1", 201)[7], float(np.linspace(-1, 1, 201)[7])
    (np.float64(-0.93), -0.9299999999999999)
    >>> axis_values("0", "1", 4).tolist()
    [0.0, 0.3333333333333333, 0.6666666666666666, 1.0]
    """
    a, b = read_fraction(start) if isinstance(start, str) else Fraction(start), \
        read_fraction(stop) if isinstance(stop, str) else Fraction(stop)
    n = int(count)
    if n == 1:
        return np.array([float(a)])
    span = n - 1
    den = math.lcm(a.denominator, b.denominator)
    ai, bi = a.numerator * (den // a.denominator), b.numerator * (den // b.denominator)
    # value_i = (ai * span + i (bi - ai)) / (den * span)
    lo, hi = ai * span, bi * span
    if max(abs(lo), abs(hi)) < _EXACT_INT and den * span < _EXACT_INT:
        num = ai * span + np.arange(n, dtype=np.int64) * (bi - ai)
        return num.astype(np.float64) / np.float64(den * span)
    return np.array([float(a + (b - a) * Fraction(i, span)) for i in range(n)])



class PoseCoordinates:
    """What a grid and a pose list share: a robot's pose coordinates ``pose_names``, the first
    ``dim`` of them positions (m), the rest angles (degrees)."""

    @property
    def pose_dim(self) -> int:
        return len(self.pose_names)

    def is_angle(self, name: str) -> bool:
        return self.pose_names.index(name) >= self.dim


@dataclass(frozen=True, eq=False)
class Grid(PoseCoordinates):
    """A regular grid of poses.

    Attributes
    ----------
    names : tuple of str
        The gridded pose coordinates, in spec order (e.g. ``("x", "y")``).
    axes : tuple of ndarray
        Each gridded coordinate's values as people give them (m; angles in degrees), shape
        ``(COUNT,)`` each.
    index : tuple of int
        Position of each gridded coordinate in the pose vector.
    base : ndarray, shape (pose_dim,)
        The pose supplying the coordinates not gridded, angles in radians.
    pose_names : tuple of str
        The robot's pose coordinate names.
    dim : int
        Position coordinates of a pose (2 planar, 3 spatial); later ones are angles.
    """

    names: tuple[str, ...]
    axes: tuple[np.ndarray, ...]
    index: tuple[int, ...]
    base: np.ndarray
    pose_names: tuple[str, ...]
    dim: int

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape, one entry per gridded coordinate."""
        return tuple(int(a.size) for a in self.axes)

    @property
    def size(self) -> int:
        """Number of poses P."""
        return math.prod(self.shape)

    def coordinates(self, start: int = 0, stop: int | None = None) -> dict[str, np.ndarray]:
        """The gridded coordinates of poses ``start:stop`` as people read them (m, degrees).

        Returns a mapping name -> array ``(stop - start,)``.
        """
        start, stop = self._range(start, stop)
        idx = np.unravel_index(np.arange(start, stop), self.shape)
        return {n: a[i] for n, a, i in zip(self.names, self.axes, idx, strict=True)}

    def pose_chunk(self, start: int, stop: int) -> np.ndarray:
        """Poses ``start:stop`` (C order), shape ``(stop - start, pose_dim)``, radians."""
        start, stop = self._range(start, stop)
        out = np.empty((stop - start, self.pose_dim))
        out[:] = self.base
        coords = self.coordinates(start, stop)
        for name, j in zip(self.names, self.index, strict=True):
            v = coords[name]
            out[:, j] = np.radians(v) if j >= self.dim else v
        return out

    def poses(self) -> np.ndarray:
        """All poses, shape ``(P, pose_dim)``, radians, C order over the specs."""
        return self.pose_chunk(0, self.size)

    def _range(self, start: int, stop: int | None) -> tuple[int, int]:
        stop = self.size if stop is None else int(stop)
        start = int(start)
        if not 0 <= start <= stop <= self.size:
            raise IndexError(f"pose range {start}:{stop} outside 0:{self.size}")
        return start, stop

    def to_dict(self) -> dict:
        base = self.base.copy()
        base[self.dim:] = np.degrees(base[self.dim:])
        return {
            "axes": {n: {"start": float(a[0]), "stop": float(a[-1]), "count": int(a.size),
                         "unit": "deg" if self.is_angle(n) else "m"}
                     for n, a in zip(self.names, self.axes, strict=True)},
            "shape": list(self.shape),
            "points": self.size,
            "base_pose": dict(zip(self.pose_names, base.tolist(), strict=True)),
            "order": "C (first axis slowest)",
        }


def _unknown_axis(robot: Robot, name: str, spec: str) -> CablewecError:
    names = robot.pose_names
    close = difflib.get_close_matches(name, names, n=1)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    where = f"planar robot in plane {robot.plane}" if robot.planar else "spatial robot"
    return CablewecError(f"unknown axis {name!r} in {spec!r} for a {where} (axes: "
                         f"{', '.join(names)}){hint}", field="grid")


def read_ends(texts, labels, spec: str) -> list[float]:
    """The numbers of a spec's range ends (``START``/``STOP``, ``LO``/``HI``), each finite."""
    ends = []
    for label, text in zip(labels, texts, strict=True):
        try:
            v = read_float(text)
        except ValueError:
            raise CablewecError(f"{label} of {spec!r} is not a number: {text!r}",
                                field="grid") from None
        if not math.isfinite(v):
            raise CablewecError(f"{label} of {spec!r} must be finite, got {text!r}",
                                field="grid")
        ends.append(v)
    return ends


def _parse_spec(robot: Robot, spec: str) -> tuple[str, np.ndarray]:
    form = "expected AXIS=START:STOP:COUNT (e.g. x=-1:1:41)"
    name, eq, rng = spec.partition("=")
    name = name.strip().lower()
    if not eq or not name:
        raise CablewecError(f"{form}, got {spec!r}", field="grid")
    if name not in robot.pose_names:
        raise _unknown_axis(robot, name, spec)
    parts = rng.split(":")
    if len(parts) != 3:
        raise CablewecError(f"{form}, got {spec!r}", field="grid")
    texts = parts[:2]
    ends = read_ends(texts, ("START", "STOP"), spec)
    try:
        count = read_int(parts[2])
    except ValueError:
        raise CablewecError(f"COUNT of {spec!r} must be a positive integer, got "
                            f"{parts[2]!r}", field="grid") from None
    if count <= 0:
        raise CablewecError(f"COUNT of {spec!r} must be a positive integer, got {count}",
                            field="grid")
    if count > MAX_GRID_POINTS:
        raise CablewecError(f"COUNT of {spec!r} is {count}, more than {MAX_GRID_POINTS} points",
                            field="grid")
    if count == 1 and ends[0] != ends[1]:
        raise CablewecError(f"{spec!r} has COUNT 1 but START != STOP; give START == STOP for a "
                            f"single value", field="grid")
    return name, axis_values(texts[0], texts[1], count)


def base_pose_of(robot: Robot, base_pose) -> np.ndarray:
    """A base pose given as ``--pose`` text, numbers (radians) or None (all 0), as ``(pose_dim,)``
    radians."""
    if base_pose is None:
        return np.zeros(robot.pose_dim)
    if isinstance(base_pose, str):
        return parse_pose(robot, base_pose)[0].copy()
    arr = as_poses(robot, base_pose)
    if arr.shape[0] != 1:
        raise CablewecError(f"the base pose is one pose, got {arr.shape[0]}", field="pose")
    return np.array(arr[0], float, copy=True)


def parse_grid(robot: Robot, specs: list[str], base_pose=None) -> Grid:
    """Build a :class:`Grid` from specs ``AXIS=START:STOP:COUNT`` (ends inclusive).

    Parameters
    ----------
    robot : Robot
    specs : list of str
        One spec per gridded pose coordinate, each axis at most once; angles in degrees.
    base_pose : str, array_like or None
        Values of the coordinates not gridded: a ``--pose`` text
        (:func:`cablewec.model.pose.parse_pose`,
        degrees), a pose array ``(pose_dim,)`` in radians, or None (all zero).

    Returns
    -------
    Grid

    Raises
    ------
    CablewecError
        On a malformed spec, unknown or repeated axis, non-finite ends, COUNT not a positive
        integer, or more than :data:`MAX_GRID_POINTS` poses.

    Examples
    --------
    >>> from cablewec.model.robot import Robot
    >>> r = Robot(model="planar", plane="xz", anchors=[[-1, 1], [1, 1]],
    ...           attachments=[[0, 0], [0, 0]], t_min=0, t_max=1)
    >>> g = parse_grid(r, ["x=-1:1:3", "z=0:1:2"], "0,0,90")
    >>> g.shape, g.poses()[1].round(4).tolist()
    ((3, 2), [-1.0, 1.0, 1.5708])
    """
    from cablewec._base import arguments

    arguments.instance(robot, Robot, "robot", "cablewec.load_robot(path)")
    specs = arguments.names(specs, "grid", optional=False)
    if not specs:
        raise CablewecError("give at least one --grid AXIS=START:STOP:COUNT", field="grid")
    base = base_pose_of(robot, base_pose)
    names: list[str] = []
    axes: list[np.ndarray] = []
    for spec in specs:
        name, values = _parse_spec(robot, spec)
        if name in names:
            raise CablewecError(f"axis {name!r} is gridded twice", field="grid")
        names.append(name)
        axes.append(values)
    total = math.prod(a.size for a in axes)
    if total > MAX_GRID_POINTS:
        raise CablewecError(f"the grid has {total} points, more than {MAX_GRID_POINTS}",
                            field="grid")
    for a in axes:
        a.setflags(write=False)
    base.setflags(write=False)
    return Grid(names=tuple(names), axes=tuple(axes),
                index=tuple(robot.pose_names.index(n) for n in names), base=base,
                pose_names=tuple(robot.pose_names), dim=robot.dim)


def is_pose_list(grid) -> bool:
    """Is ``grid`` a list of poses (a dimension ``pose``) rather than a grid?"""
    return not hasattr(grid, "axes")

"""The robot model: frame anchors, platform attachment points, tension bounds, mass, gravity.

A :class:`Robot` is immutable and already validated. Planar robots (``model="planar"``) move in the
plane ``"xy"`` (horizontal: gravity is normal to the plane and has no effect), ``"xz"`` or ``"yz"``
(vertical: gravity acts in the plane); their coordinates are ``(p, q)`` = ``(x, y)``, ``(x, z)``
or ``(y, z)`` and their wrench is ``[f_p, f_q, t]`` with ``t`` the torque about the world axis
normal to the plane: ``+z`` for ``"xy"``, ``+y`` for ``"xz"``, ``+x`` for ``"yz"`` (each the
cross product of the plane's two axes but for ``"xz"``, where ``z x x = +y``). Seen with the
plane's first axis to the right and its second up, ``+z`` (``"xy"``) and ``+x`` (``"yz"``) point
out of the page, ``+y`` (``"xz"``) into it: in plane ``"xz"`` a positive angle or torque turns
clockwise on the page, in ``"xy"`` and ``"yz"`` counter-clockwise.

Spatial robots have 6 dofs and the wrench ``[f_x, f_y, f_z, t_x, t_y, t_z]``.

Points on the platform are given in the platform frame: its origin is the point a pose places
(:mod:`cablewec.model.pose`), the attachment points ``b_i``, the centre of mass ``c`` (``com``,
default
the origin) and the *wrench point* ``p_w`` (``wrench_point``, default the centre of mass): the
point about which every torque of the WEC is taken (Eq. 1-2, :mod:`cablewec.model.wrench_matrix`),
e.g.
a tool tip. With both at the origin (the default) the origin is the centre of mass and the
reference point, as in the paper.

A cable may run over a swivel pulley at its anchor (``pulley_radius``, ``pulley_axis``): its
direction then depends on the pose (:mod:`cablewec.model.pulleys`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from cablewec._base import arguments
from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError
from cablewec.model.pulleys import unit_axis

PLANES = ("xy", "xz", "yz")
#: World axes (0 x, 1 y, 2 z) of a plane's coordinates ``(p, q)`` and of its normal.
PLANE_AXES = {"xy": (0, 1, 2), "xz": (0, 2, 1), "yz": (1, 2, 0)}
MODELS = ("planar", "spatial")


def _floats(val, src, field) -> np.ndarray:
    try:
        return np.array(arguments.floats(val, field, finite=None, what="values"))  # a copy
    except CablewecError as e:
        raise CablewecError(e.message, source=src, field=field) from None


def _per_cable(val, m: int, src, field) -> np.ndarray:
    arr = _floats(val, src, field)
    if arr.shape not in ((), (m,)):
        raise CablewecError(f"expected one number or one per cable ({m}), got shape {arr.shape}",
                            source=src, field=field)
    return np.broadcast_to(arr, (m,)).copy()


def _scalar(val, src, field) -> float:
    try:
        v = arguments.real(val, field, finite=None, what="the value")
    except CablewecError as e:
        raise CablewecError(e.message, source=src, field=field) from None
    if not np.isfinite(v):
        raise CablewecError(f"must be a finite number, got {v}", source=src, field=field)
    _check_magnitude(np.array(v), src, field)
    return v


def _check_magnitude(arr: np.ndarray, src, field) -> None:
    """Refuse numbers beyond ``MAX_INPUT_MAGNITUDE`` (they overflow the solvers' ranges)."""
    big = np.abs(arr) > tol.MAX_INPUT_MAGNITUDE
    if np.any(big):
        v = float(np.asarray(arr)[big].flat[0])
        raise CablewecError(f"values must be at most {tol.MAX_INPUT_MAGNITUDE:g} in magnitude, "
                            f"got {v:g}", source=src, field=field)


@dataclass(frozen=True, eq=False)
class Robot:
    """A cable-driven parallel robot.

    Parameters
    ----------
    model : {"planar", "spatial"}
    anchors : array_like, shape (m, k)
        Cable output points on the frame, world coordinates (k = 2 planar, 3 spatial).
    attachments : array_like, shape (m, k)
        Cable attachment points on the platform, platform frame (relative to its origin).
    t_min, t_max : array_like, shape (m,)
        Cable tension bounds in N, ``0 <= t_min <= t_max``.
    plane : {"xy", "xz", "yz"} or None
        Plane of motion of a planar robot.
    mass : float
        Platform mass in kg; its weight acts along world -z, at the centre of mass.
    gravity : float
        Gravitational acceleration in m/s^2.
    external_wrench : array_like, shape (n,)
        Extra constant wrench, its torque about the wrench point, world axes (planar:
        ``[f_p, f_q, t]``).
    name : str
    com : array_like, shape (k,) or None
        Centre of mass, platform frame; None: the origin.
    wrench_point : array_like, shape (k,) or None
        The point about which the WEC's torques are taken, platform frame; None: the centre of
        mass.
    named_poses : mapping of str to array_like, shape (pose_dim,) or (k,), or None
        Named poses (``home`` ...), angles in radians as :func:`cablewec.model.pose.as_poses` takes
        them; stored with shape ``(pose_dim,)``.
    pulley_radius : array_like, shape (m,) or (), or None
        Radius (m) of a swivel pulley at each cable's anchor, 0 for none (the point anchor);
        one number for all; None: no pulleys (:mod:`cablewec.model.pulleys`).
    pulley_axis : array_like, shape (m, k) or (k,), or None
        The pulleys' swivel axes (world directions, planar: in the plane's coordinates, pointing
        the way the cable runs as it reaches the anchor); stored as unit vectors, zero rows for
        cables without a pulley. Required with ``pulley_radius``.

    Examples
    --------
    >>> r = Robot(model="planar", plane="xy", anchors=[[-1, 0], [1, 0], [0, 1]],
    ...           attachments=[[0, 0]] * 3, t_min=[0] * 3, t_max=[10] * 3)
    >>> r.n, r.m
    (3, 3)
    """

    model: str
    anchors: np.ndarray
    attachments: np.ndarray
    t_min: np.ndarray
    t_max: np.ndarray
    plane: str | None = None
    mass: float = 0.0
    gravity: float = 9.81
    external_wrench: np.ndarray | None = None
    name: str = ""
    source: str | None = field(default=None, compare=False)
    com: np.ndarray | None = None
    wrench_point: np.ndarray | None = None
    named_poses: dict | None = None
    pulley_radius: np.ndarray | None = None
    pulley_axis: np.ndarray | None = None

    def __post_init__(self) -> None:
        src = self.source
        if not isinstance(self.model, str) or self.model not in MODELS:
            raise CablewecError(f"model must be 'planar' or 'spatial', got {self.model!r}",
                                source=src, field="model")
        k = 2 if self.model == "planar" else 3
        if self.model == "planar":
            if not isinstance(self.plane, str) or self.plane not in PLANES:
                raise CablewecError(f"plane must be 'xy', 'xz' or 'yz', got {self.plane!r}",
                                    source=src, field="plane")
        elif self.plane is not None:
            raise CablewecError("only planar robots have a plane", source=src, field="plane")
        anchors = _floats(self.anchors, src, "cable.anchor")
        attach = _floats(self.attachments, src, "cable.attachment")
        if anchors.ndim != 2 or anchors.shape[1] != k:
            raise CablewecError(f"anchors must have shape (m, {k}), got {anchors.shape}",
                                source=src, field="cable.anchor")
        if attach.shape != anchors.shape:
            raise CablewecError(f"attachments must have shape {anchors.shape}, got {attach.shape}",
                                source=src, field="cable.attachment")
        m = anchors.shape[0]
        if m < 2:
            raise CablewecError(f"a robot needs at least 2 cables, got {m}", source=src,
                                field="cable")
        t_min = _per_cable(self.t_min, m, src, "tension.min")
        t_max = _per_cable(self.t_max, m, src, "tension.max")
        n = 3 if self.model == "planar" else 6
        ext = (np.zeros(n) if self.external_wrench is None
               else _floats(self.external_wrench, src, "platform.external_wrench"))
        if ext.shape != (n,):
            raise CablewecError(f"external_wrench must have {n} components, got {ext.size}",
                                source=src, field="platform.external_wrench")
        com = np.zeros(k) if self.com is None else _floats(self.com, src, "platform.com")
        wp = com.copy() if self.wrench_point is None else _floats(self.wrench_point, src,
                                                                  "platform.wrench_point")
        for name, arr in (("platform.com", com), ("platform.wrench_point", wp)):
            if arr.shape != (k,):
                raise CablewecError(f"expected {k} numbers (a point in the platform frame), got "
                                    f"shape {arr.shape}", source=src, field=name)
        for name, arr in (("cable.anchor", anchors), ("cable.attachment", attach),
                          ("tension", t_min), ("tension", t_max),
                          ("platform.external_wrench", ext), ("platform.com", com),
                          ("platform.wrench_point", wp)):
            if not np.all(np.isfinite(arr)):
                raise CablewecError("values must be finite numbers", source=src, field=name)
            _check_magnitude(arr, src, name)
        mass = _scalar(self.mass, src, "platform.mass")
        gravity = _scalar(self.gravity, src, "gravity")
        if mass < 0:
            raise CablewecError(f"mass must be >= 0, got {mass}", source=src,
                                field="platform.mass")
        if gravity < 0:
            raise CablewecError("gravity must be >= 0 (it acts along world -z)", source=src,
                                field="gravity")
        bad = np.flatnonzero(t_min < 0)
        if bad.size:
            raise CablewecError(f"cable {bad[0] + 1}: tension min must be >= 0, got "
                                f"{t_min[bad[0]]}", source=src, field="tension.min")
        bad = np.flatnonzero(t_min > t_max)
        if bad.size:
            i = bad[0]
            raise CablewecError(f"cable {i + 1}: tension min {t_min[i]} > max {t_max[i]}",
                                source=src, field="tension")
        for attr, val in (("anchors", anchors), ("attachments", attach), ("t_min", t_min),
                          ("t_max", t_max), ("external_wrench", ext), ("com", com),
                          ("wrench_point", wp)):
            val.setflags(write=False)
            object.__setattr__(self, attr, val)
        object.__setattr__(self, "named_poses", self._named_poses(k))
        if self.pulley_radius is not None or self.pulley_axis is not None:
            radius, axis = self._pulleys(m, k)
            object.__setattr__(self, "pulley_radius", radius)
            object.__setattr__(self, "pulley_axis", axis)
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "gravity", gravity)

    def _pulleys(self, m: int, k: int) -> tuple[np.ndarray, np.ndarray]:
        """The swivel pulleys, validated: radii ``(m,)`` (0: none) and unit axes ``(m, k)``
        (zero rows where the radius is 0), both read-only (:mod:`cablewec.model.pulleys`)."""
        src = self.source
        if self.pulley_radius is None or self.pulley_axis is None:
            raise CablewecError("pulleys need both a radius and an axis per cable", source=src,
                                field="cable.pulley")
        radius = _per_cable(self.pulley_radius, m, src, "cable.pulley.radius")
        axis = _floats(self.pulley_axis, src, "cable.pulley.axis")
        if axis.shape == (k,):
            axis = np.broadcast_to(axis, (m, k))
        if axis.shape != (m, k):
            raise CablewecError(f"expected one axis of {k} numbers per cable, got shape "
                                f"{axis.shape}", source=src, field="cable.pulley.axis")
        for i in range(m):
            fld = f"cable[{i + 1}].pulley.radius"
            if not np.isfinite(radius[i]):
                raise CablewecError(f"must be a finite number, got {radius[i]}", source=src,
                                    field=fld)
            _check_magnitude(radius[i:i + 1], src, fld)
            if radius[i] < 0:
                raise CablewecError(f"must be >= 0 (m; 0 is a point anchor), got "
                                    f"{radius[i]:g}", source=src, field=fld)
        unit = np.zeros((m, k))
        for i in np.flatnonzero(radius > 0):
            unit[i] = unit_axis(axis[i], source=src, field=f"cable[{i + 1}].pulley.axis")
        radius.setflags(write=False)
        unit.setflags(write=False)
        return radius, unit

    def _named_poses(self, k: int) -> dict:
        """The named poses, validated, each read-only with shape ``(pose_dim,)`` (radians)."""
        out = {}
        if self.named_poses is not None and not isinstance(self.named_poses, Mapping):
            raise CablewecError(f"named poses are a mapping of names to poses, got "
                                f"{arguments.describe(self.named_poses)}", source=self.source,
                                field="poses")
        for name, val in (self.named_poses or {}).items():
            fld = f"poses.{name}"
            if not isinstance(name, str) or not name or not name.isprintable():
                raise CablewecError(f"a pose name is printable text, got {name!r}",
                                    source=self.source, field="poses")
            arr = _floats(val, self.source, fld)
            full = 3 if self.model == "planar" else 6
            if arr.shape not in ((k,), (full,)):
                raise CablewecError(f"a {self.model} pose has {k} or {full} numbers, got shape "
                                    f"{arr.shape}", source=self.source, field=fld)
            if not np.all(np.isfinite(arr)):
                raise CablewecError("values must be finite numbers", source=self.source,
                                    field=fld)
            _check_magnitude(arr, self.source, fld)
            arr = np.concatenate([arr, np.zeros(full - arr.size)])
            arr.setflags(write=False)
            out[name] = arr
        return out

    # -- sizes -------------------------------------------------------------------------------
    @property
    def planar(self) -> bool:
        return self.model == "planar"

    @property
    def n(self) -> int:
        """Platform degrees of freedom (wrench components): 3 planar, 6 spatial."""
        return 3 if self.planar else 6

    @property
    def m(self) -> int:
        """Number of cables."""
        return int(self.anchors.shape[0])

    @property
    def dim(self) -> int:
        """Coordinates of a point: 2 planar, 3 spatial."""
        return 2 if self.planar else 3

    @property
    def pose_dim(self) -> int:
        """Numbers of a full pose: planar ``(p, q, angle)``, spatial ``(x, y, z, rx, ry, rz)``."""
        return 3 if self.planar else 6

    @property
    def axis_names(self) -> tuple[str, ...]:
        """World coordinate names of a position: ``('x','y')``, ``('x','z')``, ``('x','y','z')``."""
        if self.planar:
            return (self.plane[0], self.plane[1])
        return ("x", "y", "z")

    @property
    def pose_names(self) -> tuple[str, ...]:
        """Names of the pose coordinates, in the order ``--pose`` takes them."""
        if self.planar:
            return (*self.axis_names, "angle")
        return ("x", "y", "z", "rx", "ry", "rz")

    @property
    def length_scale(self) -> float:
        """A characteristic length (m): the largest coordinate of an anchor or a platform point
        (attachment, centre of mass, wrench point), or pulley radius, at least 1e-300."""
        radius = 0.0 if self.pulley_radius is None else float(self.pulley_radius.max())
        return float(max(np.abs(self.anchors).max(), np.abs(self.attachments).max(),
                         np.abs(self.com).max(initial=0.0),
                         np.abs(self.wrench_point).max(initial=0.0), radius, 1e-300))

    @property
    def has_pulleys(self) -> bool:
        """True if some cable runs over a swivel pulley of positive radius."""
        return self.pulley_radius is not None and bool(np.any(self.pulley_radius > 0))

    @property
    def offset(self) -> bool:
        """True if the centre of mass or the wrench point is off the platform frame's origin."""
        return bool(np.any(self.com != 0.0) or np.any(self.wrench_point != 0.0))

    def select_cables(self, cables) -> Robot:
        """A copy with only the cables ``cables`` (0-based indices), in that order: each keeps
        its anchor, pulley, attachment and tension bounds.

        Examples
        --------
        >>> r = Robot(model="planar", plane="xy", anchors=[[-1, 0], [1, 0], [0, 1]],
        ...           attachments=[[0, 0]] * 3, t_min=[0] * 3, t_max=[10, 20, 30])
        >>> r.select_cables([2, 0]).t_max.tolist()
        [30.0, 10.0]
        """
        idx = np.asarray(cables, dtype=np.int64)
        return dataclasses.replace(self, anchors=self.anchors[idx],
                                   attachments=self.attachments[idx], t_min=self.t_min[idx],
                                   t_max=self.t_max[idx], **self._pulleys_of(idx))

    def with_anchor_order(self, order) -> Robot:
        """A copy whose cable ``i`` runs to anchor ``order[i]`` (0-based, a permutation): the
        topology (cable-to-anchor assignment) changes; each anchor keeps its pulley, each cable
        its attachment and tension bounds."""
        idx = np.asarray(order, dtype=np.int64)
        if sorted(idx.tolist()) != list(range(self.m)):
            raise CablewecError(f"an anchor order is a permutation of 0..{self.m - 1}, got "
                                f"{idx.tolist()}", field="topology")
        return dataclasses.replace(self, anchors=self.anchors[idx], **self._pulleys_of(idx))

    def _pulleys_of(self, idx: np.ndarray) -> dict:
        """The pulleys of the anchors ``idx``, in that order, as keywords of a copy."""
        if self.pulley_radius is None:
            return {}
        return {"pulley_radius": self.pulley_radius[idx], "pulley_axis": self.pulley_axis[idx]}

    def with_layout(self, *, anchors=None, attachments=None) -> Robot:
        """A copy with other anchors ``(m, k)`` (world) and / or attachments ``(m, k)``
        (platform frame); validated as any robot."""
        return dataclasses.replace(self, anchors=self.anchors if anchors is None else anchors,
                                   attachments=(self.attachments if attachments is None
                                                else attachments))

    def with_tension(self, t_min=None, t_max=None) -> Robot:
        """A copy with other tension bounds (scalars or shape (m,))."""
        return dataclasses.replace(self, t_min=self.t_min if t_min is None else t_min,
                                   t_max=self.t_max if t_max is None else t_max)

    def to_dict(self) -> dict:
        d = {"name": self.name, "model": self.model}
        if self.planar:
            d["plane"] = self.plane
        d.update(gravity=self.gravity, mass=self.mass,
                 external_wrench=self.external_wrench.tolist())
        if self.offset:
            d.update(com=self.com.tolist(), wrench_point=self.wrench_point.tolist())
        if self.named_poses:
            k = self.dim
            d["poses"] = {name: [*p[:k].tolist(), *np.degrees(p[k:]).tolist()]
                          for name, p in self.named_poses.items()}
        d["cables"] = [{"anchor": a.tolist(), "attachment": b.tolist(), "tension": [lo, hi]}
                       for a, b, lo, hi in zip(self.anchors, self.attachments,
                                               self.t_min.tolist(), self.t_max.tolist(),
                                               strict=True)]
        if self.has_pulleys:
            for c, radius, axis in zip(d["cables"], self.pulley_radius, self.pulley_axis,
                                       strict=True):
                if radius > 0:
                    c["pulley"] = {"radius": float(radius), "axis": axis.tolist()}
        return d

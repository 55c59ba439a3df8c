"""Which features of the robot model a robot uses, and the one check of what an analysis covers.

The engine, the HiGHS reference and every other computation that builds the wrench matrix
through :mod:`cablewec.model.wrench_matrix` see the whole robot model. A few analyses carry a second
description of the geometry of their own -- interval enclosures (``certify``), derivatives of the
wrench matrix (certify's tension test), another program's file format (the CASPR export). Each
declares the features it covers as a frozenset of the names below, and calls
:func:`require_features` (or :func:`covers`, to pick a route) before it answers: a robot with a
feature it does not cover is refused with one line naming the feature and the robot file's field,
never answered by a model that ignores part of the robot.

Every field of :class:`cablewec.model.robot.Robot` is either part of the base model every analysis
covers (:data:`BASE_FIELDS`) or belongs to a feature of :data:`FEATURES`;
``tests/test_features.py`` fails when a field is added to ``Robot`` without a decision here, so
that a new robot feature (obstacles, inertia, elastic cables ...) cannot reach an analysis that
silently ignores it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from cablewec._base.errors import CablewecError
from cablewec.model.robot import Robot


@dataclass(frozen=True)
class Feature:
    """A robot-model feature: its name, the robot file field that gives it, the ``Robot``
    fields it lives in, and the test of whether a robot uses it."""

    name: str
    field: str
    robot_fields: tuple[str, ...]
    used: Callable[[Robot], bool]
    what: str


def _nonzero(x) -> bool:
    return x is not None and bool(np.any(np.asarray(x) != 0.0))


#: The features of the robot model beyond point anchors and point attachments, per-cable
#: tension bounds, and gravity on a point mass at the platform origin.
FEATURES: dict[str, Feature] = {f.name: f for f in (
    Feature("pulleys", "cable.pulley", ("pulley_radius", "pulley_axis"),
            lambda r: r.has_pulleys, "swivel pulleys at the anchors"),
    Feature("com", "platform.com", ("com",),
            lambda r: _nonzero(r.com), "a centre of mass off the platform origin"),
    Feature("wrench_point", "platform.wrench_point", ("wrench_point",),
            lambda r: _nonzero(r.wrench_point), "a wrench point off the platform origin"),
    Feature("external_wrench", "platform.external_wrench", ("external_wrench",),
            lambda r: _nonzero(r.external_wrench), "a constant external wrench"),
)}

#: ``Robot`` fields of the base model, which every analysis covers.
BASE_FIELDS = frozenset({"model", "anchors", "attachments", "t_min", "t_max", "plane", "mass",
                         "gravity", "name", "source", "named_poses"})

#: Every feature: what the wrench matrix, the engine and HiGHS cover.
ALL = frozenset(FEATURES)


def robot_features(robot: Robot) -> frozenset[str]:
    """The names of the :data:`FEATURES` that ``robot`` uses."""
    return frozenset(name for name, f in FEATURES.items() if f.used(robot))


def covers(robot: Robot, supported: frozenset[str]) -> bool:
    """Whether an analysis covering the features ``supported`` covers ``robot``."""
    return robot_features(robot) <= supported


def require_features(robot: Robot, supported: frozenset[str], *, analysis: str,
                     hint: str = "") -> None:
    """Refuse ``robot`` (:class:`CablewecError` naming the robot file and the field) if it uses a
    feature that ``analysis`` does not cover.

    Parameters
    ----------
    robot : Robot
    supported : frozenset of str
        The names of :data:`FEATURES` the analysis covers.
    analysis : str
        The analysis, as the message names it (e.g. ``"certify"``).
    hint : str
        What the user can do instead, appended to the message.
    """
    unknown = set(supported) - set(FEATURES)
    if unknown:
        raise ValueError(f"unknown robot features {sorted(unknown)}")
    missing = sorted(robot_features(robot) - supported)
    if missing:
        f = FEATURES[missing[0]]
        raise CablewecError(f"{analysis} does not cover robots with {f.what}"
                            + (f"; {hint}" if hint else ""), source=robot.source,
                            field=f.field)
